//! Conversions between floe's nalgebra types and parry's glam types.

use super::math::{Rotation, Vector};
use super::parry::math::{Pose, Rot3, Vector as PVector};

/// A floe vector as a parry vector.
#[inline]
pub fn to_parry(v: &Vector) -> PVector {
    PVector::new(v.x, v.y, v.z)
}

/// A parry vector as a floe vector.
#[inline]
pub fn from_parry(v: PVector) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// The parry pose of a frame at `origin` turned by `rotation`.
#[inline]
pub fn pose(origin: &Vector, rotation: &Rotation) -> Pose {
    let q = rotation.quaternion();
    Pose { rotation: Rot3::from_xyzw(q.i, q.j, q.k, q.w), translation: to_parry(origin) }
}
