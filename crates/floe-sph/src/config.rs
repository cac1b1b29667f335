//! The fluid's settings, in one validated place.

/// Smoothing kernel (thesis §3.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KernelKind {
    /// Wendland C2, eq. 3.20 (default).
    Wendland,
    /// Cubic B-spline, eq. 3.19.
    CubicSpline,
}

/// Spatial order of the pair states (METHOD-NOTES §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// Particle states used as they are (very dissipative).
    First,
    /// MUSCL reconstruction to the pair midpoint with a slope limiter (default).
    Second,
}

/// Slope limiter of the MUSCL reconstruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limiter {
    /// minmod: the most dissipative TVD limiter (default).
    Minmod,
    /// van Leer's harmonic limiter.
    VanLeer,
}

/// How particle gradients are computed (METHOD-NOTES §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GradientKind {
    /// Difference form multiplied by the renormalisation matrix `L_a`: exact for linear fields
    /// (default).
    Renormalised,
    /// Plain difference form `Σ_b ω_b (f_b − f_a) ∇_a W_ab`.
    Plain,
}

/// Solver of the pair and wall Riemann problems (METHOD-NOTES §3, §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RiemannKind {
    /// Linearised acoustic (VFRoe) solver (default).
    Linearised,
    /// Exact iterative solver for the Tait equation of state (Toro 1999).
    Exact,
}

/// How walls and body surfaces act on the fluid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallTreatment {
    /// Semi-analytical walls consistent at zeroth and first order (default): each particle's
    /// fluid fraction γ_a = 1 − Σ_k μ_ak and wall gradients G_ak are integrated over the elements
    /// (Ferrand et al. 2013, METHOD-NOTES §11) as in [`WallTreatment::Fraction`]; in addition, a
    /// particle with walls but no free surface in its support takes its pressure force in
    /// difference form renormalised by `M_a⁻¹` and scaled to the bulk lattice moment,
    /// `−ω_a λ M_a⁻¹ Σ_b ω_b 2 (P*_ab − P_a) ∇_a W_ab`, which is exact (to the bulk's factor λ)
    /// for linear pressure fields next to walls, in corners and along side walls, and its walls
    /// add only the part of their star pressure that departs from the particle's extrapolated
    /// state (the partial Riemann response and the contact pressure). The walls are charged with
    /// exactly minus the non-gravity force the fluid receives near them, so fluid plus walls
    /// conserve momentum to round-off.
    Consistent,
    /// Semi-analytical walls with the fluid fraction only: momentum and volume right-hand sides
    /// divided by max(γ_a, floor), with G_ak in place of `s_k W_ak n_k` (the default before the
    /// renormalised pressure force; zeroth-order mismatch and a curved discrete equilibrium
    /// near walls remain).
    Fraction,
    /// The scheme of METHOD-NOTES §5–6 as written: exactly conservative pair and wall terms,
    /// but a zeroth-order kernel mismatch next to walls that keeps still water moving.
    Conservative,
}

/// Where a body's hydraulic torque comes from (its force is always `−Σ_k L_k`, the exact
/// momentum exchange with the fluid through its elements).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyTorque {
    /// The torque of the pressures the water reads at the body's elements (default; see
    /// floe-step's `element_pressure`): the consistent walls spread each particle's load over
    /// its elements in a way that does not follow the water, which cancelled the righting
    /// moment of a floating square.
    PressureReading,
    /// The torque of the elements' fluid loads, `Σ_k (x_k − x_c) × (−L_k)` (3.74, 4.9), which
    /// with the momentum exchange keeps the angular momentum the fluid and body trade exact.
    ElementLoads,
}

/// Transport velocity `u0` of a particle group (thesis §3.9).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Transport {
    /// `u0 = u`: particles move with the fluid (default).
    Lagrangian,
    /// `u0 = 0`: particles stay where they are.
    Eulerian,
}

/// Settings of the fluid scheme. Build it with [`FluidConfig::new`] and check it with
/// [`FluidConfig::validate`] before use.
#[derive(Clone, Debug, PartialEq)]
pub struct FluidConfig {
    /// Initial particle spacing Δx \[m\].
    pub dx: f64,
    /// Smoothing length over spacing, h/Δx (typically 1.2–1.5).
    pub h_factor: f64,
    /// Smoothing kernel.
    pub kernel: KernelKind,
    /// Reference density ρ0 [kg/m³].
    pub rho0: f64,
    /// Reference speed of sound c0 [m/s] (eq. 3.30: about 10× the largest flow speed).
    pub c0: f64,
    /// Tait exponent γ (eq. 3.28), 7 for water.
    pub gamma: f64,
    /// First or second order in space.
    pub order: Order,
    /// Slope limiter for second order.
    pub limiter: Limiter,
    /// Gradient operator used by the reconstruction.
    pub gradient: GradientKind,
    /// Riemann solver.
    pub riemann: RiemannKind,
    /// CFL number K of the acoustic time-step condition (METHOD-NOTES §7).
    pub cfl: f64,
    /// Fraction of the way from a particle to a wall element its state is reconstructed to
    /// for the wall Riemann problem at second order. METHOD-NOTES §6 says 1 (to the element);
    /// the default is ½, as §11's second prototype found: extrapolating the full way over up to
    /// 2h in a run-up jet gave tension at the wall that drew particles through it (2D dam break,
    /// H/20, K = 0.3 and 0.5: 1.5e-3 m ≈ 6% Δx outside with 1, none with ½ or 0).
    pub wall_reconstruction: f64,
    /// Coefficient α of the near-wall contact pressure `α ρ0 c0² max(0, 1 − d/(0.2h))²` added
    /// to the wall star pressure when a particle comes within d < 0.2h of an element's plane
    /// (METHOD-NOTES §11, second prototype, item 3). It never acts in still water (d ≥ Δx/2)
    /// and stops near misses in impacts and splashes; 0 switches it off. Default 0.1 (§11 had
    /// 0.02): the consistent walls' renormalised particles no longer feel the zeroth-order
    /// mismatch that also pushed them off walls; in the 3D dam break (H/10, second order) one
    /// particle ran 6% Δx through a side wall late in the sloshing at 0.02 (K = 0.5) and
    /// 1.4% Δx at 0.05 (K = 0.3, slow particles renormalised next to a splash); none at 0.1.
    pub wall_contact: f64,
    /// Coefficient α of near-wall shifting (consistent walls only; see
    /// `FluidSolver::wall_shift`): a particle left with a hole between it and a wall (the
    /// first row under a body that entered the water) is carried towards the wall at up to
    /// α c0 h |∇C| (C the particle plus wall kernel fraction) until its kernel sum matches the
    /// walls' fluid fraction; zero on the lattice next to walls. 0 switches it off. Default
    /// 0.1: the dropped squares of the falling-solids case (Δx = a/10) keep 0.458 (500 kg/m³,
    /// over 5.5–6 s) and 0.946 (1000 kg/m³, 2.5–3 s) of their area under water, against 0.39
    /// and 0.88 without (Archimedes: 0.5 and 1).
    pub wall_shift: f64,
    /// Coefficient F of hole filling, the second part of near-wall shifting (consistent walls
    /// only; see `FluidSolver::fill_holes`): the neighbours of a particle with a hole towards
    /// its walls are carried into it at up to F c0 h |∇s| (s the hole gate); zero on the lattice
    /// next to walls. 0 (the default) switches it off. With F = 0.15 the dropped 500 kg/m³
    /// square of the falling-solids case (Δx = a/10) keeps 0.491 of its area under water over
    /// 5.5–6 s (Archimedes: 0.5; `wall_shift` alone leaves 0.458; 0.497 since the partial
    /// renormalisation of ill-conditioned particles), but with the element loads' torque
    /// ([`BodyTorque::ElementLoads`]) it then stopped short of its 45° (39.2–40.5° at 6 s), and
    /// with the pressure-read torque one run gave 44.9° but 0.484 under water (README, "Not yet
    /// right"): not yet the default.
    pub wall_fill: f64,
    /// Wall treatment.
    pub walls: WallTreatment,
    /// Where the hydraulic torque on a body comes from.
    pub body_torque: BodyTorque,
    /// Smallest fluid fraction the consistent treatment divides by (METHOD-NOTES §11: 0.6;
    /// without it dividing by γ doubles the wall stiffness and particles crossed at K = 1).
    pub gamma_floor: f64,
}

impl FluidConfig {
    /// Defaults of METHOD-NOTES for a spacing `dx` and a speed of sound `c0`: Wendland,
    /// h = 1.3 Δx, water (ρ0 = 1000, γ = 7), MUSCL with minmod and the renormalised gradient,
    /// linearised Riemann solver, K = 0.5.
    pub fn new(dx: f64, c0: f64) -> Self {
        Self {
            dx,
            h_factor: 1.3,
            kernel: KernelKind::Wendland,
            rho0: 1000.0,
            c0,
            gamma: 7.0,
            order: Order::Second,
            limiter: Limiter::Minmod,
            gradient: GradientKind::Renormalised,
            riemann: RiemannKind::Linearised,
            cfl: 0.5,
            wall_reconstruction: 0.5,
            wall_contact: 0.1,
            wall_shift: 0.1,
            wall_fill: 0.0,
            walls: WallTreatment::Consistent,
            body_torque: BodyTorque::PressureReading,
            gamma_floor: 0.6,
        }
    }

    /// Smoothing length h \[m\].
    pub fn h(&self) -> f64 {
        self.h_factor * self.dx
    }

    /// Checks every setting; the error names the bad one and its value.
    pub fn validate(&self) -> Result<(), String> {
        fn positive(name: &str, v: f64) -> Result<(), String> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be a positive finite number, got {v}"))
            }
        }
        positive("dx", self.dx)?;
        positive("c0", self.c0)?;
        positive("rho0", self.rho0)?;
        positive("cfl", self.cfl)?;
        if !(self.h_factor.is_finite() && self.h_factor >= 0.5 && self.h_factor <= 4.0) {
            return Err(format!("h_factor must lie in [0.5, 4], got {}", self.h_factor));
        }
        if !(self.gamma.is_finite() && self.gamma >= 1.0) {
            return Err(format!("gamma must be >= 1, got {}", self.gamma));
        }
        if !(0.0..=1.0).contains(&self.wall_reconstruction) {
            return Err(format!("wall_reconstruction must lie in [0, 1], got {}", self.wall_reconstruction));
        }
        if !(self.wall_contact.is_finite() && self.wall_contact >= 0.0) {
            return Err(format!("wall_contact must be >= 0, got {}", self.wall_contact));
        }
        if !(self.wall_shift.is_finite() && self.wall_shift >= 0.0) {
            return Err(format!("wall_shift must be >= 0, got {}", self.wall_shift));
        }
        if !(self.wall_fill.is_finite() && self.wall_fill >= 0.0) {
            return Err(format!("wall_fill must be >= 0, got {}", self.wall_fill));
        }
        if !(self.gamma_floor > 0.0 && self.gamma_floor <= 1.0) {
            return Err(format!("gamma_floor must lie in (0, 1], got {}", self.gamma_floor));
        }
        if self.cfl > 2.0 {
            return Err(format!("cfl must be <= 2 (explicit scheme), got {}", self.cfl));
        }
        Ok(())
    }
}
