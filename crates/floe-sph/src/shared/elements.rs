//! Boundary surface elements (thesis §3.9, eqs. 3.70–3.74; METHOD-NOTES §5–6): small pieces
//! of wall, each with a position, a unit normal pointing INTO the fluid, a size (length in 2D,
//! area in 3D) and a velocity.

use super::math::Vector;

/// Every boundary element of a scene, as a structure of arrays; `wall[k]` says which wall (or
/// body) element k belongs to, so loads can be summed per wall.
#[derive(Clone, Debug, Default)]
pub struct Elements {
    /// Element centres p_k \[m\].
    pub position: Vec<Vector>,
    /// Unit normals n_k, pointing into the fluid.
    pub normal: Vec<Vector>,
    /// Sizes s_k [m^(d−1)].
    pub size: Vec<f64>,
    /// Velocities u_k of the wall material at p_k [m/s].
    pub velocity: Vec<Vector>,
    /// Owner (wall number) of every element.
    pub wall: Vec<u32>,
    /// Two-sided elements (a thin plate with fluid on both sides) act on a particle behind
    /// them with their normal turned around.
    pub two_sided: Vec<bool>,
}

impl Elements {
    /// Number of elements.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there is no element.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Adds a resting element; the normal is normalised here.
    pub fn push(&mut self, position: Vector, normal: Vector, size: f64, wall: u32) {
        self.position.push(position);
        self.normal.push(normal.normalize());
        self.size.push(size);
        self.velocity.push(Vector::zeros());
        self.wall.push(wall);
        self.two_sided.push(false);
    }

    /// The normal of element k as seen from `x`: `n_k`, or `−n_k` for a two-sided element when
    /// x lies behind it.
    #[inline]
    pub fn facing_normal(&self, k: usize, x: &Vector) -> Vector {
        let n = self.normal[k];
        if self.two_sided[k] && (x - self.position[k]).dot(&n) < 0.0 {
            -n
        } else {
            n
        }
    }

    /// Makes every element two-sided (or one-sided again).
    pub fn set_two_sided(&mut self, two_sided: bool) {
        self.two_sided.iter_mut().for_each(|t| *t = two_sided);
    }

    /// Moves every element of `other` into `self`, assigning them to wall `wall`.
    pub fn append(&mut self, other: Elements, wall: u32) {
        let n = other.len();
        self.position.extend(other.position);
        self.normal.extend(other.normal);
        self.size.extend(other.size);
        self.velocity.extend(other.velocity);
        self.wall.extend(std::iter::repeat_n(wall, n));
        self.two_sided.extend(other.two_sided);
    }

    /// Total measure Σ s_k.
    pub fn total_size(&self) -> f64 {
        self.size.iter().sum()
    }
}
