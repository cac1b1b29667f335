//! A running simulation: state, neighbour lists, the TVD RK3 step (METHOD-NOTES §7) and the
//! checks that stop a run that goes wrong while keeping the last good state.

use super::body::Motion;
use super::coupling::BodyCoupling;
use super::dem::{non_finite_body, STAGES};
use super::math::{moment, AngularVector, Matrix, Vector, DIM};
use super::sph::elements::Elements;
use super::sph::neighbours::{CellGrid, NeighbourList, PairNumbering};
use super::sph::particles::{Derivatives, Particles};
use super::sph::periodic::Periodicity;
use super::sph::rhs::{FluidSolver, NearWallState, RhsSummary};
use crate::error::{FailureKind, StepError};
use floe_sph::FluidConfig;
use rayon::prelude::*;
use std::ops::Range;
use std::time::{Duration, Instant};

/// A named wall and the range of its elements.
#[derive(Clone, Debug)]
pub struct WallInfo {
    /// Name given when the wall was added.
    pub name: String,
    /// Indices of its elements in [`Simulation::elements`].
    pub elements: Range<usize>,
}

/// Force and moment (about a reference point) of the fluid on one wall (3.74, 4.9).
#[derive(Clone, Copy, Debug)]
pub struct WallLoad {
    /// `F = −Σ_k L_k` (`−Σ_k s_k P_k n_k` for the conservative walls).
    pub force: Vector,
    /// `τ = Σ_k (p_k − x_ref) × (−L_k)`.
    pub moment: AngularVector,
}

/// Neighbour lists are built with this extra radius (fraction of 2h) and reused until some
/// particle has moved half of it.
const SKIN: f64 = 0.1;

/// The simulation. Its particle arrays are reordered along the neighbour grid from time to
/// time (for memory locality); `particles.id` keeps every particle's creation number.
pub struct Simulation {
    /// The fluid scheme.
    pub solver: FluidSolver,
    /// Current (last good) state.
    pub particles: Particles,
    /// Every wall element.
    pub elements: Elements,
    /// The walls.
    pub walls: Vec<WallInfo>,
    /// Simulated time \[s\].
    pub time: f64,
    /// Completed steps.
    pub step: u64,
    /// Last time step taken \[s\].
    pub last_dt: f64,
    /// Smallest time step allowed before the run is stopped \[s\].
    pub min_dt: f64,
    /// Domain bounds (None: unbounded); not checked along periodic axes.
    pub domain: Option<(Vector, Vector)>,
    pool: std::sync::Arc<rayon::ThreadPool>,
    threads: usize,
    stage: [Particles; 2],
    derivatives: Derivatives,
    pairs: NeighbourList,
    numbering: PairNumbering,
    wall_pairs: NeighbourList,
    list_origin: Vec<Vector>,
    /// Neighbour-list rebuilds at step starts so far.
    pub rebuilds: u64,
    /// Right-hand-side evaluations so far (three per step).
    pub rhs_evaluations: u64,
    /// Pair interactions (pairs closer than 2h) computed so far, each counted twice (from both
    /// particles, as a gather loop would), summed over right-hand-side evaluations.
    pub pair_evaluations: u64,
    /// Bodies in the fluid, when the scene has any.
    pub coupling: Option<BodyCoupling>,
    /// Particles within reach of every body element (rows in body-element order).
    body_element_pairs: NeighbourList,
    /// Scene elements within reach of every body element (rows in body-element order), for
    /// the film closure (`super::film`).
    body_facing: NeighbourList,
    /// Positions of the body elements when the particle–element lists were built.
    element_origin: Vec<Vector>,
    /// Positions of the particles when the particle–element lists were built (moving bodies
    /// only: those lists are then rebuilt on their own).
    wall_origin: Vec<Vector>,
}

/// Which neighbour lists a state needs rebuilt.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Rebuild {
    Nothing,
    /// The particle–element lists only.
    Walls,
    /// Every list.
    All,
}

impl Simulation {
    /// A simulation of `particles` between `elements` in a domain with the periods `periodic`
    /// (each at least twice the neighbour-search radius); see [`super::SceneBuilder`].
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        config: FluidConfig,
        gravity: Vector,
        domain: Option<(Vector, Vector)>,
        periodic: Periodicity,
        threads: usize,
        particles: Particles,
        elements: Elements,
        walls: Vec<WallInfo>,
    ) -> Result<Self, String> {
        config.validate()?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| format!("cannot start {threads} threads: {e}"))?;
        let threads = pool.current_num_threads();
        let pool = std::sync::Arc::new(pool);
        let mut solver = FluidSolver::new(config, gravity);
        solver.periodic = periodic;
        let radius = solver.kernel.support * (1.0 + SKIN);
        for axis in 0..DIM {
            if let Some((_, period)) = periodic.axis(axis) {
                if period < 2.0 * radius {
                    return Err(format!(
                        "the period {period} m along axis {axis} is shorter than twice the neighbour search radius \
                         ({:.4} m, 2.2 kernel supports): a particle would meet two images of a neighbour",
                        2.0 * radius
                    ));
                }
            }
        }
        let min_dt = 1e-4 * solver.config.cfl * solver.kernel.h / solver.config.c0;
        let sim = Self {
            solver,
            particles,
            elements,
            walls,
            time: 0.0,
            step: 0,
            last_dt: 0.0,
            min_dt,
            domain,
            pool,
            threads,
            stage: [Particles::default(), Particles::default()],
            derivatives: Derivatives::default(),
            pairs: NeighbourList::default(),
            numbering: PairNumbering::default(),
            wall_pairs: NeighbourList::default(),
            list_origin: Vec::new(),
            rebuilds: 0,
            rhs_evaluations: 0,
            pair_evaluations: 0,
            coupling: None,
            body_element_pairs: NeighbourList::default(),
            body_facing: NeighbourList::default(),
            element_origin: Vec::new(),
            wall_origin: Vec::new(),
        };
        sim.check_state(&sim.particles).map_err(|e| e.to_string())?;
        Ok(sim)
    }

    /// Adds the bodies of `coupling`, whose elements must be the last of [`Simulation::elements`]
    /// (see `SceneBuilder::set_bodies`); places them.
    pub fn attach_bodies(&mut self, coupling: BodyCoupling) -> Result<(), String> {
        if coupling.elements().end != self.elements.len() {
            return Err(format!(
                "the bodies' elements end at {} but the scene has {} elements",
                coupling.elements().end,
                self.elements.len()
            ));
        }
        coupling.place(&mut self.elements);
        self.coupling = Some(coupling);
        self.forget_lists();
        Ok(())
    }

    /// Number of worker threads.
    pub fn threads(&self) -> usize {
        self.threads
    }

    fn list_radius(&self) -> f64 {
        self.solver.kernel.support * (1.0 + SKIN)
    }

    /// The domain's periods.
    pub fn periodicity(&self) -> &Periodicity {
        &self.solver.periodic
    }

    /// A cell grid of `points` for the neighbour search, periodic where the domain is.
    fn grid(&self, points: &[Vector]) -> CellGrid {
        CellGrid::build_periodic(points, self.list_radius(), self.solver.periodic)
    }

    /// Reorders the particles along the cell grid and rebuilds both neighbour lists.
    fn rebuild_lists(&mut self, reorder: bool) {
        if reorder {
            let grid = self.grid(&self.particles.position);
            let order = grid.cell_order().to_vec();
            self.particles.permute(&order);
        }
        let mut origin = std::mem::take(&mut self.list_origin);
        origin.clone_from(&self.particles.position);
        self.build_lists_at(origin);
    }

    /// Builds both neighbour lists for particles at the positions `origin` (the current ones,
    /// or a checkpoint's), which become the lists' reference.
    pub(crate) fn build_lists_at(&mut self, origin: Vec<Vector>) {
        let radius = self.list_radius();
        let grid = self.grid(&origin);
        self.pairs = NeighbourList::build(&origin, &origin, &grid, radius, true);
        self.numbering = PairNumbering::new(&self.pairs);
        self.build_wall_lists(&origin, &grid);
        self.list_origin = origin;
    }

    /// Builds the particle–element lists (and the body-element–particle list) for particles at
    /// `x` on their cell `grid`; `x` becomes their reference.
    fn build_wall_lists(&mut self, x: &[Vector], grid: &CellGrid) {
        let radius = self.list_radius();
        let egrid = self.grid(&self.elements.position);
        self.wall_pairs = NeighbourList::build(x, &self.elements.position, &egrid, radius, false);
        if let Some(c) = &self.coupling {
            let body = &self.elements.position[c.elements()];
            self.body_element_pairs = NeighbourList::build(body, x, grid, radius, false);
            self.body_facing = NeighbourList::build(body, &self.elements.position, &egrid, radius, false);
            self.element_origin.clear();
            self.element_origin.extend_from_slice(body);
            if c.moving {
                self.wall_origin.clear();
                self.wall_origin.extend_from_slice(x);
            }
        }
    }

    /// Rebuilds only the particle–element lists at the particles' current positions (bodies
    /// moved, the particle pairs are still valid).
    fn rebuild_wall_lists(&mut self) {
        let grid = self.grid(&self.particles.position);
        let x = std::mem::take(&mut self.particles.position);
        self.build_wall_lists(&x, &grid);
        self.particles.position = x;
    }

    /// Builds the particle–element lists as they were built for particles at `x` with the body
    /// elements at `element_origin` (a checkpoint's references): the body elements are put
    /// there for the build and back afterwards.
    pub(crate) fn build_wall_lists_at(&mut self, x: Vec<Vector>, element_origin: &[Vector]) {
        let Some(range) = self.coupling.as_ref().map(|c| c.elements()) else { return };
        let now = self.elements.position[range.clone()].to_vec();
        self.elements.position[range.clone()].copy_from_slice(element_origin);
        let grid = self.grid(&x);
        self.build_wall_lists(&x, &grid);
        self.elements.position[range].copy_from_slice(&now);
    }

    /// The positions of the particles and of the body elements the particle–element lists
    /// were last built at (the particles' only with moving bodies).
    pub(crate) fn wall_list_origins(&self) -> (&[Vector], &[Vector]) {
        (&self.wall_origin, &self.element_origin)
    }

    /// Drops the neighbour lists' reference, so that the next step builds them anew.
    pub(crate) fn forget_lists(&mut self) {
        self.list_origin.clear();
        self.wall_origin.clear();
        self.element_origin.clear();
    }

    /// The positions the neighbour lists were built at.
    pub(crate) fn list_origin(&self) -> &[Vector] {
        &self.list_origin
    }

    fn lists_still_valid(&self, state: &Particles) -> bool {
        self.lists_to_rebuild(state) == Rebuild::Nothing
    }

    /// Which lists `state` needs rebuilt: the particle pairs when some particle moved half the
    /// skin since they were built; with moving bodies, only the particle–element lists when
    /// some body element (or particle) moved that much since those were built, so a fast body
    /// costs a rebuild of its walls' lists, not of every pair.
    fn lists_to_rebuild(&self, state: &Particles) -> Rebuild {
        let limit = 0.5 * SKIN * self.solver.kernel.support;
        let periodic = &self.solver.periodic;
        let farthest = |now: &[Vector], then: &[Vector]| {
            now.par_iter()
                .zip(then.par_iter())
                .map(|(x, x0)| periodic.nearest(x - x0).norm_squared())
                .reduce(|| 0.0, f64::max)
        };
        if self.list_origin.len() != state.len() || farthest(&state.position, &self.list_origin) >= limit * limit {
            return Rebuild::All;
        }
        match &self.coupling {
            Some(c) if c.moving => {
                let elements = &self.elements.position[c.elements()];
                if self.element_origin.len() != elements.len()
                    || self.wall_origin.len() != state.len()
                    || farthest(elements, &self.element_origin) >= limit * limit
                    || farthest(&state.position, &self.wall_origin) >= limit * limit
                {
                    Rebuild::Walls
                } else {
                    Rebuild::Nothing
                }
            }
            _ => Rebuild::Nothing,
        }
    }

    /// Hydraulic force and torque on every body in the state the solver was last evaluated
    /// at (the caller evaluates first).
    fn evaluated_body_loads(&self, state: &Particles) -> Vec<super::body::bodies::Load> {
        match &self.coupling {
            Some(c) => {
                let range = c.elements();
                let rates = self.solver.element_loads_in(
                    state,
                    &self.elements,
                    range,
                    &self.body_element_pairs,
                    &self.wall_pairs,
                );
                super::film::closed_hydraulic_loads(
                    c,
                    &self.elements,
                    &self.solver,
                    state,
                    &self.body_element_pairs,
                    &self.body_facing,
                    rates,
                )
            }
            None => Vec::new(),
        }
    }

    /// Prepares and evaluates the right-hand side of stage state `which` (None: the step
    /// start state) into `self.derivatives`.
    fn evaluate(&mut self, which: Option<usize>) -> RhsSummary {
        let state = match which {
            None => &self.particles,
            Some(s) => &self.stage[s],
        };
        self.solver.prepare(state, &self.pairs, &self.elements, &self.wall_pairs);
        let summary = self.solver.rhs(
            state,
            &self.elements,
            &self.pairs,
            &self.numbering,
            &self.wall_pairs,
            &mut self.derivatives,
        );
        self.rhs_evaluations += 1;
        self.pair_evaluations += 2 * summary.interacting_pairs as u64;
        summary
    }

    /// Time step of METHOD-NOTES §7: `min(K h / max(c + |u − u0|), 0.25 √(h / |f|max))`; with
    /// moving bodies the signal speed includes the fastest body element (so that no element
    /// crosses more than K h of fluid in a step) and the soft contacts' `t_c / 50` (4.47) caps it.
    fn time_step(&self, s: &RhsSummary) -> (f64, usize) {
        let h = self.solver.kernel.h;
        let (body_speed, contact_limit) = match self.coupling.as_ref().filter(|c| c.moving) {
            Some(c) => (c.max_element_speed(&self.elements), c.contacts.time_step_limit(&c.bodies)),
            None => (0.0, None),
        };
        let acoustic = self.solver.config.cfl * h / (s.max_signal_speed.0 + body_speed);
        let acoustic = contact_limit.map_or(acoustic, |t| acoustic.min(t));
        let force = if s.max_acceleration.0 > 0.0 { 0.25 * (h / s.max_acceleration.0).sqrt() } else { f64::INFINITY };
        if force < acoustic {
            (force, s.max_acceleration.1)
        } else {
            (acoustic, s.max_signal_speed.1)
        }
    }

    /// Advances one step of at most `max_dt`; returns the step taken. On failure the state
    /// (fluid and bodies) stays as it was before the step.
    pub fn step(&mut self, max_dt: f64) -> Result<f64, StepError> {
        let pool = self.pool.clone();
        let result = pool.install(|| self.step_inner(max_dt));
        match &result {
            Ok(_) => self.step += 1,
            Err(_) => {
                if let Some(c) = self.coupling.as_mut().filter(|c| c.moving) {
                    c.bodies.restore_start();
                    c.place(&mut self.elements);
                }
            }
        }
        result
    }

    /// Whether bodies move in this scene (then they are integrated in the stages).
    fn bodies_move(&self) -> bool {
        self.coupling.as_ref().is_some_and(|c| c.moving)
    }

    /// The bodies' stage `stage` of a step of `dt` (METHOD-NOTES §7), with the
    /// hydraulic loads of the state just evaluated (`state`) and the contact loads of `stage`;
    /// then the elements are placed where the bodies went.
    fn body_stage(&mut self, state: Option<usize>, stage: usize, dt: f64) {
        if !self.bodies_move() {
            return;
        }
        let particles = match state {
            None => &self.particles,
            Some(s) => &self.stage[s],
        };
        let hydraulic = self.evaluated_body_loads(particles);
        let (a, b, c) = STAGES[stage];
        let time = self.time + c * dt;
        let coupling = self.coupling.as_mut().expect("bodies move");
        coupling.stage_loads(&hydraulic, stage, dt, b);
        coupling.bodies.stage(a, b, dt, &coupling.stage_loads, time);
        coupling.place(&mut self.elements);
    }

    fn step_inner(&mut self, max_dt: f64) -> Result<f64, StepError> {
        match self.lists_to_rebuild(&self.particles) {
            Rebuild::All => {
                self.rebuilds += 1;
                // Reordering along the grid every few rebuilds keeps neighbours close in memory.
                self.rebuild_lists(self.rebuilds % 8 == 1);
            }
            Rebuild::Walls => self.rebuild_wall_lists(),
            Rebuild::Nothing => {}
        }
        for s in &mut self.stage {
            s.clone_from(&self.particles);
        }
        if let Some(c) = self.coupling.as_mut().filter(|c| c.moving) {
            c.bodies.begin_step();
        }
        let summary = self.evaluate(None);
        self.check_rates(&summary, "at the step start")?;
        let (dt_limit, limiting) = self.time_step(&summary);
        if dt_limit.is_nan() || dt_limit < self.min_dt {
            return Err(self.failure(
                FailureKind::TimeStepCollapse,
                limiting,
                format!(
                    "dt = {dt_limit:.3e} s < {:.3e} s (max signal speed {:.4e} m/s, max acceleration {:.4e} m/s²)",
                    self.min_dt, summary.max_signal_speed.0, summary.max_acceleration.0
                ),
            ));
        }
        let dt = dt_limit.min(max_dt);
        // U1 = Un + Δt L(Un)
        self.body_stage(None, 0, dt);
        let [s1, _] = &mut self.stage;
        s1.combine(0.0, &self.particles, 1.0, &self.particles, dt, &self.derivatives);
        self.refresh_lists_for(0);
        let stage = self.evaluate(Some(0));
        self.check_rates(&stage, "in a Runge–Kutta stage")?;
        // U2 = ¾ Un + ¼ (U1 + Δt L(U1))
        self.body_stage(Some(0), 1, dt);
        let [s1, s2] = &mut self.stage;
        s2.combine(0.75, &self.particles, 0.25, s1, dt, &self.derivatives);
        self.refresh_lists_for(1);
        let stage = self.evaluate(Some(1));
        self.check_rates(&stage, "in a Runge–Kutta stage")?;
        // Un+1 = ⅓ Un + ⅔ (U2 + Δt L(U2)), written into stage 0.
        self.body_stage(Some(1), 2, dt);
        let [s1, s2] = &mut self.stage;
        s1.combine(1.0 / 3.0, &self.particles, 2.0 / 3.0, s2, dt, &self.derivatives);
        let next = std::mem::take(&mut self.stage[0]);
        if let Err(e) = self.check_state(&next) {
            self.stage[0] = next;
            return Err(e);
        }
        self.end_body_step(dt)?;
        self.stage[0] = std::mem::replace(&mut self.particles, next);
        self.wrap_into_period();
        self.time += dt;
        self.last_dt = dt;
        Ok(dt)
    }

    /// Wraps the particles (and bodies) that left the period back into it, between steps, so
    /// that the stages of a step combine positions of one image; the neighbour lists stay
    /// valid (their distances are to nearest images).
    fn wrap_into_period(&mut self) {
        let periodic = self.solver.periodic;
        if !periodic.any() {
            return;
        }
        self.particles.position.par_iter_mut().for_each(|x| *x = periodic.wrap(x));
        if let Some(c) = self.coupling.as_mut().filter(|c| c.moving) {
            if c.wrap_bodies(&periodic) {
                c.place(&mut self.elements);
            }
        }
    }

    /// Hard contact impulses at the end of a step (§4.6) and the check that every body state is
    /// finite; the elements are placed with the bodies' final velocities.
    fn end_body_step(&mut self, dt: f64) -> Result<(), StepError> {
        let Some(c) = self.coupling.as_mut().filter(|c| c.moving) else {
            return Ok(());
        };
        let g = c.bodies.gravity.norm();
        c.contacts.end_of_step(&mut c.bodies.bodies, dt, g);
        if let Some(error) = non_finite_body(&c.bodies, self.step, self.time) {
            return Err(error);
        }
        c.place(&mut self.elements);
        Ok(())
    }

    /// Stops the step when a right-hand side (`when`: at the step start or in a stage) has
    /// non-finite rates; the state before the step is kept.
    fn check_rates(&self, summary: &RhsSummary, when: &str) -> Result<(), StepError> {
        if summary.max_acceleration.0.is_finite() && summary.max_signal_speed.0.is_finite() {
            return Ok(());
        }
        let a = if summary.max_acceleration.0.is_finite() {
            summary.max_signal_speed.1
        } else {
            summary.max_acceleration.1
        };
        Err(self.failure(
            FailureKind::NonFinite,
            a,
            format!(
                "the rates of change are not finite {when} (max acceleration {:e} m/s², max signal speed {:e} m/s)",
                summary.max_acceleration.0, summary.max_signal_speed.0
            ),
        ))
    }

    /// Rebuilds the neighbour lists on stage state `s` if particles moved too far.
    fn refresh_lists_for(&mut self, s: usize) {
        let needed = self.lists_to_rebuild(&self.stage[s]);
        if needed != Rebuild::Nothing {
            std::mem::swap(&mut self.particles, &mut self.stage[s]);
            if needed == Rebuild::All {
                self.rebuild_lists(false);
            } else {
                self.rebuild_wall_lists();
            }
            std::mem::swap(&mut self.particles, &mut self.stage[s]);
        }
    }

    fn failure(&self, kind: FailureKind, index: usize, detail: String) -> StepError {
        let particle = self.particles.id.get(index).copied().unwrap_or(u32::MAX);
        StepError { kind, particle, step: self.step, time: self.time, detail }
    }

    /// Checks a state for non-finite or non-positive values and for escaped particles.
    fn check_state(&self, state: &Particles) -> Result<(), StepError> {
        let bad = (0..state.len()).into_par_iter().find_first(|&a| {
            let finite = (0..DIM).all(|i| state.position[a][i].is_finite() && state.momentum[a][i].is_finite());
            !(finite
                && state.mass[a] > 0.0
                && state.volume[a] > 0.0
                && state.mass[a].is_finite()
                && state.volume[a].is_finite())
        });
        if let Some(a) = bad {
            return Err(StepError {
                kind: FailureKind::NonFinite,
                particle: state.id[a],
                step: self.step,
                time: self.time,
                detail: format!(
                    "position {:?}, mass {:e}, volume {:e}, momentum {:?}",
                    state.position[a].as_slice(),
                    state.mass[a],
                    state.volume[a],
                    state.momentum[a].as_slice()
                ),
            });
        }
        if let Some((lo, hi)) = &self.domain {
            let periodic = &self.solver.periodic;
            let out = (0..state.len()).into_par_iter().find_first(|&a| {
                (0..DIM).any(|i| {
                    periodic.axis(i).is_none() && (state.position[a][i] < lo[i] || state.position[a][i] > hi[i])
                })
            });
            if let Some(a) = out {
                return Err(StepError {
                    kind: FailureKind::Escaped,
                    particle: state.id[a],
                    step: self.step,
                    time: self.time,
                    detail: format!(
                        "position {:?} outside the domain {:?} to {:?}",
                        state.position[a].as_slice(),
                        lo.as_slice(),
                        hi.as_slice()
                    ),
                });
            }
        }
        Ok(())
    }

    /// Steps until `t_end` is reached exactly (the last step is shortened), or until
    /// `wall_limit` of wall-clock time has passed. Returns true when `t_end` was reached.
    pub fn advance_to(&mut self, t_end: f64, wall_limit: Option<Duration>) -> Result<bool, StepError> {
        let start = Instant::now();
        let tol = 1e-12 * t_end.abs().max(1.0);
        while self.time < t_end - tol {
            self.step(t_end - self.time)?;
            if let Some(limit) = wall_limit {
                if start.elapsed() >= limit {
                    return Ok(self.time >= t_end - tol);
                }
            }
        }
        Ok(true)
    }

    /// Relaxed start (METHOD-NOTES §11, item 5): runs the scheme for `duration` seconds with
    /// every velocity damped after each step (`u ← u e^(−Δt/τ)`), then sets all velocities to
    /// zero and the clock back to 0. The particles settle into the discrete equilibrium of the
    /// scheme near walls and free surfaces, which the analytic hydrostatic fill is not
    /// (the wall and lattice kernel sums differ from their continuous values by a few %).
    /// Bodies are held where they are meanwhile (their elements are walls at rest).
    pub fn relax(&mut self, duration: f64, tau: f64) -> Result<(), StepError> {
        self.relax_with(duration, tau, false)
    }

    /// [`Simulation::relax`] with the free bodies moving too (`free_bodies`): their velocities
    /// are damped like the fluid's after each step and set to zero at the end, so that a
    /// floating body settles where the discrete hydraulic force balances its weight (the
    /// scheme's equilibrium draft) before the run starts. With `free_bodies = false` the
    /// bodies are held, as in [`Simulation::relax`].
    ///
    /// # Panics
    /// With `free_bodies` in a scene where [`Simulation::has_prescribed_motion`]: free
    /// relaxation is for scenes whose bodies are free or fixed (callers check first).
    pub fn relax_with(&mut self, duration: f64, tau: f64, free_bodies: bool) -> Result<(), StepError> {
        if free_bodies {
            assert!(!self.has_prescribed_motion(), "relax_with(free_bodies) with a body on a prescribed motion");
            let result = self.relax_fluid(duration, tau, true);
            self.damp_bodies(0.0);
            return result;
        }
        let moving = self.coupling.as_ref().is_some_and(|c| c.moving);
        if let Some(c) = self.coupling.as_mut() {
            c.moving = false;
            for k in c.elements() {
                self.elements.velocity[k] = Vector::zeros();
            }
        }
        let result = self.relax_fluid(duration, tau, false);
        if let Some(c) = self.coupling.as_mut() {
            c.moving = moving;
            c.place(&mut self.elements);
        }
        result
    }

    fn relax_fluid(&mut self, duration: f64, tau: f64, damp_bodies: bool) -> Result<(), StepError> {
        let start_time = self.time;
        while self.time < start_time + duration {
            let dt = self.step(start_time + duration - self.time)?;
            let damping = (-dt / tau).exp();
            self.particles.momentum.par_iter_mut().for_each(|p| *p *= damping);
            if damp_bodies {
                self.damp_bodies(damping);
            }
        }
        self.particles.momentum.par_iter_mut().for_each(|p| *p = Vector::zeros());
        self.time = start_time;
        Ok(())
    }

    /// Whether some body of the scene moves on a prescribed motion (constant velocity or a
    /// trajectory): [`Simulation::relax_with`] cannot let free bodies settle then (the
    /// prescribed ones would run on while the clock is set back).
    pub fn has_prescribed_motion(&self) -> bool {
        self.coupling
            .as_ref()
            .is_some_and(|c| c.bodies.bodies.iter().any(|b| !matches!(b.motion, Motion::Dynamic | Motion::Fixed)))
    }

    /// Multiplies the velocity and angular velocity of every free body by `factor` and moves
    /// their elements' wall velocities along.
    fn damp_bodies(&mut self, factor: f64) {
        if let Some(c) = self.coupling.as_mut() {
            for body in c.bodies.bodies.iter_mut().filter(|b| b.motion == Motion::Dynamic) {
                body.state.velocity *= factor;
                body.state.angular_velocity *= factor;
            }
            c.place(&mut self.elements);
        }
    }

    /// Momentum rate every element gives the fluid in the current state (the element's load
    /// is its opposite); see `FluidSolver::element_loads`.
    pub fn element_loads(&mut self) -> Vec<Vector> {
        self.with_own_lists(|sim| {
            sim.evaluate(None);
            let element_pairs = sim.particles_near_elements();
            sim.solver.element_loads(&sim.particles, &sim.elements, &element_pairs, &sim.wall_pairs)
        })
    }

    /// The particles within reach of every element in the current state (row k: element k).
    fn particles_near_elements(&self) -> NeighbourList {
        let grid = self.grid(&self.particles.position);
        NeighbourList::build(&self.elements.position, &self.particles.position, &grid, self.list_radius(), false)
    }

    /// Runs `f` (on the thread pool) with neighbour lists valid for the current state: the
    /// run's own when they still are, otherwise fresh ones, after which the run's lists are put
    /// back. Either way the run's lists and counters are as before: reading outputs between
    /// steps must not change when the run rebuilds its lists (that would change the summation
    /// order of later steps).
    fn with_own_lists<T: Send>(&mut self, f: impl FnOnce(&mut Self) -> T + Send) -> T {
        let pool = self.pool.clone();
        let counters = (self.rhs_evaluations, self.pair_evaluations);
        if self.list_origin.len() == self.particles.len() && self.lists_still_valid(&self.particles) {
            let out = pool.install(|| f(self));
            (self.rhs_evaluations, self.pair_evaluations) = counters;
            return out;
        }
        let saved = (
            std::mem::take(&mut self.pairs),
            std::mem::take(&mut self.numbering),
            std::mem::take(&mut self.wall_pairs),
            std::mem::take(&mut self.list_origin),
            self.rhs_evaluations,
            self.pair_evaluations,
        );
        let saved_bodies = (
            std::mem::take(&mut self.body_element_pairs),
            std::mem::take(&mut self.body_facing),
            std::mem::take(&mut self.element_origin),
            std::mem::take(&mut self.wall_origin),
        );
        let out = pool.install(|| {
            self.rebuild_lists(false);
            f(self)
        });
        (self.pairs, self.numbering, self.wall_pairs, self.list_origin, self.rhs_evaluations, self.pair_evaluations) =
            saved;
        (self.body_element_pairs, self.body_facing, self.element_origin, self.wall_origin) = saved_bodies;
        out
    }

    /// Hydraulic force and torque (about its centre of mass) on every body in the current state
    /// (3.74, 4.9); zero for bodies without elements. Empty without bodies.
    pub fn body_loads(&mut self) -> Vec<super::body::bodies::Load> {
        if self.coupling.is_none() {
            return Vec::new();
        }
        self.with_own_lists(|sim| {
            sim.evaluate(None);
            sim.evaluated_body_loads(&sim.particles)
        })
    }

    /// Pressure on every wall element, `P_k = L_k·n_k/s_k` (3.73 for the conservative walls).
    pub fn element_pressures(&mut self) -> Vec<f64> {
        let loads = self.element_loads();
        loads.iter().enumerate().map(|(k, l)| l.dot(&self.elements.normal[k]) / self.elements.size[k]).collect()
    }

    /// What the water reads at every element in the current state (see `element_pressure`):
    /// the Shepard mean of the nearby particles' pressures brought hydrostatically to the
    /// element and their kernel sum (its wetness over `WET_KERNEL_SUM`); None where no particle
    /// is in reach. Unlike [`Simulation::element_pressures`] a local reading: the pressures
    /// that give the bodies their hydraulic torque by default.
    pub fn element_readings(&mut self) -> Vec<Option<super::element_pressure::Reading>> {
        self.with_own_lists(|sim| {
            sim.evaluate(None);
            let near = sim.particles_near_elements();
            super::element_pressure::read_elements(
                &sim.solver,
                &sim.particles,
                &sim.elements,
                0..sim.elements.len(),
                &near,
            )
        })
    }

    /// Force of the fluid on every element: the opposite of the momentum the element gives the
    /// fluid. With the consistent walls it has a part along the element's face, so its normal
    /// part alone ([`Simulation::element_pressures`]) does not add up to a wall's force.
    pub fn element_forces(&mut self) -> Vec<Vector> {
        self.element_loads().iter().map(|l| -l).collect()
    }

    /// Force and moment about `reference` of the fluid on every wall (3.74): the sum of its
    /// [`Simulation::element_forces`], so the walls receive exactly minus the non-gravity force
    /// on the fluid.
    pub fn wall_loads(&mut self, reference: &Vector) -> Vec<WallLoad> {
        let forces = self.element_forces();
        self.walls
            .iter()
            .map(|w| {
                let mut force = Vector::zeros();
                let mut torque = AngularVector::default();
                for k in w.elements.clone() {
                    let f = forces[k];
                    force += f;
                    torque += moment(&(self.elements.position[k] - reference), &f);
                }
                WallLoad { force, moment: torque }
            })
            .collect()
    }

    /// How the consistent walls see every particle in the current state (fluid fraction,
    /// kernel fraction, weight of the renormalised pressure force): a diagnostic.
    pub fn near_wall_state(&mut self) -> NearWallState {
        self.with_own_lists(|sim| {
            sim.evaluate(None);
            sim.solver.near_wall_state()
        })
    }

    /// The right-hand side of the current state (for tests of conservation and of loads).
    pub fn current_derivatives(&mut self) -> Derivatives {
        self.with_own_lists(|sim| {
            sim.evaluate(None);
            sim.derivatives.clone()
        })
    }

    /// Bytes of particle state and neighbour lists held per particle (state, two stage
    /// copies, derivatives, primitives, gradients and the lists).
    pub fn bytes_per_particle(&self) -> f64 {
        let n = self.particles.len().max(1) as f64;
        let v = std::mem::size_of::<Vector>() as f64;
        let state = 2.0 * v + 2.0 * 8.0 + 1.0 + 4.0; // x, mu, ω, m, transport, id
        let derivs = 2.0 * v + 16.0;
        let prims = 2.0 * v + 24.0;
        let matrix = (DIM * DIM * 8) as f64;
        // ∇ρ, ∇u, M⁻¹ (optional), Σ ω∇W, Σ ωW
        let grads = 2.0 * v + matrix + std::mem::size_of::<Option<Matrix>>() as f64 + 8.0;
        let wall_work = 2.0 * v + 24.0; // wall excess and share, γ, Σ|G|, renormalisation weight
        let per_pair = (24 + std::mem::size_of::<Vector>()) as f64; // stored pair fluxes
        let lists = (self.pairs.bytes() + self.numbering.bytes() + self.wall_pairs.bytes()) as f64 / n
            + per_pair * self.numbering.pairs() as f64 / n
            + 2.0 * v * self.wall_pairs.total() as f64 / n; // wall factors, approach directions
                                                            // Three copies of the state (step start and two stages) and the list origins.
        3.0 * state + v + derivs + prims + grads + wall_work + lists
    }
}
