//! One rigid body: shape, mass properties, state and how it may move (thesis §4.1–4.5).

use super::mass::MassProperties;
use super::math::{
    angular_cross, angular_dot, angular_zero, gyroscopic, inertia_apply, inertia_inverse, inertia_solve_locked,
    isotropic_scalar, lock_angular, moment, world_inertia, AngularInertia, AngularVector, Rotation, Vector,
    ANGULAR_DIM, DIM,
};
use super::motion::Motion;
use super::parry::math::Pose;
use super::shape::BodyShape;
use std::sync::Arc;

/// Degree-of-freedom locks: a locked component of the velocity (world axes) stays zero and
/// takes no force (METHOD-NOTES §8).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Locks {
    /// Locked translations along the world axes.
    pub translation: [bool; DIM],
    /// Locked rotations about the world axes (the single out-of-plane one in 2D).
    pub rotation: [bool; ANGULAR_DIM],
}

impl Locks {
    /// Zeroes the locked components of a vector.
    #[inline]
    pub fn linear(&self, v: &Vector) -> Vector {
        Vector::from_fn(|k, _| if self.translation[k] { 0.0 } else { v[k] })
    }
}

/// The kinematic state of a body (4.13), with velocities instead of momenta: the equations
/// of motion (4.8) are integrated as `m dv/dt = F`, `I dω/dt = τ − ω × Iω` in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    /// Centre of mass, m.
    pub com: Vector,
    /// Orientation of the body frame.
    pub rotation: Rotation,
    /// Velocity of the centre of mass, m/s.
    pub velocity: Vector,
    /// Angular velocity (world frame), rad/s.
    pub angular_velocity: AngularVector,
}

/// A rigid body.
#[derive(Clone, Debug)]
pub struct RigidBody {
    /// Shape in the body frame.
    pub shape: Arc<BodyShape>,
    /// Index of the body's contact material.
    pub material: usize,
    /// Volume, mass, centre of mass and inertia (body frame).
    pub mass_properties: MassProperties,
    /// Current state.
    pub state: BodyState,
    /// How the body moves.
    pub motion: Motion,
    /// Degree-of-freedom locks (dynamic bodies only).
    pub locks: Locks,
    /// Constant external force (besides gravity) on the centre of mass, N.
    pub external_force: Vector,
    /// Constant external torque about the centre of mass, N·m.
    pub external_torque: AngularVector,
    /// Inverse of the inertia in the body frame (kept so that no stage inverts a matrix).
    inverse_inertia: AngularInertia,
    /// `1/I` when the inertia is the same about every axis (spheres, discs in 2D): then
    /// `I⁻¹` needs no rotation and the gyroscopic term vanishes.
    isotropic_inverse: Option<f64>,
}

impl RigidBody {
    /// A body of `shape` with its frame origin at `origin`, turned by `rotation`, of uniform
    /// `density`, or with the total `mass` when given (then the density is `mass / V`).
    /// Shapes without volume (meshes, half-spaces) can only be [`Motion::Fixed`].
    pub fn new(
        shape: Arc<BodyShape>,
        origin: Vector,
        rotation: Rotation,
        density: Option<f64>,
        mass: Option<f64>,
        motion: Motion,
    ) -> Result<Self, String> {
        let props = match shape.unit_mass_properties() {
            Some(unit) => {
                let density = match (density, mass) {
                    (Some(_), Some(_)) => return Err("give the density or the mass of a body, not both".into()),
                    (Some(d), None) => d,
                    (None, Some(m)) => {
                        if !(m.is_finite() && m > 0.0) {
                            return Err(format!("mass must be positive and finite, got {m}"));
                        }
                        m / unit.volume
                    }
                    (None, None) if motion != Motion::Dynamic => 1.0,
                    (None, None) => return Err("a free body needs a density or a mass".into()),
                };
                if !(density.is_finite() && density > 0.0) {
                    return Err(format!("density must be positive and finite, got {density}"));
                }
                unit.with_density(density)
            }
            None => {
                if motion != Motion::Fixed {
                    return Err(format!("{:?} has no volume: it can only be a fixed wall", shape.shape()));
                }
                MassProperties {
                    volume: 0.0,
                    mass: 0.0,
                    local_com: Vector::zeros(),
                    inertia: AngularInertia::default(),
                }
            }
        };
        if !origin.iter().all(|c| c.is_finite()) {
            return Err(format!("the position of a body must be finite, got {:?}", origin.as_slice()));
        }
        let com = origin + rotation * props.local_com;
        let inverse_inertia = inertia_inverse(&props.inertia);
        let isotropic_inverse = isotropic_scalar(&props.inertia).map(|i| if i > 0.0 { 1.0 / i } else { 0.0 });
        let (velocity, angular_velocity) = match &motion {
            Motion::Kinematic { velocity, angular_velocity } => (*velocity, *angular_velocity),
            _ => (Vector::zeros(), angular_zero()),
        };
        Ok(Self {
            shape,
            material: 0,
            mass_properties: props,
            state: BodyState { com, rotation, velocity, angular_velocity },
            motion,
            locks: Locks::default(),
            external_force: Vector::zeros(),
            external_torque: angular_zero(),
            inverse_inertia,
            isotropic_inverse,
        })
    }

    /// Whether forces move the body (it is integrated).
    #[inline]
    pub fn is_dynamic(&self) -> bool {
        self.motion == Motion::Dynamic
    }

    /// Mass, kg (kg/m in 2D).
    #[inline]
    pub fn mass(&self) -> f64 {
        self.mass_properties.mass
    }

    /// Inverse mass for contacts: zero unless dynamic.
    #[inline]
    pub fn inverse_mass(&self) -> f64 {
        if self.is_dynamic() {
            1.0 / self.mass_properties.mass
        } else {
            0.0
        }
    }

    /// Origin of the body frame (where the shape is centred): `com − R·local_com`.
    #[inline]
    pub fn origin(&self) -> Vector {
        self.state.com - self.state.rotation * self.mass_properties.local_com
    }

    /// parry's pose of the body's shape.
    #[inline]
    pub fn parry_pose(&self) -> Pose {
        self.shape.parry_pose(&self.origin(), &self.state.rotation)
    }

    /// Inertia about the centre of mass in the world frame, `R I Rᵀ` (4.15).
    #[inline]
    pub fn world_inertia(&self) -> AngularInertia {
        world_inertia(&self.state.rotation, &self.mass_properties.inertia)
    }

    /// `I_world⁻¹ x` with locked rotations zero (a product with the stored inverse when
    /// nothing is locked).
    #[inline]
    pub fn solve_angular(&self, x: &AngularVector) -> AngularVector {
        if self.locks.rotation.iter().any(|&l| l) {
            inertia_solve_locked(&self.world_inertia(), x, &self.locks.rotation)
        } else if let Some(inverse) = self.isotropic_inverse {
            x * inverse
        } else {
            inertia_apply(&world_inertia(&self.state.rotation, &self.inverse_inertia), x)
        }
    }

    /// Velocity of the material point at `point`: `v + ω × (point − com)` (4.3).
    #[inline]
    pub fn velocity_at(&self, point: &Vector) -> Vector {
        self.state.velocity + angular_cross(&self.state.angular_velocity, &(point - self.state.com))
    }

    /// Linear and angular acceleration under force `force` at the centre of mass and torque
    /// `torque` about it (4.8), with locked components zero; zero unless dynamic.
    pub fn accelerations(&self, force: &Vector, torque: &AngularVector) -> (Vector, AngularVector) {
        if !self.is_dynamic() {
            return (Vector::zeros(), angular_zero());
        }
        let w = self.state.angular_velocity;
        let rhs =
            if self.isotropic_inverse.is_some() { *torque } else { torque - gyroscopic(&self.world_inertia(), &w) };
        (self.locks.linear(&(force / self.mass())), self.solve_angular(&rhs))
    }

    /// `n · K n` for the impulse response `K` of the point at `point` in direction `n`: the
    /// denominator term `1/m + n·(I⁻¹(r×n)×r)` of the impulse (4.21), with locks; zero unless
    /// dynamic.
    pub fn inverse_effective_mass(&self, point: &Vector, n: &Vector) -> f64 {
        if !self.is_dynamic() {
            return 0.0;
        }
        let r = point - self.state.com;
        let rn = moment(&r, n);
        let linear = self.locks.linear(n).dot(n) / self.mass();
        let angular = self.solve_angular(&rn);
        linear + angular_dot(&rn, &angular)
    }

    /// Applies impulse `j` at `point` (4.22–4.23): `Δv = j/m`, `Δω = I⁻¹ (r × j)`, with locks;
    /// nothing unless dynamic.
    pub fn apply_impulse(&mut self, j: &Vector, point: &Vector) {
        if !self.is_dynamic() {
            return;
        }
        let r = point - self.state.com;
        self.state.velocity += self.locks.linear(&(j / self.mass()));
        self.state.angular_velocity += self.solve_angular(&moment(&r, j));
    }

    /// Kinetic energy `½ m v² + ½ ω·Iω`, J.
    pub fn kinetic_energy(&self) -> f64 {
        let w = self.state.angular_velocity;
        0.5 * self.mass() * self.state.velocity.norm_squared()
            + 0.5 * angular_dot(&w, &inertia_apply(&self.world_inertia(), &w))
    }

    /// Angular momentum about the world point `about`: `I ω + (com − about) × m v`.
    pub fn angular_momentum_about(&self, about: &Vector) -> AngularVector {
        inertia_apply(&self.world_inertia(), &self.state.angular_velocity)
            + moment(&(self.state.com - about), &(self.state.velocity * self.mass()))
    }

    /// Sets the velocity and angular velocity, zeroing locked components.
    pub fn set_velocity(&mut self, velocity: Vector, angular_velocity: AngularVector) {
        self.state.velocity = self.locks.linear(&velocity);
        self.state.angular_velocity = lock_angular(&angular_velocity, &self.locks.rotation);
    }
}
