//! Elements on flat faces: convex polygons (faces of boxes and convex hulls) on a clipped grid,
//! and triangles of meshes cut as the fluid's wall builder cuts them.
//!
//! On a plane `n` is constant and `x ⊗ n` is linear in `x`, so pieces that tile the face, each
//! with its exact area at its exact centroid, integrate both exactly.

use super::super::element_set::pieces;
use super::super::math::{subdivide_triangle, Vector};
use super::SurfaceElements;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Pieces smaller than this many `s²` are merged into a neighbour, so `√area ≥ 0.5 s` where the
/// face allows it. A cell is under `1.25² s²` where the face is at least `1.5 s` across in both
/// directions (under `1.5 × 1.25 s²` otherwise), and grows by less than `0.25 s²` for each
/// small piece merged into it (in the tests, `√area ≤ 1.2 s` throughout).
const MERGE_BELOW: f64 = 0.25;

/// A piece of a face: its area and `area · centroid` in face coordinates, and the grid cells
/// it covers.
struct Piece {
    area: f64,
    moment: [f64; 2],
    cells: Vec<usize>,
}

/// Elements on the convex polygon `vertices` (in order around it, either way; coplanar), with
/// normal along `outward` (only its side matters).
///
/// The face's normal and area come from its vector area `½ Σ (v_i − v_0) × (v_(i+1) − v_0)`, so
/// the faces of a closed polyhedron add up to zero. The face is covered by a grid aligned
/// with its longest edge, `max(1, round(extent/s))` cells along each of its two directions, and
/// every cell is clipped to the polygon (Sutherland–Hodgman); a piece under a quarter of `s²`
/// is merged with its smallest neighbouring piece (a convex polygon meets both of two adjacent
/// cells across their common side, so the merged pieces are connected, and the centroid of
/// the union of pieces lies in their convex hull, hence on the face). Faces smaller than that
/// are one element.
pub(super) fn convex_polygon(out: &mut SurfaceElements, vertices: &[Vector], outward: &Vector, spacing: f64) {
    let k = vertices.len();
    let mut newell = Vector::zeros();
    for i in 1..k - 1 {
        newell += (vertices[i] - vertices[0]).cross(&(vertices[i + 1] - vertices[0])) * 0.5;
    }
    let mut v = vertices.to_vec();
    if newell.dot(outward) < 0.0 {
        v.reverse();
        newell = -newell;
    }
    let area = newell.norm();
    if area == 0.0 {
        return;
    }
    let n = newell / area;
    let longest = (0..k).map(|i| v[(i + 1) % k] - v[i]).max_by(|a, b| a.norm().total_cmp(&b.norm())).unwrap();
    let eu = (longest - n * longest.dot(&n)).normalize();
    let ev = n.cross(&eu);
    let offset = v.iter().map(|p| p.dot(&n)).sum::<f64>() / k as f64;
    let poly: Vec<[f64; 2]> = v.iter().map(|p| [p.dot(&eu), p.dot(&ev)]).collect();
    let lo = [0, 1].map(|c| poly.iter().map(|p| p[c]).fold(f64::INFINITY, f64::min));
    let hi = [0, 1].map(|c| poly.iter().map(|p| p[c]).fold(f64::NEG_INFINITY, f64::max));
    let cells = [0, 1].map(|c| pieces(hi[c] - lo[c], spacing));
    let h = [0, 1].map(|c| (hi[c] - lo[c]) / cells[c] as f64);
    let tol = 1e-14 * (hi[0] - lo[0] + hi[1] - lo[1]).powi(2);
    let mut owner: Vec<Option<usize>> = vec![None; cells[0] * cells[1]];
    let mut parts: Vec<Piece> = Vec::new();
    for i in 0..cells[0] {
        for j in 0..cells[1] {
            // Neighbouring cells share their sides to the bit.
            let edge = |c: usize, i: usize| if i == cells[c] { hi[c] } else { lo[c] + h[c] * i as f64 };
            let ([u0, v0], [u1, v1]) = ([edge(0, i), edge(1, j)], [edge(0, i + 1), edge(1, j + 1)]);
            let cell = vec![[u0, v0], [u1, v0], [u1, v1], [u0, v1]];
            let piece = clip(cell, &poly, tol);
            let (a, m) = area_moment(&piece, [0.5 * (u0 + u1), 0.5 * (v0 + v1)]);
            if a > 1e-12 * h[0] * h[1] {
                owner[i * cells[1] + j] = Some(parts.len());
                parts.push(Piece { area: a, moment: m, cells: vec![i * cells[1] + j] });
            }
        }
    }
    merge_small(&mut parts, &mut owner, cells, MERGE_BELOW * spacing * spacing);
    for p in parts.iter().filter(|p| p.area > 0.0) {
        let (cu, cv) = (p.moment[0] / p.area, p.moment[1] / p.area);
        out.push(eu * cu + ev * cv + n * offset, n, p.area);
    }
}

/// The convex polygon `subject` clipped to the counter-clockwise convex polygon `clip`.
fn clip(mut subject: Vec<[f64; 2]>, clip: &[[f64; 2]], tol: f64) -> Vec<[f64; 2]> {
    let k = clip.len();
    for e in 0..k {
        let (a, b) = (clip[e], clip[(e + 1) % k]);
        let side = |p: &[f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        if subject.iter().all(|p| side(p) >= -tol) {
            continue;
        }
        let mut next = Vec::with_capacity(subject.len() + 1);
        for i in 0..subject.len() {
            let (p, q) = (subject[i], subject[(i + 1) % subject.len()]);
            let (sp, sq) = (side(&p), side(&q));
            if sp >= -tol {
                next.push(p);
            }
            if (sp >= -tol) != (sq >= -tol) {
                let t = sp / (sp - sq);
                next.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
        subject = next;
        if subject.len() < 3 {
            return Vec::new();
        }
    }
    subject
}

/// Area and `area · centroid` of a polygon (shoelace, about `origin` for accuracy).
fn area_moment(poly: &[[f64; 2]], origin: [f64; 2]) -> (f64, [f64; 2]) {
    let (mut a, mut mu, mut mv) = (0.0, 0.0, 0.0);
    for i in 0..poly.len() {
        let p = [poly[i][0] - origin[0], poly[i][1] - origin[1]];
        let q = [poly[(i + 1) % poly.len()][0] - origin[0], poly[(i + 1) % poly.len()][1] - origin[1]];
        let c = p[0] * q[1] - q[0] * p[1];
        a += 0.5 * c;
        mu += (p[0] + q[0]) * c / 6.0;
        mv += (p[1] + q[1]) * c / 6.0;
    }
    (a, [mu + a * origin[0], mv + a * origin[1]])
}

/// Merges every piece under `min_area` into its smallest neighbour across a cell side, smallest
/// first, until each is large enough or has no neighbour left. Merged pieces get zero area.
fn merge_small(parts: &mut [Piece], owner: &mut [Option<usize>], cells: [usize; 2], min_area: f64) {
    // Positive floats order as their bits.
    let mut heap: BinaryHeap<Reverse<(u64, usize)>> = BinaryHeap::new();
    for (p, part) in parts.iter().enumerate() {
        if part.area < min_area {
            heap.push(Reverse((part.area.to_bits(), p)));
        }
    }
    while let Some(Reverse((bits, p))) = heap.pop() {
        if parts[p].area != f64::from_bits(bits) {
            continue; // merged away, or grown since it was queued
        }
        let target = parts[p]
            .cells
            .iter()
            .flat_map(|&c| neighbours(c, cells))
            .filter_map(|c| owner[c])
            .filter(|&q| q != p)
            .min_by(|&a, &b| parts[a].area.total_cmp(&parts[b].area));
        let Some(q) = target else { continue }; // the whole face: one element
        let moved = std::mem::take(&mut parts[p].cells);
        for &c in &moved {
            owner[c] = Some(q);
        }
        let (a, m) = (parts[p].area, parts[p].moment);
        parts[p].area = 0.0;
        let part = &mut parts[q];
        part.area += a;
        part.moment = [part.moment[0] + m[0], part.moment[1] + m[1]];
        part.cells.extend(moved);
        if part.area < min_area {
            heap.push(Reverse((part.area.to_bits(), q)));
        }
    }
}

/// The cells sharing a side with cell `c` of a grid of `cells[0] × cells[1]` (row-major).
fn neighbours(c: usize, cells: [usize; 2]) -> impl Iterator<Item = usize> {
    let (i, j) = (c / cells[1], c % cells[1]);
    [
        (i > 0).then(|| c - cells[1]),
        (i + 1 < cells[0]).then(|| c + cells[1]),
        (j > 0).then(|| c - 1),
        (j + 1 < cells[1]).then(|| c + 1),
    ]
    .into_iter()
    .flatten()
}

/// Elements on the triangle (a, b, c) as the fluid's walls get them (`floe-sph`'s
/// `wall_shapes::triangle`): `n²` similar triangles with `n = ceil(longest edge / s)`, one
/// element at each centroid, normal `(b − a) × (c − a)` normalised.
pub(super) fn triangle(out: &mut SurfaceElements, a: Vector, b: Vector, c: Vector, spacing: f64) {
    let normal = (b - a).cross(&(c - a));
    let area = 0.5 * normal.norm();
    if area <= 0.0 {
        return;
    }
    let normal = normal / (2.0 * area);
    subdivide_triangle(a, b, c, spacing, |centroid, count| out.push(centroid, normal, area / count));
}
