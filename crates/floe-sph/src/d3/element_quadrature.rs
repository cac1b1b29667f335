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
pub fn for_each_point(p: &Vector, n: &Vector, size: f64, xa: &Vector, f: impl FnMut(Vector, f64)) {
    let (u, v) = plane_basis(n);
    for_each_point_in(p, &u, &v, size, xa, f);
}

/// [`for_each_point`] with the element's in-plane basis `(u, v)` (from [`plane_basis`]) given.
#[inline]
fn for_each_point_in(p: &Vector, u: &Vector, v: &Vector, size: f64, xa: &Vector, mut f: impl FnMut(Vector, f64)) {
    let half = 0.5 * size.sqrt();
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

/// Signed solid angle of the planar convex quadrilateral (c₀, c₁, c₂, c₃) seen from x,
/// positive on the side its normal `(c₁ − c₀) × (c₂ − c₀)` points to. Each of the triangles
/// (c₀, c₁, c₂) and (c₀, c₂, c₃) has `tan(Ω/2) = N/D` (Van Oosterom & Strackee 1983); their
/// half-angles are added as the argument of the product `(D₁ + iN₁)(D₂ + iN₂)`, so one atan2
/// serves both, which is exact because a plane convex polygon subtends |Ω| < 2π.
#[inline]
fn quadrilateral_solid_angle(x: &Vector, corners: &[Vector; 4]) -> f64 {
    let r = corners.map(|c| c - x);
    let l = r.map(|ri| ri.norm());
    let half_angle = |i: usize, j: usize, k: usize| {
        let numerator = r[i].dot(&r[j].cross(&r[k]));
        let denominator = l[i] * l[j] * l[k] + r[i].dot(&r[j]) * l[k] + r[i].dot(&r[k]) * l[j] + r[j].dot(&r[k]) * l[i];
        (numerator, denominator)
    };
    let (n1, d1) = half_angle(0, 1, 2);
    let (n2, d2) = half_angle(0, 2, 3);
    -2.0 * (n1 * d2 + d1 * n2).atan2(d1 * d2 - n1 * n2)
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
    let omega = quadrilateral_solid_angle(xa, &corners);
    let t0 = kernel.radial_tail(0.0);
    let mut smooth = 0.0;
    let mut integral = 0.0;
    for_each_point_in(p, &u, &v, size, xa, |x, w| {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// On the axis of a square of side a at height z, `Ω = 4 arctan(a² / (2z √(4z² + 2a²)))`, which
    /// tends to ±2π next to the plane: the case where one atan2 of the product must not wrap.
    #[test]
    fn square_solid_angle_matches_the_on_axis_formula_up_to_the_plane() {
        let a = 0.1;
        let h = 0.5 * a;
        let corners =
            [Vector::new(-h, -h, 0.0), Vector::new(h, -h, 0.0), Vector::new(h, h, 0.0), Vector::new(-h, h, 0.0)];
        for z in [3.0, 0.2, 0.05, 1e-3, 1e-7] {
            let exact = 4.0 * (a * a / (2.0 * z * (4.0 * z * z + 2.0 * a * a).sqrt())).atan();
            for (side, sign) in [(z, 1.0), (-z, -1.0)] {
                let omega = quadrilateral_solid_angle(&Vector::new(0.0, 0.0, side), &corners);
                assert!((omega - sign * exact).abs() < 1e-9, "z = {side}: Ω = {omega}, exact {}", sign * exact);
            }
        }
        // Off axis, near an edge and beyond the square: the sum of the two triangles' angles.
        let points = [
            Vector::new(0.049, 0.01, 1e-4),
            Vector::new(0.2, -0.03, 0.02),
            Vector::new(-0.04, 0.045, -0.003),
            Vector::new(0.0, 0.0, 1e-7),
            Vector::new(0.001, 0.0, -1e-6),
        ];
        for x in points {
            let tri = |i: usize, j: usize, k: usize| {
                let (ra, rb, rc) = (corners[i] - x, corners[j] - x, corners[k] - x);
                let (la, lb, lc) = (ra.norm(), rb.norm(), rc.norm());
                let d = la * lb * lc + ra.dot(&rb) * lc + ra.dot(&rc) * lb + rb.dot(&rc) * la;
                -2.0 * ra.dot(&rb.cross(&rc)).atan2(d)
            };
            let (omega, sum) = (quadrilateral_solid_angle(&x, &corners), tri(0, 1, 2) + tri(0, 2, 3));
            assert!((omega - sum).abs() < 1e-12, "x = {x:?}: Ω = {omega}, two triangles {sum}");
        }
    }
}
