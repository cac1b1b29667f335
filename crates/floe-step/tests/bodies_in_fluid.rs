//! Bodies in the fluid without Python, in 2D and 3D from the same test body: the cut-out
//! leaves the body's volume free, elements follow their body, fluid plus body conserve
//! momentum exactly, and a failed step puts the bodies back.

macro_rules! body_fluid_tests {
    ($d:ident) => {
        mod $d {
            use floe_contact::{Material, MaterialTable};
            use floe_sph::Transport;
            use floe_step::$d::body::math::Rotation;
            use floe_step::$d::body::{BodySet, BodyShape, Motion, RigidBody, Shape};
            use floe_step::$d::contact::ContactSettings;
            use floe_step::$d::math::{Vector, DIM};
            use floe_step::$d::{SceneBuilder, Simulation};
            use floe_step::FailureKind;
            use std::sync::Arc;

            const DX: f64 = 0.05;

            /// A cube of water 0.5 m on a side, no gravity, no walls, moving at `fluid_speed`
            /// along x, with `body` in it (or beside it).
            fn scene_with(body: RigidBody, fluid_speed: f64) -> Simulation {
                let mut scene = SceneBuilder::new(DX);
                scene.gravity = Vector::zeros();
                scene.c0 = Some(20.0);
                let side = if DIM == 2 { 0.5 } else { 0.3 };
                let points =
                    floe_step::$d::fill::lattice_in_box(&Vector::zeros(), &Vector::from_element(side), DX).unwrap();
                let mut u = Vector::zeros();
                u[0] = fluid_speed;
                let velocities = vec![u; points.len()];
                scene.add_moving_fluid(&points, Some(&velocities), Transport::Lagrangian).unwrap();
                let mut bodies = BodySet::new(Vector::zeros());
                bodies.push(body);
                let mut materials = MaterialTable::default();
                materials.add(Material::default()).unwrap();
                scene.set_bodies(bodies, materials, ContactSettings::default());
                scene.build().unwrap()
            }

            fn ball(radius: f64, centre: Vector, motion: Motion) -> RigidBody {
                let shape = Arc::new(BodyShape::new(Shape::Ball { radius }).unwrap());
                let density = if motion == Motion::Dynamic { Some(500.0) } else { None };
                RigidBody::new(shape, centre, Rotation::identity(), density, None, motion).unwrap()
            }

            #[test]
            fn the_cut_out_leaves_the_body_volume_free() {
                // A ball off the lattice's symmetry, inside the water.
                let side: f64 = if DIM == 2 { 0.5 } else { 0.3 };
                let centre = Vector::from_element(0.5 * side + 0.01);
                let radius = 0.1;
                let body = ball(radius, centre, Motion::Fixed);
                let volume = body.mass_properties.volume;
                let sim = scene_with(body, 0.0);
                let cell = DX.powi(DIM as i32);
                let free = side.powi(DIM as i32) - sim.particles.len() as f64 * cell;
                // Half a particle from rounding the count, and the 8^d sub-lattice's sampling.
                assert!((free - volume).abs() <= 0.6 * cell, "free {free}, ball {volume}");
                let closest = sim.particles.position.iter().map(|x| (x - centre).norm()).fold(f64::INFINITY, f64::min);
                assert!(closest >= radius + 0.5 * DX - 1e-9, "a particle {closest} from the centre");
            }

            #[test]
            fn elements_follow_a_kinematic_body() {
                let mut v = Vector::zeros();
                v[DIM - 1] = 0.3;
                let motion = Motion::Kinematic { velocity: v, angular_velocity: Default::default() };
                let mut sim = scene_with(ball(0.08, Vector::from_element(0.15), motion), 0.0);
                let c = sim.coupling.as_ref().unwrap();
                let range = c.element_ranges[0].clone();
                let start: Vec<Vector> = sim.elements.position[range.clone()].to_vec();
                for _ in 0..20 {
                    sim.step(f64::INFINITY).unwrap();
                }
                for (k, x0) in range.clone().zip(&start) {
                    assert!((sim.elements.position[k] - (x0 + v * sim.time)).norm() < 1e-12);
                    assert!((sim.elements.velocity[k] - v).norm() < 1e-12);
                }
                let com = sim.coupling.as_ref().unwrap().bodies.bodies[0].state.com;
                assert!((com - (Vector::from_element(0.15) + v * sim.time)).norm() < 1e-12);
            }

            #[test]
            fn fluid_and_a_free_body_conserve_momentum() {
                let mut centre = Vector::from_element(0.2);
                centre[0] = -0.11;
                let mut sim = scene_with(ball(0.08, centre, Motion::Dynamic), -0.5);
                let body_momentum = |s: &Simulation| {
                    let b = &s.coupling.as_ref().unwrap().bodies.bodies[0];
                    b.state.velocity * b.mass()
                };
                let fluid0 = sim.particles.total_momentum();
                let p0 = fluid0 + body_momentum(&sim);
                for _ in 0..150 {
                    sim.step(f64::INFINITY).unwrap();
                }
                let fluid = sim.particles.total_momentum();
                assert!((fluid - fluid0).norm() > 1e-3 * fluid0.norm(), "the ball never met the water");
                let drift = (fluid + body_momentum(&sim) - p0).norm();
                assert!(drift < 1e-12 * fluid0.norm(), "drift {drift}");
            }

            #[test]
            fn a_failed_step_puts_the_bodies_back() {
                let mut v = Vector::zeros();
                v[0] = 1.0;
                let mut body = ball(0.08, Vector::from_element(0.15), Motion::Dynamic);
                body.set_velocity(v, Default::default());
                let mut sim = scene_with(body, 0.0);
                sim.step(f64::INFINITY).unwrap();
                let state = sim.coupling.as_ref().unwrap().bodies.bodies[0].state;
                let elements = sim.elements.position.clone();
                sim.domain = Some((Vector::from_element(10.0), Vector::from_element(11.0)));
                let err = sim.step(f64::INFINITY).unwrap_err();
                assert_eq!(err.kind, FailureKind::Escaped);
                assert_eq!(sim.coupling.as_ref().unwrap().bodies.bodies[0].state, state);
                assert_eq!(sim.elements.position, elements);
            }
        }
    };
}

body_fluid_tests!(d2);
body_fluid_tests!(d3);
