//! Slope limiters of the MUSCL reconstruction (METHOD-NOTES §4).

use crate::config::Limiter;

impl Limiter {
    /// Limited slope from the particle's own extrapolated change `own` and the pair difference
    /// `pair`: zero where they disagree in sign; otherwise the smaller in magnitude (minmod) or
    /// their harmonic mean `2 own·pair/(own + pair)` (van Leer, at most twice the smaller).
    #[inline]
    pub fn apply(self, own: f64, pair: f64) -> f64 {
        match self {
            // Branch-free: ½(sign a + sign b)·min(|a|, |b|) is 0 when the signs differ and when
            // either is 0, and the smaller in magnitude otherwise.
            Limiter::Minmod => 0.5 * (own.signum() + pair.signum()) * own.abs().min(pair.abs()),
            Limiter::VanLeer => {
                let prod = own * pair;
                if prod <= 0.0 {
                    0.0
                } else {
                    2.0 * prod / (own + pair)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limiters_are_tvd() {
        for lim in [Limiter::Minmod, Limiter::VanLeer] {
            assert_eq!(lim.apply(1.0, -2.0), 0.0);
            assert_eq!(lim.apply(0.0, 2.0), 0.0);
            assert_eq!(lim.apply(-3.0, 0.0), 0.0);
            let v = lim.apply(1.0, 3.0);
            assert!(v > 0.0 && v <= 2.0 * 1.0, "{lim:?}: {v}");
        }
        assert_eq!(Limiter::Minmod.apply(1.0, 3.0), 1.0);
        assert_eq!(Limiter::Minmod.apply(-4.0, -3.0), -3.0);
        assert_eq!(Limiter::VanLeer.apply(1.0, 3.0), 1.5);
    }
}
