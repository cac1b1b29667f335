//! Boundary surface elements (thesis §3.9, eqs. 3.70–3.74; METHOD-NOTES §5–6): small pieces
//! of wall, each with a position, a unit normal pointing INTO the fluid, a size (length in 2D,
//! area in 3D) and a velocity.

use super::math::Vector;

/// Every boundary element of a scene, as a structure of arrays; `wall[k]` says which wall (or
/// body) element k belongs to, so loads can be summed per wall.
#[derive(Clone, Debug, Default)]
pub struct Elements {
    /// Element centres p_k [m].
    pub position: Vec<Vector>,
    /// Unit normals n_k, pointing into the fluid.
    pub normal: Vec<Vector>,
    /// Sizes s_k [m^(d−1)].
    pub size: Vec<f64>,
    /// Velocities u_k of the wall material at p_k [m/s].
    pub velocity: Vec<Vector>,
    /// Owner (wall number) of every element.
    pub wall: Vec<u32>,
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
    }

    /// Moves every element of `other` into `self`, assigning them to wall `wall`.
    pub fn append(&mut self, other: Elements, wall: u32) {
        let n = other.len();
        self.position.extend(other.position);
        self.normal.extend(other.normal);
        self.size.extend(other.size);
        self.velocity.extend(other.velocity);
        self.wall.extend(std::iter::repeat_n(wall, n));
    }

    /// Turns every normal around (the fluid is on the other side).
    pub fn flip(&mut self) {
        for n in &mut self.normal {
            *n = -*n;
        }
    }

    /// Total measure Σ s_k.
    pub fn total_size(&self) -> f64 {
        self.size.iter().sum()
    }
}
