//! Contact materials and the parameters of a pair of them (METHOD-NOTES §9–10).

/// Which contact model acts between two bodies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactModel {
    /// Instantaneous impulses at the end of a step (4.16–4.29), any shapes.
    Hard,
    /// Linear spring–dashpot with Coulomb friction and tangential history (4.30–4.47), for
    /// spheres, 2D discs and dilated discs against anything.
    Soft,
}

/// The contact properties of one material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Coefficient of restitution ε ∈ [0, 1].
    pub restitution: f64,
    /// Coulomb friction coefficient μ_f ≥ 0.
    pub friction: f64,
    /// Normal stiffness k_n > 0, N/m (N/m per metre of span in 2D); soft model only.
    pub stiffness: f64,
    /// The model this material asks for; a pair is soft when both of its materials are.
    pub model: ContactModel,
    /// Rolling friction coefficient μ_r ≥ 0 (soft model only): a torque μ_r R* |F_n| against
    /// the relative rolling of two bodies, R* = R_a R_b / (R_a + R_b). Not in the thesis; zero
    /// (the default) leaves balls free to roll.
    pub rolling_friction: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self { restitution: 0.5, friction: 0.0, stiffness: 1e5, model: ContactModel::Hard, rolling_friction: 0.0 }
    }
}

impl Material {
    /// Checks the ranges; the message names the bad value.
    pub fn validate(&self) -> Result<(), String> {
        if !(0.0..=1.0).contains(&self.restitution) {
            return Err(format!("restitution must lie in [0, 1], got {}", self.restitution));
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(format!("friction must be non-negative and finite, got {}", self.friction));
        }
        if !(self.stiffness.is_finite() && self.stiffness > 0.0) {
            return Err(format!("stiffness must be positive and finite, got {}", self.stiffness));
        }
        if !(self.rolling_friction.is_finite() && self.rolling_friction >= 0.0) {
            return Err(format!("rolling_friction must be non-negative and finite, got {}", self.rolling_friction));
        }
        if self.model == ContactModel::Soft && self.restitution == 0.0 {
            return Err("restitution 0 is not possible with soft contacts (infinite damping, 4.44)".into());
        }
        Ok(())
    }
}

/// Parameters of a pair of materials: restitution and friction are the means of the two,
/// stiffness their harmonic mean (so equal materials keep their own values), unless the pair
/// has values of its own.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairMaterial {
    /// ε of the pair.
    pub restitution: f64,
    /// μ_f of the pair.
    pub friction: f64,
    /// k_n of the pair.
    pub stiffness: f64,
    /// Soft when both materials are soft.
    pub model: ContactModel,
    /// μ_r of the pair.
    pub rolling_friction: f64,
}

/// The materials of a scene and the pairs given explicitly.
#[derive(Clone, Debug, Default)]
pub struct MaterialTable {
    materials: Vec<Material>,
    pairs: Vec<((usize, usize), PairMaterial)>,
}

impl MaterialTable {
    /// Adds a material; returns its index.
    pub fn add(&mut self, material: Material) -> Result<usize, String> {
        material.validate()?;
        self.materials.push(material);
        Ok(self.materials.len() - 1)
    }

    /// Sets the parameters of the pair `(a, b)` explicitly.
    pub fn set_pair(&mut self, a: usize, b: usize, pair: PairMaterial) -> Result<(), String> {
        for m in [a, b] {
            if m >= self.materials.len() {
                return Err(format!("material {m} does not exist ({} defined)", self.materials.len()));
            }
        }
        Material {
            restitution: pair.restitution,
            friction: pair.friction,
            stiffness: pair.stiffness,
            model: pair.model,
            rolling_friction: pair.rolling_friction,
        }
        .validate()?;
        let key = (a.min(b), a.max(b));
        self.pairs.retain(|(k, _)| *k != key);
        self.pairs.push((key, pair));
        Ok(())
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.materials.len()
    }

    /// Whether no material is defined.
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// Material `m`.
    pub fn get(&self, m: usize) -> Option<&Material> {
        self.materials.get(m)
    }

    /// The parameters between materials `a` and `b`.
    pub fn pair(&self, a: usize, b: usize) -> PairMaterial {
        let key = (a.min(b), a.max(b));
        if let Some((_, p)) = self.pairs.iter().find(|(k, _)| *k == key) {
            return *p;
        }
        let (ma, mb) = (self.materials[a], self.materials[b]);
        PairMaterial {
            restitution: 0.5 * (ma.restitution + mb.restitution),
            friction: 0.5 * (ma.friction + mb.friction),
            stiffness: 2.0 * ma.stiffness * mb.stiffness / (ma.stiffness + mb.stiffness),
            rolling_friction: 0.5 * (ma.rolling_friction + mb.rolling_friction),
            model: if ma.model == ContactModel::Soft && mb.model == ContactModel::Soft {
                ContactModel::Soft
            } else {
                ContactModel::Hard
            },
        }
    }

    /// Whether any pair of materials is soft.
    pub fn any_soft(&self) -> bool {
        self.materials.iter().any(|m| m.model == ContactModel::Soft)
            || self.pairs.iter().any(|(_, p)| p.model == ContactModel::Soft)
    }
}

/// Spring–dashpot coefficients of a soft pair (4.44–4.46).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringDashpot {
    /// k_n, N/m.
    pub k_n: f64,
    /// η_n = −2 ln ε √(m_eff k_n) / √(π² + ln² ε) (4.44), N·s/m.
    pub eta_n: f64,
    /// k_t = 2/7 k_n.
    pub k_t: f64,
    /// η_t = −2 ln ε √(m'_eff k_t) / √(π² + ln² ε) (4.46).
    pub eta_t: f64,
    /// μ_f.
    pub friction: f64,
    /// μ_r.
    pub rolling_friction: f64,
}

impl SpringDashpot {
    /// Coefficients for `pair` between bodies of effective mass `m_eff` (4.38) and tangential
    /// effective mass `m_eff_t` (2/7 m_eff for free spheres, m/3 for discs, m with rotation
    /// locked: METHOD-NOTES §10).
    pub fn new(pair: &PairMaterial, m_eff: f64, m_eff_t: f64) -> Self {
        let ln_e = pair.restitution.ln();
        let root = (std::f64::consts::PI.powi(2) + ln_e * ln_e).sqrt();
        let k_t = 2.0 / 7.0 * pair.stiffness;
        Self {
            k_n: pair.stiffness,
            eta_n: -2.0 * ln_e * (m_eff * pair.stiffness).sqrt() / root,
            k_t,
            eta_t: -2.0 * ln_e * (m_eff_t * k_t).sqrt() / root,
            friction: pair.friction,
            rolling_friction: pair.rolling_friction,
        }
    }
}

/// Contact time t_c = √((π² + ln² ε) / (k_n / m_eff)) (4.45), s.
pub fn contact_time(restitution: f64, stiffness: f64, m_eff: f64) -> f64 {
    let ln_e = restitution.ln();
    ((std::f64::consts::PI.powi(2) + ln_e * ln_e) / (stiffness / m_eff)).sqrt()
}
