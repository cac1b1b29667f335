//! Input checks of shapes, with messages that name the bad value.

use super::math::Vector;

/// `value` when it is positive and finite, else an error naming `name`.
pub fn positive(name: &str, value: f64) -> Result<f64, String> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(format!("{name} must be positive and finite, got {value}"))
    }
}

/// An error naming the first point of `points` with a non-finite coordinate.
pub fn finite_points(name: &str, points: &[Vector]) -> Result<(), String> {
    match points.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        Some(i) => Err(format!("{name}[{i}] is not finite: {:?}", points[i].as_slice())),
        None => Ok(()),
    }
}
