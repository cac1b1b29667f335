//! The renormalised pressure force of a particle next to walls (consistent walls, see
//! [`FluidSolver::rhs`]): `M_a⁻¹` where `M_a` is well conditioned, and where it is nearly
//! singular (a particle squeezed into one row between a body and a wall) its pseudo-inverse on
//! the directions `M_a` resolves, with the conservative force along the others.

use super::super::math::DIM;
use super::{FluidSolver, Matrix, Vector};
use crate::config::WallTreatment;
use rayon::prelude::*;

/// Largest amplification `|M_a⁻¹|_F λ/√DIM` of a particle's renormalisation matrix (1 in the
/// bulk) at which `M_a⁻¹` is used as it is. On the regular lattice (h = 1.3 Δx, Wendland) a
/// particle at a flat wall has 1.7 (2D) / 1.6 (3D), at an edge 2.9 / 2.5, in a 3D corner 3.8,
/// in a two-row layer 1.9 / 1.7: all untouched. Above it, the eigen-directions of `M_a` with
/// eigenvalues under `τ = λ / (TRUSTED_AMPLIFICATION √DIM)` (the smallest this bound allows)
/// are blended out down to τ/2 ([`resolved_share`]): a particle squeezed into one disordered
/// row between a body and a wall has a nearly singular `M_a` (its determinant can stay above
/// [`super::super::gradient::MIN_RENORMALISATION_DET`]), and its amplified force went to the
/// elements on both sides and kicked a 2000 kg/m³ square resting 1.6 Δx above the floor by
/// 0.9 m/s in one step (element pressures ±1 MPa beside particles at 14 kPa). Scaling such a
/// particle's whole β_a down instead (from amplification 8 to 16) left the row's pressure
/// conservative in every direction: the dropped 2000 kg/m³ square then rested on one row of
/// particles 4.2 mm above the floor with hole filling on (benchmarks/falling_entry.py,
/// Δx = a/10), and on the floor with the pseudo-inverse.
pub(super) const TRUSTED_AMPLIFICATION: f64 = 8.0;

/// How particle a's pressure force is renormalised (see [`FluidSolver::rhs`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct Renormalisation {
    /// `M_a⁻¹`, or its pseudo-inverse on the resolved directions.
    pub inverse: Matrix,
    /// The projector `P_a` onto the resolved directions (weighted by [`resolved_share`]);
    /// `None` where all are resolved (`P_a = I`).
    pub projector: Option<Matrix>,
    /// β_a > 0, the weight of the renormalised force.
    pub weight: f64,
}

impl Renormalisation {
    /// `P_a x`: the part of `x` along the resolved directions (`x` itself where all are).
    #[inline]
    pub fn project(&self, x: &Vector) -> Vector {
        match &self.projector {
            Some(p) => p * x,
            None => *x,
        }
    }
}

/// Spectral pseudo-inverse of the symmetric matrix `m` with each eigen-direction `v_i` weighted
/// by `share(λ_i, max_j λ_j)` ∈ [0, 1]: `(Σ_i s_i v_i ⊗ v_i / λ_i, Σ_i s_i v_i ⊗ v_i)`, the
/// inverse and the projector onto the directions kept.
pub(super) fn weighted_pseudo_inverse(m: &Matrix, share: impl Fn(f64, f64) -> f64) -> (Matrix, Matrix) {
    let eigen = m.symmetric_eigen();
    let largest = eigen.eigenvalues.max();
    let mut inverse = Matrix::zeros();
    let mut projector = Matrix::zeros();
    for i in 0..DIM {
        let value = eigen.eigenvalues[i];
        let s = share(value, largest);
        if s > 0.0 {
            let v: Vector = eigen.eigenvectors.column(i).into_owned();
            let outer = v * v.transpose();
            inverse += outer * (s / value);
            projector += outer * s;
        }
    }
    (inverse, projector)
}

/// Share of an eigen-direction of `M_a` with eigenvalue `value` that is renormalised: 1 from
/// `trusted` (τ, see [`TRUSTED_AMPLIFICATION`]), 0 up to τ/2, linear between, so that the
/// direction's amplification `share/value` never exceeds 1/τ.
fn resolved_share(value: f64, trusted: f64) -> f64 {
    (2.0 * value / trusted - 1.0).clamp(0.0, 1.0)
}

impl FluidSolver {
    /// Smallest eigenvalue τ of `M_a` renormalised in full (see [`TRUSTED_AMPLIFICATION`]).
    fn trusted_eigenvalue(&self) -> f64 {
        self.lattice.moment / (TRUSTED_AMPLIFICATION * (DIM as f64).sqrt())
    }

    /// `M_a⁻¹` when particle a's amplification is within [`TRUSTED_AMPLIFICATION`]:
    /// `1/|M_a⁻¹|_F` bounds the smallest eigenvalue of `M_a` from below, so all of its
    /// directions are then resolved.
    fn trusted_inverse(&self, a: usize, trusted: f64) -> Option<Matrix> {
        self.grads.inverse[a].filter(|inverse| inverse.norm() * trusted <= 1.0)
    }

    /// The pseudo-inverse and projector of every particle with β_a > 0 beyond
    /// [`TRUSTED_AMPLIFICATION`] that resolves some direction, once per prepared state (the
    /// right-hand side and every element's loads read them; such particles are rare, so the
    /// list is sparse). Must follow [`FluidSolver::interior_blend`].
    pub(super) fn prepare_partial_renormalisation(&mut self) {
        let trusted = self.trusted_eigenvalue();
        let this = &*self;
        self.partial = (0..self.blend.len())
            .into_par_iter()
            .filter_map(|a| {
                if this.blend[a] == 0.0 || this.trusted_inverse(a, trusted).is_some() {
                    return None;
                }
                let (inverse, projector) =
                    weighted_pseudo_inverse(&this.grads.moment[a], |v, _| resolved_share(v, trusted));
                (projector != Matrix::zeros()).then_some((a, inverse, projector))
            })
            .collect();
    }

    /// The [`Renormalisation`] of particle a's pressure force when it takes one (consistent
    /// walls, β_a > 0, some direction resolved), else `None`; the caller also requires a wall
    /// term (Σ_k |G_ak| > 0). A particle within [`TRUSTED_AMPLIFICATION`] takes `M_a⁻¹`
    /// itself; the others, the pseudo-inverse of
    /// [`FluidSolver::prepare_partial_renormalisation`].
    #[inline]
    pub(super) fn renormalisation(&self, a: usize) -> Option<Renormalisation> {
        if self.config.walls != WallTreatment::Consistent {
            return None;
        }
        let weight = self.blend[a];
        if weight == 0.0 {
            return None;
        }
        if let Some(inverse) = self.trusted_inverse(a, self.trusted_eigenvalue()) {
            return Some(Renormalisation { inverse, projector: None, weight });
        }
        let slot = self.partial.binary_search_by_key(&a, |entry| entry.0).ok()?;
        let (_, inverse, projector) = self.partial[slot];
        Some(Renormalisation { inverse, projector: Some(projector), weight })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric matrix with eigenvalues `values` along the rotated axes.
    fn rotated(values: &[f64]) -> (Matrix, Vec<Vector>) {
        let mut axes = Vec::new();
        for i in 0..DIM {
            let mut v = Vector::zeros();
            for j in 0..DIM {
                v[j] = (((i * DIM + j) * (i * DIM + j)) as f64 + 0.3).sin();
            }
            for u in &axes {
                let u: &Vector = u;
                v -= u * u.dot(&v);
            }
            axes.push(v.normalize());
        }
        let m = axes.iter().zip(values).fold(Matrix::zeros(), |m, (v, &l)| m + v * v.transpose() * l);
        (m, axes)
    }

    #[test]
    fn pseudo_inverse_of_a_regular_matrix_is_its_inverse() {
        let values: Vec<f64> = (0..DIM).map(|i| 0.5 + i as f64).collect();
        let (m, _) = rotated(&values);
        let (inverse, projector) = weighted_pseudo_inverse(&m, |_, _| 1.0);
        assert!((inverse * m - Matrix::identity()).norm() < 1e-12);
        assert!((projector - Matrix::identity()).norm() < 1e-12);
    }

    #[test]
    fn pseudo_inverse_drops_the_unresolved_direction() {
        let mut values: Vec<f64> = vec![1.0; DIM];
        values[0] = 1e-6;
        let (m, axes) = rotated(&values);
        let (inverse, projector) = weighted_pseudo_inverse(&m, |v, _| resolved_share(v, 0.1));
        // Along the nearly singular axis: nothing; along the others, the inverse.
        assert!((inverse * axes[0]).norm() < 1e-9);
        assert!((projector * axes[0]).norm() < 1e-9);
        for v in &axes[1..] {
            assert!((inverse * m * v - v).norm() < 1e-12, "{}", (inverse * m * v - v).norm());
            assert!((projector * v - v).norm() < 1e-12);
        }
    }

    #[test]
    fn resolved_share_caps_the_amplification() {
        let trusted = 0.2;
        assert_eq!(resolved_share(trusted, trusted), 1.0);
        assert_eq!(resolved_share(0.5 * trusted, trusted), 0.0);
        for i in 0..=100 {
            let value = trusted * (0.4 + 0.01 * i as f64);
            assert!(resolved_share(value, trusted) / value <= 1.0 / trusted + 1e-12);
        }
    }
}
