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
        let gamma_int = (gamma.fract() == 0.0 && gamma.abs() < 64.0 && (gamma as i32) % 2 == 1)
            .then_some(gamma as i32);
        Self {
            rho0,
            c0,
            gamma,
            b: rho0 * c0 * c0 / gamma,
            inv_rho0: 1.0 / rho0,
            gamma_int,
        }
    }

    /// Pressure P(ρ), eq. 3.28.
    #[inline]
    pub fn pressure(&self, rho: f64) -> f64 {
        let r = rho * self.inv_rho0;
        let rg = match self.gamma_int {
            Some(g) => r.powi(g),
            None => r.powf(self.gamma),
        };
        self.b * (rg - 1.0)
    }

    /// Speed of sound c(ρ) = c0 (ρ/ρ0)^((γ−1)/2).
    #[inline]
    pub fn sound_speed(&self, rho: f64) -> f64 {
        let r = rho * self.inv_rho0;
        match self.gamma_int {
            Some(g) => self.c0 * r.powi((g - 1) / 2),
            None => self.c0 * r.powf(0.5 * (self.gamma - 1.0)),
        }
    }

    /// Density ρ(P), the inverse of eq. 3.28. Pressures at or below the cavitation limit −B
    /// give a vanishing (but positive) density.
    #[inline]
    pub fn density(&self, p: f64) -> f64 {
        let x = (1.0 + p / self.b).max(1e-12);
        self.rho0 * x.powf(1.0 / self.gamma)
    }
}
