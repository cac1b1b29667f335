//! The pressure the water next to a body reads at its elements, and the hydraulic torque of
//! those pressures (issue 5).
//!
//! An element's fluid load `L_k` (METHOD-NOTES §6) is not a local reading: the consistent
//! walls share each particle's renormalisation among its elements (along their normals in
//! proportion to |G_ak|², the rest in proportion to |G_ak|), so the loads add up to the force
//! the fluid receives, exactly, but spread it over the surface in a way that does not follow
//! the water. On a floating square that spreading cancels the righting moment: dropped at
//! Δx = a/10 (500 kg/m³), the square's torque from its element loads stays within
//! ±0.005 N·m/m of zero from 1.5 s on, while the hydrostatic torque of the flat water level
//! at its angle falls from 0.11 to 0.037 N·m/m, so it creeps towards its 45° over many
//! seconds (`benchmarks/square_torque.py dropped`). The pressures the water reads at the same
//! elements carry 80–90% of that righting moment.
//!
//! So a body's hydraulic torque is, by default ([`BodyTorque::PressureReading`]), that of
//! the pressures read at its elements, `τ = Σ_k (x_k − x_c) × (−λ ϖ_k p_k s_k n_k)`, while
//! its force stays `−Σ_k L_k`, the exact momentum exchange with the fluid (angular momentum
//! is not exact in the scheme anyway: the pair fluxes are not central). `p_k` is the Shepard
//! mean of the nearby particles' pressures brought hydrostatically to the element,
//! `Σ_a ω_a W_ka (P_a + ρ0 g·(x_k − x_a)) / Σ_a ω_a W_ka`; `ϖ_k` its wetness, the particles'
//! kernel sum `Σ_a ω_a W_ka` over [`WET_KERNEL_SUM`] capped at 1 (an element under water on a
//! flat face has about ½, the half-space; one above the water line tends to 0), so that an
//! element by the water line takes part of its reading and a dry one none, with no clipping of
//! the pressure at zero: water pulling on a body (below the atmosphere's pressure, as under
//! a rising block) pulls on it. λ is the bulk lattice moment (the particle pressures of water
//! at rest rise by ρ0 g / λ per metre, of which the scheme's pressure force reads λ).
//!
//! [`BodyTorque::PressureReading`]: floe_sph::BodyTorque::PressureReading

use super::body::math::moment;
use super::math::{angular_zero, AngularVector, Vector};
use super::sph::elements::Elements;
use super::sph::neighbours::NeighbourList;
use super::sph::particles::Particles;
use super::sph::rhs::FluidSolver;
use rayon::prelude::*;

/// Particles' kernel sum `Σ_a ω_a W_ka` from which a body element counts as wholly wet: 70%
/// of the half-space's ½, so that every element under water is wholly wet (the elements of a
/// fixed box and disc in still water read 0.50–0.61 and 0.45–0.57, 2D, Δx = a/10 and R/6).
pub const WET_KERNEL_SUM: f64 = 0.35;

/// What the particles near a body element read there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// Shepard mean of their pressures brought hydrostatically to the element, Pa.
    pub pressure: f64,
    /// Their kernel sum `Σ_a ω_a W_ka` at the element.
    pub kernel_sum: f64,
}

impl Reading {
    /// The element's wetness: its kernel sum over [`WET_KERNEL_SUM`], capped at 1.
    pub fn wetness(&self) -> f64 {
        (self.kernel_sum / WET_KERNEL_SUM).min(1.0)
    }
}

/// The [`Reading`] of the particles `near` a body element at `xk`: the Shepard mean
/// `Σ_a ω_a W_ka (P_a + ρ0 g·(x_k − x_a)) / Σ_a ω_a W_ka` and the kernel sum; None when no
/// particle is in reach.
pub fn read_at(solver: &FluidSolver, particles: &Particles, xk: &Vector, near: &[u32]) -> Option<Reading> {
    let (mut sum, mut weight) = (0.0, 0.0);
    let rho_g = solver.gravity * solver.eos.rho0;
    for &a in near {
        let a = a as usize;
        let d = solver.periodic.nearest(xk - particles.position[a]);
        let w = particles.volume[a] * solver.kernel.value(d.norm());
        sum += w * (solver.prims.pressure[a] + rho_g.dot(&d));
        weight += w;
    }
    (weight > 0.0).then(|| Reading { pressure: sum / weight, kernel_sum: weight })
}

/// The [`Reading`] of `particles` at every element of `range` (row i: element
/// `range.start + i`, whose particles within reach are row i of `near`).
pub fn read_elements(
    solver: &FluidSolver,
    particles: &Particles,
    elements: &Elements,
    range: std::ops::Range<usize>,
    near: &NeighbourList,
) -> Vec<Option<Reading>> {
    let first = range.start;
    range.into_par_iter().map(|k| read_at(solver, particles, &elements.position[k], near.of(k - first))).collect()
}

/// Torque about the centre of mass `com` of the pressures `(pressure, wetness)` of the
/// elements `range` of the scene: `Σ_k (x_k − com) × (−λ ϖ_k p_k s_k n_k)`, λ the bulk
/// lattice moment.
pub fn pressure_torque(
    elements: &Elements,
    range: std::ops::Range<usize>,
    com: &Vector,
    lambda: f64,
    pressures: impl Iterator<Item = (f64, f64)>,
) -> AngularVector {
    let mut torque = angular_zero();
    for (k, (pressure, wetness)) in range.zip(pressures) {
        let force = elements.normal[k] * (-lambda * wetness * pressure * elements.size[k]);
        torque += moment(&(elements.position[k] - com), &force);
    }
    torque
}

#[cfg(test)]
mod tests {
    use super::super::math::{angular_dot, DIM};
    use super::*;

    /// Elements over the faces of the cube `[0, a]^DIM`, `m` per edge, normals outwards (into
    /// the fluid).
    fn cube_elements(a: f64, m: usize) -> Elements {
        let mut elements = Elements::default();
        let step = a / m as f64;
        for axis in 0..DIM {
            for side in [0.0, 1.0] {
                for cell in 0..m.pow(DIM as u32 - 1) {
                    let (mut position, mut normal, mut rest) = (Vector::zeros(), Vector::zeros(), cell);
                    for other in (0..DIM).filter(|&i| i != axis) {
                        position[other] = (rest % m) as f64 * step + 0.5 * step;
                        rest /= m;
                    }
                    position[axis] = side * a;
                    normal[axis] = 2.0 * side - 1.0;
                    elements.push(position, normal, step.powi(DIM as i32 - 1), 0);
                }
            }
        }
        elements
    }

    #[test]
    fn hydrostatic_pressure_gives_the_moment_of_the_buoyancy() {
        // Under water at depth z0 − z with p = ρ g (z0 − z) the pressures push a body up by
        // ρ g V at its centroid; about a point off the centroid that force has a moment.
        let (a, rho_g, z0) = (0.2, 9810.0, 1.0);
        let elements = cube_elements(a, 8);
        let up = DIM - 1;
        let pressures = elements.position.iter().map(|x| (rho_g * (z0 - x[up]), 1.0));
        let centroid = Vector::repeat(0.5 * a);
        let mut point = centroid;
        point[0] -= 0.05;
        let torque = pressure_torque(&elements, 0..elements.len(), &point, 1.0, pressures.clone());
        let mut buoyancy = Vector::zeros();
        buoyancy[up] = rho_g * a.powi(DIM as i32);
        let expected = moment(&(centroid - point), &buoyancy);
        let size = |t: &AngularVector| angular_dot(t, t).sqrt();
        assert!(size(&(torque - expected)) < 1e-9 * size(&expected), "{torque:?} against {expected:?}");
        let about_centroid = pressure_torque(&elements, 0..elements.len(), &centroid, 1.0, pressures);
        assert!(size(&about_centroid) < 1e-9 * size(&expected));
    }

    #[test]
    fn wetness_rises_with_the_kernel_sum_and_is_capped_at_one() {
        let reading = |kernel_sum| Reading { pressure: 0.0, kernel_sum };
        assert_eq!(reading(0.0).wetness(), 0.0);
        assert!((reading(0.5 * WET_KERNEL_SUM).wetness() - 0.5).abs() < 1e-15);
        assert_eq!(reading(WET_KERNEL_SUM).wetness(), 1.0);
        assert_eq!(reading(0.5).wetness(), 1.0);
    }
}
