//! Laying boundary elements on 3D wall shapes: triangles, triangle meshes, rectangles and
//! box tanks.

use super::elements::Elements;
use super::math::{subdivide_triangle, Vector};

/// Elements on the triangle (a, b, c): it is cut into n² similar triangles with n chosen so
/// that their edges are no longer than ≈ `spacing`; one element at each centroid. The normal is
/// `(b − a) × (c − a)`, normalised (counter-clockwise seen from the fluid).
pub fn triangle(a: Vector, b: Vector, c: Vector, spacing: f64) -> Elements {
    let mut out = Elements::default();
    let normal = (b - a).cross(&(c - a));
    let area = 0.5 * normal.norm();
    if area <= 0.0 {
        return out;
    }
    subdivide_triangle(a, b, c, spacing, |centroid, count| out.push(centroid, normal, area / count, 0));
    out
}

/// Elements on every triangle of a mesh (`triangles` index `vertices`).
pub fn mesh(vertices: &[Vector], triangles: &[[usize; 3]], spacing: f64) -> Elements {
    let mut out = Elements::default();
    for t in triangles {
        out.append(triangle(vertices[t[0]], vertices[t[1]], vertices[t[2]], spacing), 0);
    }
    out
}

/// Signed volume enclosed by a triangle mesh (positive when its triangles are counter-clockwise
/// seen from outside, i.e. their normals point out).
pub fn signed_volume(vertices: &[Vector], triangles: &[[usize; 3]]) -> f64 {
    triangles.iter().map(|t| vertices[t[0]].dot(&vertices[t[1]].cross(&vertices[t[2]])) / 6.0).sum()
}

/// Elements on the parallelogram `corner + s·edge_u + t·edge_v` (s, t ∈ [0, 1]) on a grid of
/// cells no larger than ≈ `spacing`, with normal `edge_u × edge_v`.
pub fn rectangle(corner: Vector, edge_u: Vector, edge_v: Vector, spacing: f64) -> Elements {
    let mut out = Elements::default();
    let normal = edge_u.cross(&edge_v);
    let nu = ((edge_u.norm() / spacing).round() as usize).max(1);
    let nv = ((edge_v.norm() / spacing).round() as usize).max(1);
    let size = normal.norm() / (nu * nv) as f64;
    for i in 0..nu {
        for j in 0..nv {
            let s = (i as f64 + 0.5) / nu as f64;
            let t = (j as f64 + 0.5) / nv as f64;
            out.push(corner + edge_u * s + edge_v * t, normal, size, 0);
        }
    }
    out
}

/// The six (five with `open_top`) walls of a box tank `lower`–`upper`, normals inside.
pub fn box_walls(lower: Vector, upper: Vector, spacing: f64, open_top: bool) -> Elements {
    let d = upper - lower;
    let (ex, ey, ez) = (Vector::new(d.x, 0.0, 0.0), Vector::new(0.0, d.y, 0.0), Vector::new(0.0, 0.0, d.z));
    // Each face: corner and two edges ordered so that u × v points inside.
    let faces = [
        (lower, ex, ey),   // bottom, normal +z
        (lower, ez, ex),   // y = lower, normal +y
        (lower, ey, ez),   // x = lower, normal +x
        (upper, -ey, -ex), // top, normal −z
        (upper, -ex, -ez), // y = upper, normal −y
        (upper, -ez, -ey), // x = upper, normal −x
    ];
    let mut out = Elements::default();
    for (i, (corner, u, v)) in faces.into_iter().enumerate() {
        if open_top && i == 3 {
            continue;
        }
        out.append(rectangle(corner, u, v, spacing), 0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_normals_point_inside_and_areas_add_up() {
        let e = box_walls(Vector::zeros(), Vector::new(1.0, 2.0, 0.5), 0.1, false);
        assert!((e.total_size() - 2.0 * (2.0 + 0.5 + 1.0)).abs() < 1e-12);
        let centre = Vector::new(0.5, 1.0, 0.25);
        for k in 0..e.len() {
            assert!(e.normal[k].dot(&(centre - e.position[k])) > 0.0, "element {k}");
        }
    }

    #[test]
    fn triangle_subdivision_covers_the_area() {
        let e = triangle(Vector::zeros(), Vector::new(1.0, 0.0, 0.0), Vector::new(0.0, 1.0, 0.0), 0.1);
        assert_eq!(e.len(), 225); // longest edge √2 → n = 15
        assert!((e.total_size() - 0.5).abs() < 1e-12);
        let centroid = e.position.iter().fold(Vector::zeros(), |s, p| s + p) / e.len() as f64;
        assert!((centroid - Vector::new(1.0 / 3.0, 1.0 / 3.0, 0.0)).norm() < 1e-12);
    }
}
