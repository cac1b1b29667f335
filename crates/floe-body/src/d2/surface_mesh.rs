//! Outlines of body surfaces in the body frame (x–z plane), for pictures and VTK output (not
//! for contacts, which use the exact shapes): parry's own polylines where it has one.

use super::glue::from_parry;
use super::math::Vector;
use super::shape::{BodyShape, Shape};

/// Vertices (body frame) and segments (pairs of vertex indices; closed outlines for solids).
pub type SurfaceMesh = (Vec<Vector>, Vec<[u32; 2]>);

/// The closed polyline through `points` in order.
fn closed(points: Vec<Vector>) -> SurfaceMesh {
    let n = points.len() as u32;
    (points, (0..n).map(|k| [k, (k + 1) % n]).collect())
}

impl BodyShape {
    /// The outline of the body in its frame, `resolution` segments around curved parts; a
    /// half-plane gives a segment of length `2·half_space_extent` on its line, centred on the
    /// body origin.
    pub fn surface_mesh(&self, resolution: u32, half_space_extent: f64) -> SurfaceMesh {
        let n = resolution.max(3);
        let parry = self.parry();
        let points = |v: Vec<super::parry::math::Vector>| v.into_iter().map(from_parry).collect();
        match self.shape() {
            Shape::Ball { .. } => closed(points(parry.as_ball().expect("a disc").to_polyline(n))),
            Shape::Cuboid { .. } => closed(points(parry.as_cuboid().expect("a rectangle").to_polyline())),
            Shape::ConvexHull { .. } => {
                closed(parry.as_convex_polygon().expect("a polygon").points().iter().map(|p| from_parry(*p)).collect())
            }
            Shape::Capsule { .. } => closed(points(parry.as_capsule().expect("a capsule").to_polyline(n / 2 + 1))),
            Shape::Polyline { vertices } => {
                let k = vertices.len() as u32;
                (vertices.clone(), (1..k).map(|i| [i - 1, i]).collect())
            }
            Shape::HalfSpace { normal } => {
                let t = Vector::new(-normal.y, normal.x) * half_space_extent;
                (vec![-t, t], vec![[0, 1]])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Area enclosed by a closed outline (shoelace), positive when counter-clockwise.
    fn area((v, s): &SurfaceMesh) -> f64 {
        s.iter().map(|[a, b]| 0.5 * (v[*a as usize].x * v[*b as usize].y - v[*b as usize].x * v[*a as usize].y)).sum()
    }

    /// The outlines of the solids enclose (nearly) their areas, counter-clockwise.
    #[test]
    fn outlines_enclose_the_areas_of_the_shapes() {
        let shapes = [
            Shape::Ball { radius: 0.3 },
            Shape::Cuboid { half_extents: Vector::new(0.1, 0.2) },
            Shape::Capsule { half_height: 0.2, radius: 0.1 },
            Shape::ConvexHull { points: vec![Vector::new(0.0, 0.0), Vector::new(1.0, 0.0), Vector::new(0.0, 1.0)] },
        ];
        for shape in shapes {
            let body = BodyShape::new(shape.clone()).unwrap();
            let exact = body.unit_mass_properties().unwrap().volume;
            let a = area(&body.surface_mesh(64, 1.0));
            assert!((a / exact - 1.0).abs() < 0.01, "{shape:?}: outline {a} vs {exact}");
        }
    }
}
