//! Boundary surface elements of body outlines in 2D (the x–z plane), in the body frame: the
//! segments through which a body will exchange pressure with the fluid (issue 5, item 1).
//!
//! Every element is a point on the outline with a unit normal pointing out of the body and a
//! length (per metre of span). Elements are laid at about the given spacing so that, for a
//! closed outline, the sums the fluid coupling relies on are exact to rounding:
//!
//! * `Σ s n = 0` (a closed outline has no net vector length);
//! * `Σ s x ⊗ n = V I` (divergence theorem for linear fields, `V` the area): a linear pressure
//!   field gives exactly the buoyancy `ρ g V` and no moment about the centroid; its trace is
//!   `Σ s x·n = 2 V`.
//!
//! Straight sides (rectangles, polygons, the sides of capsules) are split into equal segments
//! with one element at each midpoint, which integrates linear fields exactly. A disc gets `N ≥ 3`
//! equal arcs with an element at each arc's middle: for equally spaced angles `θ_k`,
//! `Σ n_k = 0` and `Σ n_k ⊗ n_k = (N/2) I`, so with lengths `2πR/N` the sums above are exact.
//!
//! The half discs of a capsule are not full circles. Its straight sides are cut into equal
//! segments, and each quarter circle (centre `(0, ±h)`) into `M = max(1, round(πr/(2s)))`
//! equal arcs `[α, β]` of the angle `θ` from the x axis (point `(r cos θ, h + r sin θ)`, normal
//! `(cos θ, sin θ)` in the upper right quarter), mirrored into the other three. A single point
//! on an arc cannot integrate all of `n` and `x ⊗ n` exactly, but the mirror symmetry in x and
//! in z makes `Σ s n` and the off-diagonal terms of `Σ s x ⊗ n` vanish, so only the two
//! diagonal terms are left. Their exact values on the arc are
//!
//! ```text
//! Z = ∫ z n_z ds = r [h (cos α − cos β) + r ∫ sin²θ dθ],    X = ∫ x n_x ds = r² ∫ cos²θ dθ,
//! ```
//!
//! and an element at angle `θ_e` with length `s_e` gives `s_e g_z(θ_e)` and `s_e g_x(θ_e)`, with
//! `g_z = (h + r sin θ) sin θ` and `g_x = r cos²θ`. Both are exact when `θ_e` solves
//! `X g_z(θ) = Z g_x(θ)` — a unique root in `[α, β]`, because `g_z/g_x` increases with `θ` and
//! `Z/X` is a weighted mean of it over the arc (weight `g_x ≥ 0`) — and `s_e = (Z + X)/(g_z + g_x)`.
//! The lengths fall short of the arc lengths by a relative `O((s/r)²)` (0.03 (s/r)² on the
//! arcs' total at fine spacings, up to 4.5% with a single arc per quarter); with the mirrors,
//! `Σ s x ⊗ n = V I` to rounding.
//!
//! Element counts (the ignored test `report` prints them with the errors):
//!
//! | shape (spacing = smallest size / 20) | elements |
//! |---|---|
//! | disc, radius 0.5, spacing 0.05 | 63 |
//! | rectangle 1 × 0.5, spacing 0.025 | 120 |
//! | capsule, half height 0.5, radius 0.25, spacing 0.025 | 144 |

use super::element_set::pieces;
pub use super::element_set::SurfaceElements;
use super::math::Vector;
use super::shape::{BodyShape, Shape};
use std::f64::consts::{FRAC_PI_2, PI};

/// Elements on the segment a→b, `n = max(1, round(|b − a|/s))` equal pieces with one element at
/// each midpoint; the normal is `(b − a)` turned by +90° (`left`) or −90°, normalised.
fn segment(out: &mut SurfaceElements, a: Vector, b: Vector, left: bool, spacing: f64) {
    let d = b - a;
    let len = d.norm();
    if len == 0.0 {
        return;
    }
    let normal = if left { Vector::new(-d.y, d.x) } else { Vector::new(d.y, -d.x) } / len;
    let n = pieces(len, spacing);
    for i in 0..n {
        out.push(a + d * ((i as f64 + 0.5) / n as f64), normal, len / n as f64);
    }
}

/// A closed polygon, counter-clockwise: normals on the right of the direction of travel.
fn polygon(out: &mut SurfaceElements, points: &[Vector], spacing: f64) {
    let m = points.len();
    let twice_area: f64 = (0..m).map(|i| points[i].perp(&points[(i + 1) % m])).sum();
    let mut ccw = points.to_vec();
    if twice_area < 0.0 {
        ccw.reverse();
    }
    for i in 0..m {
        segment(out, ccw[i], ccw[(i + 1) % m], false, spacing);
    }
}

/// A disc of radius `r`: `N = max(3, round(2πr/s))` equal arcs, one element in the middle of each.
fn disc(out: &mut SurfaceElements, r: f64, spacing: f64) {
    let n = pieces(2.0 * PI * r, spacing).max(3);
    for k in 0..n {
        let t = 2.0 * PI * (k as f64 + 0.5) / n as f64;
        let normal = Vector::new(t.cos(), t.sin());
        out.push(normal * r, normal, 2.0 * PI * r / n as f64);
    }
}

/// The capsule `|x| ≤ r` along its core `−h ≤ z ≤ h`, dilated by `r` (module documentation).
fn capsule(out: &mut SurfaceElements, h: f64, r: f64, spacing: f64) {
    let nz = pieces(2.0 * h, spacing);
    let dz = 2.0 * h / nz as f64;
    for k in 0..nz {
        let z = -h + (k as f64 + 0.5) * dz;
        out.push(Vector::new(r, z), Vector::new(1.0, 0.0), dz);
        out.push(Vector::new(-r, z), Vector::new(-1.0, 0.0), dz);
    }
    let m = pieces(FRAC_PI_2 * r, spacing);
    let g_z = |t: f64| (h + r * t.sin()) * t.sin();
    let g_x = |t: f64| r * t.cos() * t.cos();
    for j in 0..m {
        let a = FRAC_PI_2 * j as f64 / m as f64;
        let b = if j + 1 == m { FRAC_PI_2 } else { FRAC_PI_2 * (j + 1) as f64 / m as f64 };
        let (d, sum) = (b - a, a + b);
        let dsc = sum.cos() * d.sin(); // sin b cos b − sin a cos a
        let z_exact = r * (h * 2.0 * (0.5 * sum).sin() * (0.5 * d).sin() + r * 0.5 * (d - dsc));
        let x_exact = r * r * 0.5 * (d + dsc);
        let t = bisect(|t| x_exact * g_z(t) - z_exact * g_x(t), a, b);
        let size = (z_exact + x_exact) / (g_z(t) + g_x(t));
        for (sx, sz) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
            let normal = Vector::new(sx * t.cos(), sz * t.sin());
            out.push(Vector::new(sx * r * t.cos(), sz * (h + r * t.sin())), normal, size);
        }
    }
}

/// A root of the increasing function `f` in `[lo, hi]` by bisection (to the last bit).
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

impl BodyShape {
    /// Boundary surface elements of the body's outline, in the body frame, at spacing ≈
    /// `spacing` (lengths between about 0.5 and 1.5 `spacing`, except on polygon edges or
    /// capsule sides shorter than that, which get one element each). Normals point out of the
    /// body. For every solid
    /// shape `Σ s n = 0` and `Σ s x ⊗ n = V I` to rounding (see the module documentation).
    ///
    /// A polyline (a wall) gets elements on each segment a→b with the normal `(b − a)` turned by
    /// +90° (on the left of the direction of travel), the convention of the fluid's wall
    /// elements (`floe-sph`'s `wall_shapes::segment`), so a wall drawn for the fluid and as a body
    /// gets the same elements. A half-plane has no bounded outline: it is an error.
    ///
    /// # Errors
    ///
    /// A message naming the value when `spacing` is not positive and finite, is larger than
    /// the body (its [`BodyShape::characteristic_size`], or for a polyline its largest extent)
    /// or would give more than 10⁸ elements, and for half-planes.
    pub fn surface_elements(&self, spacing: f64) -> Result<SurfaceElements, String> {
        self.check_element_spacing(spacing)?;
        let mut out = SurfaceElements::default();
        match self.shape() {
            Shape::Ball { radius } => disc(&mut out, *radius, spacing),
            Shape::Cuboid { half_extents: e } => {
                let corners = [Vector::new(-e.x, -e.y), Vector::new(e.x, -e.y), *e, Vector::new(-e.x, e.y)];
                polygon(&mut out, &corners, spacing);
            }
            Shape::ConvexHull { .. } => {
                let hull = self.parry().as_convex_polygon().expect("a convex polygon");
                let points: Vec<_> = hull.points().iter().map(|p| Vector::new(p.x, p.y)).collect();
                polygon(&mut out, &points, spacing);
            }
            Shape::Capsule { half_height, radius } => capsule(&mut out, *half_height, *radius, spacing),
            Shape::Polyline { vertices } => {
                for w in vertices.windows(2) {
                    segment(&mut out, w[0], w[1], true, spacing);
                }
            }
            Shape::HalfSpace { .. } => unreachable!("handled above"),
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests;
