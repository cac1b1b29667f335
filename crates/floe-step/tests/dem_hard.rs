//! Hard-sphere (impulse) contacts against exact results (thesis §6.1, METHOD-NOTES §9).

use floe_contact::{ContactModel, Material, MaterialTable};
use floe_step::d3::body::math::{Rotation, Vector};
use floe_step::d3::body::{BodySet, BodyShape, Motion, RigidBody, Shape};
use floe_step::d3::contact::ContactSettings;
use floe_step::d3::DemSimulation;
use std::sync::Arc;

fn materials(restitution: f64, friction: f64) -> MaterialTable {
    let mut m = MaterialTable::default();
    m.add(Material { restitution, friction, stiffness: 1e5, model: ContactModel::Hard }).unwrap();
    m
}

fn ball(radius: f64, at: Vector, density: f64) -> RigidBody {
    let shape = Arc::new(BodyShape::new(Shape::Ball { radius }).unwrap());
    RigidBody::new(shape, at, Rotation::identity(), Some(density), None, Motion::Dynamic).unwrap()
}

fn floor() -> RigidBody {
    let shape = Arc::new(BodyShape::new(Shape::HalfSpace { normal: Vector::z() }).unwrap());
    RigidBody::new(shape, Vector::zeros(), Rotation::identity(), None, None, Motion::Fixed).unwrap()
}

/// Thesis §6.1.1, (6.1): two identical spheres, b at rest, a at u: after the collision
/// u_a' = u(1−ε)/2, u_b' = u(1+ε)/2. Exact shapes: to 1e-6 relative.
#[test]
fn central_collision_of_two_spheres_matches_6_1() {
    for eps in [1.0, 0.0, 0.5] {
        let mut set = BodySet::new(Vector::zeros());
        let mut a = ball(0.1, Vector::new(-0.3, 0.0, 0.0), 1000.0);
        a.set_velocity(Vector::new(1.0, 0.0, 0.0), Vector::zeros());
        set.push(a);
        set.push(ball(0.1, Vector::new(0.0, 0.0, 0.0), 1000.0));
        let mut sim = DemSimulation::new(set, materials(eps, 0.0), ContactSettings::default(), Some(1e-3), 1).unwrap();
        sim.advance_to(0.5).unwrap();
        let (ua, ub) = (sim.bodies.bodies[0].state.velocity, sim.bodies.bodies[1].state.velocity);
        let (ea, eb) = ((1.0 - eps) / 2.0, (1.0 + eps) / 2.0);
        println!("eps {eps}: ua {:.9} (exact {ea}), ub {:.9} (exact {eb})", ua.x, ub.x);
        assert!((ua.x - ea).abs() < 1e-6 && (ub.x - eb).abs() < 1e-6, "eps {eps}: {ua:?} {ub:?}");
        assert!(ua.yz().norm() < 1e-12 && ub.yz().norm() < 1e-12);
    }
}

/// Thesis §6.1.2, (6.2): a sphere dropped from h0 = 0.5 m onto a plane rebounds to
/// h_k = ε^{2k} h0 at times t_k = √(2h0/g)(1 + 2ε(1−ε^k)/(1−ε)) of the k-th impact.
#[test]
fn bouncing_sphere_matches_6_2() {
    let (g, h0, r, eps) = (9.81, 0.5, 0.05, 0.8);
    let mut set = BodySet::new(Vector::new(0.0, 0.0, -g));
    set.push(ball(r, Vector::new(0.0, 0.0, h0 + r), 1000.0));
    set.push(floor());
    let mut sim = DemSimulation::new(set, materials(eps, 0.0), ContactSettings::default(), Some(2e-5), 1).unwrap();
    let t_fall = (2.0 * h0 / g).sqrt();
    let impact_time = |k: i32| t_fall * (1.0 + 2.0 * eps * (1.0 - eps.powi(k)) / (1.0 - eps));
    let mut peaks = Vec::new();
    let mut impacts = Vec::new();
    let mut last_vz = 0.0;
    let mut peak: f64 = 0.0;
    while impacts.len() < 6 {
        sim.step().unwrap();
        assert!(
            sim.time() < 10.0,
            "only {} impacts by t = 10 s; z = {}",
            impacts.len(),
            sim.bodies.bodies[0].state.com.z
        );
        let s = sim.bodies.bodies[0].state;
        let vz = s.velocity.z;
        if last_vz < 0.0 && vz > 0.0 {
            impacts.push(sim.time());
            if impacts.len() > 1 {
                peaks.push(peak);
            }
            peak = 0.0;
        }
        peak = peak.max(s.com.z - r);
        last_vz = vz;
    }
    for k in 1..=5 {
        let h = eps.powi(2 * k) * h0;
        let t = impact_time(k);
        let (hs, ts) = (peaks[k as usize - 1], impacts[k as usize]);
        println!("rebound {k}: height {hs:.6} (exact {h:.6}), impact time {ts:.6} (exact {t:.6})");
        assert!((hs / h - 1.0).abs() < 5e-3, "rebound {k} height {hs} vs {h}");
        assert!((ts / t - 1.0).abs() < 5e-3, "impact {k} time {ts} vs {t}");
    }
}
