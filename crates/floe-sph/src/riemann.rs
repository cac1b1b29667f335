//! One-dimensional Riemann problem along the pair axis for the barotropic (Tait) Euler
//! equations (thesis §3.8, METHOD-NOTES §3). Tangential velocity is handled by the caller.

use crate::config::RiemannKind;
use crate::eos::Tait;

/// A state on one side of the interface: density, normal velocity, pressure, sound speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Side {
    /// Density ρ.
    pub rho: f64,
    /// Velocity along the axis pointing from left to right.
    pub u: f64,
    /// Pressure P.
    pub p: f64,
    /// Speed of sound c.
    pub c: f64,
}

impl Side {
    /// The state of density `rho` and normal velocity `u`, with P and c from the EOS.
    #[inline]
    pub fn new(rho: f64, u: f64, eos: &Tait) -> Self {
        let (p, c) = eos.pressure_and_sound_speed(rho);
        Self { rho, u, p, c }
    }
}

/// The star (contact) state between the two acoustic waves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Star {
    /// Normal velocity u*.
    pub u: f64,
    /// Pressure P*.
    pub p: f64,
    /// Density ρ* = ρ(P*).
    pub rho: f64,
}

/// Linearised (acoustic, VFRoe-type) solution, METHOD-NOTES §3:
/// `u* = (Z_L u_L + Z_R u_R + P_L − P_R)/(Z_L + Z_R)`,
/// `P* = (Z_R P_L + Z_L P_R + Z_L Z_R (u_L − u_R))/(Z_L + Z_R)`, with `Z = ρc`.
#[inline]
pub fn linearised(l: &Side, r: &Side, eos: &Tait) -> Star {
    let zl = l.rho * l.c;
    let zr = r.rho * r.c;
    let inv = 1.0 / (zl + zr);
    let u = (zl * l.u + zr * r.u + l.p - r.p) * inv;
    let p = (zr * l.p + zl * r.p + zl * zr * (l.u - r.u)) * inv;
    // ρ(P*) from the nearer side's state: symmetric in L and R up to round-off and exact to
    // fourth order in the jump, at the cost of two powi instead of a powf.
    let near = if (p - l.p).abs() <= (p - r.p).abs() { l } else { r };
    Star { u, p, rho: eos.density_near(p, near.rho, near.p, near.c) }
}

/// Velocity change across the wave on side `k` as a function of the star pressure `p`
/// (Toro 1999, ch. 4, written for the Tait EOS): a rarefaction for `p ≤ P_k`
/// (Riemann invariant `2/(γ−1) (c* − c_k)`), a shock otherwise
/// (Rankine–Hugoniot `√((p − P_k)(ρ* − ρ_k)/(ρ* ρ_k))`). Returns (value, derivative).
fn wave_function(p: f64, side: &Side, eos: &Tait) -> (f64, f64) {
    let rho = eos.density(p);
    let c = eos.sound_speed(rho);
    if p <= side.p {
        // d/dp of 2/(γ−1) c(ρ(p)) is 1/(ρ c).
        (2.0 / (eos.gamma - 1.0) * (c - side.c), 1.0 / (rho * c))
    } else {
        let dp = p - side.p;
        let drho = rho - side.rho;
        let g = dp * drho / (rho * side.rho);
        let f = g.max(0.0).sqrt();
        // dρ/dp = 1/c², d/dp (dp·drho/(ρ ρ_k)) = drho/(ρ ρ_k) + dp/(c² ρ_k) (1/ρ − drho/ρ²).
        let dg = drho / (rho * side.rho) + dp / (c * c * side.rho) * (1.0 / rho - drho / (rho * rho));
        let df = if f > 0.0 { 0.5 * dg / f } else { 1.0 / (side.rho * side.c) };
        (f, df)
    }
}

/// Exact solution by Newton iteration on `f_L(P*) + f_R(P*) + u_R − u_L = 0`, safeguarded by
/// bisection; converges to a relative pressure tolerance of 1e-14 of `ρ0 c0²`.
pub fn exact(l: &Side, r: &Side, eos: &Tait) -> Star {
    let valid = |s: &Side| s.rho > 0.0 && s.rho.is_finite() && s.u.is_finite() && s.p.is_finite() && s.c.is_finite();
    if !(valid(l) && valid(r)) {
        // A non-physical state (vacuum or NaN from an extrapolation): no solution; the NaN
        // makes the step fail with a clear error instead of an endless bracket search.
        return Star { u: f64::NAN, p: f64::NAN, rho: f64::NAN };
    }
    let residual = |p: f64| {
        let (fl, dl) = wave_function(p, l, eos);
        let (fr, dr) = wave_function(p, r, eos);
        (fl + fr + r.u - l.u, dl + dr)
    };
    let p_min = -eos.b * (1.0 - 1e-12);
    // Bracket: the residual is increasing in p.
    let mut lo = p_min;
    let mut hi = l.p.max(r.p).max(0.0) + eos.b;
    let mut tries = 0;
    while residual(hi).0 < 0.0 {
        hi = 2.0 * hi + eos.b;
        tries += 1;
        if tries > 200 || !hi.is_finite() {
            return Star { u: f64::NAN, p: f64::NAN, rho: f64::NAN };
        }
    }
    if residual(lo).0 > 0.0 {
        // The two rarefactions open a cavity: the star state is at the cavitation limit.
        let p = lo;
        let (fl, _) = wave_function(p, l, eos);
        let (fr, _) = wave_function(p, r, eos);
        return Star { u: 0.5 * (l.u + r.u) + 0.5 * (fr - fl), p, rho: eos.density(p) };
    }
    let mut p = linearised(l, r, eos).p.clamp(lo, hi);
    let tol = 1e-14 * eos.rho0 * eos.c0 * eos.c0;
    for _ in 0..200 {
        let (f, df) = residual(p);
        if f > 0.0 {
            hi = p;
        } else {
            lo = p;
        }
        let mut next = p - f / df;
        if next <= lo || next >= hi || !next.is_finite() {
            next = 0.5 * (lo + hi);
        }
        if (next - p).abs() <= tol || hi - lo <= tol {
            p = next;
            break;
        }
        p = next;
    }
    let (fl, _) = wave_function(p, l, eos);
    let (fr, _) = wave_function(p, r, eos);
    Star { u: 0.5 * (l.u + r.u) + 0.5 * (fr - fl), p, rho: eos.density(p) }
}

impl RiemannKind {
    /// Solves the problem between `l` and `r` with this solver.
    #[inline]
    pub fn solve(self, l: &Side, r: &Side, eos: &Tait) -> Star {
        match self {
            RiemannKind::Linearised => linearised(l, r, eos),
            RiemannKind::Exact => exact(l, r, eos),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eos() -> Tait {
        Tait::new(1000.0, 40.0, 7.0)
    }

    #[test]
    fn equal_states_return_themselves() {
        let e = eos();
        for solver in [RiemannKind::Linearised, RiemannKind::Exact] {
            let s = Side::new(1003.0, 0.7, &e);
            let star = solver.solve(&s, &s, &e);
            assert!((star.u - s.u).abs() < 1e-12, "{solver:?} u {}", star.u);
            assert!((star.p - s.p).abs() < 1e-9 * e.b, "{solver:?} p {} vs {}", star.p, s.p);
            assert!((star.rho - s.rho).abs() < 1e-10 * s.rho);
        }
    }

    #[test]
    fn swapping_sides_mirrors_the_solution() {
        let e = eos();
        for solver in [RiemannKind::Linearised, RiemannKind::Exact] {
            let l = Side::new(1004.0, 0.3, &e);
            let r = Side::new(998.0, -1.1, &e);
            let a = solver.solve(&l, &r, &e);
            let l2 = Side { u: -r.u, ..r };
            let r2 = Side { u: -l.u, ..l };
            let b = solver.solve(&l2, &r2, &e);
            assert!((a.u + b.u).abs() < 1e-12 * (1.0 + a.u.abs()));
            assert!((a.p - b.p).abs() < 1e-9 * e.b);
        }
    }

    /// The linearised solver is the acoustic approximation of the exact one: their difference
    /// must shrink like the square of the jump (observed order ≈ 2 when halving the jump).
    #[test]
    fn linearised_agrees_with_exact_to_second_order() {
        let e = eos();
        let base = Side::new(1000.0, 0.0, &e);
        // (density jump fraction, velocity jump in units of c0)
        let table = [(1e-2, 0.0), (0.0, 1e-2), (5e-3, -5e-3), (-1e-2, 5e-3), (1e-2, 1e-2)];
        for (drho, du) in table {
            let mut errs = Vec::new();
            for k in 0..3 {
                let s = 0.5f64.powi(k);
                let l = Side::new(base.rho * (1.0 + s * drho), s * du * e.c0, &e);
                let r = Side::new(base.rho * (1.0 - s * drho), -s * du * e.c0, &e);
                let lin = linearised(&l, &r, &e);
                let ex = exact(&l, &r, &e);
                let err = (lin.p - ex.p).abs() / e.b + (lin.u - ex.u).abs() / e.c0;
                errs.push(err);
            }
            for w in errs.windows(2) {
                let order = (w[0] / w[1]).log2();
                assert!(order > 1.8, "jump ({drho},{du}): errors {errs:?}, order {order}");
            }
        }
    }

    #[test]
    fn exact_solver_satisfies_the_wave_relations() {
        let e = eos();
        let l = Side::new(1010.0, 2.0, &e);
        let r = Side::new(995.0, -1.0, &e);
        let star = exact(&l, &r, &e);
        let (fl, _) = wave_function(star.p, &l, &e);
        let (fr, _) = wave_function(star.p, &r, &e);
        assert!((fl + fr + r.u - l.u).abs() < 1e-9);
        assert!((star.u - (l.u - fl)).abs() < 1e-9);
    }
}
