//! Round pairs in 2D: discs are balls, handled analytically by the shared narrow phase, so
//! there is nothing special to do (the 3D module handles dilated discs).

use super::body::RigidBody;
use super::geometry::ContactPoint;

/// Never handles a pair in 2D.
pub fn round_pair_contact(_a: &RigidBody, _b: &RigidBody, _prediction: f64) -> Option<Option<ContactPoint>> {
    None
}
