//! Standard DEM scenes (thesis §6.2), used by the tests, benchmarks and examples.

use super::body::math::{angular_from_slice, integrate_rotation, Rotation, Vector, ANGULAR_DIM, DIM};
use super::body::{BodySet, BodyShape, Motion, RigidBody, Shape};
use floe_contact::{ContactModel, Material, MaterialTable};
use std::sync::Arc;

/// A small deterministic generator of jitter in [−1, 1) (no dependency, reproducible).
struct Jitter(u64);

impl Jitter {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// `value` along the vertical (last) axis.
fn vertical(value: f64) -> Vector {
    let mut v = Vector::zeros();
    v[DIM - 1] = value;
    v
}

/// Adds a fixed floor: the half-space below height 0.
fn push_floor(set: &mut BodySet) -> Result<usize, String> {
    let floor = Arc::new(BodyShape::new(Shape::HalfSpace { normal: vertical(1.0) })?);
    Ok(set.push(RigidBody::new(floor, Vector::zeros(), Rotation::identity(), None, None, Motion::Fixed)?))
}

/// A column of `counts` grains on a square (cubic) lattice of `pitch`, centred on `x = 0`
/// (and `y = 0`), resting on a floor at height 0, each grain moved by up to `jitter · pitch`
/// so that the column collapses the same way every run. Grains are balls of `radius` and
/// `density`; the grains and the floor share one material.
pub fn granular_column(
    counts: [usize; DIM],
    radius: f64,
    pitch: f64,
    density: f64,
    material: Material,
    jitter: f64,
) -> Result<(BodySet, MaterialTable), String> {
    let mut set = BodySet::new(vertical(-9.81));
    let ball = Arc::new(BodyShape::new(Shape::Ball { radius })?);
    let mut random = Jitter(12345);
    let total: usize = counts.iter().product();
    for index in 0..total {
        let mut rest = index;
        let mut at = Vector::zeros();
        for k in 0..DIM {
            let i = rest % counts[k];
            rest /= counts[k];
            let lattice = if k == DIM - 1 {
                radius + i as f64 * pitch
            } else {
                (i as f64 - 0.5 * (counts[k] - 1) as f64) * pitch
            };
            let wiggle = if k == DIM - 1 { 0.5 * (random.next() + 1.0) } else { random.next() };
            at[k] = lattice + jitter * pitch * wiggle;
        }
        set.push(RigidBody::new(ball.clone(), at, Rotation::identity(), Some(density), None, Motion::Dynamic)?);
    }
    push_floor(&mut set)?;
    let mut materials = MaterialTable::default();
    materials.add(material)?;
    Ok((set, materials))
}

/// Soft grains of the thesis's granular collapses (tables 6.3, 6.5): ε = 0.8, k_n = 1e5 N/m,
/// μ_f = tan φ.
pub fn grain_material(friction_angle_degrees: f64) -> Material {
    Material {
        restitution: 0.8,
        friction: friction_angle_degrees.to_radians().tan(),
        stiffness: 1e5,
        model: ContactModel::Soft,
        rolling_friction: 0.0,
    }
}

/// `counts` boxes (rectangles) of `half_extents`, on a lattice of `pitch` above a floor, each
/// turned a little, with hard contacts of restitution 0.5 (the hard-contact benchmark).
pub fn box_pile(counts: [usize; DIM], half_extents: Vector, pitch: f64) -> Result<(BodySet, MaterialTable), String> {
    let mut set = BodySet::new(vertical(-9.81));
    let shape = Arc::new(BodyShape::new(Shape::Cuboid { half_extents })?);
    let mut random = Jitter(777);
    let total: usize = counts.iter().product();
    let lift = half_extents.norm();
    for index in 0..total {
        let mut rest = index;
        let mut at = Vector::zeros();
        for k in 0..DIM {
            let i = rest % counts[k];
            rest /= counts[k];
            at[k] =
                if k == DIM - 1 { lift + i as f64 * pitch } else { (i as f64 - 0.5 * (counts[k] - 1) as f64) * pitch };
        }
        let turn: Vec<f64> = (0..ANGULAR_DIM).map(|_| 0.3 * random.next()).collect();
        let rotation = integrate_rotation(&Rotation::identity(), &angular_from_slice(&turn), 1.0);
        set.push(RigidBody::new(shape.clone(), at, rotation, Some(500.0), None, Motion::Dynamic)?);
    }
    push_floor(&mut set)?;
    let mut materials = MaterialTable::default();
    materials.add(Material {
        restitution: 0.5,
        friction: 0.3,
        stiffness: 1e5,
        model: ContactModel::Hard,
        ..Material::default()
    })?;
    Ok((set, materials))
}
