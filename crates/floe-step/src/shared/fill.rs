//! Filling regions with fluid particles at rest in hydrostatic equilibrium.

use super::math::{Vector, DIM};

/// Centres of a lattice of spacing `dx` filling the box `lower`–`upper`: along each axis
/// `round(L/dx)` particles at `lower + (i + ½) dx`, so the first layer sits ½Δx off the walls.
pub fn lattice_in_box(lower: &Vector, upper: &Vector, dx: f64) -> Vec<Vector> {
    let mut counts = [0usize; DIM];
    for i in 0..DIM {
        counts[i] = ((upper[i] - lower[i]) / dx).round().max(0.0) as usize;
    }
    let total: usize = counts.iter().product();
    (0..total)
        .map(|mut k| {
            let mut x = *lower;
            for i in 0..DIM {
                x[i] += ((k % counts[i]) as f64 + 0.5) * dx;
                k /= counts[i];
            }
            x
        })
        .collect()
}

/// Hydrostatic pressure of the Tait fluid at depth `depth` below the free surface:
/// solving `dP/dd = ρ(P) g` exactly with `ρ(P) = ρ0 (1 + P/B)^(1/γ)` gives
/// `P = B [(1 + (γ−1) ρ0 g d / (γ B))^(γ/(γ−1)) − 1]`.
pub fn hydrostatic_pressure(depth: f64, g: f64, eos: &floe_sph::Tait) -> f64 {
    let gamma = eos.gamma;
    if gamma == 1.0 {
        return eos.b * ((eos.rho0 * g * depth / eos.b).exp() - 1.0);
    }
    let base = 1.0 + (gamma - 1.0) * eos.rho0 * g * depth / (gamma * eos.b);
    eos.b * (base.max(0.0).powf(gamma / (gamma - 1.0)) - 1.0)
}
