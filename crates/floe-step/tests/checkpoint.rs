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

            /// Reading loads, pressures and rates between steps leaves the run as it was (they
            /// once rebuilt the run's neighbour lists, which moved later rebuilds).
            #[test]
            fn reading_outputs_does_not_change_the_run() {
                let (mut quiet, mut watched) = (scene(2), scene(2));
                for k in 0..150 {
                    quiet.step(f64::INFINITY).unwrap();
                    watched.step(f64::INFINITY).unwrap();
                    if k % 7 == 0 {
                        let _ = watched.wall_loads(&floe_step::$d::math::Vector::zeros());
                        let _ = watched.element_pressures();
                        let _ = watched.current_derivatives();
                    }
                }
                assert!(same(&quiet, &watched));
                assert_eq!(quiet.rhs_evaluations, watched.rhs_evaluations);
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

/// The same for bodies without fluid: a collapsing soft column (tangential springs, a soft
/// pair list rebuilt on the way) and a hard box pile (warm-started impulses).
macro_rules! dem_checkpoint_tests {
    ($d:ident, $counts:expr, $boxes:expr) => {
        mod $d {
            use floe_step::$d::contact::ContactSettings;
            use floe_step::$d::dem_presets::{box_pile, grain_material, granular_column};
            use floe_step::$d::math::Vector;
            use floe_step::$d::DemSimulation;

            fn column(threads: usize) -> DemSimulation {
                let (set, materials) =
                    granular_column($counts, 0.02, 0.05, 1000.0, grain_material(30.0), 0.05).unwrap();
                DemSimulation::new(set, materials, ContactSettings::default(), None, threads).unwrap()
            }

            fn boxes(threads: usize) -> DemSimulation {
                let (set, materials) = box_pile($boxes, Vector::repeat(0.04), 0.1).unwrap();
                DemSimulation::new(set, materials, ContactSettings::default(), None, threads).unwrap()
            }

            fn same(a: &DemSimulation, b: &DemSimulation) -> bool {
                a.time() == b.time()
                    && a.steps() == b.steps()
                    && a.contact_impulses() == b.contact_impulses()
                    && a.bodies.bodies.iter().zip(&b.bodies.bodies).all(|(p, q)| p.state == q.state)
            }

            fn check(make: fn(usize) -> DemSimulation, name: &str) {
                let mut straight = make(2);
                let mut first = make(2);
                for _ in 0..300 {
                    straight.step().unwrap();
                    first.step().unwrap();
                }
                for _ in 0..300 {
                    straight.step().unwrap();
                }
                let saved = first.checkpoint();
                assert!(!saved.contacts.soft.is_empty() || !saved.contacts.hard.is_empty(), "{name}: no contacts");
                for threads in [2, 1] {
                    let mut resumed = make(threads);
                    resumed.restore(saved.clone()).unwrap();
                    assert_eq!(resumed.contact_loads(), first.contact_loads(), "{name}: the last step's contact loads");
                    assert!(first.contact_loads().iter().any(|l| l.force.norm() > 0.0) || name == "soft column");
                    for _ in 0..300 {
                        resumed.step().unwrap();
                    }
                    assert!(same(&straight, &resumed), "{name}, {threads} threads: the resumed run differs");
                }
            }

            #[test]
            fn restored_soft_column_continues_bit_for_bit() {
                check(column, "soft column");
            }

            #[test]
            fn restored_hard_pile_continues_bit_for_bit() {
                check(boxes, "hard pile");
            }

            #[test]
            fn bad_dem_checkpoints_are_refused_and_change_nothing() {
                let mut sim = column(1);
                for _ in 0..50 {
                    sim.step().unwrap();
                }
                let good = sim.checkpoint();
                let before = sim.checkpoint();
                let mut short = good.clone();
                short.states.pop();
                assert!(sim.restore(short).unwrap_err().contains("body states"));
                let mut pair = good.clone();
                if let Some(p) = pair.contacts.soft.first_mut() {
                    p.b = 10_000;
                }
                assert!(sim.restore(pair).unwrap_err().contains("soft pair 0"));
                let after = sim.checkpoint();
                assert!(after.states == before.states && after.time == before.time);
            }
        }
    };
}

mod dem {
    dem_checkpoint_tests!(d2, [6, 6], [4, 4]);
    dem_checkpoint_tests!(d3, [4, 4, 4], [3, 3, 3]);
}

/// The same with moving bodies in the fluid (issue 5): a light ball thrown over the dam break
/// into its water (its particle–element lists are rebuilt on their own as it flies)
/// and a heavy ball on a hard floor (a contact wall) under water, whose warm-started impulses
/// cross the restart.
macro_rules! body_fluid_checkpoint_tests {
    ($d:ident, $dx:expr) => {
        mod $d {
            use floe_contact::{Material, MaterialTable};
            use floe_step::$d::body::math::Rotation;
            use floe_step::$d::body::{BodySet, BodyShape, Motion, RigidBody, Shape};
            use floe_step::$d::contact::ContactSettings;
            use floe_step::$d::math::{Vector, DIM};
            use floe_step::$d::presets::dam_break;
            use floe_step::$d::Simulation;
            use std::sync::Arc;

            fn ball(radius: f64, centre: Vector, density: f64) -> RigidBody {
                let shape = Arc::new(BodyShape::new(Shape::Ball { radius }).unwrap());
                RigidBody::new(shape, centre, Rotation::identity(), Some(density), None, Motion::Dynamic).unwrap()
            }

            fn scene(threads: usize) -> Simulation {
                let mut scene = dam_break($dx, 0.3, 3.0).unwrap();
                scene.threads = threads;
                let mut up = Vector::zeros();
                up[DIM - 1] = 1.0;
                let mut bodies = BodySet::new(Vector::zeros());
                let floor = Arc::new(BodyShape::new(Shape::HalfSpace { normal: up }).unwrap());
                bodies.push(
                    RigidBody::new(floor, Vector::zeros(), Rotation::identity(), None, None, Motion::Fixed).unwrap(),
                );
                let mut at = Vector::from_element(0.15);
                at[DIM - 1] = 0.5;
                let mut thrown = ball(0.05, at, 500.0);
                let mut v = Vector::zeros();
                v[0] = 3.0;
                thrown.set_velocity(v, Default::default());
                bodies.push(thrown);
                let mut low = Vector::from_element(0.15);
                low[0] = 0.4;
                low[DIM - 1] = 0.06001;
                bodies.push(ball(0.06, low, 2000.0));
                let mut materials = MaterialTable::default();
                materials.add(Material::default()).unwrap();
                scene.set_bodies(bodies, materials, ContactSettings::default());
                scene.build().unwrap()
            }

            fn same(a: &Simulation, b: &Simulation) -> bool {
                let (p, q) = (&a.particles, &b.particles);
                let (ca, cb) = (a.coupling.as_ref().unwrap(), b.coupling.as_ref().unwrap());
                p.position == q.position
                    && p.momentum == q.momentum
                    && p.volume == q.volume
                    && a.elements.position == b.elements.position
                    && ca.bodies.bodies.iter().zip(&cb.bodies.bodies).all(|(x, y)| x.state == y.state)
                    && a.time == b.time
            }

            #[test]
            fn restored_run_with_moving_bodies_continues_bit_for_bit() {
                let mut straight = scene(2);
                let mut first = scene(2);
                // Save right after a rebuild of the particle–element lists of their own (the
                // case that needs their own reference), at least 100 steps in.
                let own_rebuild =
                    |c: &floe_step::$d::Checkpoint| c.bodies.as_ref().unwrap().wall_list_origin != c.list_origin;
                let mut steps = 0;
                while steps < 100 || !own_rebuild(&first.checkpoint()) {
                    straight.step(f64::INFINITY).unwrap();
                    first.step(f64::INFINITY).unwrap();
                    steps += 1;
                    assert!(steps < 600, "no particle–element rebuild of their own in 600 steps");
                }
                let saved = first.checkpoint();
                assert!(
                    !saved.bodies.as_ref().unwrap().contacts.hard.is_empty(),
                    "the heavy ball never touched the floor"
                );
                for _ in 0..150 {
                    straight.step(f64::INFINITY).unwrap();
                }
                // The last step's loads (outputs) come back too.
                let last_loads = |s: &Simulation| {
                    let c = s.coupling.as_ref().unwrap();
                    (c.step_hydraulic_loads().to_vec(), c.contacts.contact_loads().to_vec())
                };
                let saved_loads = last_loads(&first);
                assert!(saved_loads.0[2].force.norm() > 0.0, "no hydraulic load on the heavy ball");
                assert!(saved_loads.1[2].force.norm() > 0.0, "no contact load on the heavy ball");
                for threads in [2, 1] {
                    let mut resumed = scene(threads);
                    resumed.restore(saved.clone()).unwrap();
                    assert!(last_loads(&resumed) == saved_loads, "the last step's loads differ after the restore");
                    for _ in 0..150 {
                        resumed.step(f64::INFINITY).unwrap();
                    }
                    assert!(same(&straight, &resumed), "{threads} threads: the resumed run differs");
                }
            }

            #[test]
            fn bad_body_checkpoints_are_refused_and_change_nothing() {
                let mut sim = scene(1);
                for _ in 0..5 {
                    sim.step(f64::INFINITY).unwrap();
                }
                let good = sim.checkpoint();
                let before = sim.checkpoint();
                let mut short = good.clone();
                short.bodies.as_mut().unwrap().states.pop();
                assert!(sim.restore(short).unwrap_err().contains("body states"));
                let mut nan = good.clone();
                nan.bodies.as_mut().unwrap().states[1].velocity[0] = f64::NAN;
                assert!(sim.restore(nan).unwrap_err().contains("body 1"));
                let mut hard = good.clone();
                if let Some(p) = hard.bodies.as_mut().unwrap().contacts.hard.first_mut() {
                    p.b = 7;
                }
                let mut lists = good.clone();
                lists.bodies.as_mut().unwrap().element_list_origin.pop();
                assert!(sim.restore(lists).unwrap_err().contains("element_list_origin"));
                let mut none = good.clone();
                none.bodies = None;
                assert!(sim.restore(none).unwrap_err().contains("no body states"));
                let after = sim.checkpoint();
                let states = |c: &floe_step::$d::Checkpoint| c.bodies.as_ref().unwrap().states.clone();
                assert!(after.particles.position == before.particles.position && states(&after) == states(&before));
                assert!(
                    !good.bodies.as_ref().unwrap().contacts.hard.is_empty(),
                    "the heavy ball does not touch the floor"
                );
                assert!(sim.restore(hard).unwrap_err().contains("hard point 0"));
            }
        }
    };
}

mod bodies_in_fluid {
    body_fluid_checkpoint_tests!(d2, 0.02);
    body_fluid_checkpoint_tests!(d3, 0.05);
}
