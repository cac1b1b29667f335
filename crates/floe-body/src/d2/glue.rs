//! Conversions between floe's nalgebra types (x–z plane) and parry's glam types (x–y plane):
//! floe's second coordinate is parry's `y`.

use super::math::{Rotation, Vector};
use super::parry::math::{Pose, Rot2, Vector as PVector};

/// A floe vector as a parry vector.
#[inline]
pub fn to_parry(v: &Vector) -> PVector {
    PVector::new(v.x, v.y)
}

/// A parry vector as a floe vector.
#[inline]
pub fn from_parry(v: PVector) -> Vector {
    Vector::new(v.x, v.y)
}

/// The parry pose of a frame at `origin` turned by `rotation`.
#[inline]
pub fn pose(origin: &Vector, rotation: &Rotation) -> Pose {
    Pose { rotation: Rot2::new(rotation.angle()), translation: to_parry(origin) }
}
