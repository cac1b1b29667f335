//! Checkpoints of a fluid [`Simulation`]: everything that evolves from step to step, so that a
//! restored run continues bit for bit as if it had never stopped (same thread count or not:
//! results do not depend on it).
//!
//! Besides the particles, the clock and the moving parts of the walls, a checkpoint keeps the
//! positions the neighbour lists were built at: lists rebuilt from them are the lists the run
//! had (the particle order too, since the particles are stored in their current order), and the
//! rebuild counter keeps the reordering on the same steps. With moving bodies it also keeps the
//! bodies' states, their contacts' state and where the particle–element lists were last built
//! (they are rebuilt on their own when a body moves).

use super::body::bodies::Load;
use super::body::BodyState;
use super::contact::ContactState;
use super::dem::DemSimulation;
use super::math::Vector;
use super::simulation::Simulation;
use super::sph::particles::Particles;
use floe_math::FiniteAll;

/// The evolving state of a [`Simulation`].
#[derive(Clone, Debug, Default)]
pub struct Checkpoint {
    /// Particles in their current order.
    pub particles: Particles,
    /// Positions the neighbour lists were built at (empty: build them at the next step).
    pub list_origin: Vec<Vector>,
    /// Element positions, normals and velocities (they move with bodies).
    pub element_position: Vec<Vector>,
    /// See `element_position`.
    pub element_normal: Vec<Vector>,
    /// See `element_position`.
    pub element_velocity: Vec<Vector>,
    /// Simulated time \[s\].
    pub time: f64,
    /// Completed steps.
    pub step: u64,
    /// Last time step \[s\].
    pub last_dt: f64,
    /// Neighbour-list rebuilds so far (sets the steps that reorder the particles).
    pub rebuilds: u64,
    /// Right-hand-side evaluations so far.
    pub rhs_evaluations: u64,
    /// Pair evaluations so far.
    pub pair_evaluations: u64,
    /// The moving bodies' part (None in a scene without moving bodies).
    pub bodies: Option<MovingBodies>,
}

/// The evolving state of the bodies of a fluid scene in which some body moves.
#[derive(Clone, Debug, Default)]
pub struct MovingBodies {
    /// State of every body (fixed ones included), in scene order.
    pub states: Vec<BodyState>,
    /// Soft pairs, soft-list poses and the last hard impulses.
    pub contacts: ContactState,
    /// Particle positions the particle–element lists were last built at (empty: at
    /// `list_origin`).
    pub wall_list_origin: Vec<Vector>,
    /// Body element positions the particle–element lists were last built at.
    pub element_list_origin: Vec<Vector>,
    /// Hydraulic load on every body averaged over the last step (an output; empty: zero).
    pub hydraulic: Vec<Load>,
}

/// The first body state in `states` that is not finite, as an error naming it.
fn check_body_states(states: &[BodyState]) -> Result<(), String> {
    match states.iter().position(|s| {
        !(s.com.is_finite_all()
            && s.velocity.is_finite_all()
            && s.angular_velocity.is_finite_all()
            && super::body::math::rotation_log(&s.rotation).is_finite_all())
    }) {
        Some(i) => Err(format!("checkpoint state of body {i} is not finite")),
        None => Ok(()),
    }
}

impl Simulation {
    /// The state to resume from (see [`Simulation::restore`]).
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            particles: self.particles.clone(),
            list_origin: self.list_origin().to_vec(),
            element_position: self.elements.position.clone(),
            element_normal: self.elements.normal.clone(),
            element_velocity: self.elements.velocity.clone(),
            time: self.time,
            step: self.step,
            last_dt: self.last_dt,
            rebuilds: self.rebuilds,
            rhs_evaluations: self.rhs_evaluations,
            pair_evaluations: self.pair_evaluations,
            bodies: self.coupling.as_ref().filter(|c| c.moving).map(|c| {
                let (wall_list_origin, element_list_origin) = self.wall_list_origins();
                MovingBodies {
                    states: c.bodies.bodies.iter().map(|b| b.state).collect(),
                    contacts: c.contacts.state(),
                    wall_list_origin: wall_list_origin.to_vec(),
                    element_list_origin: element_list_origin.to_vec(),
                    hydraulic: c.step_hydraulic_loads().to_vec(),
                }
            }),
        }
    }

    /// Continues from `c`, taken from a simulation of the same scene. The elements must be as
    /// many as this scene's; particles may differ in number from the scene's initial fill.
    /// On error (the message names the bad part) nothing is changed.
    pub fn restore(&mut self, c: Checkpoint) -> Result<(), String> {
        let n = c.particles.len();
        let p = &c.particles;
        for (name, len) in [
            ("volume", p.volume.len()),
            ("mass", p.mass.len()),
            ("momentum", p.momentum.len()),
            ("transport", p.transport.len()),
            ("id", p.id.len()),
        ] {
            if len != n {
                return Err(format!("checkpoint {name} has {len} entries for {n} particles"));
            }
        }
        if !c.list_origin.is_empty() && c.list_origin.len() != n {
            return Err(format!("checkpoint list_origin has {} entries for {n} particles", c.list_origin.len()));
        }
        let m = self.elements.len();
        for (name, len) in [
            ("element_position", c.element_position.len()),
            ("element_normal", c.element_normal.len()),
            ("element_velocity", c.element_velocity.len()),
        ] {
            if len != m {
                return Err(format!("checkpoint {name} has {len} entries, the scene has {m} elements"));
            }
        }
        if !(c.time.is_finite() && c.last_dt.is_finite() && c.last_dt >= 0.0) {
            return Err(format!("checkpoint time {} or last_dt {} is not valid", c.time, c.last_dt));
        }
        let finite = |v: &[Vector]| v.iter().all(|x| x.is_finite_all());
        if !(finite(&p.position) && finite(&p.momentum) && finite(&c.list_origin)) {
            return Err("checkpoint particle state is not finite".into());
        }
        let valid = |v: f64| v.is_finite() && v > 0.0;
        if let Some(a) = (0..n).find(|&a| !(valid(p.volume[a]) && valid(p.mass[a]))) {
            return Err(format!("checkpoint particle {a} has weight {} and mass {}", p.volume[a], p.mass[a]));
        }
        if let Some(b) = &c.bodies {
            self.check_moving_bodies(b, n)?;
        } else if self.coupling.as_ref().is_some_and(|c| c.moving) {
            return Err("checkpoint holds no body states, and bodies move in this scene".into());
        }
        self.particles = c.particles;
        self.elements.position = c.element_position;
        self.elements.normal = c.element_normal;
        self.elements.velocity = c.element_velocity;
        self.time = c.time;
        self.step = c.step;
        self.last_dt = c.last_dt;
        self.rebuilds = c.rebuilds;
        self.rhs_evaluations = c.rhs_evaluations;
        self.pair_evaluations = c.pair_evaluations;
        if c.list_origin.is_empty() {
            self.forget_lists();
        } else {
            self.build_lists_at(c.list_origin);
        }
        if let Some(b) = c.bodies {
            let coupling = self.coupling.as_mut().expect("checked: bodies move");
            for (body, s) in coupling.bodies.bodies.iter_mut().zip(&b.states) {
                body.state = *s;
            }
            coupling.contacts.restore_state(b.contacts, &coupling.bodies.bodies).expect("checked");
            coupling.step_hydraulic = b.hydraulic;
            coupling.step_hydraulic.resize(coupling.bodies.len(), Load::default());
            if !b.wall_list_origin.is_empty() && !self.list_origin().is_empty() {
                self.build_wall_lists_at(b.wall_list_origin, &b.element_list_origin);
            }
        }
        Ok(())
    }

    /// Checks the moving bodies' part of a checkpoint for `n` particles against this scene.
    fn check_moving_bodies(&self, b: &MovingBodies, n: usize) -> Result<(), String> {
        let Some(coupling) = self.coupling.as_ref().filter(|c| c.moving) else {
            return Err("checkpoint holds body states, and no body moves in this scene".into());
        };
        let count = coupling.bodies.len();
        if b.states.len() != count {
            return Err(format!("checkpoint has {} body states for {count} bodies", b.states.len()));
        }
        check_body_states(&b.states)?;
        if !b.wall_list_origin.is_empty() && b.wall_list_origin.len() != n {
            return Err(format!(
                "checkpoint wall_list_origin has {} entries for {n} particles",
                b.wall_list_origin.len()
            ));
        }
        let m = coupling.element_count();
        if !b.wall_list_origin.is_empty() && b.element_list_origin.len() != m {
            return Err(format!(
                "checkpoint element_list_origin has {} entries, the bodies have {m} elements",
                b.element_list_origin.len()
            ));
        }
        if !b.hydraulic.is_empty() && b.hydraulic.len() != count {
            return Err(format!("checkpoint has hydraulic loads for {} of {count} bodies", b.hydraulic.len()));
        }
        if b.hydraulic.iter().any(|l| !l.is_finite()) {
            return Err("checkpoint hydraulic loads are not finite".into());
        }
        if !(b.wall_list_origin.iter().chain(&b.element_list_origin).all(|x| x.is_finite_all())) {
            return Err("checkpoint list origins are not finite".into());
        }
        coupling.contacts.check_state(&b.contacts, &coupling.bodies.bodies)
    }
}

/// The evolving state of a [`DemSimulation`]: body states, clock, accumulated contact impulses
/// and peak overlap, and the contact solver's state.
#[derive(Clone, Debug, Default)]
pub struct DemCheckpoint {
    /// State of every body (walls included).
    pub states: Vec<BodyState>,
    /// Simulated time \[s\].
    pub time: f64,
    /// Completed steps.
    pub steps: u64,
    /// Last time step \[s\].
    pub last_dt: f64,
    /// Contact impulse every body received since the start [N·s].
    pub impulses: Vec<Vector>,
    /// Largest relative overlap since the start.
    pub peak_overlap: f64,
    /// Soft pairs, soft-list poses and the last hard impulses.
    pub contacts: ContactState,
}

impl DemSimulation {
    /// The state to resume from (see [`DemSimulation::restore`]).
    pub fn checkpoint(&self) -> DemCheckpoint {
        DemCheckpoint {
            states: self.bodies.bodies.iter().map(|b| b.state).collect(),
            time: self.time,
            steps: self.steps,
            last_dt: self.last_dt,
            impulses: self.impulses.clone(),
            peak_overlap: self.peak_overlap,
            contacts: self.contacts.state(),
        }
    }

    /// Continues from `c`, taken from a simulation of the same scene (same bodies in the same
    /// order). On error (the message names the bad entry) nothing is changed.
    pub fn restore(&mut self, c: DemCheckpoint) -> Result<(), String> {
        let n = self.bodies.bodies.len();
        if c.states.len() != n || c.impulses.len() != n {
            return Err(format!(
                "checkpoint has {} body states and {} impulses for {n} bodies",
                c.states.len(),
                c.impulses.len()
            ));
        }
        check_body_states(&c.states)?;
        if !(c.time.is_finite() && c.last_dt.is_finite() && c.peak_overlap.is_finite()) {
            return Err(format!(
                "checkpoint time {}, last_dt {} or peak_overlap {} is not finite",
                c.time, c.last_dt, c.peak_overlap
            ));
        }
        let saved: Vec<BodyState> = self.bodies.bodies.iter().map(|b| b.state).collect();
        for (b, s) in self.bodies.bodies.iter_mut().zip(&c.states) {
            b.state = *s;
        }
        if let Err(e) = self.contacts.restore_state(c.contacts, &self.bodies.bodies) {
            for (b, s) in self.bodies.bodies.iter_mut().zip(saved) {
                b.state = s;
            }
            return Err(e);
        }
        self.time = c.time;
        self.steps = c.steps;
        self.last_dt = c.last_dt;
        self.impulses = c.impulses;
        self.peak_overlap = c.peak_overlap;
        Ok(())
    }
}
