//! Dimension-specific math for floe, in the manner of parry/rapier: every other crate writes
//! its physics once against `math::{Vector, Matrix, ...}` and compiles it twice, once with
//! [`d2`] and once with [`d3`] in scope. Nothing in here is physics.

pub mod d2;
pub mod d3;

/// Index of the vertical axis is the last one: `z` in 3D, the second coordinate in 2D (the
/// x–z plane). Gravity defaults to `-9.81` along it.
pub const STANDARD_GRAVITY: f64 = 9.81;
