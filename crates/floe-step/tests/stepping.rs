//! Stepping-level checks that need no Python: conservation of a free blob and the rollback of a
//! failed step, in 2D and 3D from the same test body.

macro_rules! stepping_tests {
    ($d:ident) => {
        mod $d {
            use floe_sph::Transport;
            use floe_step::$d::math::{Vector, DIM};
            use floe_step::$d::SceneBuilder;
            use floe_step::FailureKind;

            /// A small cube of fluid with a shear velocity field, no gravity, no walls.
            fn blob() -> floe_step::$d::Simulation {
                let dx = 0.1;
                let mut scene = SceneBuilder::new(dx);
                scene.gravity = Vector::zeros();
                scene.c0 = Some(20.0);
                let n = if DIM == 2 { 8 } else { 4 };
                let points =
                    floe_step::$d::fill::lattice_in_box(&Vector::zeros(), &Vector::from_element(n as f64 * dx), dx)
                        .unwrap();
                let velocities: Vec<Vector> =
                    points.iter().map(|p| Vector::from_fn(|i, _| (p[(i + 1) % DIM] - 0.2) * 3.0)).collect();
                scene.add_moving_fluid(&points, Some(&velocities), Transport::Lagrangian).unwrap();
                scene.build().unwrap()
            }

            #[test]
            fn free_blob_conserves_mass_and_momentum() {
                let mut sim = blob();
                let (m0, p0) = (sim.particles.total_mass(), sim.particles.total_momentum());
                for _ in 0..30 {
                    sim.step(f64::INFINITY).unwrap();
                }
                let scale: f64 = (0..sim.particles.len()).map(|a| sim.particles.momentum[a].norm()).sum();
                assert!((sim.particles.total_mass() - m0).abs() < 1e-12 * m0);
                assert!((sim.particles.total_momentum() - p0).norm() < 1e-12 * scale);
                assert!(sim.time > 0.0);
            }

            #[test]
            fn a_failed_step_keeps_the_state() {
                let mut sim = blob();
                sim.step(f64::INFINITY).unwrap();
                let before = sim.particles.position.clone();
                let time = sim.time;
                sim.domain = Some((Vector::from_element(10.0), Vector::from_element(11.0)));
                let err = sim.step(f64::INFINITY).unwrap_err();
                assert_eq!(err.kind, FailureKind::Escaped);
                assert_eq!(err.step, 1);
                assert_eq!(sim.particles.position, before);
                assert_eq!(sim.time, time);
                assert!(err.to_string().contains("particle"));
            }
        }
    };
}

stepping_tests!(d2);
stepping_tests!(d3);
