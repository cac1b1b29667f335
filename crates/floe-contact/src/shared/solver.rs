//! The contact solver of a scene: broad phase, soft spring–dashpots inside the Runge–Kutta
//! stages, hard impulses at the end of each step, and the record of contact forces.
//!
//! A scene pays only for what it uses: without soft pairs no history is kept and the stages
//! do no contact work; without hard pairs the end of a step does nothing.

use super::body::bodies::Load;
use super::body::math::rotation_log;
use super::body::{BodySet, RigidBody};
use super::broad_phase::{Aabb, BroadPhase};
use super::geometry::{manifold_contacts, ManifoldScratch};
use super::hard::{resolve_impulses, HardSettings, ImpulsePoint, SolveReport};
use super::math::{AngularVector, Rotation, Vector, DIM};
use super::soft::{soft_loads, Incidence, PairForce, SoftPair};
use crate::material::{contact_time, ContactModel, MaterialTable, SpringDashpot};
use rayon::prelude::*;

/// Settings of the contact solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSettings {
    /// Impulse solver settings.
    pub hard: HardSettings,
    /// Verlet skin of the soft pair list, as a fraction of the smallest soft body's size: the
    /// list is rebuilt when a body has moved half of it.
    pub skin: f64,
    /// Steps per soft contact: Δt ≤ t_c / this (4.47).
    pub steps_per_contact: f64,
}

impl Default for ContactSettings {
    fn default() -> Self {
        Self { hard: HardSettings::default(), skin: 0.2, steps_per_contact: 50.0 }
    }
}

/// One active contact, with the force on `b` averaged over the last step (the Runge–Kutta
/// weighted mean of the stage forces for soft contacts, impulse / Δt for hard ones).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactRecord {
    /// First body.
    pub a: u32,
    /// Second body.
    pub b: u32,
    /// Contact point, m.
    pub point: Vector,
    /// Unit normal from `a` to `b`.
    pub normal: Vector,
    /// Normal force on `b` along `normal`, N.
    pub normal_force: f64,
    /// Tangential force on `b`, N.
    pub tangential_force: Vector,
    /// Overlap, m (positive when overlapping).
    pub overlap: f64,
}

/// Gives every point of `points` the impulses of the point of `previous` (last step's) of the
/// same pair whose contact point lies within 5% of the smaller body's size and whose normal
/// agrees within about 25°, as the warm start of the impulse solve. Points of one pair are
/// adjacent in both lists.
fn warm_start_from(points: &mut [ImpulsePoint], previous: &[ImpulsePoint]) {
    if previous.is_empty() {
        return;
    }
    let mut ranges: std::collections::HashMap<(u32, u32), std::ops::Range<usize>> =
        std::collections::HashMap::with_capacity(previous.len());
    for (k, p) in previous.iter().enumerate() {
        ranges.entry((p.a, p.b)).and_modify(|r| r.end = k + 1).or_insert(k..k + 1);
    }
    for p in points.iter_mut() {
        let Some(range) = ranges.get(&(p.a, p.b)) else { continue };
        let reach2 = (0.05 * p.size).powi(2);
        let mut best: Option<(f64, &ImpulsePoint)> = None;
        for q in &previous[range.clone()] {
            let d2 = (q.contact.point - p.contact.point).norm_squared();
            let close = q.normal_impulse > 0.0 && d2 <= reach2 && q.contact.normal.dot(&p.contact.normal) > 0.9;
            if close && best.is_none_or(|(b, _)| d2 < b) {
                best = Some((d2, q));
            }
        }
        if let Some((_, q)) = best {
            p.normal_impulse = q.normal_impulse;
            p.tangential_impulse = q.tangential_impulse;
        }
    }
}

/// Runge–Kutta weights of the three stage rates in the step's update (1/6, 1/6, 2/3).
pub const STAGE_WEIGHTS: [f64; 3] = [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0];

/// Contact state of a scene.
pub struct ContactSolver {
    materials: MaterialTable,
    settings: ContactSettings,
    broad: BroadPhase,
    boxes: Vec<Aabb>,
    candidates: Vec<(u32, u32)>,
    pub(super) soft_pairs: Vec<SoftPair>,
    pub(super) incidence: Incidence,
    soft_forces: Vec<Option<PairForce>>,
    soft_average: Vec<(f64, Vector)>,
    soft_stage: Vec<Load>,
    soft_step: Vec<Load>,
    pub(super) hard_records_from: usize,
    pub(super) built_at: Vec<(Vector, Rotation)>,
    skin: f64,
    pub(super) soft_possible: bool,
    hard_possible: bool,
    pub(super) hard_points: Vec<ImpulsePoint>,
    /// The hard points of the step before, with their impulses (warm start).
    previous_hard_points: Vec<ImpulsePoint>,
    pub(super) records: Vec<ContactRecord>,
    pub(super) contact_loads: Vec<Load>,
    pub(super) last_solve: SolveReport,
}

fn is_soft_shape(body: &RigidBody) -> bool {
    body.shape.supports_soft_contact()
}

/// Radius of the sphere about the centre of mass that holds the body (for the motion bounds);
/// zero for fixed bodies (walls may be unbounded).
fn bounding_radius(body: &RigidBody) -> f64 {
    if body.motion == super::body::Motion::Fixed {
        return 0.0;
    }
    if let Some(r) = body.shape.ball_radius() {
        return r;
    }
    let (lo, hi) = body.shape.aabb(&body.origin(), &body.state.rotation);
    let c = body.state.com;
    let mut r2: f64 = 0.0;
    for k in 0..DIM {
        let d = (c[k] - lo[k]).abs().max((hi[k] - c[k]).abs());
        r2 += d * d;
    }
    r2.sqrt()
}

/// Radius a body rolls on: a ball's radius, half the size of other moving bodies, infinite
/// (flat) for fixed ones.
fn rolling_radius(body: &RigidBody) -> f64 {
    match (body.motion == super::body::Motion::Fixed, body.shape.ball_radius()) {
        (true, _) => f64::INFINITY,
        (false, Some(r)) => r,
        (false, None) => 0.5 * body.shape.characteristic_size(),
    }
}

/// Inverse tangential mass at the body's surface (1/m + R²/I for a sphere: m'_eff = 2/7 m for
/// free spheres, m/3 for discs, m with rotation locked; METHOD-NOTES §10).
fn tangential_inverse_mass(body: &RigidBody) -> f64 {
    if !body.is_dynamic() {
        return 0.0;
    }
    let radius = match body.shape.ball_radius() {
        Some(r) => r,
        None => bounding_radius(body),
    };
    let mut point = body.state.com;
    point[0] += radius;
    let mut t = Vector::zeros();
    t[DIM - 1] = 1.0;
    body.inverse_effective_mass(&point, &t)
}

impl ContactSolver {
    /// A solver for `bodies` with `materials` (every body's `material` must exist).
    pub fn new(materials: MaterialTable, settings: ContactSettings, bodies: &BodySet) -> Result<Self, String> {
        if let Some((i, b)) = bodies.bodies.iter().enumerate().find(|(_, b)| b.material >= materials.len()) {
            return Err(format!("body {i} has material {} but {} are defined", b.material, materials.len()));
        }
        let moving = bodies.bodies.iter().any(|b| b.is_dynamic());
        let all_soft = (0..materials.len())
            .all(|a| (0..materials.len()).all(|b| materials.pair(a, b).model == ContactModel::Soft));
        let soft_possible = moving && materials.any_soft() && bodies.bodies.iter().any(is_soft_shape);
        let smallest_soft = bodies
            .bodies
            .iter()
            .filter(|b| is_soft_shape(b))
            .map(|b| b.shape.characteristic_size())
            .fold(f64::INFINITY, f64::min);
        Ok(Self {
            materials,
            settings,
            broad: BroadPhase::new(),
            boxes: Vec::new(),
            candidates: Vec::new(),
            soft_pairs: Vec::new(),
            incidence: Incidence::default(),
            soft_forces: Vec::new(),
            soft_average: Vec::new(),
            soft_stage: Vec::new(),
            soft_step: Vec::new(),
            hard_records_from: 0,
            built_at: Vec::new(),
            skin: if smallest_soft.is_finite() { settings.skin * smallest_soft } else { 0.0 },
            soft_possible,
            hard_possible: moving && (!all_soft || bodies.bodies.iter().any(|b| b.is_dynamic() && !is_soft_shape(b))),
            hard_points: Vec::new(),
            previous_hard_points: Vec::new(),
            records: Vec::new(),
            contact_loads: vec![Load::default(); bodies.len()],
            last_solve: SolveReport::default(),
        })
    }

    /// The materials.
    pub fn materials(&self) -> &MaterialTable {
        &self.materials
    }

    /// Whether the pair is soft: both materials soft and at least one body a sphere, disc or
    /// dilated disc.
    pub(super) fn pair_is_soft(&self, a: &RigidBody, b: &RigidBody) -> bool {
        self.materials.pair(a.material, b.material).model == ContactModel::Soft && (is_soft_shape(a) || is_soft_shape(b))
    }

    /// Largest time step the soft contacts allow: t_c / 50 (4.47) for the lightest pair of each
    /// pair of materials (a pair of bodies where two can meet, a body and a wall otherwise).
    pub fn time_step_limit(&self, bodies: &BodySet) -> Option<f64> {
        if !self.soft_possible {
            return None;
        }
        let n = self.materials.len();
        // Lightest and second lightest dynamic soft-capable body per material.
        let mut light = vec![(f64::INFINITY, f64::INFINITY); n];
        let mut has_wall = vec![false; n];
        for b in &bodies.bodies {
            if b.is_dynamic() {
                let e = &mut light[b.material];
                let m = b.mass();
                if m < e.0 {
                    *e = (m, e.0);
                } else if m < e.1 {
                    e.1 = m;
                }
            } else {
                has_wall[b.material] = true;
            }
        }
        let mut limit = f64::INFINITY;
        for ma in 0..n {
            for mb in ma..n {
                let pair = self.materials.pair(ma, mb);
                if pair.model != ContactModel::Soft {
                    continue;
                }
                let m_eff = if ma == mb {
                    let (m1, m2) = light[ma];
                    if m2.is_finite() {
                        m1 * m2 / (m1 + m2)
                    } else if has_wall[ma] {
                        m1
                    } else {
                        f64::INFINITY
                    }
                } else {
                    let (m1, m2) = (light[ma].0, light[mb].0);
                    match (m1.is_finite(), m2.is_finite()) {
                        (true, true) => m1 * m2 / (m1 + m2),
                        (true, false) if has_wall[mb] => m1,
                        (false, true) if has_wall[ma] => m2,
                        _ => f64::INFINITY,
                    }
                };
                if m_eff.is_finite() {
                    limit = limit.min(contact_time(pair.restitution, pair.stiffness, m_eff));
                }
            }
        }
        limit.is_finite().then(|| limit / self.settings.steps_per_contact)
    }

    /// Bounding boxes loosened by `margin(body)`, with unbounded ones (half-spaces) clipped to
    /// the region the moving bodies can reach.
    fn fill_boxes(&mut self, bodies: &[RigidBody], margin: impl Fn(&RigidBody) -> f64) {
        self.boxes.clear();
        let mut lo = Vector::repeat(f64::INFINITY);
        let mut hi = Vector::repeat(f64::NEG_INFINITY);
        for b in bodies {
            let (mut mins, mut maxs) = b.shape.aabb(&b.origin(), &b.state.rotation);
            let m = margin(b);
            mins.add_scalar_mut(-m);
            maxs.add_scalar_mut(m);
            if b.motion != super::body::Motion::Fixed {
                lo = lo.inf(&mins);
                hi = hi.sup(&maxs);
            }
            self.boxes.push(Aabb::new(mins, maxs));
        }
        let reach = (hi - lo).max() + 1.0;
        let (lo, hi) = (lo.add_scalar(-reach), hi.add_scalar(reach));
        for bx in &mut self.boxes {
            bx.mins = bx.mins.sup(&lo);
            bx.maxs = bx.maxs.inf(&hi);
        }
    }

    fn soft_list_is_stale(&self, bodies: &[RigidBody]) -> bool {
        if self.built_at.len() != bodies.len() {
            return true;
        }
        let half = 0.5 * self.skin;
        bodies.iter().zip(&self.built_at).any(|(b, (x, r))| {
            let moved = (b.state.com - x).norm();
            if b.shape.ball_radius().is_some() {
                // A ball's bounds do not turn with it.
                return moved > half;
            }
            let turn = rotation_log(&(b.state.rotation * r.inverse()));
            let turned: f64 = super::math::angular_dot(&turn, &turn).sqrt();
            moved + turned * bounding_radius(b) > half
        })
    }

    fn rebuild_soft_pairs(&mut self, bodies: &[RigidBody]) {
        let skin = self.skin;
        self.fill_boxes(bodies, |_| 0.5 * skin);
        self.broad.candidate_pairs(&self.boxes, &mut self.candidates);
        let old = std::mem::take(&mut self.soft_pairs);
        let mut old_iter = old.iter().peekable();
        for &(a, b) in &self.candidates {
            let (ba, bb) = (&bodies[a as usize], &bodies[b as usize]);
            if !(ba.is_dynamic() || bb.is_dynamic()) || !self.pair_is_soft(ba, bb) {
                continue;
            }
            if let (Some(ra), Some(rb)) = (ba.shape.ball_radius(), bb.shape.ball_radius()) {
                let reach = ra + rb + skin;
                if (ba.state.com - bb.state.com).norm_squared() > reach * reach {
                    continue;
                }
            }
            while old_iter.peek().is_some_and(|p| (p.a, p.b) < (a, b)) {
                old_iter.next();
            }
            let kept = old_iter.peek().filter(|p| (p.a, p.b) == (a, b)).copied();
            let fresh = self.new_soft_pair(bodies, a, b);
            self.soft_pairs.push(match kept {
                Some(p) => SoftPair { coefficients: fresh.coefficients, ..*p },
                None => fresh,
            });
        }
        self.incidence.build(&self.soft_pairs, bodies.len());
        self.built_at.clear();
        self.built_at.extend(bodies.iter().map(|b| (b.state.com, b.state.rotation)));
    }

    /// A soft pair of bodies `a < b` not yet in contact: coefficients from their materials and
    /// masses, rolling radius from their shapes.
    pub(super) fn new_soft_pair(&self, bodies: &[RigidBody], a: u32, b: u32) -> SoftPair {
        let (ba, bb) = (&bodies[a as usize], &bodies[b as usize]);
        let pair = self.materials.pair(ba.material, bb.material);
        let m_eff = 1.0 / (ba.inverse_mass() + bb.inverse_mass());
        let m_eff_t = 1.0 / (tangential_inverse_mass(ba) + tangential_inverse_mass(bb));
        SoftPair {
            a,
            b,
            coefficients: SpringDashpot::new(&pair, m_eff, m_eff_t),
            history: Vector::zeros(),
            displacement: Vector::zeros(),
            touching: false,
            rolling_radius: 1.0 / (1.0 / rolling_radius(ba) + 1.0 / rolling_radius(bb)),
        }
    }

    /// Adds the soft contact forces at the current body states to `loads` (stage `stage` of
    /// three, whose update weight is `weight`: 1, ¼, ⅔).
    pub fn stage_loads(&mut self, bodies: &[RigidBody], stage: usize, dt: f64, weight: f64, loads: &mut [Load]) {
        if !self.soft_possible {
            return;
        }
        if stage == 0 {
            if self.soft_list_is_stale(bodies) {
                self.rebuild_soft_pairs(bodies);
            }
            self.soft_average.clear();
            self.soft_average.resize(self.soft_pairs.len(), (0.0, Vector::zeros()));
        }
        if stage == 0 {
            self.soft_step.clear();
            self.soft_step.resize(bodies.len(), Load::default());
        }
        self.soft_stage.clear();
        self.soft_stage.resize(bodies.len(), Load::default());
        soft_loads(&mut self.soft_pairs, &self.incidence, bodies, stage, dt, weight, &mut self.soft_forces, &mut self.soft_stage);
        let w = STAGE_WEIGHTS[stage.min(2)];
        // The step's contact load is the Runge–Kutta weighted sum of the stage loads: exactly
        // the momentum the contacts gave over the step, divided by Δt.
        loads.par_iter_mut().zip(self.soft_step.par_iter_mut()).zip(self.soft_stage.par_iter()).with_min_len(256).for_each(
            |((load, step), stage_load)| {
                load.force += stage_load.force;
                load.torque += stage_load.torque;
                step.force += stage_load.force * w;
                step.torque += stage_load.torque * w;
            },
        );
        self.soft_average.par_iter_mut().zip(self.soft_forces.par_iter()).with_min_len(1024).for_each(|(avg, f)| {
            if let Some(f) = f {
                avg.0 += w * f.normal_force;
                avg.1 += f.tangential_force * w;
            }
        });
        if stage == 2 {
            self.records = self
                .soft_pairs
                .par_iter()
                .zip(self.soft_forces.par_iter().zip(self.soft_average.par_iter()))
                .filter_map(|(p, (f, avg))| {
                    f.as_ref().map(|f| ContactRecord {
                        a: p.a,
                        b: p.b,
                        point: f.point,
                        normal: f.normal,
                        normal_force: avg.0,
                        tangential_force: avg.1,
                        overlap: f.overlap,
                    })
                })
                .collect();
        }
    }

    /// Hard impulses at the end of a step of `dt` (after the stages) under gravity of
    /// magnitude `gravity`, then the per-body contact loads of the step.
    pub fn end_of_step(&mut self, bodies: &mut [RigidBody], dt: f64, gravity: f64) {
        if !self.soft_possible {
            self.records.clear();
        }
        self.hard_records_from = self.records.len();
        if self.hard_possible {
            self.hard_impulses(bodies, dt, gravity);
        }
        self.contact_loads.clear();
        if self.soft_possible && self.soft_step.len() == bodies.len() {
            self.contact_loads.extend_from_slice(&self.soft_step);
        } else {
            self.contact_loads.resize(bodies.len(), Load::default());
        }
        for r in &self.records[self.hard_records_from.min(self.records.len())..] {
            let force = r.normal * r.normal_force + r.tangential_force;
            let (a, b) = (r.a as usize, r.b as usize);
            let ta: AngularVector = super::math::moment(&(r.point - bodies[a].state.com), &(-force));
            let tb: AngularVector = super::math::moment(&(r.point - bodies[b].state.com), &force);
            self.contact_loads[a].force -= force;
            self.contact_loads[a].torque += ta;
            self.contact_loads[b].force += force;
            self.contact_loads[b].torque += tb;
        }
    }

    fn hard_impulses(&mut self, bodies: &mut [RigidBody], dt: f64, gravity: f64) {
        let sweep = |b: &RigidBody| {
            let w = super::math::angular_dot(&b.state.angular_velocity, &b.state.angular_velocity).sqrt();
            (b.state.velocity.norm() + w * bounding_radius(b)) * dt
        };
        let margin = 1e-3 * bodies.iter().map(|b| b.shape.characteristic_size()).fold(f64::INFINITY, f64::min);
        self.fill_boxes(bodies, |b| sweep(b) + margin);
        self.broad.candidate_pairs(&self.boxes, &mut self.candidates);
        let view: &[RigidBody] = bodies;
        let hard: Vec<(u32, u32)> = self
            .candidates
            .iter()
            .copied()
            .filter(|&(a, b)| {
                let (ba, bb) = (&view[a as usize], &view[b as usize]);
                (ba.is_dynamic() || bb.is_dynamic()) && !self.pair_is_soft(ba, bb)
            })
            .collect();
        if hard.is_empty() {
            self.last_solve = SolveReport::default();
            return;
        }
        let materials = &self.materials;
        let per_pair: Vec<Vec<ImpulsePoint>> = hard
            .par_iter()
            .map_init(
                || (ManifoldScratch::default(), Vec::new()),
                |(scratch, found), &(a, b)| {
                    let (ba, bb) = (&view[a as usize], &view[b as usize]);
                    let prediction = sweep(ba) + sweep(bb) + margin;
                    found.clear();
                    manifold_contacts(ba, bb, prediction, scratch, found);
                    let pair = materials.pair(ba.material, bb.material);
                    let size = ba.shape.characteristic_size().min(bb.shape.characteristic_size());
                    found
                        .iter()
                        .map(|c| ImpulsePoint::new(a, b, *c, pair.restitution, pair.friction, size))
                        .collect()
                },
            )
            .collect();
        std::mem::swap(&mut self.hard_points, &mut self.previous_hard_points);
        self.hard_points.clear();
        self.hard_points.extend(per_pair.into_iter().flatten());
        warm_start_from(&mut self.hard_points, &self.previous_hard_points);
        let mut settings = self.settings.hard;
        settings.restitution_threshold = settings.restitution_threshold.max(settings.gravity_steps * gravity * dt);
        self.last_solve = resolve_impulses(bodies, &mut self.hard_points, dt, &settings);
        for p in &self.hard_points {
            if p.normal_impulse > 0.0 {
                self.records.push(ContactRecord {
                    a: p.a,
                    b: p.b,
                    point: p.contact.point,
                    normal: p.contact.normal,
                    normal_force: p.normal_impulse / dt,
                    tangential_force: p.tangential_impulse / dt,
                    overlap: -p.contact.distance,
                });
            }
        }
    }

    /// The deepest overlap between any two bodies that are not both fixed, relative to the
    /// smaller one's size, as `(a, b, overlap / size)`; `None` when nothing overlaps.
    pub fn deepest_overlap(&mut self, bodies: &[RigidBody]) -> Option<(u32, u32, f64)> {
        self.fill_boxes(bodies, |_| 0.0);
        self.broad.candidate_pairs(&self.boxes, &mut self.candidates);
        let mut scratch = ManifoldScratch::default();
        let mut found = Vec::new();
        let mut worst: Option<(u32, u32, f64)> = None;
        for &(a, b) in &self.candidates {
            let (ba, bb) = (&bodies[a as usize], &bodies[b as usize]);
            if ba.motion == super::body::Motion::Fixed && bb.motion == super::body::Motion::Fixed {
                continue;
            }
            found.clear();
            manifold_contacts(ba, bb, 0.0, &mut scratch, &mut found);
            let size = ba.shape.characteristic_size().min(bb.shape.characteristic_size());
            for c in &found {
                let rel = -c.distance / size;
                if rel > 0.0 && worst.is_none_or(|w| rel > w.2) {
                    worst = Some((a, b, rel));
                }
            }
        }
        worst
    }

    /// Contacts active in the last step, with their step-averaged forces.
    pub fn records(&self) -> &[ContactRecord] {
        &self.records
    }

    /// Contact force and torque on each body, averaged over the last step.
    pub fn contact_loads(&self) -> &[Load] {
        &self.contact_loads
    }

    /// Report of the last impulse solve.
    pub fn last_solve(&self) -> SolveReport {
        self.last_solve
    }

    /// Number of soft candidate pairs held (and so of histories).
    pub fn soft_pair_count(&self) -> usize {
        self.soft_pairs.len()
    }

    /// Whether soft contacts can occur in this scene.
    pub fn has_soft(&self) -> bool {
        self.soft_possible
    }
}
