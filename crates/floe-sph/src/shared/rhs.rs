//! The right-hand side of the SPH-ALE equations (thesis 3.70 in the sign convention of
//! METHOD-NOTES §5), evaluated in parallel with one gather loop per particle, and the loads
//! the fluid puts on every boundary element.

use super::elements::Elements;
use super::fluxes::FluxContext;
use super::gradient::Gradients;
use super::kernel::Kernel;
use super::math::Vector;
use super::neighbours::{split_by_offsets, NeighbourList, PairNumbering};
use super::particles::{Derivatives, Particles};
use super::primitives::Primitives;
use super::wall_fraction::{wall_gradient, wall_terms};
use crate::config::{FluidConfig, Order, WallTreatment};
use crate::eos::Tait;
use rayon::prelude::*;

/// Per-stage quantities the time step needs (METHOD-NOTES §7).
#[derive(Clone, Copy, Debug, Default)]
pub struct RhsSummary {
    /// max_a (c_a + |u_a − u0_a|) and the particle index where it is reached.
    pub max_signal_speed: (f64, usize),
    /// max_a |d(mu)_a/dt| / m_a (gravity included) and the particle index; +∞ when some
    /// particle's rate is not finite.
    pub max_acceleration: (f64, usize),
    /// Pairs closer than 2h whose flux was computed (each counted once).
    pub interacting_pairs: usize,
}

/// The fluid scheme with its settings and its per-stage work arrays.
#[derive(Clone, Debug)]
pub struct FluidSolver {
    /// Validated settings.
    pub config: FluidConfig,
    /// Kernel of smoothing length h = h_factor Δx.
    pub kernel: Kernel,
    /// Tait equation of state.
    pub eos: Tait,
    /// Gravity g [m/s²].
    pub gravity: Vector,
    /// Primitive variables of the last prepared state.
    pub prims: Primitives,
    /// Gradients of the last prepared state.
    pub grads: Gradients,
    /// Fluid fraction γ_a of every particle's kernel support (1 with the conservative walls).
    pub gamma: Vec<f64>,
    /// Σ_b of the pair momentum fluxes of every particle in the last right-hand side.
    pair_force: Vec<Vector>,
    /// Σ_k |G_ak| of every particle in the last right-hand side.
    wall_weight: Vec<f64>,
    /// Per pair (numbered by [`PairNumbering`]): mass flux, momentum flux and
    /// `(u0_b − u0_a)·∇_a W_ab` of the pair (a < b), computed once and read by both particles.
    pair_mass: Vec<f64>,
    pair_momentum: Vec<Vector>,
    pair_divergence: Vec<f64>,
    /// Wall factor (G_ak or s_k W_ak n_k) of every (particle, element) slot of the wall list,
    /// from [`FluidSolver::prepare`].
    wall_factors: Vec<Vector>,
}

/// Offsets 0, 1, …, n: one slot per item (to split per-particle arrays like the lists).
fn unit_offsets(n: usize) -> Vec<u32> {
    (0..=n as u32).collect()
}

/// Largest value and its index; NaN counts as +∞ so that a non-finite rate is never hidden.
fn max_with_index(values: impl IndexedParallelIterator<Item = f64>) -> (f64, usize) {
    values
        .enumerate()
        .map(|(i, v)| (if v.is_nan() { f64::INFINITY } else { v }, i))
        .reduce(|| (f64::NEG_INFINITY, usize::MAX), |a, b| if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) { b } else { a })
}

impl FluidSolver {
    /// A solver for `config` (validate it first) under `gravity`.
    pub fn new(config: FluidConfig, gravity: Vector) -> Self {
        let kernel = Kernel::new(config.kernel, config.h());
        let eos = Tait::new(config.rho0, config.c0, config.gamma);
        Self {
            config,
            kernel,
            eos,
            gravity,
            prims: Primitives::default(),
            grads: Gradients::default(),
            gamma: Vec::new(),
            pair_force: Vec::new(),
            wall_weight: Vec::new(),
            pair_mass: Vec::new(),
            pair_momentum: Vec::new(),
            pair_divergence: Vec::new(),
            wall_factors: Vec::new(),
        }
    }

    /// Primitive variables, (at second order) gradients and (consistent walls) fluid fractions
    /// of `particles`; must precede [`FluidSolver::rhs`] for the same state.
    pub fn prepare(&mut self, particles: &Particles, pairs: &NeighbourList, elements: &Elements, wall_pairs: &NeighbourList) {
        profile_scope!("prepare");
        self.prims.compute(particles, &self.eos);
        if self.config.order == Order::Second {
            self.grads.compute(
                self.config.gradient,
                &self.kernel,
                &particles.position,
                &particles.volume,
                &self.prims.density,
                &self.prims.velocity,
                pairs,
            );
        }
        let mut gamma = std::mem::take(&mut self.gamma);
        gamma.resize(particles.len(), 1.0);
        let mut factors = std::mem::take(&mut self.wall_factors);
        factors.resize(wall_pairs.total(), Vector::zeros());
        {
            let this = &*self;
            let consistent = this.config.walls == WallTreatment::Consistent;
            split_by_offsets(&mut factors, wall_pairs.offsets())
                .into_par_iter()
                .zip(split_by_offsets(&mut gamma, &unit_offsets(particles.len())))
                .for_each(|((start, end, factor), (_, _, gamma))| {
                    let mut k = 0;
                    for a in start..end {
                        let xa = particles.position[a];
                        let mut cut = 0.0;
                        for &e in wall_pairs.of(a) {
                            let e = e as usize;
                            if consistent {
                                let n = elements.facing_normal(e, &xa);
                                let (p, s) = (&elements.position[e], elements.size[e]);
                                let n = &n;
                                let (mu, grad) = wall_terms(&this.kernel, &xa, p, n, s);
                                cut += mu;
                                factor[k] = grad;
                            } else {
                                factor[k] = this.wall_factor(&xa, e, elements);
                            }
                            k += 1;
                        }
                        gamma[a - start] = 1.0 - cut;
                    }
                });
        }
        self.wall_factors = factors;
        self.gamma = gamma;
    }

    fn context<'a>(&'a self, particles: &'a Particles) -> FluxContext<'a> {
        FluxContext {
            particles,
            prims: &self.prims,
            grads: &self.grads,
            kernel: &self.kernel,
            eos: &self.eos,
            order: self.config.order,
            limiter: self.config.limiter,
            riemann: self.config.riemann,
            wall_reconstruction: self.config.wall_reconstruction,
            wall_contact_scale: self.config.wall_contact * self.config.rho0 * self.config.c0 * self.config.c0,
            wall_contact_range: 0.2 * self.kernel.h,
        }
    }

    /// The geometric wall factor of particle a and element k: `G_ak` (consistent walls) or
    /// `s_k W_ak n_k` (conservative walls, eq. 3.70).
    #[inline]
    fn wall_factor(&self, xa: &Vector, k: usize, elements: &Elements) -> Vector {
        let n = elements.facing_normal(k, xa);
        let (p, n, s) = (&elements.position[k], &n, elements.size[k]);
        match self.config.walls {
            WallTreatment::Consistent => wall_gradient(&self.kernel, xa, p, n, s),
            WallTreatment::Conservative => n * (s * self.kernel.value((xa - p).norm())),
        }
    }

    /// `1/γ̂_a` with `γ̂_a = min(max(γ_a, floor), 1)` (1 for the conservative walls; γ can exceed 1
    /// for a particle behind a one-sided element, which must not weaken its pressure terms).
    #[inline]
    fn inverse_fraction(&self, a: usize) -> f64 {
        1.0 / self.gamma[a].max(self.config.gamma_floor).min(1.0)
    }

    /// Writes dx/dt, dω/dt, dm/dt and d(mu)/dt of every particle into `out`:
    ///
    /// `dω_a/dt = ω_a/γ̂_a [Σ_b ω_b (u0_b − u0_a)·∇_a W_ab − Σ_k (u_k − u0_a)·G_ak]`,
    /// `dm_a/dt = −ω_a Σ_b ω_b 2 ρ* (u* − u0_ab)·∇_a W_ab`,
    /// `d(mu)_a/dt = 1/γ̂_a [−ω_a Σ_b ω_b 2 (ρ* u* ((u* − u0_ab)·∇_a W_ab) + P* ∇_a W_ab)
    ///               + ω_a Σ_k 2 P*_ak G_ak] + m_a g`,
    ///
    /// with `G_ak = s_k W_ak n_k` and γ̂ = 1 for the conservative walls (eq. 3.70 exactly).
    /// Each pair flux is computed once, with the lower index as the left state, and added to
    /// one particle and subtracted from the other, so the two receive bit-for-bit opposite
    /// fluxes: away from walls mass and momentum are conserved to round-off, and the result
    /// does not depend on the number of threads. `numbering` must belong to `pairs`.
    pub fn rhs(
        &mut self,
        particles: &Particles,
        elements: &Elements,
        pairs: &NeighbourList,
        numbering: &PairNumbering,
        wall_pairs: &NeighbourList,
        out: &mut Derivatives,
    ) -> RhsSummary {
        profile_scope!("rhs");
        let n = particles.len();
        out.position.resize(n, Vector::zeros());
        out.volume.resize(n, 0.0);
        out.mass.resize(n, 0.0);
        out.momentum.resize(n, Vector::zeros());
        let mut pair_force = std::mem::take(&mut self.pair_force);
        let mut wall_weight = std::mem::take(&mut self.wall_weight);
        let mut pair_mass = std::mem::take(&mut self.pair_mass);
        let mut pair_momentum = std::mem::take(&mut self.pair_momentum);
        let mut pair_divergence = std::mem::take(&mut self.pair_divergence);
        pair_force.resize(n, Vector::zeros());
        wall_weight.resize(n, 0.0);
        let np = numbering.pairs();
        pair_mass.resize(np, 0.0);
        pair_momentum.resize(np, Vector::zeros());
        pair_divergence.resize(np, 0.0);
        let interacting: usize;
        {
            let this = &*self;
            let ctx = this.context(particles);
            let prims = &this.prims;
            // Pass 1: the flux of every pair (a, b > a), once.
            let offsets = &numbering.first_pair;
            interacting = split_by_offsets(&mut pair_mass, offsets)
                .into_par_iter()
                .zip(split_by_offsets(&mut pair_momentum, offsets))
                .zip(split_by_offsets(&mut pair_divergence, offsets))
                .map(|(((start, end, mass), (_, _, momentum)), (_, _, divergence))| {
                    let mut k = 0;
                    let mut count = 0;
                    for a in start..end {
                        let upper = &pairs.of(a)[numbering.first_upper[a] as usize..];
                        for &b in upper {
                            let b = b as usize;
                            match ctx.pair(a, b) {
                                Some(flux) => {
                                    count += 1;
                                    mass[k] = flux.mass;
                                    momentum[k] = flux.momentum;
                                    divergence[k] = (prims.transport[b] - prims.transport[a]).dot(&flux.grad);
                                }
                                None => {
                                    mass[k] = 0.0;
                                    momentum[k] = Vector::zeros();
                                    divergence[k] = 0.0;
                                }
                            }
                            k += 1;
                        }
                    }
                    count
                })
                .sum();
        }
        {
            let this = &*self;
            let ctx = this.context(particles);
            let prims = &this.prims;
            let g = this.gravity;
            let (pair_mass, pair_momentum, pair_divergence) = (&pair_mass, &pair_momentum, &pair_divergence);
            // Pass 2: every particle gathers its pairs (+ as the lower index, − as the upper)
            // and its walls.
            out.position
                .par_iter_mut()
                .zip(out.volume.par_iter_mut())
                .zip(out.mass.par_iter_mut().zip(out.momentum.par_iter_mut()))
                .zip(pair_force.par_iter_mut().zip(wall_weight.par_iter_mut()))
                .enumerate()
                .with_min_len(128)
                .for_each(|(a, (((dx, dvol), (dm, dmom)), (pf, ww)))| {
                    
                    let u0a = prims.transport[a];
                    let mut mass = 0.0;
                    let mut momentum = Vector::zeros();
                    let mut div = 0.0;
                    let base = pairs.start(a);
                    let first_upper = numbering.first_upper[a] as usize;
                    let first_pair = numbering.first_pair[a] as usize;
                    for (slot, &b) in pairs.of(a).iter().enumerate() {
                        let b = b as usize;
                        if slot < first_upper {
                            let q = numbering.lower_pair[base + slot] as usize;
                            mass -= pair_mass[q];
                            momentum -= pair_momentum[q];
                            div += particles.volume[b] * pair_divergence[q];
                        } else {
                            let q = first_pair + slot - first_upper;
                            mass += pair_mass[q];
                            momentum += pair_momentum[q];
                            div += particles.volume[b] * pair_divergence[q];
                        }
                    }
                    let mut wall_momentum = Vector::zeros();
                    let mut weight = 0.0;
                    let wall_base = wall_pairs.start(a);
                    for (slot, &k) in wall_pairs.of(a).iter().enumerate() {
                        let k = k as usize;
                        let factor = this.wall_factors[wall_base + slot];
                        let size = factor.norm();
                        if size == 0.0 {
                            continue;
                        }
                        weight += size;
                        let p_star = ctx.wall_star_pressure(a, k, elements);
                        wall_momentum += factor * (2.0 * particles.volume[a] * p_star);
                        div -= (elements.velocity[k] - u0a).dot(&factor);
                    }
                    let inv = this.inverse_fraction(a);
                    *dx = u0a;
                    *dvol = particles.volume[a] * div * inv;
                    *dm = mass;
                    *dmom = (momentum + wall_momentum) * inv + g * particles.mass[a];
                    *pf = momentum;
                    *ww = weight;
                });
        }
        self.pair_force = pair_force;
        self.wall_weight = wall_weight;
        self.pair_mass = pair_mass;
        self.pair_momentum = pair_momentum;
        self.pair_divergence = pair_divergence;
        let prims = &self.prims;
        let max_signal_speed = max_with_index(
            prims
                .sound_speed
                .par_iter()
                .zip(prims.velocity.par_iter().zip(prims.transport.par_iter()))
                .map(|(c, (u, u0))| c + (u - u0).norm()),
        );
        let max_acceleration =
            max_with_index(out.momentum.par_iter().zip(particles.mass.par_iter()).map(|(f, m)| f.norm() / m));
        RhsSummary { max_signal_speed, max_acceleration, interacting_pairs: interacting }
    }

    /// The momentum rate
    /// `L_k` each element gives the fluid, from the last [`FluidSolver::rhs`] of this state, so
    /// that `Σ_k L_k` equals the total non-gravity force on the fluid to round-off (the force
    /// on the wall is `−L_k`). Particle a contributes `(2 ω_a P*_ak G_ak)/γ̂_a` and, with the
    /// consistent walls, the part of its pair force that the division by γ̂_a adds,
    /// `(1/γ̂_a − 1) Σ_b F_ab`, shared among its elements in proportion to |G_ak|.
    /// `element_pairs` lists the particles within reach of each element.
    pub fn element_loads(&self, particles: &Particles, elements: &Elements, element_pairs: &NeighbourList) -> Vec<Vector> {
        let ctx = self.context(particles);
        (0..elements.len())
            .into_par_iter()
            .map(|k| {
                let mut load = Vector::zeros();
                for &a in element_pairs.of(k) {
                    let a = a as usize;
                    let xa = particles.position[a];
                    let factor = self.wall_factor(&xa, k, elements);
                    let size = factor.norm();
                    if size == 0.0 {
                        continue;
                    }
                    let inv = self.inverse_fraction(a);
                    let p_star = ctx.wall_star_pressure(a, k, elements);
                    load += factor * (2.0 * particles.volume[a] * p_star * inv);
                    if inv != 1.0 && self.wall_weight[a] > 0.0 {
                        load += self.pair_force[a] * ((inv - 1.0) * size / self.wall_weight[a]);
                    }
                }
                load
            })
            .collect()
    }
}
