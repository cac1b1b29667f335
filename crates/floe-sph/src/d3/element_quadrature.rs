//! Quadrature over one 3D boundary element. Elements carry only a centre, a normal and an area,
//! so each is integrated as a square of the same area in its plane (Gauss–Legendre points).
//! For the squares laid on boxes the shape is exact; for the sub-triangles of meshes it is an
//! approximation whose error falls off with the particle's distance.

use super::kernel::Kernel;
use super::math::Vector;

const NODES: [f64; 4] = [-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526];
const WEIGHTS: [f64; 4] = [0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538];

/// Two unit vectors spanning the plane normal to `n`, with `u × v = n` (a fixed choice per n).
#[inline]
pub fn plane_basis(n: &Vector) -> (Vector, Vector) {
    let helper = if n.x.abs() < 0.9 { Vector::x() } else { Vector::y() };
    let u = n.cross(&helper).normalize();
    (u, n.cross(&u))
}

/// Calls `f(point, weight)` at Gauss–Legendre points of the element's square (weights sum to
/// the area): 4×4 points when `xa` is within 1.5 sides of the centre, 2×2 beyond, where the
/// smooth integrands used with it vary little across the element.
#[inline]
pub fn for_each_point(p: &Vector, n: &Vector, size: f64, xa: &Vector, mut f: impl FnMut(Vector, f64)) {
    let side = size.sqrt();
    let half = 0.5 * side;
    let (u, v) = plane_basis(n);
    if (xa - p).norm_squared() > 2.25 * size {
        const NODE: f64 = 0.577_350_269_189_625_8;
        let w = half * half;
        for (a, b) in [(-NODE, -NODE), (NODE, -NODE), (-NODE, NODE), (NODE, NODE)] {
            f(p + (u * a + v * b) * half, w);
        }
        return;
    }
    for i in 0..4 {
        for j in 0..4 {
            f(p + (u * NODES[i] + v * NODES[j]) * half, WEIGHTS[i] * WEIGHTS[j] * half * half);
        }
    }
}

/// Signed solid angle of the triangle (a, b, c) seen from x (Van Oosterom & Strackee 1983),
/// positive when x lies on the side its normal `(b − a) × (c − a)` points to.
#[inline]
fn triangle_solid_angle(x: &Vector, a: &Vector, b: &Vector, c: &Vector) -> f64 {
    let (ra, rb, rc) = (a - x, b - x, c - x);
    let (la, lb, lc) = (ra.norm(), rb.norm(), rc.norm());
    let numerator = ra.dot(&rb.cross(&rc));
    let denominator = la * lb * lc + ra.dot(&rb) * lc + ra.dot(&rc) * lb + rb.dot(&rc) * la;
    -2.0 * numerator.atan2(denominator)
}

/// `μ_ak = ∫ T(r) dΩ` over the solid angle of the element, written as
/// `T(0) Ω_k − ∫_{S_k} (T(0) − T(r)) ((x_a − x)·n_k)/r³ dS`: the exact solid angle of the square
/// carries the singular part, and the remaining integrand (≈ W(0)·d/3 near the wall) is smooth,
/// so few points suffice at any distance (see [`wall_terms`], which computes it with G_ak).
#[inline]
pub fn cut_fraction(kernel: &Kernel, xa: &Vector, p: &Vector, n: &Vector, size: f64) -> f64 {
    wall_terms(kernel, xa, p, n, size).0
}

/// `(μ_ak, G_ak)` together, sharing the quadrature points (see [`cut_fraction`] and
/// `wall_fraction::wall_gradient`).
#[inline]
pub fn wall_terms(kernel: &Kernel, xa: &Vector, p: &Vector, n: &Vector, size: f64) -> (f64, Vector) {
    let d = (xa - p).dot(n);
    if d.abs() >= kernel.support {
        return (0.0, Vector::zeros());
    }
    let half = 0.5 * size.sqrt();
    let (u, v) = plane_basis(n);
    let corners = [p - u * half - v * half, p + u * half - v * half, p + u * half + v * half, p - u * half + v * half];
    let omega = triangle_solid_angle(xa, &corners[0], &corners[1], &corners[2])
        + triangle_solid_angle(xa, &corners[0], &corners[2], &corners[3]);
    let t0 = kernel.radial_tail(0.0);
    let mut smooth = 0.0;
    let mut integral = 0.0;
    for_each_point(p, n, size, xa, |x, w| {
        let r = xa - x;
        let r2 = r.norm_squared();
        if r2 > 0.0 {
            let rr = r2.sqrt();
            smooth += w * (t0 - kernel.radial_tail(rr)) * r.dot(n) / (r2 * rr);
            integral += w * kernel.value(rr);
        }
    });
    (t0 * omega - smooth, n * integral)
}
