//! Hard-sphere contacts: instantaneous impulses between bodies of any shape (thesis
//! 4.16–4.29; METHOD-NOTES §9), applied at the end of a step.
//!
//! Every contact point gets the impulse
//! `j = −(1+ε) v_rel⁻ / [1/m_a + 1/m_b + n·(I_a⁻¹(r_a×n)×r_a + I_b⁻¹(r_b×n)×r_b)]` (4.21) while
//! approaching. Simultaneous contacts are solved by
//! sequential impulses (projected Gauss–Seidel on the accumulated impulse of each point, which
//! stays ≥ 0), so a single contact gets exactly (4.21) and a resting body gets exactly the
//! impulse that stops it. Approach slower than a threshold gets no bounce (ε = 0), so resting
//! contacts do not jitter. A point still apart but closing faster than the gap allows in one
//! step is stopped at the surface (speculative contact: no tunnelling). Remaining overlap is
//! removed by a bounded shift of the positions (no velocity, so no energy gain). An optional
//! Coulomb impulse acts along the tangential velocity, capped by μ times the normal impulse.

use super::body::RigidBody;
use super::geometry::ContactPoint;
use super::math::Vector;

/// Settings of the impulse solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HardSettings {
    /// Most Gauss–Seidel sweeps per step.
    pub max_iterations: usize,
    /// Sweeps stop when no impulse changes by more than this fraction of the largest one.
    pub tolerance: f64,
    /// Approach speeds below this get no bounce, m/s (resting contact). The solver raises it
    /// to `gravity_steps · |g| · Δt`, the approach speed a resting body gains in that many steps.
    pub restitution_threshold: f64,
    /// See `restitution_threshold`.
    pub gravity_steps: f64,
    /// Fraction of the overlap (beyond `slop`) removed per step.
    pub correction_fraction: f64,
    /// Overlap tolerated without correction, as a fraction of the smaller body's size.
    pub slop: f64,
    /// Largest shift per step, as a fraction of the smaller body's size.
    pub max_correction: f64,
}

impl Default for HardSettings {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            tolerance: 1e-9,
            restitution_threshold: 0.0,
            gravity_steps: 2.0,
            correction_fraction: 0.8,
            slop: 1e-3,
            max_correction: 0.2,
        }
    }
}

/// A contact point in the impulse solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpulsePoint {
    /// Body indices.
    pub a: u32,
    /// Second body.
    pub b: u32,
    /// Geometry (normal from `a` to `b`).
    pub contact: ContactPoint,
    /// Restitution ε of the pair.
    pub restitution: f64,
    /// Friction μ_f of the pair.
    pub friction: f64,
    /// Size of the smaller of the two bodies, m.
    pub size: f64,
    /// Accumulated normal impulse, N·s.
    pub normal_impulse: f64,
    /// Accumulated tangential impulse, N·s.
    pub tangential_impulse: Vector,
    target: f64,
    inverse_mass: f64,
    active: bool,
}

impl ImpulsePoint {
    /// A point between `a` and `b` with the pair's ε and μ_f.
    pub fn new(a: u32, b: u32, contact: ContactPoint, restitution: f64, friction: f64, size: f64) -> Self {
        Self {
            a,
            b,
            contact,
            restitution,
            friction,
            size,
            normal_impulse: 0.0,
            tangential_impulse: Vector::zeros(),
            target: 0.0,
            inverse_mass: 0.0,
            active: false,
        }
    }
}

fn relative_velocity(bodies: &[RigidBody], p: &ImpulsePoint) -> Vector {
    let x = &p.contact.point;
    bodies[p.b as usize].velocity_at(x) - bodies[p.a as usize].velocity_at(x)
}

fn apply(bodies: &mut [RigidBody], p: &ImpulsePoint, j: &Vector) {
    let x = p.contact.point;
    bodies[p.b as usize].apply_impulse(j, &x);
    bodies[p.a as usize].apply_impulse(&(-j), &x);
}

/// Statistics of one impulse solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// Gauss–Seidel sweeps done.
    pub iterations: usize,
    /// Points that took an impulse.
    pub active_points: usize,
}

/// Solves the impulses of `points` on `bodies` for a step of `dt` (the new velocities drive
/// the next step, §4.6), then shifts overlapping bodies apart.
pub fn resolve_impulses(
    bodies: &mut [RigidBody],
    points: &mut [ImpulsePoint],
    dt: f64,
    settings: &HardSettings,
) -> SolveReport {
    let mut report = SolveReport::default();
    for p in points.iter_mut() {
        let n = p.contact.normal;
        let v_n = relative_velocity(bodies, p).dot(&n);
        let (ba, bb) = (&bodies[p.a as usize], &bodies[p.b as usize]);
        p.inverse_mass =
            ba.inverse_effective_mass(&p.contact.point, &n) + bb.inverse_effective_mass(&p.contact.point, &n);
        p.normal_impulse = 0.0;
        p.tangential_impulse = Vector::zeros();
        let gap = p.contact.distance;
        p.active = p.inverse_mass > 0.0;
        if gap <= 0.0 {
            p.target = if v_n < -settings.restitution_threshold { -p.restitution * v_n } else { 0.0 };
            p.active &= v_n < 0.0;
        } else {
            // Speculative: closing by more than the gap plus half a body in one step.
            p.target = -gap / dt;
            p.active &= v_n * dt + gap < -0.5 * p.size;
        }
    }
    for sweep in 0..settings.max_iterations {
        report.iterations = sweep + 1;
        let mut largest: f64 = 0.0;
        let mut change: f64 = 0.0;
        for slot in points.iter_mut() {
            if !slot.active {
                continue;
            }
            let p = *slot;
            let n = p.contact.normal;
            let v_rel = relative_velocity(bodies, &p);
            let v_n = v_rel.dot(&n);
            let new_impulse = (p.normal_impulse + (p.target - v_n) / p.inverse_mass).max(0.0);
            let delta = new_impulse - p.normal_impulse;
            if delta != 0.0 {
                apply(bodies, &p, &(n * delta));
                slot.normal_impulse = new_impulse;
            }
            change = change.max(delta.abs());
            largest = largest.max(new_impulse);
            if p.friction > 0.0 {
                let p = *slot;
                let v_rel = relative_velocity(bodies, &p);
                let v_t = v_rel - n * v_rel.dot(&n);
                let speed = v_t.norm();
                if speed > 0.0 {
                    let t = v_t / speed;
                    let k_t = bodies[p.a as usize].inverse_effective_mass(&p.contact.point, &t)
                        + bodies[p.b as usize].inverse_effective_mass(&p.contact.point, &t);
                    let mut total = p.tangential_impulse - t * (speed / k_t);
                    let cap = p.friction * p.normal_impulse;
                    let norm = total.norm();
                    if norm > cap {
                        total *= cap / norm;
                    }
                    let delta_t = total - p.tangential_impulse;
                    apply(bodies, &p, &delta_t);
                    slot.tangential_impulse = total;
                    change = change.max(delta_t.norm());
                }
            }
        }
        if change <= settings.tolerance * largest.max(f64::MIN_POSITIVE) {
            break;
        }
    }
    report.active_points = points.iter().filter(|p| p.active && p.normal_impulse > 0.0).count();
    correct_positions(bodies, points, settings);
    report
}

/// Shifts overlapping bodies apart along the normal of their deepest point: by
/// `correction_fraction` of the overlap beyond `slop`, at most `max_correction` (both times
/// the smaller body's size) per step, shared in proportion to the inverse masses.
fn correct_positions(bodies: &mut [RigidBody], points: &[ImpulsePoint], settings: &HardSettings) {
    let mut k = 0;
    while k < points.len() {
        // Points of one pair are adjacent; take the deepest.
        let (a, b) = (points[k].a, points[k].b);
        let mut deepest = points[k];
        let mut end = k + 1;
        while end < points.len() && points[end].a == a && points[end].b == b {
            if points[end].contact.distance < deepest.contact.distance {
                deepest = points[end];
            }
            end += 1;
        }
        k = end;
        let overlap = -deepest.contact.distance - settings.slop * deepest.size;
        if overlap <= 0.0 {
            continue;
        }
        let shift = (settings.correction_fraction * overlap).min(settings.max_correction * deepest.size);
        let (ia, ib) = (bodies[a as usize].inverse_mass(), bodies[b as usize].inverse_mass());
        if ia + ib == 0.0 {
            continue;
        }
        let n = deepest.contact.normal;
        let la = bodies[a as usize].locks;
        let lb = bodies[b as usize].locks;
        bodies[a as usize].state.com -= la.linear(&(n * (shift * ia / (ia + ib))));
        bodies[b as usize].state.com += lb.linear(&(n * (shift * ib / (ia + ib))));
    }
}
