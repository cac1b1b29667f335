//! Rigid bodies and contacts without fluid (DEM-only scenes): `BodySimulation{2,3}D`, built in
//! one call from plain data that `floe.BodyScene` has checked (bodies as dicts, materials as
//! tuples), so that the same conversion can later feed the coupled fluid scene.

use pyo3::prelude::*;

/// One body as `floe.bodies` hands it over: every key present, `None`/empty where unused.
/// Sizes and points depend on `kind` (see `shape` in the dimension modules); positions are
/// where the body frame's origin is, rotations an angle (2D) or a unit quaternion `[w, x, y,
/// z]` (3D).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct BodySpec {
    kind: String,
    size: Vec<f64>,
    points: Vec<Vec<f64>>,
    triangles: Vec<[u32; 3]>,
    position: Vec<f64>,
    rotation: Vec<f64>,
    density: Option<f64>,
    mass: Option<f64>,
    motion: String,
    velocity: Vec<f64>,
    angular_velocity: Vec<f64>,
    /// Times (all > 0), body-frame origins and rotations of the samples after the start pose.
    trajectory: Option<TrajectorySpec>,
    lock_translation: Vec<bool>,
    lock_rotation: Vec<bool>,
    material: usize,
    external_force: Vec<f64>,
    external_torque: Vec<f64>,
}

/// Contact solver settings; `None` keeps the solver's default.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct SettingsSpec {
    max_iterations: Option<usize>,
    tolerance: Option<f64>,
    restitution_threshold: Option<f64>,
    correction_fraction: Option<f64>,
    slop: Option<f64>,
    max_correction: Option<f64>,
    correction_iterations: Option<usize>,
    skin: Option<f64>,
    steps_per_contact: Option<f64>,
}

/// A trajectory as (times, body-frame origins, rotations) of the samples after the start.
pub type TrajectorySpec = (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>);
/// A material as (restitution, friction, stiffness, model).
pub type MaterialSpec = (f64, f64, f64, String, f64);
/// A pair of materials as (a, b, restitution, friction, stiffness, model).
pub type PairSpec = (usize, usize, f64, f64, f64, String, f64);

fn model(name: &str) -> Result<floe_contact::ContactModel, String> {
    match name {
        "hard" => Ok(floe_contact::ContactModel::Hard),
        "soft" => Ok(floe_contact::ContactModel::Soft),
        m => Err(format!("model must be 'hard' or 'soft', got {m:?}")),
    }
}

/// The material table of a scene (at least one material: the default when none is given).
pub fn material_table(materials: &[MaterialSpec], pairs: &[PairSpec]) -> Result<floe_contact::MaterialTable, String> {
    let mut table = floe_contact::MaterialTable::default();
    if materials.is_empty() {
        table.add(floe_contact::Material::default())?;
    }
    for (k, (restitution, friction, stiffness, m, rolling)) in materials.iter().enumerate() {
        let material = floe_contact::Material {
            restitution: *restitution,
            friction: *friction,
            stiffness: *stiffness,
            model: model(m)?,
            rolling_friction: *rolling,
        };
        table.add(material).map_err(|e| format!("material {k}: {e}"))?;
    }
    for (a, b, restitution, friction, stiffness, m, rolling) in pairs {
        let pair = floe_contact::PairMaterial {
            restitution: *restitution,
            friction: *friction,
            stiffness: *stiffness,
            model: model(m)?,
            rolling_friction: *rolling,
        };
        table.set_pair(*a, *b, pair).map_err(|e| format!("pair of materials ({a}, {b}): {e}"))?;
    }
    Ok(table)
}

fn len(name: &str, v: &[f64], n: usize) -> Result<(), String> {
    if v.len() != n {
        return Err(format!("{name} must have {n} components, got {}", v.len()));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(format!("{name} must be finite, got {x}"));
    }
    Ok(())
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f`, turning a panic inside it (parry on degenerate geometry) into an error message.
fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => Err(format!("{what} failed inside the geometry library: {}", panic_message(&*payload))),
    }
}

/// Runs a stepping call, turning a panic inside the solver into `floe.SimulationError` (an
/// ordinary exception, unlike PyO3's `PanicException`).
fn stepping(f: impl FnOnce() -> PyResult<()>) -> PyResult<()> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => Err(crate::SimulationError::new_err(format!(
            "internal error in the body solver ({}); the body state may be inconsistent",
            panic_message(&*payload)
        ))),
    }
}

/// The per-dimension pieces: shapes, rotations and angular vectors.
mod dim2 {
    use super::{len, BodySpec};
    use floe_step::d2::body::math::{AngularVector, Rotation, Vector};
    use floe_step::d2::body::Shape;

    pub const ROTATION_LEN: usize = 1;

    pub fn vector(v: &[f64]) -> Vector {
        Vector::new(v[0], v[1])
    }

    pub fn shape(s: &BodySpec) -> Result<Shape, String> {
        let points = |min: usize| -> Result<Vec<Vector>, String> {
            if s.points.len() < min {
                return Err(format!("{} needs at least {min} points, got {}", s.kind, s.points.len()));
            }
            s.points.iter().enumerate().map(|(k, p)| len(&format!("points[{k}]"), p, 2).map(|_| vector(p))).collect()
        };
        Ok(match s.kind.as_str() {
            "ball" => {
                len("size", &s.size, 1)?;
                Shape::Ball { radius: s.size[0] }
            }
            "box" => {
                len("half_extents", &s.size, 2)?;
                Shape::Cuboid { half_extents: vector(&s.size) }
            }
            "convex" => Shape::ConvexHull { points: points(3)? },
            "capsule" => {
                len("size", &s.size, 2)?;
                Shape::Capsule { half_height: s.size[0], radius: s.size[1] }
            }
            "polyline" => Shape::Polyline { vertices: points(2)? },
            "half_space" => {
                len("normal", &s.size, 2)?;
                Shape::HalfSpace { normal: vector(&s.size) }
            }
            k => return Err(format!("a {k} body is not available in 2D")),
        })
    }

    pub fn rotation(v: &[f64]) -> Result<Rotation, String> {
        len("rotation", v, ROTATION_LEN)?;
        Ok(Rotation::new(v[0]))
    }

    pub fn rotation_components(r: &Rotation) -> Vec<f64> {
        vec![r.angle()]
    }

    /// The unit complex number as stored, (re, im), for checkpoints (exact round trip).
    pub const RAW_ROTATION_LEN: usize = 2;

    pub fn raw_rotation(r: &Rotation) -> Vec<f64> {
        vec![r.re, r.im]
    }

    pub fn rotation_from_raw(v: &[f64]) -> Rotation {
        Rotation::new_unchecked(nalgebra::Complex::new(v[0], v[1]))
    }

    pub fn angular(name: &str, v: &[f64]) -> Result<AngularVector, String> {
        len(name, v, 1)?;
        Ok(v[0])
    }
}

mod dim3 {
    use super::{len, BodySpec};
    use floe_step::d3::body::math::{AngularVector, Rotation, Vector};
    use floe_step::d3::body::Shape;

    pub const ROTATION_LEN: usize = 4;

    pub fn vector(v: &[f64]) -> Vector {
        Vector::new(v[0], v[1], v[2])
    }

    pub fn shape(s: &BodySpec) -> Result<Shape, String> {
        let points = |min: usize| -> Result<Vec<Vector>, String> {
            if s.points.len() < min {
                return Err(format!("{} needs at least {min} points, got {}", s.kind, s.points.len()));
            }
            s.points.iter().enumerate().map(|(k, p)| len(&format!("points[{k}]"), p, 3).map(|_| vector(p))).collect()
        };
        Ok(match s.kind.as_str() {
            "ball" => {
                len("size", &s.size, 1)?;
                Shape::Ball { radius: s.size[0] }
            }
            "box" => {
                len("half_extents", &s.size, 3)?;
                Shape::Cuboid { half_extents: vector(&s.size) }
            }
            "convex" => Shape::ConvexHull { points: points(4)? },
            "capsule" => {
                len("size", &s.size, 2)?;
                Shape::Capsule { half_height: s.size[0], radius: s.size[1] }
            }
            "cylinder" => {
                len("size", &s.size, 2)?;
                Shape::Cylinder { half_height: s.size[0], radius: s.size[1] }
            }
            "dilated_disc" => {
                len("size", &s.size, 2)?;
                Shape::DilatedDisc { core_radius: s.size[0], border_radius: s.size[1] }
            }
            "mesh" => {
                let vertices = points(3)?;
                if let Some(t) = s.triangles.iter().find(|t| t.iter().any(|&i| i as usize >= vertices.len())) {
                    return Err(format!("triangle {t:?} refers to a vertex outside 0..{}", vertices.len()));
                }
                Shape::TriMesh { vertices, indices: s.triangles.clone() }
            }
            "half_space" => {
                len("normal", &s.size, 3)?;
                Shape::HalfSpace { normal: vector(&s.size) }
            }
            k => return Err(format!("a {k} body is not available in 3D")),
        })
    }

    pub fn rotation(v: &[f64]) -> Result<Rotation, String> {
        len("rotation", v, ROTATION_LEN)?;
        let q = nalgebra::Quaternion::new(v[0], v[1], v[2], v[3]);
        let n = q.norm();
        if !(n.is_finite() && n > 0.0) {
            return Err(format!("a rotation quaternion must be non-zero, got {v:?}"));
        }
        Ok(Rotation::from_quaternion(q))
    }

    pub fn rotation_components(r: &Rotation) -> Vec<f64> {
        vec![r.w, r.i, r.j, r.k]
    }

    /// The unit quaternion as stored, [w, x, y, z], for checkpoints (exact round trip).
    pub const RAW_ROTATION_LEN: usize = 4;

    pub fn raw_rotation(r: &Rotation) -> Vec<f64> {
        rotation_components(r)
    }

    pub fn rotation_from_raw(v: &[f64]) -> Rotation {
        Rotation::new_unchecked(nalgebra::Quaternion::new(v[0], v[1], v[2], v[3]))
    }

    pub fn angular(name: &str, v: &[f64]) -> Result<AngularVector, String> {
        len(name, v, 3)?;
        Ok(AngularVector::new(v[0], v[1], v[2]))
    }
}

/// Defines `$Sim` (`BodySimulation{2,3}D`) for the dimension module `$d` with helpers `$h`.
macro_rules! body_bindings {
    ($d:ident, $h:ident, $Sim:ident, $sim_name:literal) => {
        pub mod $d {
            use super::$h as h;
            use super::{guarded, len, material_table, stepping, BodySpec, MaterialSpec, PairSpec, SettingsSpec};
            use crate::convert::to_array2;
            use crate::run::run_detached;
            use floe_step::$d::body::math::periodic::Periodicity;
            use floe_step::$d::body::math::{angular_components, AngularVector, Rotation, Vector, ANGULAR_DIM, DIM};
            use floe_step::$d::body::bodies::Load;
            use floe_step::$d::body::{BodySet, BodyShape, BodyState, Locks, Motion, RigidBody, Trajectory};
            use floe_step::$d::contact::geometry::ContactPoint;
            use floe_step::$d::contact::hard::ImpulsePoint;
            use floe_step::$d::contact::{ContactSettings, ContactState, SoftPairState};
            use floe_step::$d::{DemCheckpoint, DemSimulation};
            use numpy::{PyArray1, PyArray2};
            use pyo3::exceptions::PyValueError;
            use pyo3::prelude::*;
            use pyo3::types::PyTuple;
            use std::sync::Arc;

            /// How the body moves; trajectory samples are given as body-frame origins after the
            /// start pose `(origin, rotation)` at t = 0, and become centres of mass here.
            fn motion(s: &BodySpec, origin: Vector, rotation: Rotation, local_com: Vector) -> Result<Motion, String> {
                Ok(match s.motion.as_str() {
                    "dynamic" => Motion::Dynamic,
                    "fixed" => Motion::Fixed,
                    "kinematic" => {
                        len("velocity", &s.velocity, DIM)?;
                        Motion::Kinematic {
                            velocity: h::vector(&s.velocity),
                            angular_velocity: h::angular("angular_velocity", &s.angular_velocity)?,
                        }
                    }
                    "trajectory" => {
                        let (times, positions, rotations) =
                            s.trajectory.as_ref().ok_or("motion 'trajectory' needs a trajectory")?;
                        if positions.len() != times.len() || rotations.len() != times.len() {
                            return Err(format!(
                                "a trajectory needs as many positions ({}) and rotations ({}) as times ({})",
                                positions.len(),
                                rotations.len(),
                                times.len()
                            ));
                        }
                        if let Some(t) = times.first().filter(|t| t.is_nan() || **t <= 0.0) {
                            return Err(format!("trajectory times must be > 0 (the start pose is at t = 0), got {t}"));
                        }
                        let mut t = vec![0.0];
                        let mut p = vec![origin + rotation * local_com];
                        let mut r = vec![rotation];
                        for (k, time) in times.iter().enumerate() {
                            len(&format!("trajectory positions[{k}]"), &positions[k], DIM)?;
                            let rk = h::rotation(&rotations[k]).map_err(|e| format!("trajectory sample {k}: {e}"))?;
                            t.push(*time);
                            p.push(h::vector(&positions[k]) + rk * local_com);
                            r.push(rk);
                        }
                        Motion::Trajectory(Trajectory::new(t, p, r)?)
                    }
                    m => {
                        return Err(format!("motion must be 'dynamic', 'fixed', 'kinematic' or 'trajectory', got {m:?}"))
                    }
                })
            }

            /// One rigid body from its description.
            pub fn body(s: &BodySpec) -> Result<RigidBody, String> {
                len("position", &s.position, DIM)?;
                let origin = h::vector(&s.position);
                let rotation = h::rotation(&s.rotation)?;
                let shape = Arc::new(guarded("building the shape", || BodyShape::new(h::shape(s)?))?);
                let local_com = shape.unit_mass_properties().map_or(Vector::zeros(), |u| u.local_com);
                let motion = motion(s, origin, rotation, local_com)?;
                let dynamic = motion == Motion::Dynamic;
                let mut b = guarded("computing the mass properties", || {
                    RigidBody::new(shape, origin, rotation, s.density, s.mass, motion)
                })?;
                b.material = s.material;
                if s.lock_translation.len() != DIM || s.lock_rotation.len() != ANGULAR_DIM {
                    return Err(format!(
                        "locks need {DIM} translation and {ANGULAR_DIM} rotation flags, got {} and {}",
                        s.lock_translation.len(),
                        s.lock_rotation.len()
                    ));
                }
                let mut locks = Locks::default();
                locks.translation.copy_from_slice(&s.lock_translation);
                locks.rotation.copy_from_slice(&s.lock_rotation);
                b.locks = locks;
                len("external_force", &s.external_force, DIM)?;
                b.external_force = h::vector(&s.external_force);
                b.external_torque = h::angular("external_torque", &s.external_torque)?;
                if dynamic {
                    len("velocity", &s.velocity, DIM)?;
                    let w = h::angular("angular_velocity", &s.angular_velocity)?;
                    b.set_velocity(h::vector(&s.velocity), w);
                }
                Ok(b)
            }

            /// The bodies of a scene under `gravity`; errors name the body.
            pub fn body_set(gravity: &[f64], bodies: &[BodySpec]) -> Result<BodySet, String> {
                len("gravity", gravity, DIM)?;
                let mut set = BodySet::new(h::vector(gravity));
                for (i, s) in bodies.iter().enumerate() {
                    set.push(body(s).map_err(|e| format!("body {i} ({}): {e}", s.kind))?);
                }
                Ok(set)
            }

            pub fn contact_settings(s: &SettingsSpec) -> ContactSettings {
                let mut c = ContactSettings::default();
                let hs = &mut c.hard;
                if let Some(v) = s.max_iterations {
                    hs.max_iterations = v;
                }
                if let Some(v) = s.tolerance {
                    hs.tolerance = v;
                }
                if let Some(v) = s.restitution_threshold {
                    hs.restitution_threshold = v;
                }
                if let Some(v) = s.correction_fraction {
                    hs.correction_fraction = v;
                }
                if let Some(v) = s.slop {
                    hs.slop = v;
                }
                if let Some(v) = s.max_correction {
                    hs.max_correction = v;
                }
                if let Some(v) = s.correction_iterations {
                    hs.correction_iterations = v;
                }
                if let Some(v) = s.skin {
                    c.skin = v;
                }
                if let Some(v) = s.steps_per_contact {
                    c.steps_per_contact = v;
                }
                c
            }

            pub fn flat<'a>(vs: impl Iterator<Item = &'a Vector>) -> Vec<f64> {
                vs.flat_map(|v| v.iter().copied()).collect()
            }

            /// `(n,)` in 2D, `(n, 3)` in 3D.
            pub fn angular_array<'py>(py: Python<'py>, values: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
                if ANGULAR_DIM == 1 {
                    Ok(PyArray1::from_vec(py, values).into_any())
                } else {
                    Ok(to_array2(py, values, ANGULAR_DIM)?.into_any())
                }
            }

            /// The state of `bodies` as a dict of arrays: `com`, `origin`, `velocity` (n, dim),
            /// `rotation` (angles (n,) in 2D, quaternions (n, 4) in 3D), `angular_velocity`,
            /// `mass`, `volume` (n,).
            pub fn state_dict<'py>(py: Python<'py>, bodies: &[RigidBody]) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                let d = pyo3::types::PyDict::new(py);
                d.set_item("com", to_array2(py, flat(bodies.iter().map(|b| &b.state.com)), DIM)?)?;
                let origins: Vec<Vector> = bodies.iter().map(|b| b.origin()).collect();
                d.set_item("origin", to_array2(py, flat(origins.iter()), DIM)?)?;
                d.set_item("velocity", to_array2(py, flat(bodies.iter().map(|b| &b.state.velocity)), DIM)?)?;
                let r: Vec<f64> = bodies.iter().flat_map(|b| h::rotation_components(&b.state.rotation)).collect();
                if h::ROTATION_LEN == 1 {
                    d.set_item("rotation", PyArray1::from_vec(py, r))?;
                } else {
                    d.set_item("rotation", to_array2(py, r, h::ROTATION_LEN)?)?;
                }
                let w = bodies.iter().flat_map(|b| angular_components(&b.state.angular_velocity));
                d.set_item("angular_velocity", angular_array(py, w.collect())?)?;
                d.set_item("mass", PyArray1::from_vec(py, bodies.iter().map(|b| b.mass()).collect()))?;
                d.set_item("volume", PyArray1::from_vec(py, bodies.iter().map(|b| b.mass_properties.volume).collect()))?;
                Ok(d)
            }

            /// Forces (n, dim) and torques ((n,) in 2D, (n, 3) in 3D) of `loads`.
            pub fn load_arrays<'py>(
                py: Python<'py>,
                loads: &[floe_step::$d::body::bodies::Load],
            ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyAny>)> {
                let f = to_array2(py, flat(loads.iter().map(|l| &l.force)), DIM)?;
                let t = angular_array(py, loads.iter().flat_map(|l| angular_components(&l.torque)).collect())?;
                Ok((f, t))
            }

            /// Surface mesh of `bodies[index]` in its current pose: world-frame vertices (n, dim)
            /// and faces (m, dim) of vertex indices (see `BodySimulation.surface_mesh`).
            pub fn surface_mesh<'py>(
                py: Python<'py>,
                bodies: &[RigidBody],
                index: usize,
                resolution: u32,
                half_space_extent: f64,
            ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>)> {
                let body = bodies
                    .get(index)
                    .ok_or_else(|| PyValueError::new_err(format!("index must lie in [0, {}), got {index}", bodies.len())))?;
                let (vertices, faces) = body.shape.surface_mesh(resolution, half_space_extent);
                let (origin, rotation) = (body.origin(), body.state.rotation);
                let world: Vec<Vector> = vertices.iter().map(|v| origin + rotation * v).collect();
                let faces: Vec<i64> = faces.iter().flat_map(|f| f.iter().map(|&i| i as i64)).collect();
                Ok((to_array2(py, flat(world.iter()), DIM)?, to_array2(py, faces, DIM)?))
            }

            /// Writes the bodies' `states` into the checkpoint dict `d`: `com`, `rotation` (as
            /// stored, for an exact round trip), `velocity`, `angular_velocity`.
            pub fn put_states(d: &Bound<'_, pyo3::types::PyDict>, states: &[BodyState]) -> PyResult<()> {
                let py = d.py();
                let rotations: Vec<f64> = states.iter().flat_map(|s| h::raw_rotation(&s.rotation)).collect();
                d.set_item("com", to_array2(py, flat(states.iter().map(|s| &s.com)), DIM)?)?;
                d.set_item("rotation", to_array2(py, rotations, h::RAW_ROTATION_LEN)?)?;
                d.set_item("velocity", to_array2(py, flat(states.iter().map(|s| &s.velocity)), DIM)?)?;
                let w: Vec<f64> = states.iter().flat_map(|s| angular_components(&s.angular_velocity)).collect();
                d.set_item("angular_velocity", to_array2(py, w, ANGULAR_DIM)?)
            }

            fn vectors_of(state: &Bound<'_, pyo3::types::PyDict>, key: &str) -> PyResult<Vec<Vector>> {
                Ok(crate::checkpoint::rows_of(state, key, DIM)?.iter().map(|r| h::vector(r)).collect())
            }

            fn rotations_of(state: &Bound<'_, pyo3::types::PyDict>, key: &str) -> PyResult<Vec<Rotation>> {
                let rows = crate::checkpoint::rows_of(state, key, h::RAW_ROTATION_LEN)?;
                Ok(rows.iter().map(|r| h::rotation_from_raw(r)).collect())
            }

            fn angulars_of(state: &Bound<'_, pyo3::types::PyDict>, key: &str) -> PyResult<Vec<AngularVector>> {
                crate::checkpoint::rows_of(state, key, ANGULAR_DIM)?
                    .iter()
                    .map(|r| h::angular(key, r))
                    .collect::<Result<_, String>>()
                    .map_err(PyValueError::new_err)
            }

            /// The body states written by [`put_states`].
            pub fn take_states(state: &Bound<'_, pyo3::types::PyDict>) -> PyResult<Vec<BodyState>> {
                let angular = angulars_of(state, "angular_velocity")?;
                let (com, rotation, velocity) = (vectors_of(state, "com")?, rotations_of(state, "rotation")?, vectors_of(state, "velocity")?);
                let n = com.len();
                if rotation.len() != n || velocity.len() != n || angular.len() != n {
                    return Err(PyValueError::new_err(format!(
                        "checkpoint body states disagree in length: com {n}, rotation {}, velocity {}, angular_velocity {}",
                        rotation.len(), velocity.len(), angular.len()
                    )));
                }
                Ok((0..n)
                    .map(|i| BodyState { com: com[i], rotation: rotation[i], velocity: velocity[i], angular_velocity: angular[i] })
                    .collect())
            }

            /// Writes a contact solver's state into the checkpoint dict `d`: the soft pairs
            /// (`soft_*`), the poses the soft list was built at (`built_*`) and the last hard
            /// impulses (`hard_*`).
            pub fn put_contacts(d: &Bound<'_, pyo3::types::PyDict>, c: &ContactState) -> PyResult<()> {
                let py = d.py();
                let soft = &c.soft;
                d.set_item("soft_a", PyArray1::from_vec(py, soft.iter().map(|p| p.a).collect()))?;
                d.set_item("soft_b", PyArray1::from_vec(py, soft.iter().map(|p| p.b).collect()))?;
                d.set_item("soft_history", to_array2(py, flat(soft.iter().map(|p| &p.history)), DIM)?)?;
                d.set_item("soft_displacement", to_array2(py, flat(soft.iter().map(|p| &p.displacement)), DIM)?)?;
                d.set_item("soft_touching", PyArray1::from_vec(py, soft.iter().map(|p| p.touching as u8).collect()))?;
                let built = &c.built_at;
                let rotations: Vec<f64> = built.iter().flat_map(|b| h::raw_rotation(&b.1)).collect();
                d.set_item("built_com", to_array2(py, flat(built.iter().map(|b| &b.0)), DIM)?)?;
                d.set_item("built_rotation", to_array2(py, rotations, h::RAW_ROTATION_LEN)?)?;
                let hard = &c.hard;
                d.set_item("hard_a", PyArray1::from_vec(py, hard.iter().map(|p| p.a).collect()))?;
                d.set_item("hard_b", PyArray1::from_vec(py, hard.iter().map(|p| p.b).collect()))?;
                d.set_item("hard_point", to_array2(py, flat(hard.iter().map(|p| &p.contact.point)), DIM)?)?;
                d.set_item("hard_normal", to_array2(py, flat(hard.iter().map(|p| &p.contact.normal)), DIM)?)?;
                let scalars = |f: fn(&ImpulsePoint) -> f64| PyArray1::from_vec(py, hard.iter().map(f).collect());
                d.set_item("hard_distance", scalars(|p| p.contact.distance))?;
                d.set_item("hard_restitution", scalars(|p| p.restitution))?;
                d.set_item("hard_friction", scalars(|p| p.friction))?;
                d.set_item("hard_size", scalars(|p| p.size))?;
                d.set_item("hard_normal_impulse", scalars(|p| p.normal_impulse))?;
                d.set_item("hard_tangential_impulse", to_array2(py, flat(hard.iter().map(|p| &p.tangential_impulse)), DIM)?)?;
                put_loads(d, "last_contact", &c.loads)
            }

            /// Writes `loads` into the checkpoint dict `d` as `<prefix>_force` (n, dim) and
            /// `<prefix>_torque` (n, angular dim).
            pub fn put_loads(d: &Bound<'_, pyo3::types::PyDict>, prefix: &str, loads: &[Load]) -> PyResult<()> {
                let py = d.py();
                let torques: Vec<f64> = loads.iter().flat_map(|l| angular_components(&l.torque)).collect();
                d.set_item(format!("{prefix}_force"), to_array2(py, flat(loads.iter().map(|l| &l.force)), DIM)?)?;
                d.set_item(format!("{prefix}_torque"), to_array2(py, torques, ANGULAR_DIM)?)
            }

            /// The loads written by [`put_loads`] (none when the checkpoint has no such entries:
            /// one written before they were kept).
            pub fn take_loads(state: &Bound<'_, pyo3::types::PyDict>, prefix: &str) -> PyResult<Vec<Load>> {
                let (force_key, torque_key) = (format!("{prefix}_force"), format!("{prefix}_torque"));
                if !state.contains(&force_key)? {
                    return Ok(Vec::new());
                }
                let (forces, torques) = (vectors_of(state, &force_key)?, angulars_of(state, &torque_key)?);
                if forces.len() != torques.len() {
                    return Err(PyValueError::new_err(format!("checkpoint {force_key} and {torque_key} disagree in length")));
                }
                Ok(forces.into_iter().zip(torques).map(|(force, torque)| Load { force, torque }).collect())
            }

            /// The contact state written by [`put_contacts`].
            pub fn take_contacts(state: &Bound<'_, pyo3::types::PyDict>) -> PyResult<ContactState> {
                use crate::checkpoint::array_of;
                let (soft_a, soft_b) = (array_of::<u32>(state, "soft_a")?, array_of::<u32>(state, "soft_b")?);
                let (history, displacement) = (vectors_of(state, "soft_history")?, vectors_of(state, "soft_displacement")?);
                let touching = array_of::<u8>(state, "soft_touching")?;
                let m = soft_a.len();
                if [soft_b.len(), history.len(), displacement.len(), touching.len()].iter().any(|&l| l != m) {
                    return Err(PyValueError::new_err("checkpoint soft_* entries disagree in length"));
                }
                let soft = (0..m)
                    .map(|k| SoftPairState { a: soft_a[k], b: soft_b[k], history: history[k], displacement: displacement[k], touching: touching[k] != 0 })
                    .collect();
                let (built_com, built_rotation) = (vectors_of(state, "built_com")?, rotations_of(state, "built_rotation")?);
                if built_com.len() != built_rotation.len() {
                    return Err(PyValueError::new_err("checkpoint built_com and built_rotation disagree in length"));
                }
                let built_at = built_com.into_iter().zip(built_rotation).collect();
                let (hard_a, hard_b) = (array_of::<u32>(state, "hard_a")?, array_of::<u32>(state, "hard_b")?);
                let (point, normal) = (vectors_of(state, "hard_point")?, vectors_of(state, "hard_normal")?);
                let distance = array_of::<f64>(state, "hard_distance")?;
                let restitution = array_of::<f64>(state, "hard_restitution")?;
                let friction = array_of::<f64>(state, "hard_friction")?;
                let size = array_of::<f64>(state, "hard_size")?;
                let normal_impulse = array_of::<f64>(state, "hard_normal_impulse")?;
                let tangential = vectors_of(state, "hard_tangential_impulse")?;
                let k = hard_a.len();
                let lengths = [hard_b.len(), point.len(), normal.len(), distance.len(), restitution.len(), friction.len(), size.len(), normal_impulse.len(), tangential.len()];
                if lengths.iter().any(|&l| l != k) {
                    return Err(PyValueError::new_err("checkpoint hard_* entries disagree in length"));
                }
                let hard = (0..k)
                    .map(|i| {
                        let contact = ContactPoint { point: point[i], normal: normal[i], distance: distance[i] };
                        let mut p = ImpulsePoint::new(hard_a[i], hard_b[i], contact, restitution[i], friction[i], size[i]);
                        p.normal_impulse = normal_impulse[i];
                        p.tangential_impulse = tangential[i];
                        p
                    })
                    .collect();
                Ok(ContactState { soft, built_at, hard, loads: take_loads(state, "last_contact")? })
            }

            /// Rigid bodies and contacts without fluid (use `floe.BodySimulation`).
            #[pyclass(name = $sim_name, module = "floe._core")]
            pub struct $Sim {
                inner: DemSimulation,
            }

            #[pymethods]
            impl $Sim {
                /// Builds the simulation from checked plain data (see `floe.bodies`).
                #[new]
                #[allow(clippy::too_many_arguments)]
                #[pyo3(signature = (gravity, materials, pairs, bodies, settings, dt, threads, periodic = None))]
                fn new(
                    py: Python<'_>,
                    gravity: Vec<f64>,
                    materials: Vec<MaterialSpec>,
                    pairs: Vec<PairSpec>,
                    bodies: Vec<BodySpec>,
                    settings: SettingsSpec,
                    dt: Option<f64>,
                    threads: usize,
                    periodic: Option<Vec<Option<(f64, f64)>>>,
                ) -> PyResult<Self> {
                    let periodic =
                        Periodicity::new(crate::convert::periodic_ranges::<DIM>(periodic)?).map_err(PyValueError::new_err)?;
                    let built = py.detach(|| -> Result<DemSimulation, String> {
                        let table = material_table(&materials, &pairs)?;
                        let set = body_set(&gravity, &bodies)?;
                        let s = contact_settings(&settings);
                        guarded("setting up the contacts", || {
                            let mut sim = DemSimulation::new(set, table, s, dt, threads)?;
                            sim.set_periodicity(periodic);
                            Ok(sim)
                        })
                    });
                    built.map(|inner| Self { inner }).map_err(PyValueError::new_err)
                }

                /// Number of space dimensions.
                #[getter]
                fn dim(&self) -> usize {
                    DIM
                }
                /// Per axis, the periodic range (lo, hi) or None.
                #[getter]
                fn periodic(&self) -> Vec<Option<(f64, f64)>> {
                    self.inner.periodicity().ranges().to_vec()
                }
                /// Number of bodies.
                #[getter]
                fn n_bodies(&self) -> usize {
                    self.inner.bodies.len()
                }
                /// Simulated time [s].
                #[getter]
                fn time(&self) -> f64 {
                    self.inner.time()
                }
                /// Completed steps.
                #[getter]
                fn steps(&self) -> u64 {
                    self.inner.steps()
                }
                /// Last time step [s] (0 before the first).
                #[getter]
                fn last_dt(&self) -> f64 {
                    self.inner.last_dt()
                }
                /// The time step the next step will take [s].
                #[getter]
                fn time_step(&self) -> f64 {
                    self.inner.time_step()
                }
                /// Centres of mass (n, dim) [m].
                #[getter]
                fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                    to_array2(py, flat(self.inner.bodies.bodies.iter().map(|b| &b.state.com)), DIM)
                }
                /// Body-frame origins (n, dim) [m].
                #[getter]
                fn origins<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                    let o: Vec<Vector> = self.inner.bodies.bodies.iter().map(|b| b.origin()).collect();
                    to_array2(py, flat(o.iter()), DIM)
                }
                /// Velocities of the centres of mass (n, dim) [m/s].
                #[getter]
                fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                    to_array2(py, flat(self.inner.bodies.bodies.iter().map(|b| &b.state.velocity)), DIM)
                }
                /// Orientations: angles (n,) in 2D, quaternions [w, x, y, z] (n, 4) in 3D.
                #[getter]
                fn rotations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    let r: Vec<f64> = self
                        .inner
                        .bodies
                        .bodies
                        .iter()
                        .flat_map(|b| h::rotation_components(&b.state.rotation))
                        .collect();
                    if h::ROTATION_LEN == 1 {
                        Ok(PyArray1::from_vec(py, r).into_any())
                    } else {
                        Ok(to_array2(py, r, h::ROTATION_LEN)?.into_any())
                    }
                }
                /// Angular velocities (world frame): (n,) in 2D, (n, 3) in 3D [rad/s].
                #[getter]
                fn angular_velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    let w = self.inner.bodies.bodies.iter().flat_map(|b| angular_components(&b.state.angular_velocity));
                    angular_array(py, w.collect())
                }
                /// Masses (n,) [kg] (kg/m in 2D).
                #[getter]
                fn masses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                    PyArray1::from_vec(py, self.inner.bodies.bodies.iter().map(|b| b.mass()).collect())
                }
                /// Volumes (n,) [m³] (areas in 2D; 0 for walls).
                #[getter]
                fn volumes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                    PyArray1::from_vec(py, self.inner.bodies.bodies.iter().map(|b| b.mass_properties.volume).collect())
                }
                /// Kinetic energies (n,) [J] (J/m in 2D).
                #[getter]
                fn kinetic_energies<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                    PyArray1::from_vec(py, self.inner.bodies.bodies.iter().map(|b| b.kinetic_energy()).collect())
                }
                /// Contact force on every body (n, dim), averaged over the last step [N].
                #[getter]
                fn contact_forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                    to_array2(py, flat(self.inner.contact_loads().iter().map(|l| &l.force)), DIM)
                }
                /// Contact impulse ∫F dt received by every body since the start (n, dim) [N·s].
                #[getter]
                fn contact_impulses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                    to_array2(py, flat(self.inner.contact_impulses().iter()), DIM)
                }
                /// Largest overlap of any contact since the start over the smaller body's size.
                #[getter]
                fn peak_overlap(&self) -> f64 {
                    self.inner.peak_overlap()
                }
                /// Contact torque about every body's centre of mass, averaged over the last step:
                /// (n,) in 2D, (n, 3) in 3D [N·m].
                #[getter]
                fn contact_torques<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    let t = self.inner.contact_loads().iter().flat_map(|l| angular_components(&l.torque));
                    angular_array(py, t.collect())
                }
                /// Contacts of the last step as arrays (a, b, point, normal, normal_force,
                /// tangential_force, overlap).
                fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
                    let r = self.inner.contact_records();
                    let a = PyArray1::from_vec(py, r.iter().map(|c| c.a).collect());
                    let b = PyArray1::from_vec(py, r.iter().map(|c| c.b).collect());
                    let point = to_array2(py, flat(r.iter().map(|c| &c.point)), DIM)?;
                    let normal = to_array2(py, flat(r.iter().map(|c| &c.normal)), DIM)?;
                    let fnormal = PyArray1::from_vec(py, r.iter().map(|c| c.normal_force).collect());
                    let ft = to_array2(py, flat(r.iter().map(|c| &c.tangential_force)), DIM)?;
                    let overlap = PyArray1::from_vec(py, r.iter().map(|c| c.overlap).collect());
                    PyTuple::new(
                        py,
                        [
                            a.into_any(),
                            b.into_any(),
                            point.into_any(),
                            normal.into_any(),
                            fnormal.into_any(),
                            ft.into_any(),
                            overlap.into_any(),
                        ],
                    )
                }
                /// The deepest overlap between two bodies (not both fixed) as (a, b, overlap /
                /// size of the smaller), or None.
                fn deepest_overlap(&mut self, py: Python<'_>) -> PyResult<Option<(u32, u32, f64)>> {
                    let sim = &mut self.inner;
                    py.detach(|| guarded("the overlap check", || Ok(sim.deepest_overlap())))
                        .map_err(PyValueError::new_err)
                }
                /// Advances to time `t_end` without the GIL (Ctrl-C raises KeyboardInterrupt
                /// between 0.2 s slices); the last step is shortened to land on `t_end`. The steps
                /// taken do not depend on the slicing.
                fn advance(&mut self, py: Python<'_>, t_end: f64) -> PyResult<()> {
                    if !t_end.is_finite() {
                        return Err(PyValueError::new_err(format!("t_end must be finite, got {t_end}")));
                    }
                    let sim = &mut self.inner;
                    stepping(|| run_detached(py, |slice| sim.advance_for(t_end, slice)))
                }
                /// Takes exactly `n` steps without the GIL.
                /// The full evolving state (see `floe_step::DemCheckpoint`) as a dict of arrays.
                fn checkpoint<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                    let c = self.inner.checkpoint();
                    let d = pyo3::types::PyDict::new(py);
                    d.set_item("format", crate::checkpoint::FORMAT)?;
                    d.set_item("kind", "bodies")?;
                    d.set_item("dim", DIM)?;
                    put_states(&d, &c.states)?;
                    d.set_item("impulses", to_array2(py, flat(c.impulses.iter()), DIM)?)?;
                    d.set_item("time", c.time)?;
                    d.set_item("steps", c.steps)?;
                    d.set_item("last_dt", c.last_dt)?;
                    d.set_item("peak_overlap", c.peak_overlap)?;
                    put_contacts(&d, &c.contacts)?;
                    Ok(d)
                }

                /// Continues from a dict made by `checkpoint` of a simulation of the same scene.
                fn restore(&mut self, state: &Bound<'_, pyo3::types::PyDict>) -> PyResult<()> {
                    use crate::checkpoint::{check_header, rows_of, scalar};
                    check_header(state, "bodies", DIM)?;
                    let c = DemCheckpoint {
                        states: take_states(state)?,
                        time: scalar(state, "time")?,
                        steps: scalar(state, "steps")?,
                        last_dt: scalar(state, "last_dt")?,
                        impulses: rows_of(state, "impulses", DIM)?.iter().map(|r| h::vector(r)).collect(),
                        peak_overlap: scalar(state, "peak_overlap")?,
                        contacts: take_contacts(state)?,
                    };
                    self.inner.restore(c).map_err(PyValueError::new_err)
                }

                /// Surface mesh of body `index` in its current pose: world-frame vertices
                /// (n, dim) and faces (m, dim) of vertex indices (triangles in 3D, segments of
                /// the outline in 2D), `resolution` segments around curved parts; a half-space
                /// is drawn as a square (segment) of half-size `half_space_extent` at its origin.
                fn surface_mesh<'py>(
                    &self,
                    py: Python<'py>,
                    index: usize,
                    resolution: u32,
                    half_space_extent: f64,
                ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>)> {
                    surface_mesh(py, &self.inner.bodies.bodies, index, resolution, half_space_extent)
                }

                fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
                    let sim = &mut self.inner;
                    let mut left = n;
                    stepping(|| {
                        run_detached(py, |slice| {
                            left -= sim.steps_for(left, slice)?;
                            Ok(left == 0)
                        })
                    })
                }
            }
        }
        pub use $d::$Sim;
    };
}

body_bindings!(d2, dim2, BodySimulation2D, "BodySimulation2D");
body_bindings!(d3, dim3, BodySimulation3D, "BodySimulation3D");
