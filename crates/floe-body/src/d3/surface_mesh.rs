//! Triangle meshes of body surfaces in the body frame, for pictures and VTK output (not for
//! contacts, which use the exact shapes): parry's own tessellations where it has one, and a
//! surface of revolution for the dilated disc.

use super::glue::from_parry;
use super::math::{Rotation, Vector};
use super::shape::{BodyShape, Shape};
use std::f64::consts::{FRAC_PI_2, PI};

/// Vertices (body frame) and triangles (vertex indices, outward-facing for solids).
pub type SurfaceMesh = (Vec<Vector>, Vec<[u32; 3]>);

/// The surface of revolution about local z of the profile `(ρ, z)` (from the bottom pole
/// ρ = 0 to the top pole ρ = 0), with `segments` around the axis.
fn revolve(profile: &[(f64, f64)], segments: u32) -> SurfaceMesh {
    let n = segments.max(3);
    let rings = profile.len();
    let mut vertices = Vec::with_capacity(rings * n as usize);
    for &(rho, z) in profile {
        for k in 0..n {
            let a = 2.0 * PI * k as f64 / n as f64;
            vertices.push(Vector::new(rho * a.cos(), rho * a.sin(), z));
        }
    }
    let mut triangles = Vec::new();
    for r in 0..rings as u32 - 1 {
        for k in 0..n {
            let (a, b) = (r * n + k, r * n + (k + 1) % n);
            let (c, d) = (a + n, b + n);
            triangles.push([a, b, d]);
            triangles.push([a, d, c]);
        }
    }
    (vertices, triangles)
}

impl BodyShape {
    /// A triangle mesh of the surface in the body frame, `resolution` segments around curved
    /// parts; a half-space gives a square of side `2·half_space_extent` on its plane, centred
    /// on the body origin.
    pub fn surface_mesh(&self, resolution: u32, half_space_extent: f64) -> SurfaceMesh {
        let n = resolution.max(3);
        let turn = |(v, t): (Vec<super::parry::math::Vector>, Vec<[u32; 3]>), offset: Option<Rotation>| {
            let v = v.into_iter().map(|p| {
                let p = from_parry(p);
                match offset {
                    Some(r) => r * p,
                    None => p,
                }
            });
            (v.collect(), t)
        };
        let parry = self.parry();
        match self.shape() {
            Shape::Ball { .. } => turn(parry.as_ball().expect("a ball").to_trimesh(n, n / 2 + 1), None),
            Shape::Cuboid { .. } => turn(parry.as_cuboid().expect("a cuboid").to_trimesh(), None),
            Shape::ConvexHull { .. } => turn(parry.as_convex_polyhedron().expect("a hull").to_trimesh(), None),
            Shape::Cylinder { .. } => turn(parry.as_cylinder().expect("a cylinder").to_trimesh(n), Some(y_to_z())),
            Shape::Capsule { .. } => turn(parry.as_capsule().expect("a capsule").to_trimesh(n, n / 2 + 1), None),
            Shape::TriMesh { vertices, indices } => (vertices.clone(), indices.clone()),
            Shape::HalfSpace { normal } => {
                let helper = if normal.x.abs() < 0.9 { Vector::x() } else { Vector::y() };
                let u = normal.cross(&helper).normalize() * half_space_extent;
                let w = normal.cross(&u);
                (vec![-u - w, u - w, u + w, -u + w], vec![[0, 1, 2], [0, 2, 3]])
            }
            Shape::DilatedDisc { core_radius, border_radius } => {
                let arc = (n / 2).max(2);
                let mut profile = vec![(0.0, -border_radius)];
                for k in 0..=arc {
                    let phi = -FRAC_PI_2 + PI * k as f64 / arc as f64;
                    profile.push((core_radius + border_radius * phi.cos(), border_radius * phi.sin()));
                }
                profile.push((0.0, *border_radius));
                revolve(&profile, n)
            }
        }
    }
}

/// The turn that takes parry's `y` axis onto floe's local `z` (as in `shape.rs`).
fn y_to_z() -> Rotation {
    Rotation::from_axis_angle(&Vector::x_axis(), FRAC_PI_2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signed volume of a closed mesh by the divergence theorem.
    fn volume((v, t): &SurfaceMesh) -> f64 {
        t.iter().map(|[a, b, c]| v[*a as usize].dot(&v[*b as usize].cross(&v[*c as usize])) / 6.0).sum()
    }

    /// The meshes of the solids enclose (nearly) the shapes' volumes, outward-facing; the
    /// dilated disc's revolved surface within 1% at 48 segments.
    #[test]
    fn meshes_enclose_the_volumes_of_the_shapes() {
        let shapes = [
            Shape::Ball { radius: 0.3 },
            Shape::Cuboid { half_extents: Vector::new(0.1, 0.2, 0.3) },
            Shape::Cylinder { half_height: 0.2, radius: 0.1 },
            Shape::Capsule { half_height: 0.2, radius: 0.1 },
            Shape::DilatedDisc { core_radius: 0.1, border_radius: 0.025 },
            Shape::ConvexHull {
                points: vec![
                    Vector::new(0.0, 0.0, 0.0),
                    Vector::new(1.0, 0.0, 0.0),
                    Vector::new(0.0, 1.0, 0.0),
                    Vector::new(0.0, 0.0, 1.0),
                ],
            },
        ];
        for shape in shapes {
            let body = BodyShape::new(shape.clone()).unwrap();
            let exact = body.unit_mass_properties().unwrap().volume;
            let mesh = body.surface_mesh(48, 1.0);
            let v = volume(&mesh);
            assert!((v / exact - 1.0).abs() < 0.01, "{shape:?}: mesh {v} vs {exact}");
        }
        let axis_z = BodyShape::new(Shape::Cylinder { half_height: 0.5, radius: 0.1 }).unwrap().surface_mesh(16, 1.0);
        let top = axis_z.0.iter().map(|p| p.z).fold(f64::MIN, f64::max);
        assert!((top - 0.5).abs() < 1e-12, "the cylinder's axis is local z");
    }
}
