//! The right-hand side of the SPH-ALE equations (thesis 3.70 in the sign convention of
//! METHOD-NOTES §5), evaluated in parallel with one gather loop per particle.

use super::elements::Elements;
use super::fluxes::FluxContext;
use super::gradient::Gradients;
use super::kernel::Kernel;
use super::math::Vector;
use super::neighbours::NeighbourList;
use super::particles::{Derivatives, Particles};
use super::primitives::Primitives;
use crate::config::{FluidConfig, Order};
use crate::eos::Tait;
use rayon::prelude::*;

/// Per-stage quantities the time step needs (METHOD-NOTES §7).
#[derive(Clone, Copy, Debug, Default)]
pub struct RhsSummary {
    /// max_a (c_a + |u_a − u0_a|) and the particle index where it is reached.
    pub max_signal_speed: (f64, usize),
    /// max_a |d(mu)_a/dt| / m_a (gravity included) and the particle index.
    pub max_acceleration: (f64, usize),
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
}

fn max_with_index(values: impl IndexedParallelIterator<Item = f64>) -> (f64, usize) {
    values
        .enumerate()
        .map(|(i, v)| (v, i))
        .reduce(|| (f64::NEG_INFINITY, usize::MAX), |a, b| if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) { b } else { a })
}

impl FluidSolver {
    /// A solver for `config` (validate it first) under `gravity`.
    pub fn new(config: FluidConfig, gravity: Vector) -> Self {
        let kernel = Kernel::new(config.kernel, config.h());
        let eos = Tait::new(config.rho0, config.c0, config.gamma);
        Self { config, kernel, eos, gravity, prims: Primitives::default(), grads: Gradients::default() }
    }

    /// Primitive variables and (at second order) gradients of `particles`; must precede
    /// [`FluidSolver::rhs`] and [`FluidSolver::element_pressures`] for the same state.
    pub fn prepare(&mut self, particles: &Particles, pairs: &NeighbourList) {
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

    /// Writes dx/dt, dω/dt, dm/dt and d(mu)/dt of every particle into `out`:
    ///
    /// `dω_a/dt = ω_a [Σ_b ω_b (u0_b − u0_a)·∇_a W_ab − Σ_k s_k (u_k − u0_a)·n_k W_ak]`,
    /// `dm_a/dt = −ω_a Σ_b ω_b 2 ρ* (u* − u0_ab)·∇_a W_ab`,
    /// `d(mu)_a/dt = −ω_a Σ_b ω_b 2 [ρ* u* ((u* − u0_ab)·∇_a W_ab) + P* ∇_a W_ab]
    ///               + ω_a Σ_k s_k 2 P*_ak W_ak n_k + m_a g`.
    ///
    /// Each pair flux is computed with the lower index as the left state, so the two particles
    /// of a pair receive bit-for-bit opposite fluxes: mass and momentum are conserved to
    /// round-off, and the result does not depend on the number of threads.
    pub fn rhs(
        &self,
        particles: &Particles,
        elements: &Elements,
        pairs: &NeighbourList,
        wall_pairs: &NeighbourList,
        out: &mut Derivatives,
    ) -> RhsSummary {
        profile_scope!("rhs");
        let n = particles.len();
        out.position.resize(n, Vector::zeros());
        out.volume.resize(n, 0.0);
        out.mass.resize(n, 0.0);
        out.momentum.resize(n, Vector::zeros());
        let ctx = self.context(particles);
        let kernel = &self.kernel;
        let prims = &self.prims;
        let g = self.gravity;
        out.position
            .par_iter_mut()
            .zip(out.volume.par_iter_mut())
            .zip(out.mass.par_iter_mut().zip(out.momentum.par_iter_mut()))
            .enumerate()
            .with_min_len(128)
            .for_each(|(a, ((dx, dvol), (dm, dmom)))| {
                let xa = particles.position[a];
                let u0a = prims.transport[a];
                let mut mass = 0.0;
                let mut momentum = Vector::zeros();
                let mut div = 0.0;
                for &b in pairs.of(a) {
                    let b = b as usize;
                    let (i, j, sign) = if a < b { (a, b, 1.0) } else { (b, a, -1.0) };
                    if let Some(flux) = ctx.pair(i, j) {
                        mass += sign * flux.mass;
                        momentum += flux.momentum * sign;
                        // ∇_a W_ab is ∇_i W_ij when a = i and its opposite when a = j.
                        div += sign * particles.volume[b] * (prims.transport[b] - u0a).dot(&flux.grad);
                    }
                }
                for &k in wall_pairs.of(a) {
                    let k = k as usize;
                    let w = kernel.value((xa - elements.position[k]).norm());
                    if w == 0.0 {
                        continue;
                    }
                    let p_star = ctx.wall_star_pressure(a, k, elements);
                    let s = elements.size[k];
                    let nk = elements.normal[k];
                    momentum += nk * (2.0 * particles.volume[a] * s * p_star * w);
                    div -= s * (elements.velocity[k] - u0a).dot(&nk) * w;
                }
                *dx = u0a;
                *dvol = particles.volume[a] * div;
                *dm = mass;
                *dmom = momentum + g * particles.mass[a];
            });
        let max_signal_speed = max_with_index(
            prims.sound_speed.par_iter().zip(prims.velocity.par_iter().zip(prims.transport.par_iter())).map(|(c, (u, u0))| c + (u - u0).norm()),
        );
        let max_acceleration =
            max_with_index(out.momentum.par_iter().zip(particles.mass.par_iter()).map(|(f, m)| f.norm() / m));
        RhsSummary { max_signal_speed, max_acceleration }
    }

    /// Pressure on every element, `P_k = Σ_a ω_a 2 P*_ak W_ak` (3.73), with `element_pairs`
    /// listing the particles within 2h of each element.
    pub fn element_pressures(&self, particles: &Particles, elements: &Elements, element_pairs: &NeighbourList) -> Vec<f64> {
        let ctx = self.context(particles);
        (0..elements.len())
            .into_par_iter()
            .map(|k| {
                element_pairs
                    .of(k)
                    .iter()
                    .map(|&a| {
                        let a = a as usize;
                        let w = self.kernel.value((particles.position[a] - elements.position[k]).norm());
                        if w == 0.0 {
                            0.0
                        } else {
                            2.0 * particles.volume[a] * ctx.wall_star_pressure(a, k, elements) * w
                        }
                    })
                    .sum()
            })
            .collect()
    }
}
