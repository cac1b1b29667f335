//! The set of boundary surface elements of a body (issue 5, item 1) and what both dimensions
//! share in laying it out: the container with its exact-sum checks, the piece count of a
//! length and the checks of a spacing. The per-shape layouts are in `surface_elements` of
//! each dimension.

use super::math::{Matrix, Vector, DIM};
use super::shape::{BodyShape, Shape};

/// More elements than this is taken for a mistaken spacing rather than a wish.
pub const MAX_ELEMENTS: f64 = 1e8;

/// Boundary surface elements of a body in its own frame, one entry per element in each list.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceElements {
    /// Centres of the elements, on the surface (the outline in 2D), body frame, m.
    pub position: Vec<Vector>,
    /// Unit normals pointing out of the body (into the fluid), body frame.
    pub normal: Vec<Vector>,
    /// Sizes of the elements: areas in 3D (m²), lengths per metre of span in 2D (m).
    pub size: Vec<f64>,
}

impl SurfaceElements {
    /// Number of elements.
    pub fn len(&self) -> usize {
        self.size.len()
    }

    /// Whether there are no elements.
    pub fn is_empty(&self) -> bool {
        self.size.is_empty()
    }

    /// Total size `Σ s` (area in 3D, length in 2D).
    pub fn total_size(&self) -> f64 {
        pairwise(0, self.len(), &|k| self.size[k])
    }

    /// Vector size `Σ s n`: zero for a closed surface.
    pub fn vector_area(&self) -> Vector {
        pairwise(0, self.len(), &|k| self.normal[k] * self.size[k])
    }

    /// `Σ s x nᵀ` (entry `(i, j)` is `Σ s x_i n_j`): `V I` for a closed surface around `V`.
    pub fn moment(&self) -> Matrix {
        pairwise(0, self.len(), &|k| self.position[k] * self.normal[k].transpose() * self.size[k])
    }

    /// Adds one element.
    pub(crate) fn push(&mut self, position: Vector, normal: Vector, size: f64) {
        self.position.push(position);
        self.normal.push(normal);
        self.size.push(size);
    }

    /// Relative errors `[|Σ s n| / Σ s, |Σ s x·n − d V| / d V, max |Σ s x ⊗ n − V I| / V]` of
    /// a closed surface around `v` (d the dimension): the identities the tests check.
    #[cfg(test)]
    pub(crate) fn identity_errors(&self, v: f64) -> [f64; 3] {
        let m = self.moment();
        let d = DIM as f64;
        let a = self.vector_area().norm() / self.total_size();
        let b = (m.trace() - d * v).abs() / (d * v);
        let c = (m - Matrix::identity() * v).abs().max() / v;
        [a, b, c]
    }
}

/// `Σ f(k)` for `k` in `lo..hi`, summed pairwise so that millions of terms keep their digits.
fn pairwise<T: std::ops::Add<Output = T> + Default>(lo: usize, hi: usize, f: &impl Fn(usize) -> T) -> T {
    if hi - lo <= 16 {
        (lo..hi).fold(T::default(), |sum, k| sum + f(k))
    } else {
        let mid = lo + (hi - lo) / 2;
        pairwise(lo, mid, f) + pairwise(mid, hi, f)
    }
}

/// How many pieces of about `spacing` a length `length` is cut into (at least one).
pub(crate) fn pieces(length: f64, spacing: f64) -> usize {
    ((length / spacing).round() as usize).max(1)
}

impl BodyShape {
    /// Checks an element spacing for this shape: positive and finite, not larger than the body
    /// (its [`BodyShape::characteristic_size`], or for a wall mesh or polyline its largest
    /// extent), and not so fine that the surface of its bounding box would take more than
    /// [`MAX_ELEMENTS`]; half-spaces have no bounded surface. The message names the value.
    pub(crate) fn check_element_spacing(&self, spacing: f64) -> Result<(), String> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(format!("the element spacing must be positive and finite, got {spacing}"));
        }
        if let Shape::HalfSpace { .. } = self.shape() {
            return Err("a half-space has no bounded surface to lay body elements on: \
                        it is a wall, whose elements the fluid's wall builders lay"
                .into());
        }
        let (lo, hi) = self.aabb(&Vector::zeros(), &Default::default());
        let extent = hi - lo;
        let size = match self.characteristic_size() {
            s if s.is_finite() => s,
            _ => extent.max(),
        };
        if spacing > size {
            return Err(format!("the element spacing {spacing} is larger than the body (its size is {size})"));
        }
        // Surface of the bounding box over spacing^(d−1): 2(e_x + e_y) / s, 2(e_x e_y + …) / s².
        let faces: f64 =
            (0..DIM).map(|k| (0..DIM).filter(|&j| j != k).map(|j| extent[j] / spacing).product::<f64>()).sum();
        if 2.0 * faces > MAX_ELEMENTS {
            return Err(format!("the element spacing {spacing} would give more than {MAX_ELEMENTS:e} elements"));
        }
        Ok(())
    }
}
