//! The evolving state of a [`ContactSolver`], for checkpoints: soft pairs with their tangential
//! springs, the body poses the soft pair list was built at (so the list is not rebuilt earlier
//! or later than in the run that was saved), the last step's hard impulses (the warm start
//! of the next solve) and its contact loads (an output). Everything else is rebuilt from these
//! and the bodies, except the last step's contact list (empty until the next step).

use super::body::bodies::Load;
use super::body::RigidBody;
use super::geometry::ContactPoint;
use super::hard::ImpulsePoint;
use super::math::{Rotation, Vector};
use super::solver::ContactSolver;
use floe_math::FiniteAll;

/// A soft pair's history: bodies `a < b`, the committed tangential spring, the stage
/// displacement since the step start and whether it touched at the last stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoftPairState {
    /// First body.
    pub a: u32,
    /// Second body (> a).
    pub b: u32,
    /// Committed tangential spring, m.
    pub history: Vector,
    /// Stage displacement, m.
    pub displacement: Vector,
    /// Touching at the last evaluated stage.
    pub touching: bool,
}

/// See the module documentation.
#[derive(Clone, Debug, Default)]
pub struct ContactState {
    /// Soft pairs in list order.
    pub soft: Vec<SoftPairState>,
    /// Centre of mass and orientation of every body when the soft list was built (empty:
    /// build it at the next step).
    pub built_at: Vec<(Vector, Rotation)>,
    /// Hard contact points of the last step with their impulses.
    pub hard: Vec<ImpulsePoint>,
    /// Contact force and torque on every body over the last step (empty: zero).
    pub loads: Vec<Load>,
}

impl ContactSolver {
    /// The state to resume from.
    pub fn state(&self) -> ContactState {
        ContactState {
            soft: self
                .soft_pairs
                .iter()
                .map(|p| SoftPairState {
                    a: p.a,
                    b: p.b,
                    history: p.history,
                    displacement: p.displacement,
                    touching: p.touching,
                })
                .collect(),
            built_at: self.built_at.clone(),
            hard: self.hard_points.clone(),
            loads: self.contact_loads.clone(),
        }
    }

    /// Continues from `state` for `bodies` (the bodies of the same scene, in their restored
    /// states). On error (the message names the bad entry) nothing is changed.
    pub fn restore_state(&mut self, state: ContactState, bodies: &[RigidBody]) -> Result<(), String> {
        self.check_state(&state, bodies)?;
        self.soft_pairs = state
            .soft
            .iter()
            .map(|s| {
                let fresh = self.new_soft_pair(bodies, s.a, s.b);
                super::soft::SoftPair {
                    history: s.history,
                    displacement: s.displacement,
                    touching: s.touching,
                    ..fresh
                }
            })
            .collect();
        self.incidence.build(&self.soft_pairs, bodies.len());
        self.images_stale = true;
        self.built_at = state.built_at;
        self.hard_points = state.hard;
        self.contact_loads = state.loads;
        self.contact_loads.resize(bodies.len(), Load::default());
        // The last step's contact list and solve report are not kept: none until the next step.
        self.records.clear();
        self.hard_records_from = 0;
        self.last_solve = Default::default();
        Ok(())
    }

    /// Whether [`ContactSolver::restore_state`] would accept `state` for the bodies of this
    /// scene (it depends on their shapes and materials, not on their states); the error names
    /// the bad entry.
    pub fn check_state(&self, state: &ContactState, bodies: &[RigidBody]) -> Result<(), String> {
        let n = bodies.len() as u32;
        for (k, p) in state.soft.iter().enumerate() {
            if !(p.a < p.b && p.b < n) {
                return Err(format!("soft pair {k} joins bodies {} and {} of {n}", p.a, p.b));
            }
            if !self.pair_is_soft(&bodies[p.a as usize], &bodies[p.b as usize]) {
                return Err(format!("soft pair {k} ({}, {}) is not a soft pair in this scene", p.a, p.b));
            }
            if !(p.history.is_finite_all() && p.displacement.is_finite_all()) {
                return Err(format!("soft pair {k} has a non-finite tangential spring"));
            }
        }
        if state.soft.windows(2).any(|w| (w[0].a, w[0].b) >= (w[1].a, w[1].b)) {
            return Err("soft pairs must be sorted by (a, b) without repeats".into());
        }
        if !state.built_at.is_empty() && state.built_at.len() != bodies.len() {
            return Err(format!("built_at has {} poses for {} bodies", state.built_at.len(), bodies.len()));
        }
        for (k, p) in state.hard.iter().enumerate() {
            if !(p.a < n && p.b < n && p.a != p.b) {
                return Err(format!("hard point {k} joins bodies {} and {} of {n}", p.a, p.b));
            }
            let c: &ContactPoint = &p.contact;
            if !(c.point.is_finite_all() && c.normal.is_finite_all() && p.normal_impulse.is_finite()) {
                return Err(format!("hard point {k} is not finite"));
            }
        }
        if !state.loads.is_empty() && state.loads.len() != bodies.len() {
            return Err(format!("contact loads are given for {} of {} bodies", state.loads.len(), bodies.len()));
        }
        if let Some(i) = state.loads.iter().position(|l| !l.is_finite()) {
            return Err(format!("the contact load of body {i} is not finite"));
        }
        Ok(())
    }
}
