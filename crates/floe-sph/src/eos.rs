//! Tait equation of state (thesis eq. 3.28, METHOD-NOTES §2).

/// `P = ρ0 c0²/γ ((ρ/ρ0)^γ − 1)`, `c = c0 (ρ/ρ0)^((γ−1)/2)`.
/// Integer exponents (γ = 7 for water) use `powi`, which is several times faster than `powf`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tait {
    /// Reference density ρ0.
    pub rho0: f64,
    /// Reference speed of sound c0.
    pub c0: f64,
    /// Exponent γ.
    pub gamma: f64,
    /// `B = ρ0 c0² / γ`.
    pub b: f64,
    inv_rho0: f64,
    gamma_int: Option<i32>,
}

impl Tait {
    /// The equation of state for reference density `rho0`, sound speed `c0` and exponent `gamma`.
    pub fn new(rho0: f64, c0: f64, gamma: f64) -> Self {
        let gamma_int = (gamma.fract() == 0.0 && gamma.abs() < 64.0 && (gamma as i32) % 2 == 1).then_some(gamma as i32);
        Self { rho0, c0, gamma, b: rho0 * c0 * c0 / gamma, inv_rho0: 1.0 / rho0, gamma_int }
    }

    /// `((ρ/ρ0)^γ, (ρ/ρ0)^((γ−1)/2))`, by multiplications for water's γ = 7.
    #[inline]
    fn powers(&self, rho: f64) -> (f64, f64) {
        let r = rho * self.inv_rho0;
        match self.gamma_int {
            Some(7) => {
                let r3 = r * r * r;
                (r3 * r3 * r, r3)
            }
            Some(g) => (r.powi(g), r.powi((g - 1) / 2)),
            None => (r.powf(self.gamma), r.powf(0.5 * (self.gamma - 1.0))),
        }
    }

    /// Pressure P(ρ), eq. 3.28.
    #[inline]
    pub fn pressure(&self, rho: f64) -> f64 {
        self.b * (self.powers(rho).0 - 1.0)
    }

    /// Speed of sound c(ρ) = c0 (ρ/ρ0)^((γ−1)/2).
    #[inline]
    pub fn sound_speed(&self, rho: f64) -> f64 {
        self.c0 * self.powers(rho).1
    }

    /// Pressure and speed of sound together (one evaluation of the powers).
    #[inline]
    pub fn pressure_and_sound_speed(&self, rho: f64) -> (f64, f64) {
        let (pg, pc) = self.powers(rho);
        (self.b * (pg - 1.0), self.c0 * pc)
    }

    /// Density ρ(P) near a known state (ρ_ref, with its P_ref and c_ref): the acoustic guess
    /// `ρ_ref + (P − P_ref)/c_ref²` refined by one Newton step on eq. 3.28. For the small jumps
    /// of a weakly compressible flow this equals [`Tait::density`] to round-off (the error is
    /// of fourth order in (P − P_ref)/(ρ c²)) at the cost of two `powi` instead of a `powf`.
    #[inline]
    pub fn density_near(&self, p: f64, rho_ref: f64, p_ref: f64, c_ref: f64) -> f64 {
        if self.gamma_int.is_none() {
            return self.density(p);
        }
        let guess = rho_ref + (p - p_ref) / (c_ref * c_ref);
        if guess.is_nan() || guess <= 0.0 {
            return self.density(p);
        }
        let (pg, c) = self.pressure_and_sound_speed(guess);
        guess - (pg - p) / (c * c)
    }

    /// Density ρ(P), the inverse of eq. 3.28. Pressures at or below the cavitation limit −B
    /// give a vanishing (but positive) density.
    #[inline]
    pub fn density(&self, p: f64) -> f64 {
        let x = (1.0 + p / self.b).max(1e-12);
        self.rho0 * x.powf(1.0 / self.gamma)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn density_inverts_pressure() {
        let e = Tait::new(1000.0, 30.0, 7.0);
        for rho in [990.0, 1000.0, 1003.0, 1020.0] {
            let p = e.pressure(rho);
            assert!((e.density(p) - rho).abs() < 1e-10 * rho);
            // Near-state inverse from a reference 0.1% away (a large pair jump).
            let r0 = rho * 1.001;
            let near = e.density_near(p, r0, e.pressure(r0), e.sound_speed(r0));
            assert!((near - rho).abs() < 1e-9 * rho, "{near} vs {rho}");
        }
    }
}
