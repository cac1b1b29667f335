//! Quadrature over one 3D boundary element. Elements carry only a centre, a normal and an area,
//! so each is integrated as a square of the same area in its plane, with 4×4 Gauss–Legendre
//! points on each of 1, 4, 16 or 64 sub-squares (more when the particle is closer than the
//! square's side). For the squares laid on boxes the shape is exact; for the sub-triangles of
//! meshes it is an approximation whose error falls off with the particle's distance.

use super::kernel::Kernel;
use super::math::Vector;

const NODES: [f64; 4] = [-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526];
const WEIGHTS: [f64; 4] = [0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538];

/// Two unit vectors spanning the plane normal to `n` (a fixed choice for each n).
#[inline]
pub fn plane_basis(n: &Vector) -> (Vector, Vector) {
    let helper = if n.x.abs() < 0.9 { Vector::x() } else { Vector::y() };
    let u = n.cross(&helper).normalize();
    (u, n.cross(&u))
}

/// Calls `f(point, weight)` at the quadrature points of the element as seen from `xa`
/// (weights sum to the area).
#[inline]
pub fn for_each_point(p: &Vector, n: &Vector, size: f64, xa: &Vector, mut f: impl FnMut(Vector, f64)) {
    let side = size.sqrt();
    let dist = (xa - p).dot(n).abs();
    // Sub-squares no larger than ≈ the distance, so the integrand's peak (width ≈ dist) is
    // resolved; 16 at most per side.
    let splits = ((2.0 * side / dist.max(1e-300)).ceil() as usize).clamp(1, 16);
    let (u, v) = plane_basis(n);
    let sub = side / splits as f64;
    let half = 0.5 * sub;
    for a in 0..splits {
        for b in 0..splits {
            let centre = p + u * ((a as f64 + 0.5) * sub - 0.5 * side) + v * ((b as f64 + 0.5) * sub - 0.5 * side);
            for i in 0..4 {
                for j in 0..4 {
                    f(centre + (u * NODES[i] + v * NODES[j]) * half, WEIGHTS[i] * WEIGHTS[j] * half * half);
                }
            }
        }
    }
}

/// `μ_ak` in the surface form `∫_{S_k} T(r) ((x_a − x)·n_k) / r³ dS`.
#[inline]
pub fn cut_fraction(kernel: &Kernel, xa: &Vector, p: &Vector, n: &Vector, size: f64) -> f64 {
    let mut mu = 0.0;
    for_each_point(p, n, size, xa, |x, w| {
        let d = xa - x;
        let r2 = d.norm_squared();
        if r2 < kernel.support_sq() && r2 > 0.0 {
            let r = r2.sqrt();
            mu += w * kernel.radial_tail(r) * d.dot(n) / (r2 * r);
        }
    });
    mu
}
