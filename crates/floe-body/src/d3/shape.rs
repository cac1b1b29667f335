//! Body shapes in 3D and their parry counterparts.
//!
//! Axisymmetric shapes (cylinder, capsule, dilated disc) have their axis along the body's
//! local `z` (vertical for an unrotated body: a pier, a floe lying flat); parry puts them
//! along `y`, so their parry shape sits in a frame turned +90° about `x`.

use super::checks::{finite_points, positive};
use super::dilated_disc::DilatedDisc;
use super::glue::{from_parry, pose, to_parry};
use super::mass::MassProperties;
use super::math::{Matrix, Rotation, Vector};
use super::parry::math::Pose;
use super::parry::shape::{Shape as ParryShape, SharedShape};
use std::f64::consts::FRAC_PI_2;

/// The geometric shape of a body, in the body frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Sphere of `radius`, centred on the origin.
    Ball {
        /// Radius, m.
        radius: f64,
    },
    /// Box with `half_extents` along the local axes, centred on the origin.
    Cuboid {
        /// Half-sizes along x, y, z, m.
        half_extents: Vector,
    },
    /// Convex hull of `points` (wedges, blocks, any polyhedron).
    ConvexHull {
        /// Points whose hull is the body, m.
        points: Vec<Vector>,
    },
    /// Circular cylinder about local `z`, centred on the origin.
    Cylinder {
        /// Half the length along the axis, m.
        half_height: f64,
        /// Radius, m.
        radius: f64,
    },
    /// Capsule about local `z`: a segment of half-length `half_height` dilated by `radius`.
    Capsule {
        /// Half the length of the core segment, m.
        half_height: f64,
        /// Radius, m.
        radius: f64,
    },
    /// Triangle mesh (static walls only: it has no volume of its own).
    TriMesh {
        /// Vertex positions, m.
        vertices: Vec<Vector>,
        /// Triangles as triples of vertex indices.
        indices: Vec<[u32; 3]>,
    },
    /// Half-space `{x : x·normal ≤ 0}` in the body frame (static walls only).
    HalfSpace {
        /// Outward normal (pointing away from the solid), normalised on construction.
        normal: Vector,
    },
    /// Flat circular core of radius `core_radius` in the local x–y plane dilated by a sphere
    /// of radius `border_radius` (Hopkins 1996; thesis §6.2.4).
    DilatedDisc {
        /// Radius of the flat core, m.
        core_radius: f64,
        /// Radius of the dilating sphere (half the thickness), m.
        border_radius: f64,
    },
}

/// A validated shape with its parry shape and its mass properties at unit density.
#[derive(Clone)]
pub struct BodyShape {
    shape: Shape,
    parry: SharedShape,
    offset: Option<Rotation>,
    unit: Option<MassProperties>,
}

impl std::fmt::Debug for BodyShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BodyShape").field("shape", &self.shape).finish()
    }
}

/// The turn that takes parry's `y` axis onto floe's local `z`.
fn y_to_z() -> Rotation {
    Rotation::from_axis_angle(&Vector::x_axis(), FRAC_PI_2)
}

fn unit_from_parry(parry: &SharedShape, volume: f64, offset: Option<Rotation>) -> MassProperties {
    let mp = parry.mass_properties(1.0);
    let m = mp.reconstruct_inertia_matrix();
    let mut inertia = Matrix::from_fn(|i, j| m.col(j)[i]);
    let mut com = from_parry(mp.local_com);
    if let Some(r) = offset {
        let r = r.to_rotation_matrix();
        inertia = r.matrix() * inertia * r.matrix().transpose();
        com = r * com;
    }
    MassProperties { volume, mass: mp.mass(), local_com: com, inertia }
}

impl BodyShape {
    /// Checks `shape` and builds its parry shape; the message names the bad value.
    pub fn new(shape: Shape) -> Result<Self, String> {
        let (parry, offset, volume_override) = match &shape {
            Shape::Ball { radius } => (SharedShape::ball(positive("radius", *radius)?), None, None),
            Shape::Cuboid { half_extents } => {
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    positive(&format!("half_extents.{axis}"), half_extents[k])?;
                }
                (SharedShape::cuboid(half_extents.x, half_extents.y, half_extents.z), None, None)
            }
            Shape::ConvexHull { points } => {
                finite_points("points", points)?;
                if points.len() < 4 {
                    return Err(format!("a convex hull needs at least 4 points, got {}", points.len()));
                }
                let p: Vec<_> = points.iter().map(to_parry).collect();
                let hull = SharedShape::convex_hull(&p).ok_or("the points of the convex hull are degenerate (flat)")?;
                (hull, None, None)
            }
            Shape::Cylinder { half_height, radius } => {
                let s = SharedShape::cylinder(positive("half_height", *half_height)?, positive("radius", *radius)?);
                (s, Some(y_to_z()), None)
            }
            Shape::Capsule { half_height, radius } => (
                SharedShape::capsule_z(positive("half_height", *half_height)?, positive("radius", *radius)?),
                None,
                None,
            ),
            Shape::TriMesh { vertices, indices } => {
                finite_points("vertices", vertices)?;
                if let Some(t) = indices.iter().find(|t| t.iter().any(|&i| i as usize >= vertices.len())) {
                    return Err(format!("triangle {t:?} refers to a vertex beyond the {} given", vertices.len()));
                }
                if indices.is_empty() {
                    return Err("a triangle mesh needs at least one triangle".into());
                }
                let v: Vec<_> = vertices.iter().map(to_parry).collect();
                let mesh = SharedShape::trimesh(v, indices.clone()).map_err(|e| format!("bad triangle mesh: {e:?}"))?;
                (mesh, None, Some(0.0))
            }
            Shape::HalfSpace { normal } => {
                let n = normal.norm();
                if !(n.is_finite() && n > 0.0) {
                    return Err(format!("the normal of a half-space must be non-zero, got {:?}", normal.as_slice()));
                }
                (SharedShape::halfspace(to_parry(&(normal / n))), None, Some(0.0))
            }
            Shape::DilatedDisc { core_radius, border_radius } => {
                let disc = DilatedDisc::new(*core_radius, *border_radius)?;
                (disc.parry_shape(), Some(y_to_z()), None)
            }
        };
        let unit = match (&shape, volume_override) {
            (_, Some(_)) => None,
            (Shape::DilatedDisc { core_radius, border_radius }, _) => {
                let disc = DilatedDisc::new(*core_radius, *border_radius)?;
                let (axis, diameter) = disc.principal_inertia(1.0);
                Some(MassProperties {
                    volume: disc.volume(),
                    mass: disc.mass(1.0),
                    local_com: Vector::zeros(),
                    inertia: Matrix::from_diagonal(&Vector::new(diameter, diameter, axis)),
                })
            }
            _ => {
                let volume = parry.mass_properties(1.0).mass();
                if !(volume.is_finite() && volume > 0.0) {
                    return Err(format!("the shape has no volume ({volume}): are its points coplanar?"));
                }
                Some(unit_from_parry(&parry, volume, offset))
            }
        };
        let shape = match shape {
            Shape::HalfSpace { normal } => Shape::HalfSpace { normal: normal.normalize() },
            s => s,
        };
        Ok(Self { shape, parry, offset, unit })
    }

    /// The shape as given (half-space normals normalised).
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// parry's shape, for contact queries in the frame given by [`BodyShape::parry_pose`].
    pub fn parry(&self) -> &dyn ParryShape {
        self.parry.as_ref()
    }

    /// parry's pose of the shape for a body frame at `origin` turned by `rotation`.
    pub fn parry_pose(&self, origin: &Vector, rotation: &Rotation) -> Pose {
        match &self.offset {
            Some(r) => pose(origin, &(rotation * r)),
            None => pose(origin, rotation),
        }
    }

    /// Mass properties at unit density; `None` for shapes without volume (meshes, half-spaces),
    /// which can only be static walls.
    pub fn unit_mass_properties(&self) -> Option<&MassProperties> {
        self.unit.as_ref()
    }

    /// Radius when the shape is a sphere (the soft-contact fast path).
    pub fn ball_radius(&self) -> Option<f64> {
        match self.shape {
            Shape::Ball { radius } => Some(radius),
            _ => None,
        }
    }

    /// Whether soft (spring–dashpot) contacts are defined for this shape: spheres, discs and
    /// dilated discs (METHOD-NOTES §10).
    pub fn supports_soft_contact(&self) -> bool {
        matches!(self.shape, Shape::Ball { .. } | Shape::DilatedDisc { .. })
    }

    /// Axis-aligned bounding box `(mins, maxs)` of the body at `origin` turned by `rotation`.
    pub fn aabb(&self, origin: &Vector, rotation: &Rotation) -> (Vector, Vector) {
        let b = self.parry.compute_aabb(&self.parry_pose(origin, rotation));
        (from_parry(b.mins), from_parry(b.maxs))
    }

    /// Smallest size of the shape (diameter, thickness or shortest edge), for tolerances;
    /// infinite for walls without volume (meshes, polylines, half-spaces), so that a contact's
    /// tolerances come from the body that touches them.
    pub fn characteristic_size(&self) -> f64 {
        if self.unit.is_none() {
            return f64::INFINITY;
        }
        match &self.shape {
            Shape::Ball { radius } => 2.0 * radius,
            Shape::Cuboid { half_extents } => 2.0 * half_extents.min(),
            Shape::Cylinder { half_height, radius } => 2.0 * half_height.min(*radius),
            Shape::Capsule { radius, .. } => 2.0 * radius,
            Shape::DilatedDisc { border_radius, .. } => 2.0 * border_radius,
            _ => {
                let b = self.parry.compute_local_aabb();
                let e = from_parry(b.maxs - b.mins);
                e.min().max(f64::MIN_POSITIVE)
            }
        }
    }
}
