//! Contacts between dilated discs, and between a dilated disc and a ball (a dilated disc with a
//! core of radius 0), from floe's exact core-to-core distance (`disc_contact`): parry's
//! round-cylinder queries miss 1–4% of overlapping coplanar pairs (measured, see the tests of
//! `floe-body`'s `dilated_disc`).

use super::body::{RigidBody, Shape};
use super::disc_contact::dilated_disc_contact;
use super::geometry::ContactPoint;
use super::math::Vector;

/// Core radius, dilation radius and axis of a dilated disc or a ball.
fn round_core(body: &RigidBody) -> Option<(f64, f64, Vector)> {
    match *body.shape.shape() {
        Shape::DilatedDisc { core_radius, border_radius } => {
            Some((core_radius, border_radius, body.state.rotation * Vector::z()))
        }
        Shape::Ball { radius } => Some((0.0, radius, Vector::z())),
        _ => None,
    }
}

/// The contact when both bodies are dilated discs or one is a disc and the other a ball:
/// `Some(contact or None)`; `None` when this module does not handle the pair.
pub fn round_pair_contact(a: &RigidBody, b: &RigidBody, prediction: f64) -> Option<Option<ContactPoint>> {
    let discs =
        matches!(a.shape.shape(), Shape::DilatedDisc { .. }) || matches!(b.shape.shape(), Shape::DilatedDisc { .. });
    if !discs {
        return None;
    }
    let ((core_a, border_a, axis_a), (core_b, border_b, axis_b)) = (round_core(a)?, round_core(b)?);
    let (ca, cb) = (a.origin(), b.origin());
    Some(
        dilated_disc_contact(&ca, &axis_a, core_a, border_a, &cb, &axis_b, core_b, border_b, prediction)
            .map(|(point, normal, distance)| ContactPoint { point, normal, distance }),
    )
}

#[cfg(test)]
mod tests {
    use super::super::body::math::Rotation;
    use super::super::body::{BodyShape, Motion};
    use super::super::geometry::deepest_contact;
    use super::*;
    use std::sync::Arc;

    fn disc(at: Vector, rotation: Rotation) -> RigidBody {
        let shape = Arc::new(BodyShape::new(Shape::DilatedDisc { core_radius: 0.1, border_radius: 0.025 }).unwrap());
        RigidBody::new(shape, at, rotation, Some(917.0), None, Motion::Dynamic).unwrap()
    }

    /// Coplanar discs turned about their axes (where parry's round cylinders fail): the overlap
    /// is 2(R_c + r) − D whatever the turn; a ball on a flat disc's face: depth r_d + r_b − h.
    #[test]
    fn coplanar_discs_and_a_ball_on_a_disc() {
        for k in 0..50 {
            let turn = Rotation::from_axis_angle(&Vector::z_axis(), 0.37 * k as f64);
            let a = disc(Vector::zeros(), turn);
            let b = disc(Vector::new(0.24, 0.0, 0.0), turn.inverse());
            let c = deepest_contact(&a, &b, 0.0).expect("overlapping");
            assert!((c.distance + 0.01).abs() < 1e-12 && (c.normal - Vector::x()).norm() < 1e-12, "{c:?}");
        }
        let shape = Arc::new(BodyShape::new(Shape::Ball { radius: 0.05 }).unwrap());
        let ball =
            RigidBody::new(shape, Vector::new(0.03, 0.0, 0.07), Rotation::identity(), Some(1.0), None, Motion::Dynamic)
                .unwrap();
        let c = deepest_contact(&disc(Vector::zeros(), Rotation::identity()), &ball, 0.0).unwrap();
        assert!((c.distance + 0.005).abs() < 1e-12 && (c.normal - Vector::z()).norm() < 1e-12, "{c:?}");
    }
}
