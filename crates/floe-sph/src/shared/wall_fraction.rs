//! Semi-analytical wall quantities (Ferrand et al. 2013; METHOD-NOTES §11, second prototype):
//! the part `μ_ak` of particle a's kernel cut off by element k, so that the fluid fraction of
//! its support is `γ_a = 1 − Σ_k μ_ak`, and the wall gradient `G_ak = n_k ∫_{S_k} W dS` with
//! `∇γ_a = Σ_k G_ak`, integrated by Gauss quadrature over the element (the per-dimension
//! `element_quadrature` module; μ in 2D uses the angle form that stays exact near the wall).

use super::element_quadrature::for_each_point;
pub use super::element_quadrature::{cut_fraction, wall_terms};
use super::kernel::Kernel;
use super::math::Vector;

/// `G_ak = n_k ∫_{S_k} W(|x_a − x|) dS`, the element's share of `∇γ_a` (it replaces
/// `s_k W_ak n_k` of eq. 3.70 in the consistent treatment).
#[inline]
pub fn wall_gradient(kernel: &Kernel, xa: &Vector, p: &Vector, n: &Vector, size: f64) -> Vector {
    let mut integral = 0.0;
    for_each_point(p, n, size, xa, |x, w| integral += w * kernel.value((xa - x).norm()));
    n * integral
}

#[cfg(test)]
mod tests {
    use super::super::elements::Elements;
    use super::super::math::DIM;
    use super::*;
    use crate::config::KernelKind;

    /// Elements at spacing dx on the walls x = 0 and z = 0 of the quadrant x, z ≥ 0 (and y free
    /// in 3D), covering |coordinates| ≤ 4h around the origin.
    fn corner(dx: f64, extent: f64) -> Elements {
        let mut e = Elements::default();
        let n = (extent / dx).round() as i64;
        let cells: Vec<f64> = (-n..n).map(|i| (i as f64 + 0.5) * dx).collect();
        let size = dx.powi(DIM as i32 - 1);
        for &a in &cells {
            for &b in if DIM == 3 { &cells[..] } else { &cells[..1] } {
                for axis in [0, DIM - 1] {
                    let mut p = Vector::zeros();
                    let mut nrm = Vector::zeros();
                    nrm[axis] = 1.0;
                    let other = if axis == 0 { DIM - 1 } else { 0 };
                    p[other] = a;
                    if DIM == 3 {
                        p[1] = b;
                    }
                    if p[other] > 0.0 {
                        e.push(p, nrm, size, 0);
                    }
                }
            }
        }
        e
    }

    fn gamma(kernel: &Kernel, e: &Elements, x: &Vector) -> f64 {
        1.0 - (0..e.len()).map(|k| cut_fraction(kernel, x, &e.position[k], &e.normal[k], e.size[k])).sum::<f64>()
    }

    /// Brute-force fluid fraction in the quadrant: a fine midpoint sum of W over x, z > 0 on
    /// cells whose faces lie on the walls (so the cut is not smeared by half a cell).
    fn brute_gamma(kernel: &Kernel, x: &Vector) -> f64 {
        let m = if DIM == 2 { 800 } else { 240 };
        let l = kernel.support;
        let step = 2.0 * l / m as f64;
        let mut total = 0.0;
        let m = m + 1;
        let mut idx = [0usize; DIM];
        loop {
            let mut y = Vector::zeros();
            for i in 0..DIM {
                y[i] = ((x[i] - l) / step).floor() * step + (idx[i] as f64 + 0.5) * step;
            }
            if y[0] > 0.0 && y[DIM - 1] > 0.0 {
                total += kernel.value((y - x).norm());
            }
            let mut axis = 0;
            loop {
                if axis == DIM {
                    return total * step.powi(DIM as i32);
                }
                idx[axis] += 1;
                if idx[axis] < m {
                    break;
                }
                idx[axis] = 0;
                axis += 1;
            }
        }
    }

    #[test]
    fn fluid_fraction_matches_brute_force_near_a_wall_and_in_a_corner() {
        let dx = 0.1;
        let kernel = Kernel::new(KernelKind::Wendland, 1.3 * dx);
        let e = corner(dx, 6.0 * kernel.h);
        let far = 3.0 * kernel.h;
        let tol = 2e-3;
        // One wall: a flat wall gives γ = ½ on the wall itself, approached from d = Δx/4.
        for d in [1.5 * dx, 0.5 * dx, 0.25 * dx] {
            let mut x = Vector::from_element(far);
            x[DIM - 1] = d;
            let (g, b) = (gamma(&kernel, &e, &x), brute_gamma(&kernel, &x));
            assert!((g - b).abs() < tol, "wall, d = {d}: γ = {g}, brute force {b}");
        }
        // Corner (¼ at the corner itself).
        for d in [0.5 * dx, 1.0 * dx] {
            let mut x = Vector::from_element(far);
            x[0] = d;
            x[DIM - 1] = d;
            let (g, b) = (gamma(&kernel, &e, &x), brute_gamma(&kernel, &x));
            assert!((g - b).abs() < tol, "corner, d = {d}: γ = {g}, brute force {b}");
        }
        let near_wall = {
            let mut x = Vector::from_element(far);
            x[DIM - 1] = 0.02 * dx;
            gamma(&kernel, &e, &x)
        };
        assert!((near_wall - 0.5).abs() < 0.03, "γ next to a flat wall = {near_wall}");
    }

    #[test]
    fn combined_wall_terms_equal_the_separate_integrals() {
        let kernel = Kernel::new(KernelKind::Wendland, 0.13);
        let e = corner(0.1, 0.8);
        let x = Vector::from_element(0.07);
        for k in 0..e.len() {
            let (p, n, s) = (&e.position[k], &e.normal[k], e.size[k]);
            let (mu, g) = wall_terms(&kernel, &x, p, n, s);
            assert!((mu - cut_fraction(&kernel, &x, p, n, s)).abs() < 1e-14);
            assert!((g - wall_gradient(&kernel, &x, p, n, s)).norm() < 1e-12);
        }
    }

    #[test]
    fn wall_gradient_is_the_gradient_of_the_fluid_fraction() {
        let dx = 0.1;
        let kernel = Kernel::new(KernelKind::Wendland, 1.3 * dx);
        let e = corner(dx, 6.0 * kernel.h);
        let mut x = Vector::from_element(3.0 * kernel.h);
        x[0] = 0.7 * dx;
        x[DIM - 1] = 1.1 * dx;
        let g: Vector = (0..e.len()).map(|k| wall_gradient(&kernel, &x, &e.position[k], &e.normal[k], e.size[k])).sum();
        for i in 0..DIM {
            let mut step = Vector::zeros();
            step[i] = 1e-5;
            let fd = (gamma(&kernel, &e, &(x + step)) - gamma(&kernel, &e, &(x - step))) / 2e-5;
            assert!((fd - g[i]).abs() < 0.02 * g.norm() + 1e-9, "axis {i}: finite difference {fd}, Σ G {}", g[i]);
        }
    }
}
