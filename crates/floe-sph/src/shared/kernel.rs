//! Smoothing kernels with support 2h (thesis §3.3, METHOD-NOTES §1).

use super::math::{Vector, DIM};
use crate::config::KernelKind;
use std::f64::consts::PI;

/// A kernel of smoothing length `h`: value `W(r)` and gradient `∇_a W_ab = F(r) r_ab`, where
/// `r_ab = x_a − x_b`, so the gradient points from a towards b.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    kind: KernelKind,
    /// Smoothing length h.
    pub h: f64,
    /// Support radius 2h.
    pub support: f64,
    support_sq: f64,
    inv_h: f64,
    /// `C / h^d`.
    value_scale: f64,
    /// `C / h^(d+2)`.
    gradient_scale: f64,
    /// The radial tail's polynomial pieces (see [`Kernel::radial_tail`]).
    tail_outer: TailIntegral,
    tail_inner: TailIntegral,
}

impl Kernel {
    /// Normalisation constant C of `W = C/h^d f(q)` in this dimension.
    pub const fn normalisation(kind: KernelKind) -> f64 {
        match (kind, DIM) {
            (KernelKind::Wendland, 2) => 7.0 / (64.0 * PI),
            (KernelKind::Wendland, _) => 21.0 / (256.0 * PI),
            (KernelKind::CubicSpline, 2) => 5.0 / (14.0 * PI),
            (KernelKind::CubicSpline, _) => 1.0 / (4.0 * PI),
        }
    }

    /// The kernel `kind` with smoothing length `h`.
    pub fn new(kind: KernelKind, h: f64) -> Self {
        let c = Self::normalisation(kind);
        let hd = h.powi(DIM as i32);
        Self {
            kind,
            h,
            support: 2.0 * h,
            support_sq: 4.0 * h * h,
            inv_h: 1.0 / h,
            value_scale: c / hd,
            gradient_scale: c / (hd * h * h),
            tail_outer: match kind {
                // (2−q)^4 (1+2q) = 16 − 40q² + 40q³ − 15q⁴ + 2q⁵
                KernelKind::Wendland => TailIntegral::new(&[16.0, 0.0, -40.0, 40.0, -15.0, 2.0], 2.0),
                // (2−q)³ = 8 − 12q + 6q² − q³ everywhere …
                KernelKind::CubicSpline => TailIntegral::new(&[8.0, -12.0, 6.0, -1.0], 2.0),
            },
            // … minus 4(1−q)³ = 4 − 12q + 12q² − 4q³ for q < 1 (unused for Wendland).
            tail_inner: TailIntegral::new(&[4.0, -12.0, 12.0, -4.0], 1.0),
        }
    }

    /// Squared support radius (4h²).
    #[inline]
    pub fn support_sq(&self) -> f64 {
        self.support_sq
    }

    /// `W(r)`: Wendland C2 `C/h^d (2−q)^4 (1+2q)` (3.20) or cubic spline
    /// `C/h^d [(2−q)³ − 4(1−q)³₊]` (3.19), `q = r/h < 2`, zero beyond.
    #[inline]
    pub fn value(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 2.0 - q;
        match self.kind {
            KernelKind::Wendland => self.value_scale * t * t * t * t * (1.0 + 2.0 * q),
            KernelKind::CubicSpline => {
                let inner = if q < 1.0 { 4.0 * (1.0 - q).powi(3) } else { 0.0 };
                self.value_scale * (t * t * t - inner)
            }
        }
    }

    /// `F(r) = W'(r)/r`, so that `∇_a W_ab = F(r) r_ab`; finite at r = 0, zero beyond 2h.
    /// Wendland: `F = −10 C/h^(d+2) (2−q)³`; cubic spline: `C/h^(d+2) (−12 + 9q)` for q < 1 and
    /// `−3 C/h^(d+2) (2−q)²/q` for 1 ≤ q < 2.
    #[inline]
    pub fn gradient_factor(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 2.0 - q;
        match self.kind {
            KernelKind::Wendland => -10.0 * self.gradient_scale * t * t * t,
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    self.gradient_scale * (-12.0 + 9.0 * q)
                } else {
                    -3.0 * self.gradient_scale * t * t / q
                }
            }
        }
    }

    /// Kernel mass per unit solid angle beyond radius r:
    /// `T(r) = ∫_r^{2h} W(s) s^(d−1) ds` (so `T(0)` times 2π in 2D, 4π in 3D, is 1). It is the
    /// radial part of the kernel fraction cut off by a wall element (METHOD-NOTES §11).
    #[inline]
    pub fn radial_tail(&self, r: f64) -> f64 {
        let q = (r * self.inv_h).max(0.0);
        if q >= 2.0 {
            return 0.0;
        }
        let c = Self::normalisation(self.kind);
        match self.kind {
            KernelKind::Wendland => c * self.tail_outer.from(q),
            KernelKind::CubicSpline => {
                let inner = if q < 1.0 { self.tail_inner.from(q) } else { 0.0 };
                c * (self.tail_outer.from(q) - inner)
            }
        }
    }

    /// `∇_a W_ab` for `r_ab = x_a − x_b`.
    #[inline]
    pub fn gradient(&self, r_ab: &Vector) -> Vector {
        r_ab * self.gradient_factor(r_ab.norm())
    }
}

/// `∫_q^end Σ_i c_i t^i · t^(d−1) dt` for a polynomial of degree ≤ 5: its antiderivative
/// `A(t) = t^d Σ_i c_i t^i / (i + d)` has its coefficients divided and `A(end)` evaluated once,
/// when the kernel is made, since the wall quadrature calls it at every point.
#[derive(Clone, Copy, Debug)]
struct TailIntegral {
    /// `c_i / (i + d)`, zero-padded.
    scaled: [f64; 6],
    /// `A(end)`.
    at_end: f64,
}

impl TailIntegral {
    fn new(coefficients: &[f64], end: f64) -> Self {
        let mut scaled = [0.0; 6];
        for (i, c) in coefficients.iter().enumerate() {
            scaled[i] = c / (i + DIM) as f64;
        }
        let mut out = Self { scaled, at_end: 0.0 };
        out.at_end = out.antiderivative(end);
        out
    }

    /// `A(t)` by Horner's rule.
    #[inline]
    fn antiderivative(&self, t: f64) -> f64 {
        self.scaled.iter().rev().fold(0.0, |acc, c| acc * t + c) * t.powi(DIM as i32)
    }

    /// `∫_q^end`, that is `A(end) − A(q)`.
    #[inline]
    fn from(&self, q: f64) -> f64 {
        self.at_end - self.antiderivative(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Surface measure of the unit sphere in this dimension (2π in 2D, 4π in 3D).
    fn sphere_measure() -> f64 {
        if DIM == 2 {
            2.0 * PI
        } else {
            4.0 * PI
        }
    }

    /// ∫W dV = 1, by composite Simpson quadrature of the radial integral (error ≪ 1e-6).
    #[test]
    fn kernels_are_normalised() {
        for kind in [KernelKind::Wendland, KernelKind::CubicSpline] {
            let k = Kernel::new(kind, 0.37);
            let n = 20000;
            let dr = k.support / n as f64;
            let f = |r: f64| k.value(r) * r.powi(DIM as i32 - 1);
            let mut s = f(0.0) + f(k.support);
            for i in 1..n {
                s += f(i as f64 * dr) * if i % 2 == 1 { 4.0 } else { 2.0 };
            }
            let integral = s * dr / 3.0 * sphere_measure();
            assert!((integral - 1.0).abs() < 1e-6, "{kind:?}: ∫W = {integral}");
        }
    }

    /// The radial tail is the integral of W beyond r: T(0)·|S^(d−1)| = 1, and −dT/dr = W r^(d−1).
    #[test]
    fn radial_tail_integrates_the_kernel() {
        for kind in [KernelKind::Wendland, KernelKind::CubicSpline] {
            let k = Kernel::new(kind, 0.5);
            assert!((k.radial_tail(0.0) * sphere_measure() - 1.0).abs() < 1e-12, "{kind:?}");
            for i in 1..20 {
                let r = 0.05 * i as f64;
                let e = 1e-6;
                let fd = -(k.radial_tail(r + e) - k.radial_tail(r - e)) / (2.0 * e);
                let exact = k.value(r) * r.powi(DIM as i32 - 1);
                assert!((fd - exact).abs() < 1e-6 * (1.0 + exact), "{kind:?} r={r}: {fd} vs {exact}");
            }
            assert_eq!(k.radial_tail(1.0), 0.0);
        }
    }

    /// The analytic gradient factor agrees with a central difference of W.
    #[test]
    fn gradient_matches_finite_difference() {
        for kind in [KernelKind::Wendland, KernelKind::CubicSpline] {
            let k = Kernel::new(kind, 1.0);
            for i in 1..40 {
                let r = 0.05 * i as f64;
                let e = 1e-6;
                let fd = (k.value(r + e) - k.value(r - e)) / (2.0 * e);
                let an = k.gradient_factor(r) * r;
                assert!((fd - an).abs() < 1e-6 * (1.0 + an.abs()), "{kind:?} r={r}: {fd} vs {an}");
            }
        }
    }
}
