//! Where a point lies relative to a body: inside or not, and the nearest point of its surface
//! (parry's point projection), for cutting the fluid out of bodies when a scene is built.

use super::glue::{from_parry, to_parry};
use super::math::{Rotation, Vector};
use super::shape::BodyShape;

impl BodyShape {
    /// Whether `point` lies inside the body placed at `origin` turned by `rotation`, and the
    /// nearest point of its surface (from inside as from outside).
    pub fn project_point(&self, origin: &Vector, rotation: &Rotation, point: &Vector) -> (bool, Vector) {
        let projection = self.parry().project_point(&self.parry_pose(origin, rotation), to_parry(point), false);
        (projection.is_inside, from_parry(projection.point))
    }
}
