//! Fluxes between two particles and between a particle and a boundary element
//! (thesis 3.68–3.73, METHOD-NOTES §3–6).

use super::elements::Elements;
use super::gradient::Gradients;
use super::kernel::Kernel;
use super::math::{Matrix, Vector, DIM};
use super::particles::Particles;
use super::periodic::Periodicity;
use super::primitives::Primitives;
use crate::config::{Limiter, Order, RiemannKind};
use crate::eos::Tait;
use crate::riemann::Side;

/// Everything a flux needs to read, for one Runge–Kutta stage.
pub struct FluxContext<'a> {
    /// Conserved state (positions and weights are used).
    pub particles: &'a Particles,
    /// Primitive variables of the stage.
    pub prims: &'a Primitives,
    /// Gradients of the stage (ignored at first order).
    pub grads: &'a Gradients,
    /// Smoothing kernel.
    pub kernel: &'a Kernel,
    /// Equation of state.
    pub eos: &'a Tait,
    /// Spatial order.
    pub order: Order,
    /// Slope limiter.
    pub limiter: Limiter,
    /// Riemann solver.
    pub riemann: RiemannKind,
    /// Fraction of the particle–element distance the wall state is reconstructed over.
    pub wall_reconstruction: f64,
    /// `α ρ0 c0²` of the near-wall contact pressure (0: none).
    pub wall_contact_scale: f64,
    /// Range 0.2h of the near-wall contact pressure.
    pub wall_contact_range: f64,
    /// The domain's periods: every separation is to the nearest image.
    pub periodic: &'a Periodicity,
}

/// What particle i receives from particle j: `dm_i/dt` and `d(mu)_i/dt` contributions
/// (particle j receives exactly the opposite).
#[derive(Clone, Copy, Debug)]
pub struct PairFlux {
    /// −ω_i ω_j 2 ρ* (u* − u0_ij)·∇_i W_ij.
    pub mass: f64,
    /// −ω_i ω_j 2 [ρ* u* ((u* − u0_ij)·∇_i W_ij) + P* ∇_i W_ij].
    pub momentum: Vector,
    /// The kernel gradient ∇_i W_ij.
    pub grad: Vector,
    /// `2 ω_i ω_j P*`: the pressure part of `momentum` is `−pressure ∇_i W_ij`.
    pub pressure: f64,
}

#[inline]
fn limited(limiter: Limiter, own: &Vector, pair: &Vector) -> Vector {
    let mut out = Vector::zeros();
    for k in 0..DIM {
        out[k] = limiter.apply(own[k], pair[k]);
    }
    out
}

impl FluxContext<'_> {
    /// Density and velocity of particle i reconstructed half-way towards j (MUSCL, §4), and
    /// of j half-way towards i.
    #[inline]
    fn reconstruct(&self, i: usize, j: usize, dx: &Vector) -> (f64, Vector, f64, Vector) {
        let p = self.prims;
        let (rho_i, rho_j, u_i, u_j) = (p.density[i], p.density[j], p.velocity[i], p.velocity[j]);
        if self.order == Order::First {
            return (rho_i, u_i, rho_j, u_j);
        }
        let g = self.grads;
        let d_rho = rho_j - rho_i;
        let d_u = u_j - u_i;
        let lim = self.limiter;
        let rho_l = rho_i + 0.5 * lim.apply(g.density[i].dot(dx), d_rho);
        let rho_r = rho_j - 0.5 * lim.apply(g.density[j].dot(dx), d_rho);
        let u_l = u_i + 0.5 * limited(lim, &(g.velocity[i] * dx), &d_u);
        let u_r = u_j - 0.5 * limited(lim, &(g.velocity[j] * dx), &d_u);
        (rho_l, u_l, rho_r, u_r)
    }

    /// The flux particle i receives from particle j (eq. 3.68 with METHOD-NOTES §5 signs),
    /// or `None` when they are not within 2h. The pair Riemann problem is posed along
    /// `e = (x_j − x_i)/|x_j − x_i|`; the tangential velocity is upwinded on the contact wave
    /// relative to the interface speed `u0_ij·e` (averaged when it sits on the interface,
    /// which keeps the solution symmetric).
    #[inline]
    pub fn pair(&self, i: usize, j: usize) -> Option<PairFlux> {
        let x = &self.particles.position;
        let dx = self.periodic.nearest(x[j] - x[i]);
        let r2 = dx.norm_squared();
        if r2 >= self.kernel.support_sq() || r2 == 0.0 {
            return None;
        }
        let r = r2.sqrt();
        let e = dx / r;
        let f = self.kernel.gradient_factor(r);
        // ∇_i W_ij = F r_ij = −F dx; e·∇_i W_ij = −F r (> 0).
        let grad = dx * (-f);
        let e_grad = -f * r;
        let (rho_l, u_l, rho_r, u_r) = self.reconstruct(i, j, &dx);
        let (ul, ur) = (u_l.dot(&e), u_r.dot(&e));
        let star = self.riemann.solve(&Side::new(rho_l, ul, self.eos), &Side::new(rho_r, ur, self.eos), self.eos);
        let u0 = (self.prims.transport[i] + self.prims.transport[j]) * 0.5;
        let s = u0.dot(&e);
        let tangential = if star.u > s {
            u_l - e * ul
        } else if star.u < s {
            u_r - e * ur
        } else {
            (u_l - e * ul + u_r - e * ur) * 0.5
        };
        let u_star = e * star.u + tangential;
        let coef = 2.0 * self.particles.volume[i] * self.particles.volume[j];
        let flux_n = star.rho * (star.u - s) * e_grad;
        Some(PairFlux {
            mass: -coef * flux_n,
            momentum: -(u_star * flux_n + grad * star.p) * coef,
            grad,
            pressure: coef * star.p,
        })
    }

    /// State of particle a reconstructed towards the point `target` (second order: along its
    /// gradients over the fraction `wall_reconstruction` of the way; first order: unchanged).
    #[inline]
    pub fn extrapolate(&self, a: usize, target: &Vector) -> (f64, Vector) {
        let p = self.prims;
        if self.order == Order::First {
            return (p.density[a], p.velocity[a]);
        }
        let d = self.periodic.nearest(target - self.particles.position[a]) * self.wall_reconstruction;
        let g: &Matrix = &self.grads.velocity[a];
        let rho = p.density[a] + self.grads.density[a].dot(&d);
        if rho > 0.0 {
            (rho, p.velocity[a] + g * d)
        } else {
            // A gradient so steep that the extrapolation leaves the physical range.
            (p.density[a], p.velocity[a])
        }
    }

    /// Star pressure of the wall partial Riemann problem between particle a and element k
    /// (METHOD-NOTES §6): along `e = −n_k`, the right state is a's mirror image in the moving
    /// wall (normal speed `2 u_k·e − u_a·e`); linearised, `P* = P_a + Z_a (u_a − u_k)·e`.
    /// At second order a's state is reconstructed the fraction `wall_reconstruction` of the way
    /// to p_k (½ by default; 1 is §6 as written). Within 0.2h of the element's plane a
    /// contact pressure is added (see `FluidConfig::wall_contact`).
    #[inline]
    pub fn wall_star_pressure(&self, a: usize, k: usize, elements: &Elements, approach: Option<&Vector>) -> f64 {
        self.wall_pressures(a, k, elements, approach).0
    }

    /// The wall star pressure of [`FluxContext::wall_star_pressure`] and the pressure of a's
    /// state extrapolated towards the element, `P(ρ_a + ∇ρ_a·d)`: the star pressure a wall
    /// moving with the fluid would return.
    /// `approach`, when given, is the unit vector (towards the wall) along which a's speed
    /// relative to the element is measured instead of `−n_k`: the mean normal of the elements
    /// facing the same way, so that fluid sliding past a curved wall meets no pressure from
    /// the spread of its elements' normals.
    #[inline]
    pub fn wall_pressures(&self, a: usize, k: usize, elements: &Elements, approach: Option<&Vector>) -> (f64, f64) {
        let (rho, u) = self.extrapolate(a, &elements.position[k]);
        let p_static = self.eos.pressure(rho);
        (self.wall_star_pressure_of(a, k, elements, rho, &u, approach), p_static)
    }

    #[inline]
    fn wall_star_pressure_of(
        &self,
        a: usize,
        k: usize,
        elements: &Elements,
        rho: f64,
        u: &Vector,
        approach: Option<&Vector>,
    ) -> f64 {
        // a's position relative to the element, to its image nearest the element.
        let rel = self.periodic.nearest(self.particles.position[a] - elements.position[k]);
        let normal = elements.facing_normal(k, &(elements.position[k] + rel));
        let e = approach.copied().unwrap_or(-normal);
        let un = u.dot(&e);
        let wall_un = elements.velocity[k].dot(&e);
        let left = Side::new(rho, un, self.eos);
        let right = Side { u: 2.0 * wall_un - un, ..left };
        let p = self.riemann.solve(&left, &right, self.eos).p;
        if self.wall_contact_scale == 0.0 {
            return p;
        }
        // Contact pressure only for a particle whose foot lies on the element and which is
        // within the range of its plane (or slightly through it): never for a particle beside
        // another face of a convex body, which lies "behind" this face's plane.
        let d = rel.dot(&normal);
        let lateral = (rel - normal * d).norm();
        let half_extent =
            if DIM == 2 { 0.5 * elements.size[k] } else { 0.5 * std::f64::consts::SQRT_2 * elements.size[k].sqrt() };
        if d.abs() < self.wall_contact_range && lateral <= half_extent * (1.0 + 1e-9) {
            let t = 1.0 - d / self.wall_contact_range;
            p + self.wall_contact_scale * t * t
        } else {
            p
        }
    }
}
