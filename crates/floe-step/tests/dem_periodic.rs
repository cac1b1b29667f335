//! Contacts across periodic boundaries (issue 5, item 4): a collision through the boundary is
//! the collision inside the period, translated (the equations of motion and of contact are
//! invariant under translation, so the two runs differ by round-off only).

use floe_contact::{ContactModel, Material, MaterialTable};
use floe_step::d3::body::math::periodic::Periodicity;
use floe_step::d3::body::math::{Rotation, Vector};
use floe_step::d3::body::{BodySet, BodyShape, Motion, RigidBody, Shape};
use floe_step::d3::contact::ContactSettings;
use floe_step::d3::DemSimulation;
use std::sync::Arc;

/// The period along x and y, m (z is open).
const PERIOD: f64 = 1.0;

fn materials(model: ContactModel) -> MaterialTable {
    let mut m = MaterialTable::default();
    m.add(Material { restitution: 0.7, friction: 0.3, stiffness: 1e5, model, ..Material::default() }).unwrap();
    m
}

fn periodic_xy() -> Periodicity {
    Periodicity::new([Some((0.0, PERIOD)), Some((0.0, PERIOD)), None]).unwrap()
}

fn body(shape: Shape, at: Vector, rotation: Rotation, motion: Motion) -> RigidBody {
    let shape = Arc::new(BodyShape::new(shape).unwrap());
    RigidBody::new(shape, at, rotation, Some(900.0), None, motion).unwrap()
}

/// A body of `shape` thrown at a second one (free, or fixed like a pier) with its centre of
/// mass at `second`, the first starting 0.17 m from it in x and 0.12 m in y, both translated by
/// `shift`; 0.3 s without gravity. Returns the final states (position wrapped into the
/// period, velocity, angular velocity) and the contact impulse the first one received.
fn collide(model: ContactModel, shape: &Shape, second: Vector, fixed: bool, shift: Vector) -> (Vec<[Vector; 3]>, f64) {
    let turn = Rotation::from_euler_angles(0.3, 0.2, 0.5);
    let mut set = BodySet::new(Vector::zeros());
    let mut thrown = body(shape.clone(), second - Vector::new(0.17, 0.12, 0.01) + shift, turn, Motion::Dynamic);
    thrown.set_velocity(Vector::new(1.0, 0.7, 0.05), Vector::new(0.0, 0.0, 2.0));
    set.push(thrown);
    let motion = if fixed { Motion::Fixed } else { Motion::Dynamic };
    set.push(body(shape.clone(), second + shift, Rotation::identity(), motion));
    let mut sim = DemSimulation::new(set, materials(model), ContactSettings::default(), Some(2e-5), 1).unwrap();
    sim.set_periodicity(periodic_xy());
    sim.advance_to(0.3).unwrap();
    let impulse = sim.contact_impulses()[0].norm();
    let p = periodic_xy();
    let states =
        sim.bodies.bodies.iter().map(|b| [p.wrap(&(b.state.com - shift)), b.state.velocity, b.state.angular_velocity]);
    (states.collect(), impulse)
}

/// Two bodies (balls, and tilted boxes on parry's manifolds), free or the second fixed, hard
/// and soft, meeting across the corner of a period doubly periodic in x and y give what they
/// give when they meet in the middle of the period: final states equal within 1e-9 (m, m/s,
/// rad/s; the velocities are of order 1), and they did collide.
#[test]
fn collisions_across_a_periodic_boundary_match_those_inside_the_period() {
    let shapes = [
        ("ball", Shape::Ball { radius: 0.06 }),
        ("box", Shape::Cuboid { half_extents: Vector::new(0.07, 0.05, 0.04) }),
    ];
    let second = Vector::new(0.5, 0.5, 0.5);
    // Moves the meeting point from the middle of the period to its corner (x = y = 0 ≡ 1).
    let to_corner = Vector::new(0.55, 0.52, 0.0);
    for model in [ContactModel::Hard, ContactModel::Soft] {
        for (name, shape) in &shapes {
            if model == ContactModel::Soft && *name == "box" {
                continue; // soft contacts are for round bodies
            }
            for fixed in [false, true] {
                let (inside, impulse) = collide(model, shape, second, fixed, Vector::zeros());
                let (across, impulse_across) = collide(model, shape, second, fixed, to_corner);
                let speed = inside[if fixed { 0 } else { 1 }][1].norm();
                let mut worst: f64 = 0.0;
                for (a, b) in inside.iter().zip(&across) {
                    let d = periodic_xy().nearest(a[0] - b[0]);
                    worst = worst.max(d.norm()).max((a[1] - b[1]).norm()).max((a[2] - b[2]).norm());
                }
                println!(
                    "{model:?} {name} (second {}): difference {worst:.2e}, impulse {impulse:.6e} / {impulse_across:.6e} N s",
                    if fixed { "fixed" } else { "free" }
                );
                assert!(
                    impulse > 0.05 && (impulse_across / impulse - 1.0).abs() < 1e-9,
                    "{model:?} {name}: no collision"
                );
                if !fixed {
                    assert!(speed > 0.2, "{model:?} {name}: the second body was not pushed ({speed})");
                }
                assert!(worst < 1e-9, "{model:?} {name} fixed {fixed}: the runs differ by {worst:.3e}");
            }
        }
    }
}

/// A box resting across the periodic boundary on a floor (a half-space, as long as the period)
/// is held by it once, not once per image: after 1 s its mean contact force over the last
/// 0.5 s is its weight within 1e-3 and it has sunk by less than 1% of its height.
#[test]
fn a_box_resting_across_the_boundary_on_a_floor_takes_its_weight_once() {
    let g = 9.81;
    for model in [ContactModel::Hard, ContactModel::Soft] {
        let mut set = BodySet::new(Vector::new(0.0, 0.0, -g));
        let half = Vector::new(0.1, 0.08, 0.05);
        let shape = if model == ContactModel::Hard {
            Shape::Cuboid { half_extents: half }
        } else {
            Shape::Ball { radius: 0.05 }
        };
        let height = if model == ContactModel::Hard { half.z } else { 0.05 };
        set.push(body(shape, Vector::new(0.02, 0.995, height), Rotation::identity(), Motion::Dynamic));
        let floor = Arc::new(BodyShape::new(Shape::HalfSpace { normal: Vector::z() }).unwrap());
        set.push(RigidBody::new(floor, Vector::zeros(), Rotation::identity(), None, None, Motion::Fixed).unwrap());
        let mut sim = DemSimulation::new(set, materials(model), ContactSettings::default(), Some(2e-4), 1).unwrap();
        sim.set_periodicity(periodic_xy());
        let weight = sim.bodies.bodies[0].mass() * g;
        sim.advance_to(0.5).unwrap();
        let start = sim.contact_impulses()[0];
        sim.advance_to(1.0).unwrap();
        let force = (sim.contact_impulses()[0] - start) / 0.5;
        let sunk = height - sim.bodies.bodies[0].state.com.z;
        println!("{model:?}: contact force / weight {:.6}, sunk {sunk:.2e} m", force.z / weight);
        assert!((force.z / weight - 1.0).abs() < 1e-3, "{model:?}: {force:?} against {weight}");
        assert!(sunk < 0.01 * 2.0 * height, "{model:?}: sunk {sunk}");
    }
}
