//! Particle gradients of density and velocity for the MUSCL reconstruction
//! (METHOD-NOTES §1 and §4): the difference form `Σ_b ω_b (f_b − f_a) ∇_a W_ab`, optionally
//! renormalised by `M_a⁻¹` with `M_a = Σ_b ω_b ∇_a W_ab ⊗ (x_b − x_a)` (the transpose of the
//! notes' `L_a⁻¹`), which makes it exact for linear fields next to walls and free surfaces.

use super::kernel::Kernel;
use super::math::{try_inverse, Matrix, Vector};
use super::neighbours::NeighbourList;
use super::periodic::Periodicity;
use crate::config::GradientKind;
use rayon::prelude::*;

/// Smallest determinant of `M_a` for which the renormalised gradient is trusted; below it
/// (a particle with few, collinear neighbours, as in a splash) the gradient is set to zero and
/// the particle's pairs fall back to first order.
pub const MIN_RENORMALISATION_DET: f64 = 1e-3;

/// ∇ρ and ∇u (`velocity[a][(i, j)] = ∂u_i/∂x_j`) of every particle.
#[derive(Clone, Debug, Default)]
pub struct Gradients {
    /// Density gradients.
    pub density: Vec<Vector>,
    /// Velocity gradients.
    pub velocity: Vec<Matrix>,
    /// `M_a = Σ_b ω_b ∇_a W_ab ⊗ (x_b − x_a)` (symmetric: the kernel is radial).
    pub moment: Vec<Matrix>,
    /// `M_a⁻¹` of the renormalised gradient, or `None` where `M_a` is singular.
    pub inverse: Vec<Option<Matrix>>,
    /// `Σ_b ω_b ∇_a W_ab`, the kernel-gradient sum: zero in the bulk, ≈ ∇γ_a = Σ_k G_ak next to
    /// walls (both point into the fluid: a uniform pressure's pair and wall terms then cancel).
    pub kernel_sum: Vec<Vector>,
    /// `Σ_b ω_b W_ab` over the neighbours and the particle itself: the particles' estimate of
    /// the fluid fraction of a's support (below the walls' γ_a next to a free surface).
    pub kernel_fraction: Vec<f64>,
}

impl Gradients {
    /// Gradients of the scalar field `rho` and vector field `u` sampled at `position`, with
    /// weights `volume` and the neighbour lists `pairs` (separations to nearest images under
    /// `periodic`).
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        &mut self,
        kind: GradientKind,
        kernel: &Kernel,
        position: &[Vector],
        volume: &[f64],
        rho: &[f64],
        u: &[Vector],
        pairs: &NeighbourList,
        periodic: &Periodicity,
    ) {
        let n = position.len();
        self.density.resize(n, Vector::zeros());
        self.velocity.resize(n, Matrix::zeros());
        self.moment.resize(n, Matrix::zeros());
        self.inverse.resize(n, None);
        self.kernel_sum.resize(n, Vector::zeros());
        self.kernel_fraction.resize(n, 0.0);
        self.density
            .par_iter_mut()
            .zip(self.velocity.par_iter_mut())
            .zip(self.inverse.par_iter_mut().zip(self.kernel_sum.par_iter_mut()))
            .zip(self.kernel_fraction.par_iter_mut().zip(self.moment.par_iter_mut()))
            .enumerate()
            .with_min_len(256)
            .for_each(|(a, (((grad_rho, grad_u), (inverse, kernel_sum)), (fraction, moment)))| {
                let xa = position[a];
                let mut m = Matrix::zeros();
                let mut g_rho = Vector::zeros();
                let mut s_u = Matrix::zeros();
                let mut sum = Vector::zeros();
                let mut value_sum = kernel.value(0.0) * volume[a];
                for &b in pairs.of(a) {
                    let b = b as usize;
                    let dx = periodic.nearest(position[b] - xa);
                    let r2 = dx.norm_squared();
                    // Listed within the lists' skin but outside the support: adds nothing.
                    if r2 >= kernel.support_sq() {
                        continue;
                    }
                    let r = r2.sqrt();
                    let grad = (-dx) * kernel.gradient_factor(r) * volume[b];
                    m += grad * dx.transpose();
                    sum += grad;
                    value_sum += kernel.value(r) * volume[b];
                    g_rho += grad * (rho[b] - rho[a]);
                    s_u += (u[b] - u[a]) * grad.transpose();
                }
                *kernel_sum = sum;
                *fraction = value_sum;
                *inverse = try_inverse(&m, MIN_RENORMALISATION_DET);
                *moment = m;
                match kind {
                    GradientKind::Plain => {
                        *grad_rho = g_rho;
                        *grad_u = s_u;
                    }
                    GradientKind::Renormalised => match *inverse {
                        Some(inv) => {
                            *grad_rho = inv * g_rho;
                            *grad_u = s_u * inv.transpose();
                        }
                        None => {
                            *grad_rho = Vector::zeros();
                            *grad_u = Matrix::zeros();
                        }
                    },
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::super::math::DIM;
    use super::super::neighbours::CellGrid;
    use super::*;
    use crate::config::KernelKind;

    /// A cube lattice of `n^d` points at spacing `dx`, each moved by up to `jitter·dx` per axis.
    fn lattice(n: usize, dx: f64, jitter: f64) -> Vec<Vector> {
        let mut seed = 12345u64;
        let mut rand = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        (0..n.pow(DIM as u32))
            .map(|mut k| {
                let mut x = Vector::zeros();
                for i in 0..DIM {
                    x[i] = ((k % n) as f64 + 0.5 + 2.0 * jitter * rand()) * dx;
                    k /= n;
                }
                x
            })
            .collect()
    }

    fn gradients_of_linear_fields(kind: GradientKind, jitter: f64) -> (f64, f64, usize) {
        let dx = 0.1;
        let n = if DIM == 2 { 14 } else { 9 };
        let x = lattice(n, dx, jitter);
        let volume = vec![dx.powi(DIM as i32); x.len()];
        let kernel = Kernel::new(KernelKind::Wendland, 1.3 * dx);
        let grid = CellGrid::build(&x, kernel.support);
        let pairs = NeighbourList::build(&x, &x, &grid, kernel.support, true);
        let slope = Vector::from_fn(|i, _| 1.0 + i as f64);
        let a = Matrix::from_fn(|i, j| (i as f64 - 2.0 * j as f64) + 0.5);
        let rho: Vec<f64> = x.iter().map(|p| 1000.0 + slope.dot(p)).collect();
        let u: Vec<Vector> = x.iter().map(|p| a * p + Vector::from_element(0.3)).collect();
        let mut g = Gradients::default();
        g.compute(kind, &kernel, &x, &volume, &rho, &u, &pairs, &Periodicity::none());
        let mut worst_rho: f64 = 0.0;
        let mut worst_u: f64 = 0.0;
        let mut interior = 0;
        for (k, xk) in x.iter().enumerate() {
            let inside = (0..DIM).all(|i| xk[i] > 3.0 * dx && xk[i] < (n as f64 - 3.0) * dx);
            if kind == GradientKind::Plain && !inside {
                continue;
            }
            interior += inside as usize;
            worst_rho = worst_rho.max((g.density[k] - slope).norm() / slope.norm());
            worst_u = worst_u.max((g.velocity[k] - a).norm() / a.norm());
        }
        (worst_rho, worst_u, interior)
    }

    /// The renormalised gradient is exact for linear fields everywhere, including the edges
    /// and corners of the lattice (where the kernel support is cut as at a wall or a free
    /// surface), on regular and perturbed lattices.
    #[test]
    fn renormalised_gradient_is_exact_for_linear_fields() {
        for jitter in [0.0, 0.2] {
            let (e_rho, e_u, interior) = gradients_of_linear_fields(GradientKind::Renormalised, jitter);
            assert!(interior > 0);
            assert!(e_rho < 1e-10 && e_u < 1e-10, "jitter {jitter}: errors {e_rho:e}, {e_u:e}");
        }
    }

    /// The plain gradient carries the lattice error of the kernel sum (≈ 2.6% at h = 1.3 Δx);
    /// printed for the record, not asserted beyond being small.
    #[test]
    fn plain_gradient_lattice_error_is_reported() {
        let (e_rho, e_u, _) = gradients_of_linear_fields(GradientKind::Plain, 0.0);
        println!("{DIM}D plain gradient relative error in the interior: density {e_rho:.4}, velocity {e_u:.4}");
        assert!(e_rho < 0.1 && e_u < 0.1);
    }
}
