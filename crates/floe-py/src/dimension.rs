//! The scene and simulation classes, written once and instantiated for 2D and 3D.

/// Defines `Scene{2,3}D` and `Simulation{2,3}D` for the dimension module `$d`.
macro_rules! dimension_bindings {
    ($d:ident, $Scene:ident, $Sim:ident, $scene_name:literal, $sim_name:literal) => {
        mod $d {
            use crate::convert::{point, rows, to_array2, values};
            use crate::run::run_detached;
            use floe_math::$d::{vector_from_slice, Vector, DIM};
            use floe_sph::$d::elements::Elements;
            use floe_sph::$d::periodic::Periodicity;
            use floe_sph::{BodyTorque, GradientKind, KernelKind, Limiter, Order, RiemannKind, Transport, WallTreatment};
            use floe_step::$d::{SceneBuilder, Simulation};
            use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
            use pyo3::exceptions::PyValueError;
            use pyo3::prelude::*;

            fn vector(name: &str, v: &[f64]) -> PyResult<Vector> {
                point(name, v, DIM)?;
                Ok(vector_from_slice(v))
            }

            fn transport(name: &str) -> PyResult<Transport> {
                match name {
                    "lagrangian" => Ok(Transport::Lagrangian),
                    "eulerian" => Ok(Transport::Eulerian),
                    other => Err(PyValueError::new_err(format!("transport must be 'lagrangian' or 'eulerian', got {other:?}"))),
                }
            }

            fn flat(vs: &[Vector]) -> Vec<f64> {
                vs.iter().flat_map(|v| v.iter().copied()).collect()
            }

            /// A scene under construction (use `floe.Scene`, which checks the arguments).
            #[pyclass(name = $scene_name, module = "floe._core")]
            pub struct $Scene {
                inner: Option<SceneBuilder>,
            }

            impl $Scene {
                fn builder(&mut self) -> PyResult<&mut SceneBuilder> {
                    self.inner.as_mut().ok_or_else(|| PyValueError::new_err("this scene was already built"))
                }
            }

            #[pymethods]
            impl $Scene {
                /// An empty scene of particle spacing `dx` [m].
                #[new]
                fn new(dx: f64) -> PyResult<Self> {
                    if !(dx.is_finite() && dx > 0.0) {
                        return Err(PyValueError::new_err(format!("dx must be a positive number, got {dx}")));
                    }
                    Ok(Self { inner: Some(SceneBuilder::new(dx)) })
                }

                /// Sets every option at once (strings for the choices; `c0 = None` is automatic).
                #[allow(clippy::too_many_arguments)]
                #[pyo3(signature = (*, h_factor, kernel, c0, rho0, gamma, order, limiter, gradient, riemann, cfl, gravity, threads, domain, wall_reconstruction = 0.5, wall_contact = 0.1, wall_shift = 0.1, wall_fill = 0.0, walls = "consistent", gamma_floor = 0.6, periodic = None, body_torque = "pressure"))]
                fn configure(
                    &mut self,
                    h_factor: f64,
                    kernel: &str,
                    c0: Option<f64>,
                    rho0: f64,
                    gamma: f64,
                    order: u8,
                    limiter: &str,
                    gradient: &str,
                    riemann: &str,
                    cfl: f64,
                    gravity: Vec<f64>,
                    threads: usize,
                    domain: Option<(Vec<f64>, Vec<f64>)>,
                    wall_reconstruction: f64,
                    wall_contact: f64,
                    wall_shift: f64,
                    wall_fill: f64,
                    walls: &str,
                    gamma_floor: f64,
                    periodic: Option<Vec<Option<(f64, f64)>>>,
                    body_torque: &str,
                ) -> PyResult<()> {
                    let periodic = Periodicity::new(crate::convert::periodic_ranges::<DIM>(periodic)?)
                        .map_err(PyValueError::new_err)?;
                    let gravity = vector("gravity", &gravity)?;
                    let domain = match domain {
                        Some((lo, hi)) => Some((vector("domain lower", &lo)?, vector("domain upper", &hi)?)),
                        None => None,
                    };
                    let b = self.builder()?;
                    let c = &mut b.config;
                    c.h_factor = h_factor;
                    c.kernel = match kernel {
                        "wendland" => KernelKind::Wendland,
                        "cubic_spline" => KernelKind::CubicSpline,
                        k => return Err(PyValueError::new_err(format!("kernel must be 'wendland' or 'cubic_spline', got {k:?}"))),
                    };
                    c.rho0 = rho0;
                    c.gamma = gamma;
                    c.order = match order {
                        1 => Order::First,
                        2 => Order::Second,
                        o => return Err(PyValueError::new_err(format!("order must be 1 or 2, got {o}"))),
                    };
                    c.limiter = match limiter {
                        "minmod" => Limiter::Minmod,
                        "van_leer" => Limiter::VanLeer,
                        l => return Err(PyValueError::new_err(format!("limiter must be 'minmod' or 'van_leer', got {l:?}"))),
                    };
                    c.gradient = match gradient {
                        "renormalised" => GradientKind::Renormalised,
                        "plain" => GradientKind::Plain,
                        g => return Err(PyValueError::new_err(format!("gradient must be 'renormalised' or 'plain', got {g:?}"))),
                    };
                    c.riemann = match riemann {
                        "linearised" => RiemannKind::Linearised,
                        "exact" => RiemannKind::Exact,
                        r => return Err(PyValueError::new_err(format!("riemann must be 'linearised' or 'exact', got {r:?}"))),
                    };
                    c.cfl = cfl;
                    c.wall_reconstruction = wall_reconstruction;
                    c.wall_contact = wall_contact;
                    c.wall_shift = wall_shift;
                    c.wall_fill = wall_fill;
                    c.walls = match walls {
                        "consistent" => WallTreatment::Consistent,
                        "fraction" => WallTreatment::Fraction,
                        "conservative" => WallTreatment::Conservative,
                        w => return Err(PyValueError::new_err(format!("walls must be 'consistent', 'fraction' or 'conservative', got {w:?}"))),
                    };
                    c.gamma_floor = gamma_floor;
                    c.body_torque = match body_torque {
                        "pressure" => BodyTorque::PressureReading,
                        "loads" => BodyTorque::ElementLoads,
                        t => return Err(PyValueError::new_err(format!("body_torque must be 'pressure' or 'loads', got {t:?}"))),
                    };
                    b.c0 = c0;
                    b.gravity = gravity;
                    b.threads = threads;
                    b.domain = domain;
                    b.periodic = periodic;
                    Ok(())
                }

                /// Adds a box tank's walls; returns the wall index.
                fn add_box_walls(&mut self, lower: Vec<f64>, upper: Vec<f64>, open_top: bool) -> PyResult<usize> {
                    let (lo, hi) = (vector("lower", &lower)?, vector("upper", &upper)?);
                    self.builder()?.add_box_walls(lo, hi, open_top).map_err(PyValueError::new_err)
                }

                /// Adds a wall from element arrays (positions, normals into the fluid, sizes);
                /// `two_sided` for a thin plate with fluid on both sides.
                #[pyo3(signature = (name, positions, normals, sizes, two_sided = false))]
                fn add_wall_elements(
                    &mut self,
                    name: &str,
                    positions: PyReadonlyArray2<'_, f64>,
                    normals: PyReadonlyArray2<'_, f64>,
                    sizes: PyReadonlyArray1<'_, f64>,
                    two_sided: bool,
                ) -> PyResult<usize> {
                    let p = rows("positions", &positions, DIM)?;
                    let n = rows("normals", &normals, DIM)?;
                    if n.len() != p.len() {
                        return Err(PyValueError::new_err(format!("normals must have {} rows like positions, got {}", p.len(), n.len())));
                    }
                    let s = values("sizes", &sizes, Some(p.len()))?;
                    let mut e = Elements::default();
                    for k in 0..p.len() {
                        let normal = vector_from_slice(&n[k]);
                        if normal.norm().is_nan() || normal.norm() <= 0.0 {
                            return Err(PyValueError::new_err(format!("normal {k} of wall '{name}' is zero or not finite")));
                        }
                        e.push(vector_from_slice(&p[k]), normal, s[k], 0);
                    }
                    e.set_two_sided(two_sided);
                    self.builder()?.add_wall(name, e).map_err(PyValueError::new_err)
                }

                /// Fills a box with fluid at rest; returns the number of particles.
                fn fill_box(&mut self, lower: Vec<f64>, upper: Vec<f64>, transport_law: &str) -> PyResult<usize> {
                    let (lo, hi) = (vector("lower", &lower)?, vector("upper", &upper)?);
                    let t = transport(transport_law)?;
                    self.builder()?.fill_box(lo, hi, t).map_err(PyValueError::new_err)
                }

                /// Adds fluid particles at the given points (one fill), optionally with initial
                /// velocities; returns how many.
                #[pyo3(signature = (points, transport_law, velocities = None))]
                fn add_fluid(
                    &mut self,
                    points: PyReadonlyArray2<'_, f64>,
                    transport_law: &str,
                    velocities: Option<PyReadonlyArray2<'_, f64>>,
                ) -> PyResult<usize> {
                    let pts: Vec<Vector> = rows("points", &points, DIM)?.iter().map(|r| vector_from_slice(r)).collect();
                    let vel: Option<Vec<Vector>> = match velocities {
                        Some(v) => Some(rows("velocities", &v, DIM)?.iter().map(|r| vector_from_slice(r)).collect()),
                        None => None,
                    };
                    let t = transport(transport_law)?;
                    self.builder()?.add_moving_fluid(&pts, vel.as_deref(), t).map_err(PyValueError::new_err)
                }

                /// Puts bodies in the scene (plain data checked by `floe.Scene`, see
                /// `floe.bodies`); they take the scene's gravity.
                fn set_bodies(
                    &mut self,
                    materials: Vec<crate::bodies::MaterialSpec>,
                    pairs: Vec<crate::bodies::PairSpec>,
                    bodies: Vec<crate::bodies::BodySpec>,
                    settings: crate::bodies::SettingsSpec,
                ) -> PyResult<()> {
                    let b = self.builder()?;
                    let gravity = b.gravity.as_slice().to_vec();
                    let table = crate::bodies::material_table(&materials, &pairs).map_err(PyValueError::new_err)?;
                    let set = crate::bodies::$d::body_set(&gravity, &bodies).map_err(PyValueError::new_err)?;
                    b.set_bodies(set, table, crate::bodies::$d::contact_settings(&settings));
                    Ok(())
                }

                /// Number of fluid particles added so far.
                fn particle_count(&self) -> PyResult<usize> {
                    Ok(self.inner.as_ref().map_or(0, |b| b.particle_count()))
                }

                /// Validates the scene and returns the simulation (the scene is consumed).
                fn build(&mut self) -> PyResult<$Sim> {
                    let b = self.inner.take().ok_or_else(|| PyValueError::new_err("this scene was already built"))?;
                    let keep = b.clone();
                    match b.build() {
                        Ok(sim) => Ok($Sim { inner: sim }),
                        Err(e) => {
                            self.inner = Some(keep);
                            Err(PyValueError::new_err(e))
                        }
                    }
                }
            }

            /// A running simulation (use `floe.Simulation`, which wraps it).
            #[pyclass(name = $sim_name, module = "floe._core")]
            pub struct $Sim {
                inner: Simulation,
            }

            #[pymethods]
            impl $Sim {
                /// Number of space dimensions.
                #[getter]
                fn dim(&self) -> usize {
                    DIM
                }
                /// Simulated time [s].
                #[getter]
                fn time(&self) -> f64 {
                    self.inner.time
                }
                /// Completed steps.
                #[getter]
                fn step_count(&self) -> u64 {
                    self.inner.step
                }
                /// Last time step [s].
                #[getter]
                fn last_dt(&self) -> f64 {
                    self.inner.last_dt
                }
                /// Worker threads.
                #[getter]
                fn threads(&self) -> usize {
                    self.inner.threads()
                }
                /// Number of fluid particles.
                #[getter]
                fn n_particles(&self) -> usize {
                    self.inner.particles.len()
                }
                /// Speed of sound c0 in use [m/s].
                #[getter]
                fn c0(&self) -> f64 {
                    self.inner.solver.config.c0
                }
                /// Smoothing length h [m].
                #[getter]
                fn h(&self) -> f64 {
                    self.inner.solver.kernel.h
                }
                /// Right-hand-side evaluations so far.
                #[getter]
                fn rhs_evaluations(&self) -> u64 {
                    self.inner.rhs_evaluations
                }
                /// Pair interactions so far (each pair counted from both particles).
                #[getter]
                fn pair_evaluations(&self) -> u64 {
                    self.inner.pair_evaluations
                }
                /// Bytes of memory per particle.
                #[getter]
                fn bytes_per_particle(&self) -> f64 {
                    self.inner.bytes_per_particle()
                }
                /// Domain bounds (lower, upper) or None.
                #[getter]
                fn domain(&self) -> Option<(Vec<f64>, Vec<f64>)> {
                    self.inner.domain.map(|(l, h)| (l.as_slice().to_vec(), h.as_slice().to_vec()))
                }
                /// Per axis, the periodic range (lo, hi) or None.
                #[getter]
                fn periodic(&self) -> Vec<Option<(f64, f64)>> {
                    self.inner.periodicity().ranges().to_vec()
                }
                /// Positions (n, dim) [m].
                #[getter]
                fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                    to_array2(py, flat(&self.inner.particles.position), DIM)
                }
                /// Velocities (n, dim) [m/s].
                #[getter]
                fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                    let p = &self.inner.particles;
                    let v: Vec<Vector> = (0..p.len()).map(|a| p.velocity(a)).collect();
                    to_array2(py, flat(&v), DIM)
                }
                /// Densities (n,) [kg/m³].
                #[getter]
                fn density<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                    let p = &self.inner.particles;
                    PyArray1::from_vec(py, (0..p.len()).map(|a| p.density(a)).collect())
                }
                /// Pressures (n,) [Pa] from the Tait EOS.
                #[getter]
                fn pressure<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                    let p = &self.inner.particles;
                    let eos = &self.inner.solver.eos;
                    PyArray1::from_vec(py, (0..p.len()).map(|a| eos.pressure(p.density(a))).collect())
                }
                /// Masses (n,) [kg] (per metre of span in 2D).
                #[getter]
                fn mass<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                    PyArray1::from_slice(py, &self.inner.particles.mass)
                }
                /// Weights ω (volumes) (n,) [m^dim].
                #[getter]
                fn volume<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                    PyArray1::from_slice(py, &self.inner.particles.volume)
                }
                /// Creation ids (n,).
                #[getter]
                fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
                    PyArray1::from_slice(py, &self.inner.particles.id)
                }
                /// Element centres (k, dim).
                #[getter]
                fn element_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                    to_array2(py, flat(&self.inner.elements.position), DIM)
                }
                /// Element normals into the fluid (k, dim).
                #[getter]
                fn element_normals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                    to_array2(py, flat(&self.inner.elements.normal), DIM)
                }
                /// Element sizes (k,).
                #[getter]
                fn element_sizes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                    PyArray1::from_slice(py, &self.inner.elements.size)
                }
                /// Wall index of every element (k,).
                #[getter]
                fn element_walls<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
                    PyArray1::from_slice(py, &self.inner.elements.wall)
                }
                /// Names of the walls.
                #[getter]
                fn wall_names(&self) -> Vec<String> {
                    self.inner.walls.iter().map(|w| w.name.clone()).collect()
                }
                /// Total fluid mass.
                fn total_mass(&self) -> f64 {
                    self.inner.particles.total_mass()
                }
                /// Total fluid momentum.
                fn total_momentum(&self) -> Vec<f64> {
                    self.inner.particles.total_momentum().as_slice().to_vec()
                }
                /// Advances to time `t_end` without the GIL (Ctrl-C raises KeyboardInterrupt
                /// between 0.2 s slices, leaving a consistent state).
                fn advance(&mut self, py: Python<'_>, t_end: f64) -> PyResult<()> {
                    if !t_end.is_finite() {
                        return Err(PyValueError::new_err(format!("t_end must be finite, got {t_end}")));
                    }
                    let sim = &mut self.inner;
                    run_detached(py, |slice| sim.advance_to(t_end, Some(slice)))
                }
                /// Takes exactly `n` steps, each of at most `max_dt` [s], without the GIL.
                #[pyo3(signature = (n, max_dt = f64::INFINITY))]
                fn steps(&mut self, py: Python<'_>, n: u64, max_dt: f64) -> PyResult<()> {
                    if max_dt.is_nan() || max_dt <= 0.0 {
                        return Err(PyValueError::new_err(format!("max_dt must be > 0, got {max_dt}")));
                    }
                    let sim = &mut self.inner;
                    let mut left = n;
                    run_detached(py, |slice| {
                        let start = std::time::Instant::now();
                        while left > 0 {
                            sim.step(max_dt)?;
                            left -= 1;
                            if start.elapsed() >= slice {
                                break;
                            }
                        }
                        Ok(left == 0)
                    })
                }
                /// Relaxed start: `duration` seconds with velocities damped over `tau`, then at
                /// rest with the clock back where it was (GIL released); free bodies move and are
                /// damped too with `free_bodies`, else they are held.
                #[pyo3(signature = (duration, tau, free_bodies = false))]
                fn relax(&mut self, py: Python<'_>, duration: f64, tau: f64, free_bodies: bool) -> PyResult<()> {
                    if !(duration.is_finite() && duration >= 0.0) {
                        return Err(PyValueError::new_err(format!("duration must be >= 0, got {duration}")));
                    }
                    if !(tau.is_finite() && tau > 0.0) {
                        return Err(PyValueError::new_err(format!("tau must be > 0, got {tau}")));
                    }
                    if free_bodies && self.inner.has_prescribed_motion() {
                        return Err(PyValueError::new_err(
                            "free_bodies = True needs every body free or fixed (a body on a prescribed motion would run on while the clock is set back)",
                        ));
                    }
                    let sim = &mut self.inner;
                    py.detach(|| sim.relax_with(duration, tau, free_bodies)).map_err(|e| crate::SimulationError::new_err(e.to_string()))
                }
                /// The full evolving state (see `floe_step::Checkpoint`) as a dict of arrays.
                fn checkpoint<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                    let c = self.inner.checkpoint();
                    let d = pyo3::types::PyDict::new(py);
                    d.set_item("format", crate::checkpoint::FORMAT)?;
                    d.set_item("kind", "fluid")?;
                    d.set_item("dim", DIM)?;
                    let p = &c.particles;
                    d.set_item("position", to_array2(py, flat(&p.position), DIM)?)?;
                    d.set_item("volume", PyArray1::from_slice(py, &p.volume))?;
                    d.set_item("mass", PyArray1::from_slice(py, &p.mass))?;
                    d.set_item("momentum", to_array2(py, flat(&p.momentum), DIM)?)?;
                    let transport: Vec<u8> = p.transport.iter().map(|t| (*t == Transport::Eulerian) as u8).collect();
                    d.set_item("transport", PyArray1::from_vec(py, transport))?;
                    d.set_item("id", PyArray1::from_slice(py, &p.id))?;
                    d.set_item("list_origin", to_array2(py, flat(&c.list_origin), DIM)?)?;
                    d.set_item("element_position", to_array2(py, flat(&c.element_position), DIM)?)?;
                    d.set_item("element_normal", to_array2(py, flat(&c.element_normal), DIM)?)?;
                    d.set_item("element_velocity", to_array2(py, flat(&c.element_velocity), DIM)?)?;
                    d.set_item("time", c.time)?;
                    d.set_item("step", c.step)?;
                    d.set_item("last_dt", c.last_dt)?;
                    d.set_item("rebuilds", c.rebuilds)?;
                    d.set_item("rhs_evaluations", c.rhs_evaluations)?;
                    d.set_item("pair_evaluations", c.pair_evaluations)?;
                    if let Some(b) = &c.bodies {
                        crate::bodies::$d::put_states(&d, &b.states)?;
                        crate::bodies::$d::put_contacts(&d, &b.contacts)?;
                        d.set_item("wall_list_origin", to_array2(py, flat(&b.wall_list_origin), DIM)?)?;
                        d.set_item("element_list_origin", to_array2(py, flat(&b.element_list_origin), DIM)?)?;
                        crate::bodies::$d::put_loads(&d, "last_hydraulic", &b.hydraulic)?;
                    }
                    Ok(d)
                }

                /// Continues from a dict made by `checkpoint` of a simulation of the same scene.
                fn restore(&mut self, state: &Bound<'_, pyo3::types::PyDict>) -> PyResult<()> {
                    use crate::checkpoint::{array_of, check_header, rows_of, scalar};
                    check_header(state, "fluid", DIM)?;
                    let vectors = |key: &str| -> PyResult<Vec<Vector>> {
                        Ok(rows_of(state, key, DIM)?.iter().map(|r| vector_from_slice(r)).collect())
                    };
                    let transport = array_of::<u8>(state, "transport")?
                        .into_iter()
                        .map(|t| match t {
                            0 => Ok(Transport::Lagrangian),
                            1 => Ok(Transport::Eulerian),
                            t => Err(PyValueError::new_err(format!("checkpoint transport code {t} is not 0 or 1"))),
                        })
                        .collect::<PyResult<Vec<_>>>()?;
                    let particles = floe_sph::$d::particles::Particles {
                        position: vectors("position")?,
                        volume: array_of::<f64>(state, "volume")?,
                        mass: array_of::<f64>(state, "mass")?,
                        momentum: vectors("momentum")?,
                        transport,
                        id: array_of::<u32>(state, "id")?,
                    };
                    let c = floe_step::$d::Checkpoint {
                        particles,
                        list_origin: vectors("list_origin")?,
                        element_position: vectors("element_position")?,
                        element_normal: vectors("element_normal")?,
                        element_velocity: vectors("element_velocity")?,
                        time: scalar(state, "time")?,
                        step: scalar(state, "step")?,
                        last_dt: scalar(state, "last_dt")?,
                        rebuilds: scalar(state, "rebuilds")?,
                        rhs_evaluations: scalar(state, "rhs_evaluations")?,
                        pair_evaluations: scalar(state, "pair_evaluations")?,
                        // A checkpoint of a scene with moving bodies holds their states.
                        bodies: match state.contains("com")? {
                            true => Some(floe_step::$d::MovingBodies {
                                states: crate::bodies::$d::take_states(state)?,
                                contacts: crate::bodies::$d::take_contacts(state)?,
                                wall_list_origin: vectors("wall_list_origin")?,
                                element_list_origin: vectors("element_list_origin")?,
                                hydraulic: crate::bodies::$d::take_loads(state, "last_hydraulic")?,
                            }),
                            false => None,
                        },
                    };
                    self.inner.restore(c).map_err(PyValueError::new_err)
                }

                /// Pressure on every element (3.73) for the current state.
                fn element_pressures<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                    let sim = &mut self.inner;
                    let p = py.detach(|| sim.element_pressures());
                    PyArray1::from_vec(py, p)
                }
                /// (pressure, wetness) the water reads at every element in the current state
                /// (pressure NaN, wetness 0 where no particle is in reach).
                fn element_readings<'py>(&mut self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
                    let sim = &mut self.inner;
                    let readings = py.detach(|| sim.element_readings());
                    let pressure = readings.iter().map(|r| r.map_or(f64::NAN, |r| r.pressure)).collect();
                    let wetness = readings.iter().map(|r| r.map_or(0.0, |r| r.wetness())).collect();
                    (PyArray1::from_vec(py, pressure), PyArray1::from_vec(py, wetness))
                }
                /// Force (elements, dim) of the fluid on every element in the current state.
                fn element_forces<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                    let sim = &mut self.inner;
                    let forces = py.detach(|| sim.element_forces());
                    to_array2(py, flat(&forces), DIM)
                }
                /// Force (walls, dim) and moment about `reference` of the fluid on every wall.
                fn wall_loads<'py>(&mut self, py: Python<'py>, reference: Vec<f64>) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
                    let r = vector("reference", &reference)?;
                    let sim = &mut self.inner;
                    let loads = py.detach(|| sim.wall_loads(&r));
                    let f: Vec<f64> = loads.iter().flat_map(|l| l.force.iter().copied().collect::<Vec<_>>()).collect();
                    let m: Vec<f64> = loads.iter().flat_map(|l| floe_math::$d::angular_components(&l.moment)).collect();
                    Ok((to_array2(py, f, DIM)?, to_array2(py, m, floe_math::$d::ANGULAR_DIM)?))
                }
                /// Whether some body moves (free or on a prescribed motion).
                #[getter]
                fn bodies_move(&self) -> bool {
                    self.inner.coupling.as_ref().is_some_and(|c| c.moving)
                }
                /// Number of bodies.
                #[getter]
                fn n_bodies(&self) -> usize {
                    self.inner.coupling.as_ref().map_or(0, |c| c.bodies.len())
                }
                /// The bodies' state as a dict of arrays (see `floe.Simulation.bodies`).
                fn body_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                    let bodies = self.inner.coupling.as_ref().map_or(&[][..], |c| &c.bodies.bodies[..]);
                    crate::bodies::$d::state_dict(py, bodies)
                }
                /// Hydraulic force and torque (about the centre of mass) on every body in the
                /// current state.
                fn body_loads<'py>(&mut self, py: Python<'py>) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyAny>)> {
                    let sim = &mut self.inner;
                    let loads = py.detach(|| sim.body_loads());
                    crate::bodies::$d::load_arrays(py, &loads)
                }
                /// Hydraulic force and torque on every body averaged over the last step (the
                /// Runge–Kutta weighted mean of its stage loads).
                fn body_step_loads<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyAny>)> {
                    let loads = self.inner.coupling.as_ref().map_or(&[][..], |c| c.step_hydraulic_loads());
                    crate::bodies::$d::load_arrays(py, loads)
                }
                /// Contact force and torque on every body over the last step.
                fn body_contact_loads<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyAny>)> {
                    let loads = self.inner.coupling.as_ref().map_or(&[][..], |c| c.contacts.contact_loads());
                    crate::bodies::$d::load_arrays(py, loads)
                }
                /// Surface mesh of body `index` in its current pose (see
                /// `BodySimulation.surface_mesh`).
                fn surface_mesh<'py>(
                    &self,
                    py: Python<'py>,
                    index: usize,
                    resolution: u32,
                    half_space_extent: f64,
                ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>)> {
                    let bodies = self.inner.coupling.as_ref().map_or(&[][..], |c| &c.bodies.bodies[..]);
                    crate::bodies::$d::surface_mesh(py, bodies, index, resolution, half_space_extent)
                }
                /// `(first, end)` of every body's elements among the scene's elements.
                fn body_element_ranges(&self) -> Vec<(usize, usize)> {
                    self.inner.coupling.as_ref().map_or(Vec::new(), |c| c.element_ranges.iter().map(|r| (r.start, r.end)).collect())
                }
                /// How the consistent walls see every particle in the current state: dict of
                /// `fluid_fraction`, `kernel_fraction` and `renormalised_weight` arrays (n,).
                fn near_wall_state<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                    let sim = &mut self.inner;
                    let state = py.detach(|| sim.near_wall_state());
                    let out = pyo3::types::PyDict::new(py);
                    out.set_item("fluid_fraction", PyArray1::from_vec(py, state.fluid_fraction))?;
                    out.set_item("kernel_fraction", PyArray1::from_vec(py, state.kernel_fraction))?;
                    out.set_item("renormalised_weight", PyArray1::from_vec(py, state.renormalised_weight))?;
                    Ok(out)
                }
                /// Right-hand side of the current state: (dx/dt, dω/dt, dm/dt, d(mu)/dt).
                fn derivatives<'py>(&mut self, py: Python<'py>) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>)> {
                    let sim = &mut self.inner;
                    let d = py.detach(|| sim.current_derivatives());
                    Ok((to_array2(py, flat(&d.position), DIM)?, PyArray1::from_vec(py, d.volume), PyArray1::from_vec(py, d.mass), to_array2(py, flat(&d.momentum), DIM)?))
                }
            }
        }
        pub use $d::{$Scene, $Sim};
    };
}

pub(crate) use dimension_bindings;
