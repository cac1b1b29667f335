//! The bodies of a scene and their Runge–Kutta stages.
//!
//! Each stage of the third-order TVD scheme (METHOD-NOTES §7) is
//! `U ← a·Uⁿ + b·(U + Δt L(U))` with `(a, b) = (0, 1), (¾, ¼), (⅓, ⅔)`, where `U` is
//! (com, orientation, velocity, angular velocity) and `L` gives (v, ω, F/m, I⁻¹(τ − ω×Iω))
//! (4.8). Orientations combine as renormalised quaternions (angles in 2D) after an exact
//! rotation by `ω Δt`. Fixed bodies are never touched, kinematic ones move at their constant
//! velocity, prescribed ones are set to their trajectory at the stage time.

use super::body::{BodyState, RigidBody};
use super::math::periodic::Periodicity;
use super::math::{combine_rotations, integrate_rotation, rotation_log, AngularVector, FiniteAll, Vector};
use super::motion::Motion;
use rayon::prelude::*;

/// Force on the centre of mass and torque about it, besides gravity and the external load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Load {
    /// Force, N.
    pub force: Vector,
    /// Torque about the centre of mass, N·m.
    pub torque: AngularVector,
}

impl Default for Load {
    fn default() -> Self {
        Self { force: Vector::zeros(), torque: super::math::angular_zero() }
    }
}

impl Load {
    /// Whether force and torque are finite.
    pub fn is_finite(&self) -> bool {
        self.force.is_finite_all() && self.torque.is_finite_all()
    }
}

/// All the bodies of a scene, with gravity and the state at the start of the current step.
#[derive(Clone, Debug)]
pub struct BodySet {
    /// The bodies, in the order they were added.
    pub bodies: Vec<RigidBody>,
    /// Gravity, m/s².
    pub gravity: Vector,
    start: Vec<BodyState>,
}

impl BodySet {
    /// An empty set under `gravity`.
    pub fn new(gravity: Vector) -> Self {
        Self { bodies: Vec::new(), gravity, start: Vec::new() }
    }

    /// Adds a body; returns its index.
    pub fn push(&mut self, body: RigidBody) -> usize {
        self.bodies.push(body);
        self.bodies.len() - 1
    }

    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    /// Whether there is no body.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// Whether any body moves at all (else a step has nothing to integrate).
    pub fn any_moving(&self) -> bool {
        self.bodies.iter().any(|b| b.motion != Motion::Fixed)
    }

    /// Remembers the state at the start of a step (`Uⁿ`).
    pub fn begin_step(&mut self) {
        self.start.clear();
        self.start.extend(self.bodies.iter().map(|b| b.state));
    }

    /// Puts every body back to the start of the step (after a failed step).
    pub fn restore_start(&mut self) {
        for (b, s) in self.bodies.iter_mut().zip(&self.start) {
            b.state = *s;
        }
    }

    /// Wraps every free and constant-velocity body whose centre of mass left the period of
    /// `periodic` back into it (a body on a prescribed trajectory keeps its trajectory's
    /// position: every distance is to nearest images, so it acts the same); true when some
    /// body moved. Between steps only, so that the stages of a step combine positions of one
    /// image.
    pub fn wrap_into(&mut self, periodic: &Periodicity) -> bool {
        if !periodic.any() {
            return false;
        }
        let mut moved = false;
        for body in &mut self.bodies {
            if matches!(body.motion, Motion::Dynamic | Motion::Kinematic { .. }) {
                let wrapped = periodic.wrap(&body.state.com);
                if wrapped != body.state.com {
                    body.state.com = wrapped;
                    moved = true;
                }
            }
        }
        moved
    }

    /// The first body whose position, orientation, velocity or angular velocity is not finite.
    pub fn first_non_finite(&self) -> Option<usize> {
        self.bodies.iter().position(|b| {
            let s = &b.state;
            !(s.com.iter().chain(s.velocity.iter()).all(|c| c.is_finite())
                && rotation_log(&s.rotation).is_finite_all()
                && s.angular_velocity.is_finite_all())
        })
    }

    /// The state at the start of the current step.
    pub fn start_states(&self) -> &[BodyState] {
        &self.start
    }

    /// One Runge–Kutta stage `U ← a·Uⁿ + b·(U + Δt L(U))` for every body, with `loads[i]` the
    /// contact and hydraulic load on body `i` evaluated at the current `U`; `time` is the time
    /// the stage's result stands for (prescribed bodies are placed there).
    pub fn stage(&mut self, a: f64, b: f64, dt: f64, loads: &[Load], time: f64) {
        debug_assert_eq!(self.start.len(), self.bodies.len(), "begin_step before the stages");
        let gravity = self.gravity;
        let start = &self.start;
        self.bodies.par_iter_mut().zip(start.par_iter()).enumerate().with_min_len(64).for_each(|(i, (body, start))| {
            let load = loads.get(i).copied().unwrap_or_default();
            let force = load.force + body.external_force + gravity * body.mass();
            let torque = load.torque + body.external_torque;
            match &body.motion {
                Motion::Fixed => {}
                Motion::Trajectory(path) => {
                    let k = path.sample(time);
                    body.state = BodyState {
                        com: k.com,
                        rotation: k.rotation,
                        velocity: k.velocity,
                        angular_velocity: k.angular_velocity,
                    };
                }
                Motion::Kinematic { .. } | Motion::Dynamic => {
                    let (acc, alpha) = body.accelerations(&force, &torque);
                    let s = body.state;
                    let euler_rotation = integrate_rotation(&s.rotation, &s.angular_velocity, dt);
                    body.state = BodyState {
                        com: start.com * a + (s.com + s.velocity * dt) * b,
                        rotation: if a == 0.0 {
                            euler_rotation
                        } else {
                            combine_rotations(a, &start.rotation, b, &euler_rotation)
                        },
                        velocity: start.velocity * a + (s.velocity + acc * dt) * b,
                        angular_velocity: start.angular_velocity * a + (s.angular_velocity + alpha * dt) * b,
                    };
                }
            }
        });
    }
}
