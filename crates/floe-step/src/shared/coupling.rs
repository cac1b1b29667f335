//! Bodies in the fluid (thesis ch. 4 and §6.3, issue 5): every body that touches the fluid
//! carries boundary elements laid over its surface at spacing Δx, which are walls moving with
//! it (wall velocity `v + ω × r`, METHOD-NOTES §6). The elements' loads give the hydraulic
//! force and torque on the body (3.74, 4.9), which enter its equations of motion (4.8) in
//! the same Runge–Kutta stages as the fluid, together with gravity and the contact loads.

use super::body::bodies::Load;
use super::body::math::moment;
use super::body::{BodySet, Motion};
use super::contact::{ContactSolver, STAGE_WEIGHTS};
use super::math::Vector;
use super::sph::elements::Elements;
use super::sph::periodic::Periodicity;
use std::ops::Range;

/// The bodies of a fluid scene, their contacts and their elements.
pub struct BodyCoupling {
    /// The bodies (read their states here).
    pub bodies: BodySet,
    /// Contacts between the bodies (and their contact walls).
    pub contacts: ContactSolver,
    /// Per body, the range of its elements in the simulation's elements (empty for a body
    /// without any, such as a contact wall).
    pub element_ranges: Vec<Range<usize>>,
    /// Index of the first body element: the bodies' elements are the last of the scene's.
    pub first_element: usize,
    /// Per body element, its centre and normal in the body frame (relative to the frame's
    /// origin) and its body.
    local_position: Vec<Vector>,
    local_normal: Vec<Vector>,
    owner: Vec<u32>,
    /// Load on every body in the current stage (hydraulic + contact).
    pub(crate) stage_loads: Vec<Load>,
    /// Hydraulic load on every body over the last step: the Runge–Kutta weighted mean of its
    /// stage loads, so that `Δt` times it is exactly the momentum the fluid gave the body.
    pub(crate) step_hydraulic: Vec<Load>,
    /// Whether some body moves (else nothing is integrated and the elements stay put).
    pub moving: bool,
}

impl BodyCoupling {
    /// The coupling of `bodies` whose elements, in their body frames (centres relative to the
    /// frame's origin), are `locals[i]` for body i; the simulation holds them from
    /// `first_element` onwards in the same order.
    pub fn new(bodies: BodySet, contacts: ContactSolver, locals: Vec<Elements>, first_element: usize) -> Self {
        let mut element_ranges = Vec::with_capacity(locals.len());
        let (mut local_position, mut local_normal, mut owner) = (Vec::new(), Vec::new(), Vec::new());
        let mut next = first_element;
        for (b, e) in locals.into_iter().enumerate() {
            element_ranges.push(next..next + e.len());
            next += e.len();
            local_position.extend(e.position);
            local_normal.extend(e.normal);
            owner.extend(std::iter::repeat_n(b as u32, e.size.len()));
        }
        let moving = bodies.bodies.iter().any(|b| b.motion != Motion::Fixed);
        let n = bodies.len();
        Self {
            bodies,
            contacts,
            element_ranges,
            first_element,
            local_position,
            local_normal,
            owner,
            stage_loads: vec![Load::default(); n],
            step_hydraulic: vec![Load::default(); n],
            moving,
        }
    }

    /// Number of body elements.
    pub fn element_count(&self) -> usize {
        self.owner.len()
    }

    /// The body that scene element `k` belongs to (None for a wall element).
    pub fn owner_of(&self, k: usize) -> Option<usize> {
        k.checked_sub(self.first_element).and_then(|i| self.owner.get(i)).map(|&b| b as usize)
    }

    /// The range of the body elements in the simulation's elements.
    pub fn elements(&self) -> Range<usize> {
        self.first_element..self.first_element + self.owner.len()
    }

    /// Places every body element where its body is now: `p = o + R p_local`, `n = R n_local`,
    /// velocity `v + ω × (p − com)` (4.3).
    pub fn place(&self, elements: &mut Elements) {
        for (i, k) in self.elements().enumerate() {
            let body = &self.bodies.bodies[self.owner[i] as usize];
            let rotation = body.state.rotation;
            let p = body.origin() + rotation * self.local_position[i];
            elements.position[k] = p;
            elements.normal[k] = rotation * self.local_normal[i];
            elements.velocity[k] = body.velocity_at(&p);
        }
    }

    /// Largest speed of a body element, m/s.
    pub fn max_element_speed(&self, elements: &Elements) -> f64 {
        self.elements().map(|k| elements.velocity[k].norm()).fold(0.0, f64::max)
    }

    /// Force and torque about its centre of mass of the fluid on every body, from the momentum
    /// rates `rates[i]` the body elements give the fluid (element `first_element + i`):
    /// `F = −Σ_k L_k`, `τ = Σ_k (p_k − com) × (−L_k)` (3.74, 4.9).
    pub fn hydraulic_loads(&self, elements: &Elements, rates: &[Vector]) -> Vec<Load> {
        let mut loads = vec![Load::default(); self.bodies.len()];
        for (i, rate) in rates.iter().enumerate() {
            let b = self.owner[i] as usize;
            let k = self.first_element + i;
            let f = -rate;
            loads[b].force += f;
            loads[b].torque += moment(&(elements.position[k] - self.bodies.bodies[b].state.com), &f);
        }
        loads
    }

    /// Sets the stage loads to `hydraulic` plus the contact loads of stage `stage` (update
    /// weight `weight`) and adds `hydraulic` to the step's weighted mean.
    pub(crate) fn stage_loads(&mut self, hydraulic: &[Load], stage: usize, dt: f64, weight: f64) {
        if stage == 0 {
            self.step_hydraulic.iter_mut().for_each(|l| *l = Load::default());
        }
        let w = STAGE_WEIGHTS[stage];
        for ((load, step), h) in self.stage_loads.iter_mut().zip(&mut self.step_hydraulic).zip(hydraulic) {
            *load = *h;
            step.force += h.force * w;
            step.torque += h.torque * w;
        }
        self.contacts.stage_loads(&self.bodies.bodies, stage, dt, weight, &mut self.stage_loads);
    }

    /// The hydraulic load on every body averaged over the last step (zero before the first).
    pub fn step_hydraulic_loads(&self) -> &[Load] {
        &self.step_hydraulic
    }

    /// Wraps the bodies that left the period back into it ([`BodySet::wrap_into`]); true when
    /// some body moved.
    pub fn wrap_bodies(&mut self, periodic: &Periodicity) -> bool {
        let moved = self.bodies.wrap_into(periodic);
        if moved {
            self.contacts.bodies_wrapped();
        }
        moved
    }
}
