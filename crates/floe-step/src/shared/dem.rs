//! Scenes of rigid bodies and contacts without fluid (DEM): the bodies advance in the
//! third-order TVD Runge–Kutta stages of METHOD-NOTES §7 with soft contact forces evaluated at
//! every stage, and hard impulses act at the end of each step (§4.6). No SPH work is done.

use super::body::bodies::Load;
use super::body::BodySet;
use super::contact::{ContactRecord, ContactSettings, ContactSolver};
use super::math::periodic::Periodicity;
use crate::error::{FailureKind, StepError};
use floe_contact::MaterialTable;

/// Stage coefficients `(a, b, c)`: `U ← a·Uⁿ + b·(U + Δt L(U))`, standing for time `tⁿ + c Δt`.
pub(crate) const STAGES: [(f64, f64, f64); 3] = [(0.0, 1.0, 1.0), (0.75, 0.25, 0.5), (1.0 / 3.0, 2.0 / 3.0, 1.0)];

/// The error for the first body whose state is not finite after step `step` from `time`.
pub(crate) fn non_finite_body(bodies: &BodySet, step: u64, time: f64) -> Option<StepError> {
    let i = bodies.first_non_finite()?;
    let s = &bodies.bodies[i].state;
    Some(StepError {
        kind: FailureKind::BodyNonFinite,
        particle: i as u32,
        step,
        time,
        detail: format!("position {:?}, velocity {:?}", s.com.as_slice(), s.velocity.as_slice()),
    })
}

/// A scene of bodies and contacts.
pub struct DemSimulation {
    /// The bodies (read their states here).
    pub bodies: BodySet,
    pub(crate) contacts: ContactSolver,
    pub(crate) time: f64,
    pub(crate) steps: u64,
    fixed_dt: Option<f64>,
    pub(crate) last_dt: f64,
    loads: Vec<Load>,
    pub(crate) impulses: Vec<super::body::math::Vector>,
    pub(crate) peak_overlap: f64,
    pool: std::sync::Arc<rayon::ThreadPool>,
    /// The domain's periods (none unless [`DemSimulation::set_periodicity`] gave some).
    periodic: Periodicity,
}

impl DemSimulation {
    /// A simulation of `bodies` with contact `materials`, on `threads` threads (0: all cores).
    /// `dt`, when given, caps the time step (the soft-contact limit t_c/50 still applies).
    pub fn new(
        bodies: BodySet,
        materials: MaterialTable,
        settings: ContactSettings,
        dt: Option<f64>,
        threads: usize,
    ) -> Result<Self, String> {
        if let Some(dt) = dt {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(format!("dt must be positive and finite, got {dt}"));
            }
        }
        let contacts = ContactSolver::new(materials, settings, &bodies)?;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| e.to_string())?;
        let n = bodies.len();
        Ok(Self {
            bodies,
            contacts,
            time: 0.0,
            steps: 0,
            fixed_dt: dt,
            last_dt: 0.0,
            loads: vec![Load::default(); n],
            impulses: vec![super::body::math::Vector::zeros(); n],
            peak_overlap: 0.0,
            pool: std::sync::Arc::new(pool),
            periodic: Periodicity::none(),
        })
    }

    /// Makes the scene periodic along the axes of `periodic`: the bodies wrap round into the
    /// period between steps (they are wrapped into it now) and meet each other's nearest
    /// images across its boundaries ([`ContactSolver::image_offset`]).
    pub fn set_periodicity(&mut self, periodic: Periodicity) {
        self.periodic = periodic;
        self.contacts.set_periodicity(periodic);
        // set_periodicity has marked the pairs' images for a new search at the next step.
        self.bodies.wrap_into(&periodic);
    }

    /// The domain's periods.
    pub fn periodicity(&self) -> &Periodicity {
        &self.periodic
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps done.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The last step's Δt, s.
    pub fn last_dt(&self) -> f64 {
        self.last_dt
    }

    /// The contact solver (records, loads, settings).
    pub fn contacts(&self) -> &ContactSolver {
        &self.contacts
    }

    /// The deepest overlap between two bodies (not both fixed), relative to the smaller one's
    /// size, as `(a, b, overlap / size)` (for checking a scene before it runs).
    pub fn deepest_overlap(&mut self) -> Option<(u32, u32, f64)> {
        self.contacts.deepest_overlap(&self.bodies.bodies)
    }

    /// Contact force and torque on each body, averaged over the last step (gravity and
    /// external loads not included).
    pub fn contact_loads(&self) -> &[Load] {
        self.contacts.contact_loads()
    }

    /// Contacts of the last step with their step-averaged forces.
    pub fn contact_records(&self) -> &[ContactRecord] {
        self.contacts.records()
    }

    /// The time step the next step will take: the user's Δt, capped by t_c/50 (4.47); without
    /// either, 1% of the smallest body size per fastest speed (or per √(g·size) at rest).
    pub fn time_step(&self) -> f64 {
        let soft = self.contacts.time_step_limit(&self.bodies);
        match (self.fixed_dt, soft) {
            (Some(a), Some(b)) => a.min(b),
            (Some(a), None) => a,
            (None, Some(b)) => b,
            (None, None) => {
                let moving = self.bodies.bodies.iter().filter(|b| b.motion != super::body::Motion::Fixed);
                let size = moving.clone().map(|b| b.shape.characteristic_size()).fold(f64::INFINITY, f64::min);
                let speed = moving.map(|b| b.state.velocity.norm()).fold(0.0, f64::max);
                let g = self.bodies.gravity.norm();
                if size.is_finite() {
                    0.01 * size / speed.max((g * size).sqrt()).max(f64::MIN_POSITIVE)
                } else {
                    1e-3
                }
            }
        }
    }

    /// One step; on failure the state before it is kept and the error names the body.
    pub fn step(&mut self) -> Result<(), StepError> {
        let pool = self.pool.clone();
        pool.install(|| self.step_inner(None))
    }

    fn step_inner(&mut self, max_dt: Option<f64>) -> Result<(), StepError> {
        let mut dt = self.time_step();
        if let Some(m) = max_dt {
            dt = dt.min(m);
        }
        self.bodies.begin_step();
        for (stage, &(a, b, c)) in STAGES.iter().enumerate() {
            self.loads.iter_mut().for_each(|l| *l = Load::default());
            self.contacts.stage_loads(&self.bodies.bodies, stage, dt, b, &mut self.loads);
            self.bodies.stage(a, b, dt, &self.loads, self.time + c * dt);
        }
        let g = self.bodies.gravity.norm();
        self.contacts.end_of_step(&mut self.bodies.bodies, dt, g);
        if let Some(error) = non_finite_body(&self.bodies, self.steps, self.time) {
            self.bodies.restore_start();
            return Err(error);
        }
        for (total, load) in self.impulses.iter_mut().zip(self.contacts.contact_loads()) {
            *total += load.force * dt;
        }
        let bodies = &self.bodies.bodies;
        for r in self.contacts.records() {
            let size =
                bodies[r.a as usize].shape.characteristic_size().min(bodies[r.b as usize].shape.characteristic_size());
            self.peak_overlap = self.peak_overlap.max(r.overlap / size);
        }
        if self.bodies.wrap_into(&self.periodic) {
            self.contacts.bodies_wrapped();
        }
        self.time += dt;
        self.steps += 1;
        self.last_dt = dt;
        Ok(())
    }

    /// Steps towards `time` for at most `budget` of wall time (the last step is shortened to
    /// land on it); returns whether `time` was reached. The steps taken do not depend on the
    /// budget, so a run cut into slices is the same run.
    pub fn advance_for(&mut self, time: f64, budget: std::time::Duration) -> Result<bool, StepError> {
        let pool = self.pool.clone();
        let start = std::time::Instant::now();
        pool.install(|| {
            while self.time < time * (1.0 - 1e-14) {
                if start.elapsed() > budget {
                    return Ok(false);
                }
                self.step_inner(Some(time - self.time))?;
            }
            Ok(true)
        })
    }

    /// Contact impulse `∫ F dt` each body has received since the start, N·s: the mean contact
    /// force over an interval is the difference of two readings over its length.
    pub fn contact_impulses(&self) -> &[super::body::math::Vector] {
        &self.impulses
    }

    /// Largest overlap of any contact since the start, over the size of the smaller of its
    /// two bodies (diameter of a sphere, thickness of a dilated disc).
    pub fn peak_overlap(&self) -> f64 {
        self.peak_overlap
    }

    /// Takes up to `n` steps within `budget` of wall time, entering the thread pool once;
    /// returns the number taken.
    pub fn steps_for(&mut self, n: u64, budget: std::time::Duration) -> Result<u64, StepError> {
        let pool = self.pool.clone();
        let start = std::time::Instant::now();
        pool.install(|| {
            let mut taken = 0;
            while taken < n && (taken == 0 || start.elapsed() < budget) {
                self.step_inner(None)?;
                taken += 1;
            }
            Ok(taken)
        })
    }

    /// Worker threads of this simulation.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Steps until `time` (the last step is shortened to land on it).
    pub fn advance_to(&mut self, time: f64) -> Result<(), StepError> {
        let pool = self.pool.clone();
        pool.install(|| {
            while self.time < time * (1.0 - 1e-14) {
                self.step_inner(Some(time - self.time))?;
            }
            Ok(())
        })
    }
}
