//! Quadrature over one 2D boundary element: the segment of length s centred at p, normal n.

use super::kernel::Kernel;
use super::math::Vector;

const NODES: [f64; 4] = [0.1834346424956498, 0.525532409916329, 0.7966664774136267, 0.9602898564975363];
const WEIGHTS: [f64; 4] = [0.362683783378362, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763];

/// Calls `f(point, weight)` at the 8 Gauss–Legendre points of the segment (weights sum to its
/// length); the kernel integrands along a segment are smooth, so `_xa` is not needed.
#[inline]
pub fn for_each_point(p: &Vector, n: &Vector, size: f64, _xa: &Vector, mut f: impl FnMut(Vector, f64)) {
    let half = 0.5 * size;
    let t = Vector::new(-n.y, n.x) * half;
    for i in 0..4 {
        f(p + t * NODES[i], WEIGHTS[i] * half);
        f(p - t * NODES[i], WEIGHTS[i] * half);
    }
}

/// `μ_ak` in the angle form that stays exact as the particle nears the segment:
/// `μ = sign(d) ∫_{φ1}^{φ2} T(|d| / cos φ) dφ`, with d the signed distance of x_a from the
/// segment's line (positive on the fluid side) and φ the angle from the normal, integrated
/// with 8 Gauss–Legendre points.
#[inline]
pub fn cut_fraction(kernel: &Kernel, xa: &Vector, p: &Vector, n: &Vector, size: f64) -> f64 {
    let rel = xa - p;
    let d = rel.dot(n);
    let t = Vector::new(-n.y, n.x);
    let foot = rel.dot(&t); // the foot of x_a on the line, in the segment's coordinate
    let dist = d.abs();
    if dist >= kernel.support || dist == 0.0 {
        return 0.0;
    }
    let (phi1, phi2) = ((-0.5 * size - foot).atan2(dist), (0.5 * size - foot).atan2(dist));
    let (mid, half) = (0.5 * (phi1 + phi2), 0.5 * (phi2 - phi1));
    let mut mu = 0.0;
    for i in 0..4 {
        for s in [-1.0, 1.0] {
            let phi = mid + s * half * NODES[i];
            mu += WEIGHTS[i] * kernel.radial_tail(dist / phi.cos());
        }
    }
    d.signum() * mu * half
}

/// `(μ_ak, G_ak)` of the segment: μ in the angle form, `G = n ∫ W dl` on the Gauss points.
#[inline]
pub fn wall_terms(kernel: &Kernel, xa: &Vector, p: &Vector, n: &Vector, size: f64) -> (f64, Vector) {
    let mut integral = 0.0;
    for_each_point(p, n, size, xa, |x, w| integral += w * kernel.value((xa - x).norm()));
    (cut_fraction(kernel, xa, p, n, size), n * integral)
}
