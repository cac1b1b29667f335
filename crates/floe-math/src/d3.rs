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

/// Orientation of a rigid body, as a unit quaternion.
pub type Rotation = nalgebra::UnitQuaternion<f64>;
/// Angular inertia tensor about the centre of mass.
pub type AngularInertia = nalgebra::Matrix3<f64>;

/// Velocity `ω × r` of a point at lever arm `r` of a body turning at `ω`.
#[inline]
pub fn angular_cross(w: &AngularVector, r: &Vector) -> Vector {
    w.cross(r)
}

/// World-frame inertia `R I Rᵀ` (4.15).
#[inline]
pub fn world_inertia(rotation: &Rotation, local: &AngularInertia) -> AngularInertia {
    let r = rotation.to_rotation_matrix();
    r.matrix() * local * r.matrix().transpose()
}

/// `I⁻¹ x` for a symmetric positive inertia `I`; zero where `I` is singular.
#[inline]
pub fn inertia_solve(inertia: &AngularInertia, x: &AngularVector) -> AngularVector {
    match inertia.cholesky() {
        Some(c) => c.solve(x),
        None => AngularVector::zeros(),
    }
}

/// `I ω` for an inertia `I` and an angular velocity `ω`.
#[inline]
pub fn inertia_apply(inertia: &AngularInertia, w: &AngularVector) -> AngularVector {
    inertia * w
}

/// Gyroscopic term `ω × (I ω)` of Euler's equations (4.8).
#[inline]
pub fn gyroscopic(inertia: &AngularInertia, w: &AngularVector) -> AngularVector {
    w.cross(&(inertia * w))
}

/// Dot product of two angular vectors.
#[inline]
pub fn angular_dot(a: &AngularVector, b: &AngularVector) -> f64 {
    a.dot(b)
}

/// Orientation after turning at a constant `ω` for `dt` from `rotation` (exact exponential map).
#[inline]
pub fn integrate_rotation(rotation: &Rotation, w: &AngularVector, dt: f64) -> Rotation {
    Rotation::from_scaled_axis(w * dt) * rotation
}

/// Weighted sum `a·qa + b·qb` of two orientations (used by the Runge–Kutta combinations),
/// renormalised; `qb` is taken in the hemisphere of `qa` so that `q` and `−q` combine right.
#[inline]
pub fn combine_rotations(a: f64, qa: &Rotation, b: f64, qb: &Rotation) -> Rotation {
    let (qa, mut qb) = (qa.into_inner(), qb.into_inner());
    if qa.dot(&qb) < 0.0 {
        qb = -qb;
    }
    Rotation::new_normalize(qa * a + qb * b)
}

/// `I⁻¹ x` restricted to the free rotation axes: the rows and columns of locked world axes are
/// removed, so the free components solve `I_ff y_f = x_f` and the locked ones are zero.
#[inline]
pub fn inertia_solve_locked(
    inertia: &AngularInertia,
    x: &AngularVector,
    locked: &[bool; ANGULAR_DIM],
) -> AngularVector {
    if !locked.iter().any(|&l| l) {
        return inertia_solve(inertia, x);
    }
    let mut m = *inertia;
    let mut rhs = *x;
    for (k, &l) in locked.iter().enumerate() {
        if l {
            m.row_mut(k).fill(0.0);
            m.column_mut(k).fill(0.0);
            m[(k, k)] = 1.0;
            rhs[k] = 0.0;
        }
    }
    inertia_solve(&m, &rhs)
}

/// An angular vector with its locked components set to zero.
#[inline]
pub fn lock_angular(w: &AngularVector, locked: &[bool; ANGULAR_DIM]) -> AngularVector {
    AngularVector::from_fn(|k, _| if locked[k] { 0.0 } else { w[k] })
}

/// The zero angular vector.
#[inline]
pub fn angular_zero() -> AngularVector {
    AngularVector::zeros()
}

/// The rotation vector (axis × angle) of `r`: the `ω dt` that turns the identity into `r`.
#[inline]
pub fn rotation_log(r: &Rotation) -> AngularVector {
    r.scaled_axis()
}

pub use crate::FiniteAll;

/// An angular vector from a slice of exactly [`ANGULAR_DIM`] numbers.
#[inline]
pub fn angular_from_slice(v: &[f64]) -> AngularVector {
    AngularVector::new(v[0], v[1], v[2])
}

/// Inverse of an inertia tensor (zero for a singular one: such a body does not turn).
#[inline]
pub fn inertia_inverse(inertia: &AngularInertia) -> AngularInertia {
    inertia.try_inverse().unwrap_or_else(AngularInertia::zeros)
}

/// The matrix of a linear map of angular vectors from its images of the unit vectors (for
/// instance a locked world inverse inertia, from `I_world⁻¹ e_k`).
#[inline]
pub fn angular_matrix(map: impl Fn(&AngularVector) -> AngularVector) -> AngularInertia {
    AngularInertia::from_columns(&[map(&AngularVector::x()), map(&AngularVector::y()), map(&AngularVector::z())])
}

/// The scalar `I` when an inertia tensor is `I·1` (to 1e-12 relative), else `None`.
#[inline]
pub fn isotropic_scalar(inertia: &AngularInertia) -> Option<f64> {
    let i = inertia.trace() / 3.0;
    let deviation = (inertia - AngularInertia::identity() * i).abs().max();
    (deviation <= 1e-12 * i.abs()).then_some(i)
}

/// The rolling part of a relative angular velocity `w` at a contact of normal `n`: `w` less
/// its twist about `n`.
#[inline]
pub fn rolling_part(w: &AngularVector, n: &Vector) -> AngularVector {
    w - n * w.dot(n)
}

/// Cuts the triangle (a, b, c) into `n²` similar triangles, `n = max(1, ceil(longest edge /
/// spacing))`, and calls `piece(centroid, n²)` for each (each piece has the area over n²).
/// How wall and body elements are laid on triangles.
pub fn subdivide_triangle(a: Vector, b: Vector, c: Vector, spacing: f64, mut piece: impl FnMut(Vector, f64)) {
    let longest = (b - a).norm().max((c - b).norm()).max((a - c).norm());
    let n = ((longest / spacing).ceil() as usize).max(1);
    let (u, v) = ((b - a) / n as f64, (c - a) / n as f64);
    let count = (n * n) as f64;
    for i in 0..n {
        for j in 0..n - i {
            let o = a + u * i as f64 + v * j as f64;
            piece(o + (u + v) / 3.0, count);
            if i + j + 1 < n {
                piece(o + (u + v) * (2.0 / 3.0), count);
            }
        }
    }
}

/// Periodic boundaries: nearest images and wrapping (shared by the fluid and the contacts).
#[path = "shared/periodic.rs"]
pub mod periodic;
