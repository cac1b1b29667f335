//! Filling regions with fluid particles at rest in hydrostatic equilibrium.

use super::math::{Vector, DIM};

/// Largest number of particles one fill may create.
pub const MAX_FILL_PARTICLES: usize = 1 << 30;

/// Centres of a lattice of spacing `dx` filling the box `lower`–`upper`: along each axis
/// `floor(L/dx)` particles (to within 1e-6 of a spacing) at `lower + (i + ½) dx`, so every
/// particle lies at least ½Δx inside the box (exactly ½Δx when L is a multiple of Δx).
/// Errors when the lattice would exceed [`MAX_FILL_PARTICLES`].
pub fn lattice_in_box(lower: &Vector, upper: &Vector, dx: f64) -> Result<Vec<Vector>, String> {
    let mut counts = [0usize; DIM];
    let mut total = 1usize;
    for i in 0..DIM {
        let n = ((upper[i] - lower[i]) / dx + 1e-6).floor().max(0.0);
        if n.is_nan() || n >= MAX_FILL_PARTICLES as f64 {
            return Err(format!("the box spans {n} spacings along axis {i}: too many particles"));
        }
        counts[i] = n as usize;
        total = total
            .checked_mul(counts[i])
            .filter(|&t| t <= MAX_FILL_PARTICLES)
            .ok_or_else(|| format!("the box would hold more than {MAX_FILL_PARTICLES} particles at dx = {dx}"))?;
    }
    Ok((0..total)
        .map(|mut k| {
            let mut x = *lower;
            for i in 0..DIM {
                x[i] += ((k % counts[i]) as f64 + 0.5) * dx;
                k /= counts[i];
            }
            x
        })
        .collect())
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
