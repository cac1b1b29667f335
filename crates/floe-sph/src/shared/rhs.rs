//! The right-hand side of the SPH-ALE equations (thesis 3.70 in the sign convention of
//! METHOD-NOTES §5), evaluated in parallel with one gather loop per particle, and the loads
//! the fluid puts on every boundary element.

use super::elements::Elements;
use super::fluxes::FluxContext;
use super::gradient::Gradients;
use super::kernel::Kernel;
use super::math::{Matrix, Vector};
use super::neighbours::{split_by_offsets, NeighbourList, PairNumbering};
use super::particles::{Derivatives, Particles};
use super::periodic::Periodicity;
use super::primitives::Primitives;
use super::wall_fraction::{wall_gradient, wall_terms};
use crate::config::{FluidConfig, Order, WallTreatment};
use crate::eos::Tait;
use rayon::prelude::*;

#[path = "renormalisation.rs"]
mod renormalisation;
#[path = "wall_shift.rs"]
mod wall_shift;

use renormalisation::weighted_pseudo_inverse;

/// Excess of the walls' fluid fraction γ_a over the particles' `Σ_b ω_b W_ab` (normalised by
/// its lattice value) from which a particle counts as next to a free surface and keeps the
/// conservative pressure force; the renormalised force is blended in over
/// [`FREE_SURFACE_BLEND`] below it. On a regular lattice a particle next to walls only has
/// gaps of −0.05 to 0 (row, edge and corner particles, 2D and 3D) and one in the first row
/// under a free surface +0.09 to +0.2.
const FREE_SURFACE_GAP: f64 = 0.06;
/// Neighbours closer than this many Δx pass their free-surface flag on (so a particle whose
/// nearest neighbour is a free-surface particle, as in a two-particle sheet running along a
/// wall, keeps the conservative force).
const NEAREST_NEIGHBOUR_REACH: f64 = 1.2;
/// Width of the blend below [`FREE_SURFACE_GAP`].
const FREE_SURFACE_BLEND: f64 = 0.04;
/// Speed relative to its walls, over c0, from which a particle takes on all of its nearest
/// neighbours' free-surface flag (a sheet running along a wall), blended in over the same
/// width above it from [`SLOW_NEIGHBOUR_SHARE`]. Still water moves at under 1e-3 c0, the
/// 10 m/s jet at 0.07 c0.
const FAST_ALONG_WALL: f64 = 0.01;
/// Share of its nearest neighbours' free-surface flag a slow particle takes. Measured on the
/// hydrostatic tank (largest speed over √(gH), 2D H/20 and H/40 for 10 s, 3D H/10 for 2 s):
/// 1 (the whole flag): 0.14%, 0.08%, 0.37% (3D at the vertical edges three rows under the
/// surface); 0.5: 0.034%, 0.017%, 0.22%; 0.25: 0.046%, 0.028%, 0.14%; 0: 0.08%, 0.05%, 0.07%
/// but in 2D the surface rises at the walls (0.13 Δx at H/20, 0.19 Δx at H/40 after 10 s).
const SLOW_NEIGHBOUR_SHARE: f64 = 0.25;

/// Elements whose normals are within this angle of each other count as one face when a
/// particle's approach direction to an element is averaged (a box's faces meet at 90°).
const SAME_FACE_ANGLE: f64 = std::f64::consts::FRAC_PI_4;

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

/// How the consistent walls see every particle in the last prepared state (diagnostics: which
/// particles take the renormalised pressure force, and why).
#[derive(Clone, Debug, Default)]
pub struct NearWallState {
    /// γ_a, the fluid fraction of the particle's support that its walls leave (1 away from
    /// walls; 1 for every particle with the conservative walls).
    pub fluid_fraction: Vec<f64>,
    /// `Σ_b ω_b W_ab` (the particle itself included) over its regular-lattice value: the
    /// particles' own estimate of the same fraction. Below γ_a by more than 0.06 the particle
    /// counts as next to a free surface (the renormalised force is blended out from 0.02).
    /// NaN where the scheme does not compute it (first order with the conservative walls).
    pub kernel_fraction: Vec<f64>,
    /// β_a, the weight of the renormalised pressure force (1: renormalised, 0: conservative;
    /// all 0 unless the walls are consistent; a particle with a nearly singular `M_a` is
    /// renormalised only along the directions it resolves).
    pub renormalised_weight: Vec<f64>,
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
    /// The domain's periods (none by default): pairs and particle–element terms are taken
    /// between nearest images.
    pub periodic: Periodicity,
    /// Primitive variables of the last prepared state.
    pub prims: Primitives,
    /// Gradients of the last prepared state.
    pub grads: Gradients,
    /// Fluid fraction γ_a of every particle's kernel support (1 with the conservative walls).
    pub gamma: Vec<f64>,
    /// Per particle, the part of its non-gravity momentum rate that is neither its
    /// antisymmetric pair fluxes nor its direct wall terms (the division by γ̂, the
    /// renormalisation) and not in the span of its wall normals (`wall_share`): charged to its
    /// walls in proportion to |G_ak|.
    wall_excess: Vec<Vector>,
    /// Per particle, `c_a` with `Σ_k G_ak (G_ak·c_a)` the part of its excess that lies in the
    /// span of its wall normals (the rest stays in `wall_excess`).
    wall_share: Vec<Vector>,
    /// Σ_k |G_ak| of every particle in the last right-hand side.
    wall_weight: Vec<f64>,
    /// Per pair (numbered by [`PairNumbering`]): mass flux, momentum flux and
    /// `(u0_b − u0_a)·∇_a W_ab` of the pair (a < b), computed once and read by both particles.
    pair_mass: Vec<f64>,
    pair_momentum: Vec<Vector>,
    pair_divergence: Vec<f64>,
    /// Per pair, `2 ω_a ω_b P*` (the pressure part of the momentum flux over `−∇_a W_ab`).
    pair_pressure: Vec<f64>,
    /// Wall factor (G_ak or s_k W_ak n_k) of every (particle, element) slot of the wall list,
    /// from [`FluidSolver::prepare`].
    wall_factors: Vec<Vector>,
    /// Bulk kernel sums of the regular lattice.
    lattice: LatticeSums,
    /// Weight of the renormalised pressure force of every particle (consistent walls).
    blend: Vec<f64>,
    /// (particle, pseudo-inverse, projector) of every particle renormalised along part of its
    /// directions, sorted by particle (see `renormalisation.rs`).
    partial: Vec<(usize, Matrix, Matrix)>,
    /// Per (particle, element) slot of the wall list, the direction (towards the wall) along
    /// which the particle's speed relative to the element is measured (see
    /// [`FluidSolver::smooth_approach`]).
    approach: Vec<Vector>,
}

/// Kernel sums over the regular lattice of spacing Δx, the bulk values the near-wall
/// corrections are scaled to.
#[derive(Clone, Copy, Debug)]
struct LatticeSums {
    /// `(1/DIM) tr Σ_b ω_b ∇_a W_ab ⊗ (x_b − x_a)`: the factor by which the bulk's
    /// conservative pressure force under-reads a linear gradient (0.974 in 2D, 0.979 in 3D at
    /// h = 1.3 Δx with Wendland).
    moment: f64,
    /// `Σ_b ω_b W_ab` with the particle itself (1.010 at h = 1.3 Δx).
    shepard: f64,
}

/// The [`LatticeSums`] of `kernel` on the square (cubic) lattice of spacing `dx`.
fn lattice_sums(kernel: &Kernel, dx: f64) -> LatticeSums {
    let reach = (kernel.support / dx).ceil() as i64;
    let volume = dx.powi(super::math::DIM as i32);
    let mut total = 0.0;
    let mut shepard = 0.0;
    let mut index = [-reach; super::math::DIM];
    loop {
        let mut d = Vector::zeros();
        for i in 0..super::math::DIM {
            d[i] = index[i] as f64 * dx;
        }
        let r = d.norm();
        if r < kernel.support {
            shepard += kernel.value(r) * volume;
            if r > 0.0 {
                total += kernel.gradient(&(-d)).dot(&d) * volume;
            }
        }
        let mut axis = 0;
        loop {
            if axis == super::math::DIM {
                return LatticeSums { moment: total / super::math::DIM as f64, shepard };
            }
            index[axis] += 1;
            if index[axis] <= reach {
                break;
            }
            index[axis] = -reach;
            axis += 1;
        }
    }
}

/// Splits a particle's wall excess `e` into `c` with `A c` its part in the span of the wall
/// normals, `A = Σ_k G_ak ⊗ G_ak`, and the rest `e − A c`: element k then takes `G_ak (G_ak·c)`,
/// a load along its own normal, so a particle next to a floor and a side wall puts its weight
/// on the floor and only its horizontal excess on the side wall. (Pseudo-inverse of A by its
/// eigenvectors, ignoring directions with eigenvalues under 1e-9 of the largest.)
fn split_along_normals(normals: &Matrix, excess: &Vector) -> (Vector, Vector) {
    if excess.norm_squared() == 0.0 || normals.norm_squared() == 0.0 {
        return (Vector::zeros(), *excess);
    }
    let (inverse, _) =
        weighted_pseudo_inverse(normals, |value, largest| if value > 1e-9 * largest { 1.0 } else { 0.0 });
    let c = inverse * excess;
    (c, excess - normals * c)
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
        let lattice = lattice_sums(&kernel, config.dx);
        Self {
            lattice,
            blend: Vec::new(),
            partial: Vec::new(),
            approach: Vec::new(),
            config,
            kernel,
            eos,
            gravity,
            periodic: Periodicity::none(),
            prims: Primitives::default(),
            grads: Gradients::default(),
            gamma: Vec::new(),
            wall_excess: Vec::new(),
            wall_share: Vec::new(),
            wall_weight: Vec::new(),
            pair_mass: Vec::new(),
            pair_momentum: Vec::new(),
            pair_divergence: Vec::new(),
            pair_pressure: Vec::new(),
            wall_factors: Vec::new(),
        }
    }

    /// Primitive variables, (at second order) gradients and (consistent walls) fluid fractions
    /// of `particles`; must precede [`FluidSolver::rhs`] for the same state.
    pub fn prepare(
        &mut self,
        particles: &Particles,
        pairs: &NeighbourList,
        elements: &Elements,
        wall_pairs: &NeighbourList,
    ) {
        profile_scope!("prepare");
        self.prims.compute(particles, &self.eos);
        if self.config.order == Order::Second || self.config.walls == WallTreatment::Consistent {
            self.grads.compute(
                self.config.gradient,
                &self.kernel,
                &particles.position,
                &particles.volume,
                &self.prims.density,
                &self.prims.velocity,
                pairs,
                &self.periodic,
            );
        }
        let mut gamma = std::mem::take(&mut self.gamma);
        gamma.resize(particles.len(), 1.0);
        let mut factors = std::mem::take(&mut self.wall_factors);
        factors.resize(wall_pairs.total(), Vector::zeros());
        {
            let this = &*self;
            let consistent = this.config.walls != WallTreatment::Conservative;
            split_by_offsets(&mut factors, wall_pairs.offsets())
                .into_par_iter()
                .zip(split_by_offsets(&mut gamma, &unit_offsets(particles.len())))
                .for_each(|((start, end, factor), (_, _, gamma))| {
                    let mut k = 0;
                    for a in start..end {
                        let mut cut = 0.0;
                        for &e in wall_pairs.of(a) {
                            let e = e as usize;
                            let xa = this.periodic.image_near(&elements.position[e], &particles.position[a]);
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
        self.smooth_approach(&particles.position, elements, wall_pairs);
        if self.config.walls == WallTreatment::Consistent {
            self.interior_blend(&particles.position, pairs, elements, wall_pairs);
            self.prepare_partial_renormalisation();
            self.wall_shift(particles, elements, wall_pairs, pairs);
        }
    }

    /// The weight of the renormalised pressure force of every particle: 1 where the particle
    /// has no free surface in its support, 0 where it has, blended in between
    /// ([`FREE_SURFACE_GAP`], [`FREE_SURFACE_BLEND`]); a free surface counts where `γ_a`
    /// exceeds the particles' lattice-normalised `Σ_b ω_b W_ab`. The weight then moves
    /// towards the smallest own weight of the particle's nearest neighbours (closer than
    /// [`NEAREST_NEIGHBOUR_REACH`] Δx), by [`SLOW_NEIGHBOUR_SHARE`] for a slow particle and
    /// wholly for one moving fast along its walls ([`FAST_ALONG_WALL`]), so that a thin sheet
    /// running along a wall keeps the conservative force throughout.
    fn interior_blend(
        &mut self,
        positions: &[Vector],
        pairs: &NeighbourList,
        elements: &Elements,
        wall_pairs: &NeighbourList,
    ) {
        let reach_sq = (NEAREST_NEIGHBOUR_REACH * self.config.dx).powi(2);
        let own: Vec<f64> = (0..self.gamma.len())
            .into_par_iter()
            .map(|a| ((FREE_SURFACE_GAP - self.support_shortfall(a)) / FREE_SURFACE_BLEND).clamp(0.0, 1.0))
            .collect();
        let mut blend = std::mem::take(&mut self.blend);
        blend.resize(own.len(), 0.0);
        let slow = FAST_ALONG_WALL * self.config.c0;
        blend.par_iter_mut().enumerate().for_each(|(a, out)| {
            let ua = self.prims.velocity[a];
            let speed =
                wall_pairs.of(a).iter().fold(0.0_f64, |m, &k| m.max((ua - elements.velocity[k as usize]).norm()));
            let fast = ((speed - slow) / slow).clamp(0.0, 1.0);
            let share = SLOW_NEIGHBOUR_SHARE + (1.0 - SLOW_NEIGHBOUR_SHARE) * fast;
            let xa = positions[a];
            let nearest = pairs.of(a).iter().fold(own[a], |m, &b| {
                let b = b as usize;
                if self.periodic.nearest(positions[b] - xa).norm_squared() < reach_sq {
                    m.min(own[b])
                } else {
                    m
                }
            });
            *out = own[a] + share * (nearest - own[a]);
        });
        self.blend = blend;
    }

    /// `γ_a − Σ_b ω_b W_ab / S` (S the lattice value): how far particle a's own kernel sum
    /// falls short of its walls' fluid fraction (a free surface or a hole in its support).
    fn support_shortfall(&self, a: usize) -> f64 {
        self.gamma[a] - self.grads.kernel_fraction[a] / self.lattice.shepard
    }

    /// The direction along which particle a's speed relative to element k enters the wall
    /// Riemann problem (METHOD-NOTES §6), for every slot of the wall list: minus the
    /// |G_aj|-weighted mean of the facing normals of a's elements j within
    /// [`SAME_FACE_ANGLE`] of k's. On a flat face this is `−n_k`; by a curved surface the
    /// elements' normals spread over the kernel, and with each element's own normal, fluid
    /// sliding past the surface at speed w would approach the elements ahead and leave those
    /// behind at w sin α, so that their star pressures differ by ρc w sin α: a tangential drag of
    /// order ρ c0 w (h/R)², which made the fluid stick to a sinking disc (R = 4 Δx, 2000 kg/m³:
    /// 65% of the potential-flow acceleration after 0.09 s with the elements' normals, 84% with
    /// the mean; at R = 8 Δx 91% with the mean).
    fn smooth_approach(&mut self, positions: &[Vector], elements: &Elements, wall_pairs: &NeighbourList) {
        let mut approach = std::mem::take(&mut self.approach);
        approach.clear();
        if self.config.walls == WallTreatment::Conservative {
            // METHOD-NOTES §6 as written: each element's own normal.
            self.approach = approach;
            return;
        }
        approach.resize(wall_pairs.total(), Vector::zeros());
        let factors = &self.wall_factors;
        let same_face = SAME_FACE_ANGLE.cos();
        let periodic = &self.periodic;
        split_by_offsets(&mut approach, wall_pairs.offsets()).into_par_iter().for_each(|(start, end, out)| {
            // A particle's elements grouped by facing normal (bit-equal normals: a flat face's
            // elements share theirs), each with its Σ|G_aj|: the mean for element k is then a
            // sum over the groups, O(m × groups) instead of O(m²) (a 3D corner particle has
            // ~80 elements in 3 groups; round a curved body every element is its own group).
            let mut groups: Vec<(Vector, f64)> = Vec::new();
            let mut normals: Vec<Vector> = Vec::new();
            let mut slot = 0;
            for (a, xa) in positions.iter().enumerate().take(end).skip(start) {
                let list = wall_pairs.of(a);
                let base = wall_pairs.start(a);
                groups.clear();
                normals.clear();
                for (j, &e) in list.iter().enumerate() {
                    let e = e as usize;
                    let n = elements.facing_normal(e, &periodic.image_near(&elements.position[e], xa));
                    normals.push(n);
                    let weight = factors[base + j].norm();
                    match groups.iter_mut().find(|g| g.0 == n) {
                        Some(group) => group.1 += weight,
                        None => groups.push((n, weight)),
                    }
                }
                for nk in &normals {
                    let sum = groups
                        .iter()
                        .filter(|g| g.0.dot(nk) > same_face)
                        .fold(Vector::zeros(), |sum, g| sum + g.0 * g.1);
                    let norm = sum.norm();
                    out[slot] = if norm > 0.0 { -sum / norm } else { -nk };
                    slot += 1;
                }
            }
        });
        self.approach = approach;
    }

    /// The [`NearWallState`] of the last prepared state.
    pub fn near_wall_state(&self) -> NearWallState {
        let n = self.gamma.len();
        let mut renormalised_weight = self.blend.clone();
        renormalised_weight.resize(n, 0.0);
        let kernel_fraction = if self.grads.kernel_fraction.len() == n {
            self.grads.kernel_fraction.iter().map(|k| k / self.lattice.shepard).collect()
        } else {
            vec![f64::NAN; n]
        };
        NearWallState { fluid_fraction: self.gamma.clone(), kernel_fraction, renormalised_weight }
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
            periodic: &self.periodic,
        }
    }

    /// The geometric wall factor of particle a and element k: `G_ak` (consistent walls) or
    /// `s_k W_ak n_k` (conservative walls, eq. 3.70), with `xa` a's image nearest the element.
    #[inline]
    fn wall_factor(&self, xa: &Vector, k: usize, elements: &Elements) -> Vector {
        let n = elements.facing_normal(k, xa);
        let (p, n, s) = (&elements.position[k], &n, elements.size[k]);
        match self.config.walls {
            WallTreatment::Fraction | WallTreatment::Consistent => wall_gradient(&self.kernel, xa, p, n, s),
            WallTreatment::Conservative => n * (s * self.kernel.value((xa - p).norm())),
        }
    }

    /// The pressure part `−Σ_b 2 ω_a ω_b P*_ab ∇_a W_ab` of particle a's pair momentum rate,
    /// from the per-pair `2 ω_a ω_b P*` of the last pass.
    fn pair_pressure_force(
        &self,
        a: usize,
        particles: &Particles,
        pairs: &NeighbourList,
        numbering: &PairNumbering,
        pair_pressure: &[f64],
    ) -> Vector {
        let xa = particles.position[a];
        let mut force = Vector::zeros();
        for (slot, &b) in pairs.of(a).iter().enumerate() {
            let c = pair_pressure[numbering.pair_of(pairs, a, slot).0];
            if c != 0.0 {
                force -= self.kernel.gradient(&self.periodic.nearest(xa - particles.position[b as usize])) * c;
            }
        }
        force
    }

    /// The wall star pressure of particle a and element k and, when a's pressure force is
    /// renormalised (`renormalised`), a's extrapolated pressure (else 0).
    #[inline]
    fn wall_pressures(
        &self,
        ctx: &FluxContext,
        a: usize,
        k: usize,
        slot: usize,
        elements: &Elements,
        renormalised: bool,
    ) -> (f64, f64) {
        let approach = self.approach.get(slot);
        if renormalised {
            ctx.wall_pressures(a, k, elements, approach)
        } else {
            (ctx.wall_star_pressure(a, k, elements, approach), 0.0)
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
    /// With the consistent walls a particle a with walls in reach and no free surface near
    /// (weight β_a, see `FREE_SURFACE_GAP`) takes instead
    /// `d(mu)_a/dt = β_a λ M_a⁻¹ D_a + (1 − β_a) F_a/γ̂_a
    ///               + 1/γ̂_a ω_a Σ_k 2 (P*_ak − β_a P(ρ_a + ∇ρ_a·d_ak)) G_ak + m_a g`,
    /// with `F_a` the pair sum above, `D_a = F_a + 2 ω_a P_a Σ_b ω_b ∇_a W_ab` its difference
    /// form (zero for uniform pressure), `M_a = Σ_b ω_b ∇_a W_ab ⊗ (x_b − x_a)` and λ the bulk
    /// lattice moment: for a linear pressure field the pressure force is then `−λ ω_a ∇P`
    /// next to walls as in the bulk, so hydrostatic water has a discrete rest state. Where
    /// `M_a` is nearly singular (see `renormalisation`), `M_a⁻¹` is its pseudo-inverse and
    /// the β_a-terms taken off `F_a` and the wall terms are projected onto the directions it
    /// resolves (`P_a F_a`, `P_a G_ak`): along the others the force stays conservative.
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
        let mut wall_excess = std::mem::take(&mut self.wall_excess);
        let mut wall_share = std::mem::take(&mut self.wall_share);
        let mut wall_weight = std::mem::take(&mut self.wall_weight);
        let mut pair_mass = std::mem::take(&mut self.pair_mass);
        let mut pair_momentum = std::mem::take(&mut self.pair_momentum);
        let mut pair_divergence = std::mem::take(&mut self.pair_divergence);
        let mut pair_pressure = std::mem::take(&mut self.pair_pressure);
        wall_excess.resize(n, Vector::zeros());
        wall_share.resize(n, Vector::zeros());
        wall_weight.resize(n, 0.0);
        let np = numbering.pairs();
        pair_mass.resize(np, 0.0);
        pair_momentum.resize(np, Vector::zeros());
        pair_divergence.resize(np, 0.0);
        pair_pressure.resize(np, 0.0);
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
                .zip(split_by_offsets(&mut pair_pressure, offsets))
                .map(|((((start, end, mass), (_, _, momentum)), (_, _, divergence)), (_, _, pressure))| {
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
                                    pressure[k] = flux.pressure;
                                }
                                None => {
                                    mass[k] = 0.0;
                                    momentum[k] = Vector::zeros();
                                    divergence[k] = 0.0;
                                    pressure[k] = 0.0;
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
            let pair_pressure = &pair_pressure;
            // Pass 2: every particle gathers its pairs (+ as the lower index, − as the upper)
            // and its walls.
            out.position
                .par_iter_mut()
                .zip(out.volume.par_iter_mut())
                .zip(out.mass.par_iter_mut().zip(out.momentum.par_iter_mut()))
                .zip(wall_excess.par_iter_mut().zip(wall_weight.par_iter_mut()))
                .zip(wall_share.par_iter_mut())
                .enumerate()
                .with_min_len(128)
                .for_each(|(a, ((((dx, dvol), (dm, dmom)), (pf, ww)), share))| {
                    let u0a = prims.transport[a];
                    let mut mass = 0.0;
                    let mut momentum = Vector::zeros();
                    let mut div = 0.0;
                    for (slot, &b) in pairs.of(a).iter().enumerate() {
                        let (q, lower) = numbering.pair_of(pairs, a, slot);
                        if lower {
                            mass += pair_mass[q];
                            momentum += pair_momentum[q];
                        } else {
                            mass -= pair_mass[q];
                            momentum -= pair_momentum[q];
                        }
                        div += particles.volume[b as usize] * pair_divergence[q];
                    }
                    let mut wall_momentum = Vector::zeros();
                    let mut weight = 0.0;
                    let wall_base = wall_pairs.start(a);
                    let mut wall_static = Vector::zeros();
                    let mut normals = Matrix::zeros();
                    let renormalised = this.renormalisation(a);
                    for (slot, &k) in wall_pairs.of(a).iter().enumerate() {
                        let k = k as usize;
                        let factor = this.wall_factors[wall_base + slot];
                        let size = factor.norm();
                        if size == 0.0 {
                            continue;
                        }
                        weight += size;
                        normals += factor * factor.transpose();
                        let (p_star, p_static) =
                            this.wall_pressures(&ctx, a, k, wall_base + slot, elements, renormalised.is_some());
                        wall_momentum += factor * (2.0 * particles.volume[a] * p_star);
                        wall_static += factor * (2.0 * particles.volume[a] * p_static);
                        div -= (elements.velocity[k] - u0a).dot(&factor);
                    }
                    let inv = this.inverse_fraction(a);
                    // A particle none of whose elements has a wall term (they all lie beyond its
                    // kernel, where the 3D cut fraction can keep a quadrature residue) has no
                    // element to charge the division by γ̂ to: its momentum rate is not divided.
                    let momentum_inv = if weight > 0.0 { inv } else { 1.0 };
                    *dx = u0a;
                    *dvol = particles.volume[a] * div * inv;
                    *dm = mass;
                    let force = match renormalised.filter(|_| weight > 0.0) {
                        Some(r) => {
                            let pressure = this.pair_pressure_force(a, particles, pairs, numbering, pair_pressure);
                            let difference =
                                pressure + this.grads.kernel_sum[a] * (2.0 * particles.volume[a] * prims.pressure[a]);
                            let renormalised = r.inverse * difference * this.lattice.moment;
                            wall_momentum -= r.project(&wall_static) * r.weight;
                            renormalised * r.weight
                                + (momentum - r.project(&pressure) * r.weight) * inv
                                + wall_momentum * inv
                        }
                        None => (momentum + wall_momentum) * momentum_inv,
                    };
                    *dmom = force + g * particles.mass[a];
                    let excess = force - wall_momentum * inv - momentum;
                    let (along_normals, rest) = split_along_normals(&normals, &excess);
                    *share = along_normals;
                    *pf = rest;
                    *ww = weight;
                });
        }
        self.wall_excess = wall_excess;
        self.wall_share = wall_share;
        self.wall_weight = wall_weight;
        self.pair_mass = pair_mass;
        self.pair_momentum = pair_momentum;
        self.pair_divergence = pair_divergence;
        self.pair_pressure = pair_pressure;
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

    /// The bulk lattice moment λ (`(1/DIM) tr Σ_b ω_b ∇_a W_ab ⊗ (x_b − x_a)` on the regular
    /// lattice): the scheme's pressure force on a linear pressure field is `−λ ω_a ∇P`, so
    /// water at rest carries its weight with a particle pressure gradient of `ρ g / λ`.
    pub fn lattice_moment(&self) -> f64 {
        self.lattice.moment
    }

    /// The momentum rate
    /// `L_k` each element gives the fluid, from the last [`FluidSolver::rhs`] of this state, so
    /// that `Σ_k L_k` equals the total non-gravity force on the fluid to round-off (the force
    /// on the wall is `−L_k`). Particle a contributes its direct wall term
    /// `2 ω_a (P*_ak − β_a P_ext,ak) G_ak/γ̂_a` and, with the semi-analytical walls, the part of its
    /// rate that is not its antisymmetric pair sum or a direct wall term (what the division by
    /// γ̂_a and the renormalisation add), shared among its elements in proportion to |G_ak|.
    /// `element_pairs` lists the particles within reach of each element; `wall_pairs` is the
    /// particle–element list the right-hand side was evaluated with (its factors are reused).
    pub fn element_loads(
        &self,
        particles: &Particles,
        elements: &Elements,
        element_pairs: &NeighbourList,
        wall_pairs: &NeighbourList,
    ) -> Vec<Vector> {
        self.element_loads_in(particles, elements, 0..elements.len(), element_pairs, wall_pairs)
    }

    /// [`FluidSolver::element_loads`] of the elements in `range` only, with row i of
    /// `element_pairs` listing the particles within reach of element `range.start + i`: the
    /// cost of a body's loads is proportional to its elements.
    pub fn element_loads_in(
        &self,
        particles: &Particles,
        elements: &Elements,
        range: std::ops::Range<usize>,
        element_pairs: &NeighbourList,
        wall_pairs: &NeighbourList,
    ) -> Vec<Vector> {
        let ctx = self.context(particles);
        let first = range.start;
        range
            .into_par_iter()
            .map(|k| {
                let mut load = Vector::zeros();
                for &a in element_pairs.of(k - first) {
                    let a = a as usize;
                    // The (a, k) slot of a's wall list, whose factor the right-hand side used;
                    // an element not in a's list gave a nothing.
                    let Some(position) = wall_pairs.of(a).iter().position(|&e| e as usize == k) else {
                        continue;
                    };
                    let slot = wall_pairs.start(a) + position;
                    let factor = self.wall_factors[slot];
                    let size = factor.norm();
                    if size == 0.0 {
                        continue;
                    }
                    let inv = self.inverse_fraction(a);
                    // size > 0, so a's wall weight is positive.
                    let renormalised = self.renormalisation(a);
                    let (p_star, p_static) = self.wall_pressures(&ctx, a, k, slot, elements, renormalised.is_some());
                    let p_wall = match renormalised {
                        Some(r) => p_star - p_static * r.weight,
                        None => p_star,
                    };
                    load += factor * (2.0 * particles.volume[a] * p_wall * inv);
                    if let Some(r) = renormalised.filter(|r| r.projector.is_some()) {
                        // The extrapolated pressure is taken off only along the resolved
                        // directions, as in the right-hand side: give back the rest.
                        load += (factor - r.project(&factor)) * (2.0 * particles.volume[a] * p_static * r.weight * inv);
                    }
                    load += factor * factor.dot(&self.wall_share[a]);
                    load += self.wall_excess[a] * (size / self.wall_weight[a]);
                }
                load
            })
            .collect()
    }
}
