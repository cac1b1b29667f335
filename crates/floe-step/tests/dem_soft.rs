//! Soft-sphere contacts against exact results (thesis 4.37–4.47, METHOD-NOTES §10).

use floe_contact::material::contact_time;
use floe_contact::{ContactModel, Material, MaterialTable};
use floe_step::d3::contact::ContactSettings;
use std::sync::Arc;

fn soft(restitution: f64, friction: f64, stiffness: f64) -> MaterialTable {
    let mut m = MaterialTable::default();
    m.add(Material { restitution, friction, stiffness, model: ContactModel::Soft, ..Material::default() }).unwrap();
    m
}

/// Times at which a signed distance history crosses zero, linearly interpolated.
fn crossings(history: &[(f64, f64)]) -> Vec<f64> {
    history
        .windows(2)
        .filter(|w| (w[0].1 >= 0.0) != (w[1].1 >= 0.0))
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * w[0].1 / (w[0].1 - w[1].1))
        .collect()
}

mod d3 {
    use super::*;
    use floe_step::d3::body::math::{Rotation, Vector};
    use floe_step::d3::body::{BodySet, BodyShape, Motion, RigidBody, Shape};
    use floe_step::d3::DemSimulation;

    pub fn ball(radius: f64, at: Vector) -> RigidBody {
        let shape = Arc::new(BodyShape::new(Shape::Ball { radius }).unwrap());
        RigidBody::new(shape, at, Rotation::identity(), Some(1000.0), None, Motion::Dynamic).unwrap()
    }

    pub fn plane(normal: Vector) -> RigidBody {
        let shape = Arc::new(BodyShape::new(Shape::HalfSpace { normal }).unwrap());
        RigidBody::new(shape, Vector::zeros(), Rotation::identity(), None, None, Motion::Fixed).unwrap()
    }

    /// Normal impact without gravity, against a wall (`pair = false`) or a second sphere at rest:
    /// returns (measured ε, measured t_c, exact t_c (4.45)).
    pub fn impact(eps: f64, pair: bool, steps_per_contact: f64) -> (f64, f64, f64) {
        let (r, k_n, u) = (0.05, 1e5, 1.0);
        let mut set = BodySet::new(Vector::zeros());
        let mut a = ball(r, Vector::new(-r - 0.01, 0.0, 0.0));
        a.set_velocity(Vector::new(u, 0.0, 0.0), Vector::zeros());
        let m = a.mass();
        set.push(a);
        set.push(if pair { ball(r, Vector::new(r, 0.0, 0.0)) } else { plane(Vector::new(-1.0, 0.0, 0.0)) });
        let m_eff = if pair { m / 2.0 } else { m };
        let tc = contact_time(eps, k_n, m_eff);
        let settings = ContactSettings { steps_per_contact, ..ContactSettings::default() };
        let mut sim = DemSimulation::new(set, soft(eps, 0.0, k_n), settings, None, 1).unwrap();
        let gap = |s: &DemSimulation| {
            let xa = s.bodies.bodies[0].state.com.x;
            if pair {
                s.bodies.bodies[1].state.com.x - xa - 2.0 * r
            } else {
                -xa - r
            }
        };
        let mut history = vec![(0.0, gap(&sim))];
        while sim.time() < 0.01 / u + 3.0 * tc {
            sim.step().unwrap();
            history.push((sim.time(), gap(&sim)));
        }
        let x = crossings(&history);
        assert_eq!(x.len(), 2, "one contact: {x:?}");
        let b = &sim.bodies.bodies;
        let v_rel_after = if pair { b[1].state.velocity.x - b[0].state.velocity.x } else { -b[0].state.velocity.x };
        (v_rel_after / u, x[1] - x[0], tc)
    }
}

/// Normal impact on a wall and between two spheres: restitution equals ε within 1% and contact
/// time equals (4.45) within 2%, for ε ∈ {0.5, 0.8, 0.95}. METHOD-NOTES §10 measured a
/// restitution scatter of about ±1.1|ln ε|/N over contact phases for N steps per contact, so
/// these tests run at N = 100 (ε = 0.5 needs N ≳ 80 for 1%); at N = 50 (the default) they
/// are printed too. t_c/Δt is not an integer here (the contact starts between steps).
#[test]
fn soft_normal_impact_gives_restitution_and_contact_time() {
    for pair in [false, true] {
        for eps in [0.5, 0.8, 0.95] {
            let (e50, t50, _) = d3::impact(eps, pair, 50.0);
            let (e, t, tc) = d3::impact(eps, pair, 100.0);
            println!(
                "{} ε {eps}: N=100 ε {e:.5} ({:+.3}%), t_c {t:.6e} ({:+.3}%); N=50 ε {:+.3}%, t_c {:+.3}%",
                if pair { "sphere pair" } else { "wall" },
                100.0 * (e / eps - 1.0),
                100.0 * (t / tc - 1.0),
                100.0 * (e50 / eps - 1.0),
                100.0 * (t50 / tc - 1.0)
            );
            assert!((e / eps - 1.0).abs() < 0.01, "ε {eps}: measured {e}");
            assert!((t / tc - 1.0).abs() < 0.02, "ε {eps}: contact time {t} vs {tc}");
        }
    }
}

/// A free sphere rolling without slip down an incline (tan θ < 7μ/2) accelerates at
/// 5/7 g sin θ (I = 2/5 m r²), within 1%.
#[test]
fn sphere_rolls_down_an_incline_at_five_sevenths_g_sin_theta() {
    use floe_step::d3::body::math::Vector;
    use floe_step::d3::body::BodySet;
    use floe_step::d3::DemSimulation;
    let (g, theta, r, k_n, mu) = (9.81_f64, 20f64.to_radians(), 0.05, 1e5, 0.5);
    let normal = Vector::new(theta.sin(), 0.0, theta.cos());
    let down = Vector::new(theta.cos(), 0.0, -theta.sin());
    let mut set = BodySet::new(Vector::new(0.0, 0.0, -g));
    let probe = d3::ball(r, Vector::zeros());
    let sink = probe.mass() * g * theta.cos() / k_n;
    set.push(d3::ball(r, normal * (r - sink)));
    set.push(d3::plane(normal));
    let mut sim = DemSimulation::new(set, soft(0.5, mu, k_n), ContactSettings::default(), None, 1).unwrap();
    sim.advance_to(0.2).unwrap();
    let (t1, v1) = (sim.time(), sim.bodies.bodies[0].state.velocity.dot(&down));
    sim.advance_to(1.0).unwrap();
    let (t2, v2) = (sim.time(), sim.bodies.bodies[0].state.velocity.dot(&down));
    let a = (v2 - v1) / (t2 - t1);
    let exact = 5.0 / 7.0 * g * theta.sin();
    let b = &sim.bodies.bodies[0];
    let slip = (b.state.velocity + b.state.angular_velocity.cross(&(-normal * r))).norm();
    println!(
        "rolling: a = {a:.5} m/s² (exact {exact:.5}, {:+.3}%), slip speed {slip:.2e} m/s",
        100.0 * (a / exact - 1.0)
    );
    assert!((a / exact - 1.0).abs() < 0.01, "acceleration {a} vs {exact}");
}

mod d2 {
    use super::*;
    use floe_step::d2::body::math::{Rotation, Vector};
    use floe_step::d2::body::{BodySet, BodyShape, Locks, Motion, RigidBody, Shape};
    use floe_step::d2::contact::ContactSettings;
    use floe_step::d2::DemSimulation;

    /// A disc with its rotation locked (a block) on a plane inclined at `theta`; returns the
    /// simulation and the down-slope direction.
    pub fn block_on_incline(theta: f64, mu: f64) -> (DemSimulation, Vector) {
        let (g, r, k_n) = (9.81, 0.05, 1e5);
        let normal = Vector::new(theta.sin(), theta.cos());
        let down = Vector::new(theta.cos(), -theta.sin());
        let shape = Arc::new(BodyShape::new(Shape::Ball { radius: r }).unwrap());
        let mut block =
            RigidBody::new(shape, Vector::zeros(), Rotation::identity(), Some(1000.0), None, Motion::Dynamic).unwrap();
        block.locks = Locks { translation: [false, false], rotation: [true] };
        let sink = block.mass() * g * theta.cos() / k_n;
        block.state.com = normal * (r - sink);
        let plane = Arc::new(BodyShape::new(Shape::HalfSpace { normal }).unwrap());
        let plane = RigidBody::new(plane, Vector::zeros(), Rotation::identity(), None, None, Motion::Fixed).unwrap();
        let mut set = BodySet::new(Vector::new(0.0, -g));
        set.push(block);
        set.push(plane);
        (DemSimulation::new(set, soft(0.5, mu, k_n), ContactSettings::default(), None, 1).unwrap(), down)
    }
}

/// Coulomb friction: a block on an incline steeper than atan μ slides at g(sin θ − μ cos θ)
/// within 1%; below atan μ it stays put (creep under 1e-4 m in 2 s).
#[test]
fn block_slides_above_and_sticks_below_the_friction_angle() {
    let (g, mu) = (9.81_f64, 0.4);
    let steep = 35f64.to_radians();
    let (mut sim, down) = d2::block_on_incline(steep, mu);
    sim.advance_to(0.2).unwrap();
    let (t1, v1) = (sim.time(), sim.bodies.bodies[0].state.velocity.dot(&down));
    sim.advance_to(1.0).unwrap();
    let (t2, v2) = (sim.time(), sim.bodies.bodies[0].state.velocity.dot(&down));
    let a = (v2 - v1) / (t2 - t1);
    let exact = g * (steep.sin() - mu * steep.cos());
    println!("sliding at 35°, μ 0.4: a = {a:.5} (exact {exact:.5}, {:+.3}%)", 100.0 * (a / exact - 1.0));
    assert!((a / exact - 1.0).abs() < 0.01, "acceleration {a} vs {exact}");

    let gentle = 15f64.to_radians();
    let (mut sim, down) = d2::block_on_incline(gentle, mu);
    // The tangential spring takes the load within a few 1/(ζω) ≈ 0.08 s (ζ = 0.22 for ε = 0.5,
    // ω = √(k_t/m) = 60 rad/s): it stretches m g sin θ / k_t = 0.7 mm. Creep is measured after.
    sim.advance_to(0.5).unwrap();
    let start = sim.bodies.bodies[0].state.com;
    sim.advance_to(2.5).unwrap();
    let creep = (sim.bodies.bodies[0].state.com - start).dot(&down);
    println!("resting at 15°, μ 0.4: creep over 2 s {creep:.3e} m");
    assert!(creep.abs() < 1e-4, "creep {creep}");
}

/// Oblique impact of a sphere on a wall without gravity (METHOD-NOTES §10): below
/// tan θ = 7μ/2 (θ from the normal) the contact sticks, and after it the tangential velocity
/// and the spin are v_t' = v_t (1 − 2(1+ε_t)/7) and R ω' = 5(1+ε_t)/7 v_t with ε_t the tangential
/// restitution of the tangential spring (here ε, 4.46); above it the sphere slides throughout
/// and v_t' = v_t − μ(1+ε) v_n. Within 0.5%.
#[test]
fn oblique_impact_of_a_sphere_on_a_wall() {
    use floe_step::d3::body::math::Vector;
    use floe_step::d3::body::BodySet;
    use floe_step::d3::DemSimulation;
    let (r, k_n, eps, mu) = (0.05, 1e5, 0.8, 0.4);
    for (v_t, v_n, sliding) in [(0.2, 1.0, false), (3.0, 1.0, true)] {
        let mut set = BodySet::new(Vector::zeros());
        let mut ball = d3::ball(r, Vector::new(0.0, 0.0, r + 0.005));
        ball.set_velocity(Vector::new(v_t, 0.0, -v_n), Vector::zeros());
        set.push(ball);
        set.push(d3::plane(Vector::z()));
        let settings = ContactSettings { steps_per_contact: 200.0, ..ContactSettings::default() };
        let mut sim = DemSimulation::new(set, soft(eps, mu, k_n), settings, None, 1).unwrap();
        sim.advance_to(0.05).unwrap();
        let b = &sim.bodies.bodies[0];
        let (vt_after, spin) = (b.state.velocity.x, b.state.angular_velocity.y * r);
        let vn_after = b.state.velocity.z;
        if sliding {
            let exact = v_t - mu * (1.0 + eps) * v_n;
            println!("sliding: v_t' {vt_after:.5} (exact {exact:.5}), v_n' {vn_after:.5}");
            assert!((vt_after / exact - 1.0).abs() < 5e-3, "v_t' {vt_after} vs {exact}");
        } else {
            let (e_vt, e_spin) = (v_t * (1.0 - 2.0 * (1.0 + eps) / 7.0), 5.0 * (1.0 + eps) / 7.0 * v_t);
            println!("sticking: v_t' {vt_after:.6} (exact {e_vt:.6}), Rω' {spin:.6} (exact {e_spin:.6})");
            assert!((vt_after / e_vt - 1.0).abs() < 5e-3, "v_t' {vt_after} vs {e_vt}");
            assert!((spin / e_spin - 1.0).abs() < 5e-3, "spin {spin} vs {e_spin}");
        }
    }
}

/// Rolling resistance (an option beyond the thesis): a sphere rolling on a flat floor with
/// rolling friction μ_r under a torque μ_r R m g slows at (5/7) μ_r g (rolling without slip:
/// m a = −F, (2/5) m R a = F R − μ_r R m g), within 1%; on an incline with tan θ < μ_r it does
/// not roll away: the torque is capped at what stops the rolling within a step, so below that it
/// acts like a damper and the ball creeps at ω ≈ M Δt / I (here about 1e-4 m/s; a rolling spring,
/// "type C" of Ai et al. 2011, would hold it exactly).
#[test]
fn rolling_resistance_slows_a_rolling_sphere_and_holds_it_on_a_gentle_slope() {
    use floe_step::d3::body::math::Vector;
    use floe_step::d3::body::BodySet;
    use floe_step::d3::DemSimulation;
    let (g, r, k_n, mu, mu_r) = (9.81, 0.05, 1e5, 0.5, 0.05);
    let material = |m: &mut MaterialTable| {
        m.add(Material {
            restitution: 0.5,
            friction: mu,
            stiffness: k_n,
            model: ContactModel::Soft,
            rolling_friction: mu_r,
        })
        .unwrap();
    };
    for theta in [0.0f64, 2f64.to_radians()] {
        let normal = Vector::new(theta.sin(), 0.0, theta.cos());
        let down = Vector::new(theta.cos(), 0.0, -theta.sin());
        let mut set = BodySet::new(Vector::new(0.0, 0.0, -g));
        let probe = d3::ball(r, Vector::zeros());
        let sink = probe.mass() * g * theta.cos() / k_n;
        let mut ball = d3::ball(r, normal * (r - sink));
        if theta == 0.0 {
            ball.set_velocity(Vector::new(1.0, 0.0, 0.0), Vector::new(0.0, 1.0 / r, 0.0));
        }
        set.push(ball);
        set.push(d3::plane(normal));
        let mut materials = MaterialTable::default();
        material(&mut materials);
        let mut sim = DemSimulation::new(set, materials, ContactSettings::default(), None, 1).unwrap();
        sim.advance_to(0.2).unwrap();
        let (t1, v1, x1) = (sim.time(), sim.bodies.bodies[0].state.velocity.dot(&down), sim.bodies.bodies[0].state.com);
        sim.advance_to(1.0).unwrap();
        let (t2, v2, x2) = (sim.time(), sim.bodies.bodies[0].state.velocity.dot(&down), sim.bodies.bodies[0].state.com);
        if theta == 0.0 {
            let a = (v2 - v1) / (t2 - t1);
            let exact = -5.0 / 7.0 * mu_r * g;
            println!("rolling resistance: a = {a:.5} (exact {exact:.5}, {:+.3}%)", 100.0 * (a / exact - 1.0));
            assert!((a / exact - 1.0).abs() < 0.01, "deceleration {a} vs {exact}");
        } else {
            let creep = (x2 - x1).dot(&down);
            println!("rolling resistance on 2°: creep {creep:.2e} m in 0.8 s, speed {v2:.2e}");
            // Free rolling would reach 5/7 g sin θ · 0.8 s = 0.2 m/s.
            assert!(creep.abs() < 5e-4 && v2.abs() < 1e-3, "creep {creep}, speed {v2}");
        }
    }
}
