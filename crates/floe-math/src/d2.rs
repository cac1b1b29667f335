//! Two dimensions: the x–z plane, angular quantities are scalars about the out-of-plane axis.

/// Number of space dimensions.
pub const DIM: usize = 2;
/// A point or vector of the plane.
pub type Vector = nalgebra::Vector2<f64>;
/// A 2×2 matrix (gradients of vectors, renormalisation matrices).
pub type Matrix = nalgebra::Matrix2<f64>;
/// Angular velocity, torque and angular momentum: one scalar about the normal to the plane.
pub type AngularVector = f64;

/// Moment `r × f` of a force `f` applied at lever arm `r` (scalar in 2D).
#[inline]
pub fn moment(r: &Vector, f: &Vector) -> AngularVector {
    r.x * f.y - r.y * f.x
}

/// Inverse of a 2×2 matrix, or `None` when its determinant is below `min_det` in magnitude.
#[inline]
pub fn try_inverse(m: &Matrix, min_det: f64) -> Option<Matrix> {
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    if det.abs() <= min_det || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    Some(Matrix::new(m[(1, 1)] * inv, -m[(0, 1)] * inv, -m[(1, 0)] * inv, m[(0, 0)] * inv))
}

/// A vector from a slice of exactly [`DIM`] numbers.
#[inline]
pub fn vector_from_slice(v: &[f64]) -> Vector {
    Vector::new(v[0], v[1])
}

/// Number of components of an [`AngularVector`].
pub const ANGULAR_DIM: usize = 1;

/// Components of an angular vector, as a list.
#[inline]
pub fn angular_components(w: &AngularVector) -> Vec<f64> {
    vec![*w]
}

/// Orientation of a rigid body: an angle about the normal to the plane, as a unit complex.
pub type Rotation = nalgebra::UnitComplex<f64>;
/// Angular inertia about the centre of mass (a scalar in 2D: the same in every frame).
pub type AngularInertia = f64;

/// Velocity `ω × r` of a point at lever arm `r` of a body turning at `ω` (scalar in 2D).
#[inline]
pub fn angular_cross(w: &AngularVector, r: &Vector) -> Vector {
    Vector::new(-w * r.y, w * r.x)
}

/// World-frame inertia `R I Rᵀ` (4.15); a scalar in 2D does not change with orientation.
#[inline]
pub fn world_inertia(_rotation: &Rotation, local: &AngularInertia) -> AngularInertia {
    *local
}

/// `I⁻¹ x` for an inertia `I` (scalar division in 2D); zero where `I` is not positive.
#[inline]
pub fn inertia_solve(inertia: &AngularInertia, x: &AngularVector) -> AngularVector {
    if *inertia > 0.0 {
        x / inertia
    } else {
        0.0
    }
}

/// `I ω` for an inertia `I` and an angular velocity `ω`.
#[inline]
pub fn inertia_apply(inertia: &AngularInertia, w: &AngularVector) -> AngularVector {
    inertia * w
}

/// Gyroscopic term `ω × (I ω)` of Euler's equations: zero in the plane.
#[inline]
pub fn gyroscopic(_inertia: &AngularInertia, _w: &AngularVector) -> AngularVector {
    0.0
}

/// Dot product of two angular vectors.
#[inline]
pub fn angular_dot(a: &AngularVector, b: &AngularVector) -> f64 {
    a * b
}

/// Orientation after turning at a constant `ω` for `dt` from `rotation`.
#[inline]
pub fn integrate_rotation(rotation: &Rotation, w: &AngularVector, dt: f64) -> Rotation {
    Rotation::new(w * dt) * rotation
}

/// Weighted sum `a·ra + b·rb` of two orientations (used by the Runge–Kutta combinations),
/// renormalised. In 2D the angles combine linearly, so this is exact.
#[inline]
pub fn combine_rotations(a: f64, ra: &Rotation, b: f64, rb: &Rotation) -> Rotation {
    // Combine the angle of rb relative to ra, so that wrapping at ±π cannot bite.
    let relative = (ra.inverse() * rb).angle();
    Rotation::new(ra.angle() + b / (a + b) * relative)
}

/// `I⁻¹ x` with the locked rotation zeroed (the locked component neither turns nor takes torque).
#[inline]
pub fn inertia_solve_locked(
    inertia: &AngularInertia,
    x: &AngularVector,
    locked: &[bool; ANGULAR_DIM],
) -> AngularVector {
    if locked[0] {
        0.0
    } else {
        inertia_solve(inertia, x)
    }
}

/// An angular vector with its locked components set to zero.
#[inline]
pub fn lock_angular(w: &AngularVector, locked: &[bool; ANGULAR_DIM]) -> AngularVector {
    if locked[0] {
        0.0
    } else {
        *w
    }
}

/// The zero angular vector.
#[inline]
pub fn angular_zero() -> AngularVector {
    0.0
}

/// The rotation vector (angle) of `r`: the `ω dt` that turns the identity into `r`.
#[inline]
pub fn rotation_log(r: &Rotation) -> AngularVector {
    r.angle()
}

pub use crate::FiniteAll;

/// An angular vector from a slice of exactly [`ANGULAR_DIM`] numbers.
#[inline]
pub fn angular_from_slice(v: &[f64]) -> AngularVector {
    v[0]
}

/// Inverse of an inertia (zero for a zero inertia: such a body does not turn).
#[inline]
pub fn inertia_inverse(inertia: &AngularInertia) -> AngularInertia {
    if *inertia > 0.0 {
        1.0 / inertia
    } else {
        0.0
    }
}

/// The "matrix" (a scalar in 2D) of a linear map of angular vectors from its image of the
/// unit vector (for instance a locked world inverse inertia, from `I_world⁻¹ 1`).
#[inline]
pub fn angular_matrix(map: impl Fn(&AngularVector) -> AngularVector) -> AngularInertia {
    map(&1.0)
}

/// The scalar `I` when an inertia is the same about every axis (always, in 2D).
#[inline]
pub fn isotropic_scalar(inertia: &AngularInertia) -> Option<f64> {
    Some(*inertia)
}

/// The rolling part of a relative angular velocity `w` at a contact of normal `n`: all of it
/// in 2D (there is no twist about an in-plane normal).
#[inline]
pub fn rolling_part(w: &AngularVector, _n: &Vector) -> AngularVector {
    *w
}

/// Periodic boundaries: nearest images and wrapping (shared by the fluid and the contacts).
#[path = "shared/periodic.rs"]
pub mod periodic;
