//! Dimension-specific math for floe, in the manner of parry/rapier: every other crate writes
//! its physics once against `math::{Vector, Matrix, ...}` and compiles it twice, once with
//! [`d2`] and once with [`d3`] in scope. Nothing in here is physics.

// `src/shared/` is compiled once per dimension on purpose, as in the other crates.
#![allow(clippy::duplicate_mod)]

pub mod d2;
pub mod d3;

/// Index of the vertical axis is the last one: `z` in 3D, the second coordinate in 2D (the
/// x–z plane). Gravity defaults to `-9.81` along it.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Finiteness of every component of a scalar, vector or angular vector (both dimensions).
pub trait FiniteAll {
    /// Whether every component is finite.
    fn is_finite_all(&self) -> bool;
}

impl FiniteAll for f64 {
    fn is_finite_all(&self) -> bool {
        self.is_finite()
    }
}

impl<const D: usize> FiniteAll for nalgebra::SVector<f64, D> {
    fn is_finite_all(&self) -> bool {
        self.iter().all(|c| c.is_finite())
    }
}
