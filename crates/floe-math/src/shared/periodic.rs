//! Periodic boundaries: along a periodic axis the domain `[lo, lo + L)` wraps round, every
//! distance is taken to the nearest image (minimum image convention) and positions are
//! wrapped back into the period. An open axis has `1/L = 0` and is left alone, so an
//! open scene computes bit for bit what it computed without this module.

use super::{Vector, DIM};

/// The periods of a domain, axis by axis (none, some or all axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Periodicity {
    /// Lower end of every periodic axis (0 on open axes).
    lo: Vector,
    /// Period L of every periodic axis (0 on open axes).
    period: Vector,
    /// 1/L on periodic axes, 0 on open ones.
    inverse: Vector,
    /// Whether some axis is periodic (so that an open scene skips the per-axis tests).
    some: bool,
}

impl Default for Periodicity {
    fn default() -> Self {
        Self::none()
    }
}

impl Periodicity {
    /// No periodic axis.
    pub fn none() -> Self {
        Self { lo: Vector::zeros(), period: Vector::zeros(), inverse: Vector::zeros(), some: false }
    }

    /// Periodic along every axis given as `Some((lo, hi))`, with period `hi − lo > 0`.
    pub fn new(axes: [Option<(f64, f64)>; DIM]) -> Result<Self, String> {
        let mut out = Self::none();
        for (axis, range) in axes.iter().enumerate() {
            if let Some((lo, hi)) = *range {
                if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                    return Err(format!("periodic axis {axis}: the range {lo} to {hi} must be finite with hi > lo"));
                }
                out.lo[axis] = lo;
                out.period[axis] = hi - lo;
                out.inverse[axis] = 1.0 / (hi - lo);
                out.some = true;
            }
        }
        Ok(out)
    }

    /// Whether some axis is periodic.
    #[inline]
    pub fn any(&self) -> bool {
        self.some
    }

    /// The `(lo, L)` of `axis` when it is periodic.
    #[inline]
    pub fn axis(&self, axis: usize) -> Option<(f64, f64)> {
        (self.inverse[axis] != 0.0).then(|| (self.lo[axis], self.period[axis]))
    }

    /// The `(lo, hi)` of every axis (None: open), as [`Periodicity::new`] takes them.
    pub fn ranges(&self) -> [Option<(f64, f64)>; DIM] {
        std::array::from_fn(|axis| self.axis(axis).map(|(lo, l)| (lo, lo + l)))
    }

    /// The separation `d` (from one point to another) to the nearest image: `d − L round(d/L)`
    /// on periodic axes, `d` unchanged on open ones. Open axes are skipped, not multiplied by a
    /// zero period: `round` is a library call on baseline x86-64 and this sits in every pair
    /// loop, so an open scene pays one predictable branch for it.
    #[inline]
    pub fn nearest(&self, d: Vector) -> Vector {
        if !self.some {
            return d;
        }
        let mut out = d;
        for i in 0..DIM {
            if self.inverse[i] != 0.0 {
                out[i] -= self.period[i] * (d[i] * self.inverse[i]).round();
            }
        }
        out
    }

    /// The image of `x` nearest `reference`.
    #[inline]
    pub fn image_near(&self, reference: &Vector, x: &Vector) -> Vector {
        reference + self.nearest(x - reference)
    }

    /// `x` wrapped into `[lo, lo + L)` on every periodic axis.
    #[inline]
    pub fn wrap(&self, x: &Vector) -> Vector {
        if !self.some {
            return *x;
        }
        let mut out = *x;
        for i in 0..DIM {
            if self.inverse[i] != 0.0 {
                out[i] -= self.period[i] * ((x[i] - self.lo[i]) * self.inverse[i]).floor();
                // Round-off can leave lo + L itself; that is lo.
                if out[i] >= self.lo[i] + self.period[i] {
                    out[i] = self.lo[i];
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_axes_leave_separations_bit_for_bit() {
        let p = Periodicity::none();
        let d = Vector::from_element(0.1 + 0.2);
        assert_eq!(p.nearest(d), d);
        assert_eq!(p.wrap(&Vector::from_element(-7.3)), Vector::from_element(-7.3));
    }

    #[test]
    fn separations_go_to_the_nearest_image_and_positions_wrap() {
        let mut axes = [None; DIM];
        axes[0] = Some((-0.5, 1.5));
        let p = Periodicity::new(axes).unwrap();
        let mut d = Vector::zeros();
        d[0] = 1.7;
        d[DIM - 1] = 1.7;
        let n = p.nearest(d);
        assert!((n[0] + 0.3).abs() < 1e-12 && n[DIM - 1] == 1.7);
        let mut x = Vector::zeros();
        x[0] = 3.6;
        assert!((p.wrap(&x)[0] - (-0.4)).abs() < 1e-12);
        x[0] = -0.5 - 1e-17;
        let w = p.wrap(&x)[0];
        assert!((-0.5..1.5).contains(&w));
        assert!(Periodicity::new([Some((1.0, 1.0)); DIM]).is_err());
    }
}
