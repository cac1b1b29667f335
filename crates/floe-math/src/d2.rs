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
