//! Three dimensions: `z` is vertical, angular quantities are 3-vectors.

/// Number of space dimensions.
pub const DIM: usize = 3;
/// A point or vector of space.
pub type Vector = nalgebra::Vector3<f64>;
/// A 3×3 matrix (gradients of vectors, renormalisation matrices, inertia tensors).
pub type Matrix = nalgebra::Matrix3<f64>;
/// Angular velocity, torque and angular momentum.
pub type AngularVector = nalgebra::Vector3<f64>;

/// Moment `r × f` of a force `f` applied at lever arm `r`.
#[inline]
pub fn moment(r: &Vector, f: &Vector) -> AngularVector {
    r.cross(f)
}

/// Inverse of a 3×3 matrix by cofactors, or `None` when its determinant is below `min_det`
/// in magnitude.
#[inline]
pub fn try_inverse(m: &Matrix, min_det: f64) -> Option<Matrix> {
    let det = m.determinant();
    if det.abs() <= min_det || !det.is_finite() {
        return None;
    }
    m.try_inverse()
}

/// A vector from a slice of exactly [`DIM`] numbers.
#[inline]
pub fn vector_from_slice(v: &[f64]) -> Vector {
    Vector::new(v[0], v[1], v[2])
}

/// Number of components of an [`AngularVector`].
pub const ANGULAR_DIM: usize = 3;

/// Components of an angular vector, as a list.
#[inline]
pub fn angular_components(w: &AngularVector) -> Vec<f64> {
    w.as_slice().to_vec()
}
