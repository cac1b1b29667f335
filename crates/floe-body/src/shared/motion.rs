//! How a body moves: free (dynamic), fixed, at a constant velocity, or along a prescribed
//! trajectory (METHOD-NOTES §8: prescribed motion replaces integration).

use super::math::{integrate_rotation, rotation_log, AngularVector, Rotation, Vector};

/// A trajectory given by samples, linearly interpolated: the velocity is the slope between two
/// samples and the orientation turns at a constant rate between them. Before the first sample
/// and after the last the body rests at the end pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    times: Vec<f64>,
    positions: Vec<Vector>,
    rotations: Vec<Rotation>,
}

/// Pose and velocity of a prescribed body at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    /// Centre of mass, m.
    pub com: Vector,
    /// Orientation.
    pub rotation: Rotation,
    /// Velocity of the centre of mass, m/s.
    pub velocity: Vector,
    /// Angular velocity, rad/s.
    pub angular_velocity: AngularVector,
}

impl Trajectory {
    /// A trajectory through `positions` (of the centre of mass) and `rotations` at strictly
    /// increasing `times`; at least one sample. The message names the bad value.
    pub fn new(times: Vec<f64>, positions: Vec<Vector>, rotations: Vec<Rotation>) -> Result<Self, String> {
        if times.is_empty() {
            return Err("a trajectory needs at least one sample".into());
        }
        if positions.len() != times.len() || rotations.len() != times.len() {
            return Err(format!(
                "a trajectory needs as many positions ({}) and rotations ({}) as times ({})",
                positions.len(),
                rotations.len(),
                times.len()
            ));
        }
        if let Some(i) = times.iter().position(|t| !t.is_finite()) {
            return Err(format!("times[{i}] is not finite: {}", times[i]));
        }
        if let Some(i) = (1..times.len()).find(|&i| times[i] <= times[i - 1]) {
            return Err(format!("times must increase strictly: times[{i}] = {} after {}", times[i], times[i - 1]));
        }
        if let Some(i) = positions.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(format!("positions[{i}] is not finite"));
        }
        Ok(Self { times, positions, rotations })
    }

    /// Pose and velocity at time `t`.
    pub fn sample(&self, t: f64) -> Kinematics {
        let n = self.times.len();
        let rest = |k: usize| Kinematics {
            com: self.positions[k],
            rotation: self.rotations[k],
            velocity: Vector::zeros(),
            angular_velocity: rotation_log(&Rotation::identity()),
        };
        if n == 1 || t <= self.times[0] {
            return rest(0);
        }
        if t >= self.times[n - 1] {
            return rest(n - 1);
        }
        let k = self.times.partition_point(|&s| s <= t) - 1;
        let span = self.times[k + 1] - self.times[k];
        let s = t - self.times[k];
        let velocity = (self.positions[k + 1] - self.positions[k]) / span;
        let angular_velocity = rotation_log(&(self.rotations[k + 1] * self.rotations[k].inverse())) / span;
        Kinematics {
            com: self.positions[k] + velocity * s,
            rotation: integrate_rotation(&self.rotations[k], &angular_velocity, s),
            velocity,
            angular_velocity,
        }
    }
}

/// How a body moves.
#[derive(Clone, Debug, PartialEq)]
pub enum Motion {
    /// Free: driven by gravity, external, hydraulic and contact forces (4.8).
    Dynamic,
    /// Never moves and is never integrated; infinite mass in contacts.
    Fixed,
    /// Moves at a constant velocity and angular velocity whatever acts on it (infinite mass).
    Kinematic {
        /// Velocity of the centre of mass, m/s.
        velocity: Vector,
        /// Angular velocity, rad/s.
        angular_velocity: AngularVector,
    },
    /// Follows a prescribed trajectory (infinite mass).
    Trajectory(Trajectory),
}
