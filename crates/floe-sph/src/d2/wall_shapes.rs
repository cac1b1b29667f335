//! Laying boundary elements on 2D wall shapes: segments, polylines and rectangular tanks.

use super::elements::Elements;
use super::math::Vector;

/// Elements on the segment a→b at spacing ≈ `spacing` (at least one), each of length
/// |b − a|/n. The normal is the left-hand normal of a→b (the tangent turned by +90°), so a
/// counter-clockwise polygon has its normals pointing inward.
pub fn segment(a: Vector, b: Vector, spacing: f64) -> Elements {
    let mut out = Elements::default();
    let d = b - a;
    let len = d.norm();
    let n = ((len / spacing).round() as usize).max(1);
    let normal = Vector::new(-d.y, d.x) / len;
    for i in 0..n {
        let t = (i as f64 + 0.5) / n as f64;
        out.push(a + d * t, normal, len / n as f64, 0);
    }
    out
}

/// Elements along a polyline through `points` (closed: back to the first point), normals on
/// the left of the direction of travel.
pub fn polyline(points: &[Vector], closed: bool, spacing: f64) -> Elements {
    let mut out = Elements::default();
    let m = points.len();
    let segments = if closed { m } else { m.saturating_sub(1) };
    for i in 0..segments {
        out.append(segment(points[i], points[(i + 1) % m], spacing), 0);
    }
    out
}

/// The walls of a rectangular tank `lower`–`upper` with normals pointing inside; with
/// `open_top` the top side is left out.
pub fn box_walls(lower: Vector, upper: Vector, spacing: f64, open_top: bool) -> Elements {
    let corners = [lower, Vector::new(upper.x, lower.y), upper, Vector::new(lower.x, upper.y)];
    let mut out = Elements::default();
    for i in 0..4 {
        if open_top && i == 2 {
            continue;
        }
        out.append(segment(corners[i], corners[(i + 1) % 4], spacing), 0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tank_normals_point_inside_and_sizes_add_up() {
        let e = box_walls(Vector::new(0.0, 0.0), Vector::new(2.0, 1.0), 0.1, false);
        assert!((e.total_size() - 6.0).abs() < 1e-12);
        let centre = Vector::new(1.0, 0.5);
        for k in 0..e.len() {
            assert!(e.normal[k].dot(&(centre - e.position[k])) > 0.0);
        }
        assert_eq!(e.len(), 60);
    }
}
