//! Soft-sphere contacts: linear spring–dashpot with Coulomb friction and a tangential history
//! per contact (thesis 4.30–4.47; METHOD-NOTES §10).
//!
//! Inside the three Runge–Kutta stages the tangential spring is a stage variable: each stage
//! uses the history committed at the start of the step, turned onto the stage's contact plane,
//! plus the stage displacement `D`, which follows the Runge–Kutta combinations
//! (`D₁ = Δt v_t⁰`, `D₂ = ¼(D₁ + Δt v_t¹)`, `D₃ = ⅔(D₂ + Δt v_t²)`). The friction cap acts on
//! each stage's force only; the history is committed once per step, from the end-of-step state
//! (at the first stage of the next step), and reset to the capped force when the contact slides.

use super::body::bodies::Load;
use super::body::RigidBody;
use super::geometry::{deepest_contact, image_of, ContactPoint};
use super::math::{angular_cross, angular_dot, angular_zero, moment, rolling_part, AngularVector, Vector};
use crate::material::SpringDashpot;
use rayon::prelude::*;

/// History and stage state of one candidate pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoftPair {
    /// Body indices, `a < b`.
    pub a: u32,
    /// Second body.
    pub b: u32,
    /// Spring–dashpot coefficients of the pair.
    pub coefficients: SpringDashpot,
    /// Tangential spring committed at the start of the step (zero when not in contact).
    pub history: Vector,
    /// Stage displacement `D` of the tangential spring since the start of the step.
    pub displacement: Vector,
    /// Whether the pair touched at the last evaluated stage.
    pub touching: bool,
    /// Effective rolling radius R* = R_a R_b / (R_a + R_b) (a wall counts as flat), m.
    pub rolling_radius: f64,
    /// Shift of the image of `b` that `a` meets (zero unless across a periodic boundary; set
    /// when the pair is made and found again at the start of the step after a body wrapped
    /// round, see `ContactSolver::bodies_wrapped`).
    pub offset: Vector,
}

/// The force one pair exerts in one stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairForce {
    /// Contact point, m.
    pub point: Vector,
    /// Lever arm from `a`'s centre of mass to where the force acts on it, m.
    pub lever_a: Vector,
    /// Lever arm from `b`'s centre of mass to where the force acts on it, m.
    pub lever_b: Vector,
    /// Unit normal from `a` to `b`.
    pub normal: Vector,
    /// Normal force magnitude on `b` along `normal` (negative when the dashpot pulls), N.
    pub normal_force: f64,
    /// Tangential force on `b`, N.
    pub tangential_force: Vector,
    /// Overlap δ_n (4.31), m.
    pub overlap: f64,
    /// Rolling-resistance torque on `a` (`b` takes its opposite), N·m.
    pub rolling_torque: AngularVector,
}

/// `v` turned onto the plane normal to `n` keeping its length (the accepted equivalent of
/// the rotation (4.35–4.36), METHOD-NOTES §10).
#[inline]
fn onto_plane_keep_length(v: &Vector, n: &Vector) -> Vector {
    let len2 = v.norm_squared();
    if len2 == 0.0 {
        return *v;
    }
    let p = v - n * v.dot(n);
    let plen2 = p.norm_squared();
    if plen2 > 0.0 {
        p * (len2 / plen2).sqrt()
    } else {
        Vector::zeros()
    }
}

/// Evaluates one pair at the current state.
///
/// `stage` 0 commits the history of the last step first; `weight` is the `b` of the stage
/// (`U ← a·Uⁿ + b·(U + Δt L)`), used to advance the stage displacement.
#[inline]
pub fn evaluate_pair(
    pair: &mut SoftPair,
    bodies: &[RigidBody],
    stage: usize,
    dt: f64,
    weight: f64,
) -> Option<PairForce> {
    let ba = &bodies[pair.a as usize];
    let image = image_of(&bodies[pair.b as usize], pair.offset);
    let bb = &*image;
    let contact = deepest_contact(ba, bb, 0.0).filter(|c| c.distance < 0.0);
    let Some(ContactPoint { point, normal, distance }) = contact else {
        pair.touching = false;
        pair.history = Vector::zeros();
        pair.displacement = Vector::zeros();
        return None;
    };
    let c = &pair.coefficients;
    // A ball takes the force at its surface, a radius from its centre along the normal (the
    // usual DEM convention, e.g. LAMMPS gran/hooke/history): then the tangential response is
    // that of rigid spheres whatever the overlap. Other shapes take it at the contact point.
    let lever = |body: &RigidBody, towards: Vector| match body.shape.ball_radius() {
        Some(r) => towards * r,
        None => point - body.state.com,
    };
    let (lever_a, lever_b) = (lever(ba, normal), lever(bb, -normal));
    let v_rel = (bb.state.velocity + angular_cross(&bb.state.angular_velocity, &lever_b))
        - (ba.state.velocity + angular_cross(&ba.state.angular_velocity, &lever_a));
    let v_n = v_rel.dot(&normal);
    let v_t = v_rel - normal * v_n;
    let overlap = -distance;
    // (4.30): spring and dashpot, not clamped at zero (METHOD-NOTES §10).
    let normal_force = c.k_n * overlap - c.eta_n * v_n;
    let mut tangential_force = Vector::zeros();
    if c.friction > 0.0 {
        let spring = onto_plane_keep_length(&pair.history, &normal)
            + (pair.displacement - normal * pair.displacement.dot(&normal));
        let trial = -spring * c.k_t - v_t * c.eta_t;
        let limit = c.friction * normal_force.max(0.0);
        let trial_norm = trial.norm();
        let capped = trial_norm > limit;
        tangential_force = if capped && trial_norm > 0.0 { trial * (limit / trial_norm) } else { trial };
        if stage == 0 {
            // Commit the end-of-step history; after sliding it matches the capped force.
            pair.history = if capped { -(tangential_force + v_t * c.eta_t) / c.k_t } else { spring };
            pair.displacement = Vector::zeros();
        }
        pair.displacement = (pair.displacement + v_t * dt) * weight;
    } else if stage == 0 {
        pair.history = Vector::zeros();
        pair.displacement = Vector::zeros();
    }
    pair.touching = true;
    let mut rolling_torque = angular_zero();
    if c.rolling_friction > 0.0 && normal_force > 0.0 {
        // Constant-torque rolling resistance against the relative rolling ω_a − ω_b, capped at
        // what stops that rolling within the step (no reversal, no chatter).
        let w = rolling_part(&(ba.state.angular_velocity - bb.state.angular_velocity), &normal);
        let speed = angular_dot(&w, &w).sqrt();
        if speed > 0.0 {
            let axis = w / speed;
            let inverse = angular_dot(&axis, &ba.solve_angular(&axis)) + angular_dot(&axis, &bb.solve_angular(&axis));
            let limit = if inverse > 0.0 { speed / (inverse * dt) } else { 0.0 };
            rolling_torque = -axis * (c.rolling_friction * pair.rolling_radius * normal_force).min(limit);
        }
    }
    Some(PairForce { point, lever_a, lever_b, normal, normal_force, tangential_force, overlap, rolling_torque })
}

/// For each body, the soft pairs it belongs to (compressed rows: `entries[offsets[i]..offsets[i+1]]`
/// holds `2·pair + 1` where the body is the pair's `b`, `2·pair` where it is `a`), so that the
/// forces are gathered per body in parallel and in a fixed order.
#[derive(Clone, Debug, Default)]
pub struct Incidence {
    offsets: Vec<u32>,
    entries: Vec<u32>,
}

impl Incidence {
    /// The incidence of `pairs` among `bodies` bodies.
    pub fn build(&mut self, pairs: &[SoftPair], bodies: usize) {
        self.offsets.clear();
        self.offsets.resize(bodies + 1, 0);
        for p in pairs {
            self.offsets[p.a as usize + 1] += 1;
            self.offsets[p.b as usize + 1] += 1;
        }
        for i in 0..bodies {
            self.offsets[i + 1] += self.offsets[i];
        }
        let mut fill: Vec<u32> = self.offsets[..bodies].to_vec();
        self.entries.clear();
        self.entries.resize(2 * pairs.len(), 0);
        for (k, p) in pairs.iter().enumerate() {
            let k = k as u32;
            self.entries[fill[p.a as usize] as usize] = 2 * k;
            fill[p.a as usize] += 1;
            self.entries[fill[p.b as usize] as usize] = 2 * k + 1;
            fill[p.b as usize] += 1;
        }
    }

    fn of(&self, body: usize) -> &[u32] {
        match (self.offsets.get(body), self.offsets.get(body + 1)) {
            (Some(&lo), Some(&hi)) => &self.entries[lo as usize..hi as usize],
            _ => &[],
        }
    }
}

/// Evaluates every pair and adds the forces and torques to `loads`, both in parallel (pairs,
/// then bodies through `incidence`); leaves the per-pair forces (`None` where not touching)
/// in `forces`, in pair order.
#[allow(clippy::too_many_arguments)]
pub fn soft_loads(
    pairs: &mut [SoftPair],
    incidence: &Incidence,
    bodies: &[RigidBody],
    stage: usize,
    dt: f64,
    weight: f64,
    forces: &mut Vec<Option<PairForce>>,
    loads: &mut [Load],
) {
    forces.clear();
    pairs.par_iter_mut().map(|p| evaluate_pair(p, bodies, stage, dt, weight)).collect_into_vec(forces);
    let forces: &[Option<PairForce>] = forces;
    loads.par_iter_mut().enumerate().with_min_len(256).for_each(|(i, load)| {
        for &e in incidence.of(i) {
            let Some(f) = &forces[(e >> 1) as usize] else { continue };
            let mut force = f.normal * f.normal_force + f.tangential_force;
            let (lever, rolling) = if e & 1 == 0 {
                force = -force;
                (f.lever_a, f.rolling_torque)
            } else {
                (f.lever_b, -f.rolling_torque)
            };
            let torque: AngularVector = moment(&lever, &force) + rolling;
            load.force += force;
            load.torque += torque;
        }
    });
}
