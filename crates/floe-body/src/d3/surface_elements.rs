//! Boundary surface elements of body surfaces in 3D, in the body frame: the patches through
//! which a body will exchange pressure with the fluid (issue 5, item 1).
//!
//! Every element is a point on the surface with a unit normal pointing out of the body and an
//! area. Elements are laid at about the given spacing so that, for a closed surface, the sums
//! the fluid coupling relies on are exact to rounding:
//!
//! * `Σ s n = 0` (a closed surface has no net vector area);
//! * `Σ s x ⊗ n = V I` (divergence theorem for linear fields, `V` the volume): a linear pressure
//!   field, in any direction, gives exactly the buoyancy `ρ g V` and no moment about the
//!   centroid; its trace is `Σ s x·n = 3 V`.
//!
//! Flat faces (boxes, convex hulls, the ends of cylinders, the faces of dilated discs) are tiled
//! with pieces carrying their exact areas at their exact centroids (module `flat`, and
//! `revolved::flat_disc` for discs). Curved surfaces are surfaces of revolution about local z,
//! cut into rings whose heights and sizes make every ring's sums exact (module `revolved`, whose
//! documentation has the derivations): cylinder sides at mid-heights; spheres, capsule ends and
//! the rim of a dilated disc by a two-height rule per band.
//!
//! Element counts (the ignored test `report` prints them with the errors):
//!
//! | shape (spacing = smallest size / 20) | elements |
//! |---|---|
//! | ball, radius 0.5, spacing 0.05 | 1 260 |
//! | box 1 × 0.5 × 0.25, spacing 0.0125 | 11 200 |
//! | cylinder, radius 0.25, height 1, spacing 0.025 | 3 148 |
//! | capsule, radius 0.25, core 1, spacing 0.025 | 3 780 |
//! | dilated disc, core radius 1, border radius 0.25, spacing 0.025 | 19 206 |
//! | tetrahedron (0, e_x, e_y, e_z), spacing 0.05 | 978 |

mod flat;
mod revolved;
#[cfg(test)]
mod tests;

pub use super::element_set::SurfaceElements;
use super::glue::from_parry;
use super::math::Vector;
use super::shape::{BodyShape, Shape};
use revolved::{flat_disc, Arc};
use std::f64::consts::PI;

/// The upper quarter arc (`θ ∈ [0, π/2]`, centre `(ρ0, z0)`) and the lower one (`[−π/2, 0]`,
/// centre `(ρ0, −z0)`) of profile circles of radius `a`, each with `atom` folded in at its pole.
fn quarter_arcs(out: &mut SurfaceElements, rho0: f64, z0: f64, a: f64, atom: f64, spacing: f64) {
    for up in [true, false] {
        let z0 = if up { z0 } else { -z0 };
        revolved::arc(out, &Arc { rho0, z0, a, up, atom }, spacing);
    }
}

impl BodyShape {
    /// Boundary surface elements of the body's surface, in the body frame, at spacing ≈
    /// `spacing`: `√area` between about 0.45 and 1.2 `spacing` (never above 1.5; smaller only on
    /// a face, or a capsule's side, that is itself smaller). Normals point out of the body. For
    /// every solid shape `Σ s n = 0` and `Σ s x ⊗ n = V I` to rounding (see the module
    /// documentation); on curved surfaces every ring of elements is exact on its own.
    ///
    /// A triangle mesh (a wall) gets its triangles cut as the fluid's wall elements are
    /// (`floe-sph`'s `wall_shapes::triangle`: `n²` similar triangles, normal `(b − a) × (c − a)`,
    /// counter-clockwise seen from the fluid), so a wall drawn for the fluid and as a body gets
    /// the same elements; their sizes follow the triangles' shapes. A half-space has no bounded
    /// surface: it is an error.
    ///
    /// # Errors
    ///
    /// A message naming the value when `spacing` is not positive and finite, is larger than
    /// the body (its [`BodyShape::characteristic_size`], or for a mesh its largest extent) or
    /// would give more than 10⁸ elements, and for half-spaces.
    pub fn surface_elements(&self, spacing: f64) -> Result<SurfaceElements, String> {
        self.check_element_spacing(spacing)?;
        let mut out = SurfaceElements::default();
        let s = spacing;
        match self.shape() {
            Shape::Ball { radius } => quarter_arcs(&mut out, 0.0, 0.0, *radius, 0.0, s),
            Shape::Cuboid { half_extents: h } => {
                for axis in 0..3 {
                    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                    for sign in [1.0, -1.0] {
                        let corner = |a: f64, b: f64| {
                            let mut p = Vector::zeros();
                            p[axis] = sign * h[axis];
                            p[u] = a * h[u];
                            p[v] = b * h[v];
                            p
                        };
                        let face = [corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
                        let mut outward = Vector::zeros();
                        outward[axis] = sign;
                        flat::convex_polygon(&mut out, &face, &outward, s);
                    }
                }
            }
            Shape::ConvexHull { .. } => {
                let hull = self.parry().as_convex_polyhedron().expect("a convex polyhedron");
                let (points, adjacent) = (hull.points(), hull.vertices_adj_to_face());
                for face in hull.faces() {
                    let (first, count) = (face.first_vertex_or_edge as usize, face.num_vertices_or_edges as usize);
                    let v: Vec<_> =
                        adjacent[first..first + count].iter().map(|&i| from_parry(points[i as usize])).collect();
                    flat::convex_polygon(&mut out, &v, &from_parry(face.normal), s);
                }
            }
            Shape::Cylinder { half_height: h, radius: r } => {
                revolved::cylinder_side(&mut out, *r, -h, *h, s);
                flat_disc(&mut out, *r, *h, true, s);
                flat_disc(&mut out, *r, -h, false, s);
            }
            Shape::Capsule { half_height: h, radius: r } => {
                revolved::cylinder_side(&mut out, *r, -h, *h, s);
                quarter_arcs(&mut out, 0.0, *h, *r, 0.0, s);
            }
            Shape::DilatedDisc { core_radius: rc, border_radius: r } => {
                // Flat faces of their own when they are at least half a spacing across,
                // otherwise folded into the rim's polar bands (see `revolved::Arc`).
                if *rc >= 0.5 * s {
                    flat_disc(&mut out, *rc, *r, true, s);
                    flat_disc(&mut out, *rc, -r, false, s);
                    quarter_arcs(&mut out, *rc, 0.0, *r, 0.0, s);
                } else {
                    quarter_arcs(&mut out, *rc, 0.0, *r, PI * rc * rc, s);
                }
            }
            Shape::TriMesh { vertices, indices } => {
                for t in indices {
                    let [a, b, c] = t.map(|i| vertices[i as usize]);
                    flat::triangle(&mut out, a, b, c, s);
                }
            }
            Shape::HalfSpace { .. } => unreachable!("handled above"),
        }
        Ok(out)
    }
}
