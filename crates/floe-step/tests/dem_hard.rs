//! Hard-sphere (impulse) contacts against exact results (thesis §6.1, METHOD-NOTES §9).

use floe_contact::{ContactModel, Material, MaterialTable};
use floe_step::d2::body::Motion as Motion2;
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

/// Drops `body` onto the fixed `wall` under gravity along the last axis (hard, ε = 0.3,
/// μ = 0.5) and returns (mean wall force over 2–3 s along the vertical / weight, speed at 3 s,
/// sinking below the wall top / body size).
macro_rules! settle_on_wall {
    ($dim:ident, $body:expr, $wall:expr) => {{
        use floe_step::$dim as dm;
        let (body, wall) = ($body, $wall);
        let up = dm::body::math::DIM - 1;
        let (size, weight) = (body.shape.characteristic_size(), body.mass() * 9.81);
        let mut gravity = dm::body::math::Vector::zeros();
        gravity[up] = -9.81;
        let mut set = dm::body::BodySet::new(gravity);
        set.push(body);
        set.push(wall);
        let settings = dm::contact::ContactSettings::default();
        let mut sim = dm::DemSimulation::new(set, materials(0.3, 0.5), settings, None, 1).unwrap();
        sim.advance_to(2.0).unwrap();
        let (i0, t0) = (sim.contact_impulses()[1], sim.time());
        sim.advance_to(3.0).unwrap();
        let force = (sim.contact_impulses()[1] - i0) / (sim.time() - t0);
        let b = &sim.bodies.bodies[0];
        let (lo, _) = b.shape.aabb(&b.origin(), &b.state.rotation);
        (-force[up] / weight, b.state.velocity.norm(), -lo[up] / size)
    }};
}

/// The checks of a body settled on a wall: the wall carries its weight within 0.1%, it has
/// stopped (below `speed_bound`) and sinks less than 1% of its size.
fn check_rest(label: &str, (force, speed, sink): (f64, f64, f64), speed_bound: f64) {
    println!("{label}: wall force / weight {force:.6}, speed {speed:.1e}, sink {sink:.2e} of size");
    assert!((force - 1.0).abs() < 1e-3, "{label}: wall force / weight {force}");
    assert!(speed < speed_bound, "{label}: still moving at {speed}");
    assert!(sink < 0.01, "{label}: sinks {sink} of its size");
}

fn shape_name<T: std::fmt::Debug>(shape: &T) -> String {
    format!("{shape:?}").chars().take_while(|c| c.is_alphanumeric()).collect()
}

/// Every 3D shape with volume, dropped (hard contacts, ε = 0.3, μ = 0.5) onto each kind of
/// fixed wall (half-space, box, triangle mesh), comes to rest on it with the wall carrying its
/// weight (mean over 2–3 s, within 0.1%) and without sinking into it (less than 1% of its size).
#[test]
fn every_shape_rests_on_every_wall_kind() {
    let shapes = [
        Shape::Ball { radius: 0.05 },
        Shape::Cuboid { half_extents: Vector::new(0.08, 0.05, 0.03) },
        Shape::ConvexHull {
            points: vec![
                Vector::new(-0.1, -0.05, 0.0),
                Vector::new(0.1, -0.05, 0.0),
                Vector::new(0.0, -0.05, 0.06),
                Vector::new(-0.1, 0.05, 0.0),
                Vector::new(0.1, 0.05, 0.0),
                Vector::new(0.0, 0.05, 0.06),
            ],
        },
        Shape::Cylinder { half_height: 0.04, radius: 0.05 },
        Shape::Capsule { half_height: 0.05, radius: 0.03 },
        Shape::DilatedDisc { core_radius: 0.08, border_radius: 0.02 },
    ];
    let square = vec![
        Vector::new(-1.0, -1.0, 0.0),
        Vector::new(1.0, -1.0, 0.0),
        Vector::new(1.0, 1.0, 0.0),
        Vector::new(-1.0, 1.0, 0.0),
    ];
    let walls = [
        ("half-space", Shape::HalfSpace { normal: Vector::z() }, Vector::zeros()),
        ("box", Shape::Cuboid { half_extents: Vector::new(1.0, 1.0, 0.1) }, Vector::new(0.0, 0.0, -0.1)),
        ("mesh", Shape::TriMesh { vertices: square, indices: vec![[0, 1, 2], [0, 2, 3]] }, Vector::zeros()),
    ];
    for shape in &shapes {
        for (wall_name, wall_shape, wall_at) in &walls {
            let body_shape = Arc::new(BodyShape::new(shape.clone()).unwrap());
            let rotation = Rotation::from_scaled_axis(Vector::new(0.2, -0.1, 0.05));
            let at = Vector::new(0.3, -0.2, 0.2);
            let body = RigidBody::new(body_shape, at, rotation, Some(900.0), None, Motion::Dynamic).unwrap();
            let wall_shape = Arc::new(BodyShape::new(wall_shape.clone()).unwrap());
            let wall = RigidBody::new(wall_shape, *wall_at, Rotation::identity(), None, None, Motion::Fixed).unwrap();
            check_rest(&format!("{} on {wall_name}", shape_name(shape)), settle_on_wall!(d3, body, wall), 1e-3);
        }
    }
}

/// The same in 2D: disc, rectangle, convex polygon and capsule on a half-plane, a rectangle and
/// a polyline (measured speeds ≤ 3e-9 m/s; a capsule was kicked to ~3e-3 m/s by the earlier
/// translation-only position correction, which split impulses replaced).
#[test]
fn every_2d_shape_rests_on_every_wall_kind() {
    use floe_step::d2::body::math::{Rotation as Rotation2, Vector as Vector2};
    use floe_step::d2::body::{BodyShape as BodyShape2, RigidBody as RigidBody2, Shape as Shape2};
    let shapes = [
        Shape2::Ball { radius: 0.05 },
        Shape2::Cuboid { half_extents: Vector2::new(0.08, 0.03) },
        Shape2::ConvexHull { points: vec![Vector2::new(-0.1, 0.0), Vector2::new(0.1, 0.0), Vector2::new(0.0, 0.06)] },
        Shape2::Capsule { half_height: 0.05, radius: 0.03 },
    ];
    let line = vec![Vector2::new(-1.0, 0.0), Vector2::new(1.0, 0.0)];
    let walls = [
        ("half-plane", Shape2::HalfSpace { normal: Vector2::y() }, Vector2::zeros()),
        ("rectangle", Shape2::Cuboid { half_extents: Vector2::new(1.0, 0.1) }, Vector2::new(0.0, -0.1)),
        ("polyline", Shape2::Polyline { vertices: line }, Vector2::zeros()),
    ];
    for shape in &shapes {
        for (wall_name, wall_shape, wall_at) in &walls {
            let body_shape = Arc::new(BodyShape2::new(shape.clone()).unwrap());
            let at = Vector2::new(0.3, 0.2);
            let body =
                RigidBody2::new(body_shape, at, Rotation2::new(0.25), Some(900.0), None, Motion2::Dynamic).unwrap();
            let wall_shape = Arc::new(BodyShape2::new(wall_shape.clone()).unwrap());
            let wall =
                RigidBody2::new(wall_shape, *wall_at, Rotation2::identity(), None, None, Motion2::Fixed).unwrap();
            let name = shape_name(shape);
            check_rest(&format!("2D {name} on {wall_name}"), settle_on_wall!(d2, body, wall), 1e-6);
        }
    }
}

/// Dynamic non-spherical pairs (hard): a box, a cylinder and a capsule, each stacked on a box
/// on the floor, settle; the floor carries both weights and the lower box carries the upper
/// body's (mean over 2–3 s, within 0.1%), and they come to rest (measured: 1e-8 m/s for the
/// box and the cylinder). The capsule may roll about its axis on the flat face (neutral
/// equilibrium, no rolling resistance: 4e-5 m/s measured), so its bound is 1e-3 m/s. Before
/// every touching point took part in the impulse solve (not only those approaching), the
/// upper box sat in a one-step cycle at 5e-3 m/s.
#[test]
fn bodies_stacked_on_a_box_rest_and_pass_their_weight_down() {
    let g = 9.81;
    let tops = [
        Shape::Cuboid { half_extents: Vector::new(0.06, 0.04, 0.03) },
        Shape::Cylinder { half_height: 0.03, radius: 0.04 },
        Shape::Capsule { half_height: 0.04, radius: 0.02 },
    ];
    for top in tops {
        let bottom = Arc::new(BodyShape::new(Shape::Cuboid { half_extents: Vector::new(0.1, 0.1, 0.05) }).unwrap());
        let lower = RigidBody::new(
            bottom,
            Vector::new(0.0, 0.0, 0.06),
            Rotation::identity(),
            Some(900.0),
            None,
            Motion::Dynamic,
        )
        .unwrap();
        let tilt = Rotation::from_scaled_axis(Vector::new(0.1, 0.15, 0.0));
        let top_shape = Arc::new(BodyShape::new(top.clone()).unwrap());
        let upper =
            RigidBody::new(top_shape, Vector::new(0.01, -0.02, 0.2), tilt, Some(500.0), None, Motion::Dynamic).unwrap();
        let (w_lower, w_upper) = (lower.mass() * g, upper.mass() * g);
        let mut set = BodySet::new(Vector::new(0.0, 0.0, -g));
        set.push(lower);
        set.push(upper);
        set.push(floor());
        let mut sim = DemSimulation::new(set, materials(0.3, 0.5), ContactSettings::default(), None, 1).unwrap();
        sim.advance_to(2.0).unwrap();
        let (i0, t0) = (sim.contact_impulses().to_vec(), sim.time());
        sim.advance_to(3.0).unwrap();
        let mean = |i: usize| (sim.contact_impulses()[i] - i0[i]) / (sim.time() - t0);
        let (floor_force, upper_force) = (mean(2), mean(1));
        let speed = sim.bodies.bodies[1].state.velocity.norm().max(sim.bodies.bodies[0].state.velocity.norm());
        let name = shape_name(&top);
        println!(
            "{name} on a box: floor / both weights {:.6}, contact force on it / its weight {:.6}, speed {speed:.1e}",
            -floor_force.z / (w_lower + w_upper),
            upper_force.z / w_upper
        );
        assert!((-floor_force.z / (w_lower + w_upper) - 1.0).abs() < 1e-3, "{name}: floor {floor_force:?}");
        assert!((upper_force.z / w_upper - 1.0).abs() < 1e-3, "{name}: upper {upper_force:?}");
        let bound = if name == "Capsule" { 1e-3 } else { 1e-6 };
        assert!(speed < bound, "{name}: still moving at {speed}");
    }
}
