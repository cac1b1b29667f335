//! Hard-sphere (impulse) contacts against exact results (thesis §6.1, METHOD-NOTES §9).

use floe_contact::{ContactModel, Material, MaterialTable};
use floe_step::d3::body::math::{Rotation, Vector};
use floe_step::d3::body::{BodySet, BodyShape, Motion, RigidBody, Shape};
use floe_step::d3::contact::ContactSettings;
use floe_step::d3::DemSimulation;
use std::sync::Arc;

fn materials(restitution: f64, friction: f64) -> MaterialTable {
    let mut m = MaterialTable::default();
    m.add(Material { restitution, friction, stiffness: 1e5, model: ContactModel::Hard, ..Material::default() })
        .unwrap();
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

/// METHOD-NOTES §9 / (4.21–4.23): a tilted box hitting a frictionless plane at one corner.
/// Through the impulse the tangential momentum and the angular momentum about the contact
/// point are conserved, and the kinetic energy falls by ½(1−ε²) v_n² / K, with K the inverse
/// effective mass of the corner along the normal.
#[test]
fn tilted_box_impulse_conserves_tangential_and_angular_momentum() {
    use floe_step::d3::contact::geometry::{manifold_contacts, ManifoldScratch};
    use floe_step::d3::contact::hard::{resolve_impulses, HardSettings, ImpulsePoint};
    for eps in [0.0, 0.5, 1.0] {
        let shape = Arc::new(BodyShape::new(Shape::Cuboid { half_extents: Vector::new(0.05, 0.1, 0.3) }).unwrap());
        let rotation = Rotation::from_scaled_axis(Vector::new(0.4, -0.3, 0.2));
        let mut bx = RigidBody::new(shape, Vector::zeros(), rotation, Some(917.0), None, Motion::Dynamic).unwrap();
        // Put the lowest corner just into the floor, moving down, sideways and spinning.
        let (lo, _) = bx.shape.aabb(&bx.origin(), &bx.state.rotation);
        bx.state.com.z -= lo.z + 1e-6;
        bx.set_velocity(Vector::new(0.3, -0.2, -2.0), Vector::new(1.0, 0.5, -0.7));
        let mut bodies = vec![bx, floor()];
        let mut found = Vec::new();
        manifold_contacts(&bodies[0], &bodies[1], 0.0, &mut ManifoldScratch::default(), &mut found);
        assert_eq!(found.len(), 1, "one corner touches: {found:?}");
        let c = found[0];
        let before = bodies[0].clone();
        let k = before.inverse_effective_mass(&c.point, &c.normal);
        let v_n = -before.velocity_at(&c.point).dot(&c.normal); // floor is b, box is a: v_rel = −v_box
        let mut points = vec![ImpulsePoint::new(0, 1, c, eps, 0.0, 0.1)];
        let settings = HardSettings { correction_fraction: 0.0, ..HardSettings::default() };
        resolve_impulses(&mut bodies, &mut points, 1e-4, &settings);
        let after = &bodies[0];
        let p0 = before.state.velocity * before.mass();
        let p1 = after.state.velocity * after.mass();
        let l0 = before.angular_momentum_about(&c.point);
        let l1 = after.angular_momentum_about(&c.point);
        let de = after.kinetic_energy() - before.kinetic_energy();
        let de_exact = -0.5 * (1.0 - eps * eps) * v_n * v_n / k;
        println!(
            "eps {eps}: Δp_t {:.2e}, ΔL {:.2e}, ΔE {de:.6e} (exact {de_exact:.6e})",
            (p1 - p0).xy().norm(),
            (l1 - l0).norm()
        );
        assert!((p1 - p0).xy().norm() < 1e-12 * p0.norm());
        assert!((l1 - l0).norm() < 1e-12 * l0.norm().max(1.0));
        assert!((de - de_exact).abs() < 1e-9 * before.kinetic_energy(), "ΔE {de} vs {de_exact}");
        // The corner leaves at −ε times its approach speed.
        let v_after = -bodies[0].velocity_at(&c.point).dot(&c.normal);
        assert!((v_after + eps * v_n).abs() < 1e-9, "corner speed {v_after} vs {}", -eps * v_n);
    }
}

/// A tilted box with ε = 0.5 dropped on a plane comes to rest: after 5 s its penetration is
/// under 1% of its size, and for a further 5 s its kinetic energy stays below 1e-6 of its
/// initial potential energy (no jitter, no energy gain).
#[test]
fn dropped_box_comes_to_rest() {
    let g = 9.81;
    let half = Vector::new(0.05, 0.05, 0.05);
    let shape = Arc::new(BodyShape::new(Shape::Cuboid { half_extents: half }).unwrap());
    let rotation = Rotation::from_scaled_axis(Vector::new(0.3, 0.2, 0.1));
    let bx = RigidBody::new(shape, Vector::new(0.0, 0.0, 0.3), rotation, Some(500.0), None, Motion::Dynamic).unwrap();
    let pe0 = bx.mass() * g * (0.3 - 0.05);
    let mut set = BodySet::new(Vector::new(0.0, 0.0, -g));
    set.push(bx);
    set.push(floor());
    let mut sim = DemSimulation::new(set, materials(0.5, 0.0), ContactSettings::default(), None, 1).unwrap();
    sim.advance_to(5.0).unwrap();
    let mut worst_ke: f64 = 0.0;
    let mut worst_pen: f64 = 0.0;
    let weight = sim.bodies.bodies[0].mass() * g;
    let impulse0 = sim.contact_impulses()[1];
    let t0 = sim.time();
    while sim.time() < 10.0 {
        sim.step().unwrap();
        let b = &sim.bodies.bodies[0];
        worst_ke = worst_ke.max(b.kinetic_energy());
        let (lo, _) = b.shape.aabb(&b.origin(), &b.state.rotation);
        worst_pen = worst_pen.max(-lo.z);
    }
    let floor_force = (sim.contact_impulses()[1] - impulse0) / (sim.time() - t0);
    println!(
        "dt {:.2e}: largest KE/PE0 over 5–10 s {:.2e}, penetration {:.2e} of the size, floor force / weight {:?}",
        sim.last_dt(),
        worst_ke / pe0,
        worst_pen / 0.1,
        (floor_force / weight).as_slice()
    );
    // At rest the floor carries the weight: the impulses remove exactly what gravity adds.
    assert!((floor_force.z / weight + 1.0).abs() < 1e-3 && floor_force.xy().norm() < 1e-3 * weight);
    assert!(worst_pen < 0.01 * 0.1, "penetration {worst_pen}");
    assert!(worst_ke < 1e-6 * pe0, "kinetic energy {worst_ke} vs potential {pe0}");
}
