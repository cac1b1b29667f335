//! Slope limiters of the MUSCL reconstruction (METHOD-NOTES §4).

use crate::config::Limiter;

impl Limiter {
    /// Limited slope from the particle's own extrapolated change `own` and the pair difference
    /// `pair`: zero where they disagree in sign, otherwise no larger than either.
    #[inline]
    pub fn apply(self, own: f64, pair: f64) -> f64 {
        match self {
            Limiter::Minmod => {
                if own * pair <= 0.0 {
                    0.0
                } else if own.abs() < pair.abs() {
                    own
                } else {
                    pair
                }
            }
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
