//! Body shapes in 2D (the x–z plane) and their parry counterparts. Everything is per metre of
//! span: "volume" is an area, mass is kg/m, inertia kg·m²/m.

use super::checks::{finite_points, positive};
use super::glue::{from_parry, pose, to_parry};
use super::mass::MassProperties;
use super::math::{Rotation, Vector};
use super::parry::math::Pose;
use super::parry::shape::{Shape as ParryShape, SharedShape};

/// The geometric shape of a body, in the body frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Disc of `radius`, centred on the origin.
    Ball {
        /// Radius, m.
        radius: f64,
    },
    /// Rectangle with `half_extents` along the local axes, centred on the origin.
    Cuboid {
        /// Half-sizes along x and z, m.
        half_extents: Vector,
    },
    /// Convex hull of `points` (wedges, blocks, any convex polygon).
    ConvexHull {
        /// Points whose hull is the body, m.
        points: Vec<Vector>,
    },
    /// Capsule along local `z`: a segment of half-length `half_height` dilated by `radius`.
    Capsule {
        /// Half the length of the core segment, m.
        half_height: f64,
        /// Radius, m.
        radius: f64,
    },
    /// Open or closed polyline (static walls only: it has no area of its own).
    Polyline {
        /// Vertices in order, m.
        vertices: Vec<Vector>,
    },
    /// Half-plane `{x : x·normal ≤ 0}` in the body frame (static walls only).
    HalfSpace {
        /// Outward normal (pointing away from the solid), normalised on construction.
        normal: Vector,
    },
}

/// A validated shape with its parry shape and its mass properties at unit density.
#[derive(Clone)]
pub struct BodyShape {
    shape: Shape,
    parry: SharedShape,
    unit: Option<MassProperties>,
}

impl std::fmt::Debug for BodyShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BodyShape").field("shape", &self.shape).finish()
    }
}

impl BodyShape {
    /// Checks `shape` and builds its parry shape; the message names the bad value.
    pub fn new(shape: Shape) -> Result<Self, String> {
        let (parry, solid) = match &shape {
            Shape::Ball { radius } => (SharedShape::ball(positive("radius", *radius)?), true),
            Shape::Cuboid { half_extents } => {
                positive("half_extents.x", half_extents.x)?;
                positive("half_extents.z", half_extents.y)?;
                (SharedShape::cuboid(half_extents.x, half_extents.y), true)
            }
            Shape::ConvexHull { points } => {
                finite_points("points", points)?;
                if points.len() < 3 {
                    return Err(format!("a convex polygon needs at least 3 points, got {}", points.len()));
                }
                let p: Vec<_> = points.iter().map(to_parry).collect();
                let hull = SharedShape::convex_hull(&p).ok_or("the points of the convex polygon are collinear")?;
                (hull, true)
            }
            Shape::Capsule { half_height, radius } => {
                (SharedShape::capsule_y(positive("half_height", *half_height)?, positive("radius", *radius)?), true)
            }
            Shape::Polyline { vertices } => {
                finite_points("vertices", vertices)?;
                if vertices.len() < 2 {
                    return Err(format!("a polyline needs at least 2 vertices, got {}", vertices.len()));
                }
                (SharedShape::polyline(vertices.iter().map(to_parry).collect(), None), false)
            }
            Shape::HalfSpace { normal } => {
                let n = normal.norm();
                if !(n.is_finite() && n > 0.0) {
                    return Err(format!("the normal of a half-plane must be non-zero, got {:?}", normal.as_slice()));
                }
                (SharedShape::halfspace(to_parry(&(normal / n))), false)
            }
        };
        let unit = solid.then(|| {
            let mp = parry.mass_properties(1.0);
            MassProperties {
                volume: mp.mass(),
                mass: mp.mass(),
                local_com: from_parry(mp.local_com),
                inertia: mp.principal_inertia(),
            }
        });
        if let Some(u) = &unit {
            if !(u.volume.is_finite() && u.volume > 0.0) {
                return Err(format!("the shape has no area ({}): are its points collinear?", u.volume));
            }
        }
        let shape = match shape {
            Shape::HalfSpace { normal } => Shape::HalfSpace { normal: normal.normalize() },
            s => s,
        };
        Ok(Self { shape, parry, unit })
    }

    /// The shape as given (half-plane normals normalised).
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// parry's shape, for contact queries in the frame given by [`BodyShape::parry_pose`].
    pub fn parry(&self) -> &dyn ParryShape {
        self.parry.as_ref()
    }

    /// parry's pose of the shape for a body frame at `origin` turned by `rotation`.
    pub fn parry_pose(&self, origin: &Vector, rotation: &Rotation) -> Pose {
        pose(origin, rotation)
    }

    /// Mass properties at unit density; `None` for shapes without area (polylines,
    /// half-planes), which can only be static walls.
    pub fn unit_mass_properties(&self) -> Option<&MassProperties> {
        self.unit.as_ref()
    }

    /// Radius when the shape is a disc (the soft-contact fast path).
    pub fn ball_radius(&self) -> Option<f64> {
        match self.shape {
            Shape::Ball { radius } => Some(radius),
            _ => None,
        }
    }

    /// Whether soft (spring–dashpot) contacts are defined for this shape: spheres, discs and
    /// dilated discs (METHOD-NOTES §10).
    pub fn supports_soft_contact(&self) -> bool {
        matches!(self.shape, Shape::Ball { .. })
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
            Shape::Capsule { radius, .. } => 2.0 * radius,
            _ => {
                let b = self.parry.compute_local_aabb();
                let e = from_parry(b.maxs - b.mins);
                e.min().max(f64::MIN_POSITIVE)
            }
        }
    }
}
