//! Checkpoint and restart (issue: outputs): 200 steps in one go, or 100 + checkpoint + restore
//! into a newly built simulation of the same scene + 100, give bit-identical states, in 2D and
//! 3D, also when the restored run uses another number of threads (results do not depend on it).

macro_rules! checkpoint_tests {
    ($d:ident, $dx:expr) => {
        mod $d {
            use floe_step::$d::presets::dam_break;
            use floe_step::$d::Simulation;

            fn scene(threads: usize) -> Simulation {
                let mut scene = dam_break($dx, 0.3, 3.0).unwrap();
                scene.threads = threads;
                scene.build().unwrap()
            }

            fn same(a: &Simulation, b: &Simulation) -> bool {
                let (p, q) = (&a.particles, &b.particles);
                p.position == q.position
                    && p.momentum == q.momentum
                    && p.mass == q.mass
                    && p.volume == q.volume
                    && p.id == q.id
                    && a.time == b.time
                    && a.step == b.step
            }

            #[test]
            fn restored_run_continues_bit_for_bit() {
                let mut straight = scene(2);
                for _ in 0..200 {
                    straight.step(f64::INFINITY).unwrap();
                }
                let mut first = scene(2);
                for _ in 0..100 {
                    first.step(f64::INFINITY).unwrap();
                }
                let saved = first.checkpoint();
                for threads in [2, 1] {
                    let mut resumed = scene(threads);
                    resumed.restore(saved.clone()).unwrap();
                    for _ in 0..100 {
                        resumed.step(f64::INFINITY).unwrap();
                    }
                    assert!(same(&straight, &resumed), "{threads} threads: the resumed run differs");
                }
                // The neighbour lists were rebuilt after the checkpoint (otherwise the test is weak)
                // and the particles had been reordered before it (ids no longer in order).
                assert!(straight.checkpoint().list_origin != saved.list_origin, "no list rebuild after the save");
                assert!(saved.particles.id.windows(2).any(|w| w[0] > w[1]), "the particles were never reordered");
            }

            #[test]
            fn bad_checkpoints_are_refused_and_change_nothing() {
                let mut sim = scene(1);
                sim.step(f64::INFINITY).unwrap();
                let good = sim.checkpoint();
                let mut short = good.clone();
                short.particles.mass.pop();
                let before = sim.checkpoint();
                let err = sim.restore(short).unwrap_err();
                assert!(err.contains("mass"), "{err}");
                let mut nan = good.clone();
                nan.particles.position[3][0] = f64::NAN;
                assert!(sim.restore(nan).is_err());
                let mut walls = good.clone();
                walls.element_position.pop();
                assert!(sim.restore(walls).unwrap_err().contains("element_position"));
                let after = sim.checkpoint();
                assert!(after.particles.position == before.particles.position && after.time == before.time);
            }
        }
    };
}

checkpoint_tests!(d2, 0.02);
checkpoint_tests!(d3, 0.05);
