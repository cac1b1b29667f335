//! Mass properties of a body: volume, mass, centre of mass and inertia tensor in the body frame.

use super::math::{AngularInertia, Vector};

/// Volume, mass, centre of mass (body frame) and inertia about the centre of mass (body frame).
#[derive(Clone, Debug, PartialEq)]
pub struct MassProperties {
    /// Volume (area in 2D, i.e. per metre of span), m³.
    pub volume: f64,
    /// Mass, kg (kg per metre in 2D).
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub local_com: Vector,
    /// Inertia tensor about the centre of mass, in the body frame (4.5), kg·m².
    pub inertia: AngularInertia,
}

impl MassProperties {
    /// The same shape at another uniform density: mass and inertia scale with `density / ρ`.
    pub fn with_density(&self, density: f64) -> Self {
        let scale = density * self.volume / self.mass;
        Self { volume: self.volume, mass: self.mass * scale, local_com: self.local_com, inertia: self.inertia * scale }
    }

    /// Density `m / V` of the body, kg/m³.
    pub fn density(&self) -> f64 {
        self.mass / self.volume
    }
}
