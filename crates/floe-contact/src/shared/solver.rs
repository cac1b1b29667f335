//! The contact solver of a scene: broad phase, soft spring–dashpots inside the Runge–Kutta
//! stages, hard impulses at the end of each step, and the record of contact forces.
//!
//! A scene pays only for what it uses: without soft pairs no history is kept and the stages
//! do no contact work; without hard pairs the end of a step does nothing.

use super::body::bodies::Load;
use super::body::math::rotation_log;
use super::body::{BodySet, RigidBody};
use super::broad_phase::{Aabb, BroadPhase};
use super::geometry::{image_of, manifold_contacts, ManifoldScratch};
use super::hard::{resolve_impulses, HardSettings, ImpulsePoint, SolveReport};
use super::math::periodic::Periodicity;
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
    /// The domain's periods (none by default): bodies meet across them as nearest images.
    periodic: Periodicity,
    /// Per body, [`enclosing_radius`] (for the image rule of [`ContactSolver::image_offset`]).
    image_radius: Vec<f64>,
    /// The body of every box of the last broad phase: the bodies', then their periodic images'.
    box_body: Vec<u32>,
    /// Whether the soft pairs' image shifts must be found again at the next step (some body
    /// wrapped round, or the pairs were rebuilt; see [`ContactSolver::bodies_wrapped`]).
    pub(super) images_stale: bool,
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
    enclosing_radius(body)
}

/// Radius of a sphere about the centre of mass that holds the body whatever its rotation: the
/// farthest corner of its bounding box at the present one (every point of the body lies in the
/// box, and its distances from the centre of mass do not change as it turns); +∞ for a body
/// without bounds (a half-space).
fn enclosing_radius(body: &RigidBody) -> f64 {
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
            periodic: Periodicity::none(),
            image_radius: bodies.bodies.iter().map(enclosing_radius).collect(),
            box_body: Vec::new(),
            images_stale: true,
        })
    }

    /// Tells the solver that some body wrapped round a periodic boundary since the last step,
    /// so that the soft pairs find the images they meet again. Only a wrap changes the image
    /// of a pair within the pair list's reach (its two bodies are far closer than half the
    /// period), so the shifts are not searched for at every step.
    pub fn bodies_wrapped(&mut self) {
        self.images_stale = true;
    }

    /// Lets bodies meet across the periodic boundaries of `periodic` (see
    /// [`ContactSolver::image_offset`]).
    pub fn set_periodicity(&mut self, periodic: Periodicity) {
        self.periodic = periodic;
        self.images_stale = true;
    }

    /// The shift of the image of body `b` that body `a` meets: along every periodic axis on
    /// which both are shorter than half the period (enclosing radii under L/4, so that one image
    /// of `b` at most can touch `a`, the one whose centre of mass is nearest `a`'s), to that
    /// image; zero along the other axes, where a body as long as the period (a floor under a
    /// periodic channel) meets the other where it is. Zero without periodic axes.
    pub fn image_offset(&self, bodies: &[RigidBody], a: usize, b: usize) -> Vector {
        let mut offset = Vector::zeros();
        if !self.periodic.any() {
            return offset;
        }
        let d = bodies[b].state.com - bodies[a].state.com;
        let nearest = self.periodic.nearest(d);
        let radius = |i: usize| self.image_radius.get(i).copied().unwrap_or_else(|| enclosing_radius(&bodies[i]));
        for k in 0..DIM {
            if let Some((_, period)) = self.periodic.axis(k) {
                if radius(a).max(radius(b)) < 0.25 * period {
                    offset[k] = nearest[k] - d[k];
                }
            }
        }
        offset
    }

    /// The materials.
    pub fn materials(&self) -> &MaterialTable {
        &self.materials
    }

    /// Whether the pair is soft: both materials soft and at least one body a sphere, disc or
    /// dilated disc.
    pub(super) fn pair_is_soft(&self, a: &RigidBody, b: &RigidBody) -> bool {
        self.materials.pair(a.material, b.material).model == ContactModel::Soft
            && (is_soft_shape(a) || is_soft_shape(b))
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
    /// the region the moving bodies can reach; along periodic axes followed by the images that
    /// [`ContactSolver::add_periodic_images`] adds (`box_body` maps every box to its body).
    fn fill_boxes(&mut self, bodies: &[RigidBody], margin: impl Fn(&RigidBody) -> f64) {
        self.boxes.clear();
        for b in bodies {
            let (mut mins, mut maxs) = b.shape.aabb(&b.origin(), &b.state.rotation);
            let m = margin(b);
            mins.add_scalar_mut(-m);
            maxs.add_scalar_mut(m);
            self.boxes.push(Aabb::new(mins, maxs));
        }
        self.box_body.clear();
        if self.periodic.any() {
            if self.image_radius.len() != bodies.len() {
                self.image_radius = bodies.iter().map(enclosing_radius).collect();
            }
            self.box_body.extend(0..bodies.len() as u32);
            self.add_periodic_images();
        }
        let mut lo = Vector::repeat(f64::INFINITY);
        let mut hi = Vector::repeat(f64::NEG_INFINITY);
        for (i, bx) in self.boxes.iter().enumerate() {
            let body = self.box_body.get(i).map_or(i, |&b| b as usize);
            if bodies[body].motion != super::body::Motion::Fixed {
                lo = lo.inf(&bx.mins);
                hi = hi.sup(&bx.maxs);
            }
        }
        let reach = (hi - lo).max() + 1.0;
        let (lo, hi) = (lo.add_scalar(-reach), hi.add_scalar(reach));
        for bx in &mut self.boxes {
            bx.mins = bx.mins.sup(&lo);
            bx.maxs = bx.maxs.inf(&hi);
        }
    }

    /// Appends, for every body shorter than half the period along some periodic axis (see
    /// [`ContactSolver::image_offset`]), the images of its box that a pair meeting across the
    /// boundary needs: along each such axis the shifts 0, the one that brings the box's centre
    /// into the period `[lo, lo + L)`, and from there ±L when the box lies within the longest
    /// such box's extent of the period's far end, combined over the axes. Two boxes of
    /// centres in the period whose bodies touch through an image shifted by +L (−L) have the
    /// one within that reach of `lo` (`lo + L`), so every such pair meets in some image pair.
    fn add_periodic_images(&mut self) {
        let n = self.boxes.len();
        let mut axes: Vec<(usize, f64, f64, f64)> = Vec::new();
        for k in 0..DIM {
            if let Some((lo, period)) = self.periodic.axis(k) {
                let short = |i: usize| self.image_radius[i] < 0.25 * period;
                let span = (0..n)
                    .filter(|&i| short(i))
                    .map(|i| self.boxes[i].maxs[k] - self.boxes[i].mins[k])
                    .fold(0.0, f64::max);
                axes.push((k, lo, period, span));
            }
        }
        let mut shifts: Vec<Vector> = Vec::new();
        for i in 0..n {
            let bx = self.boxes[i];
            shifts.clear();
            shifts.push(Vector::zeros());
            for &(k, lo, period, span) in &axes {
                if self.image_radius[i] >= 0.25 * period || !bx.is_valid() {
                    continue;
                }
                let centre = 0.5 * (bx.mins[k] + bx.maxs[k]);
                let home = -period * ((centre - lo) / period).floor();
                let mut along = vec![home];
                if bx.mins[k] + home < lo + span {
                    along.push(home + period);
                }
                if bx.maxs[k] + home > lo + period - span {
                    along.push(home - period);
                }
                let count = shifts.len();
                for s in along.into_iter().filter(|&s| s != 0.0) {
                    for j in 0..count {
                        let mut shifted = shifts[j];
                        shifted[k] += s;
                        shifts.push(shifted);
                    }
                }
            }
            for s in &shifts[1..] {
                self.boxes.push(Aabb::new(bx.mins + s, bx.maxs + s));
                self.box_body.push(i as u32);
            }
        }
    }

    /// The candidate pairs of bodies from the boxes of [`ContactSolver::fill_boxes`]: the
    /// broad phase's pairs of boxes, mapped to their bodies (without a body's pair with its
    /// own image), ascending and each once.
    fn find_candidates(&mut self) {
        self.broad.candidate_pairs(&self.boxes, &mut self.candidates);
        if self.box_body.is_empty() {
            return;
        }
        let body = &self.box_body;
        self.candidates.retain_mut(|(a, b)| {
            let (i, j) = (body[*a as usize], body[*b as usize]);
            (*a, *b) = (i.min(j), i.max(j));
            i != j
        });
        self.candidates.sort_unstable();
        self.candidates.dedup();
    }

    fn soft_list_is_stale(&self, bodies: &[RigidBody]) -> bool {
        if self.built_at.len() != bodies.len() {
            return true;
        }
        let half = 0.5 * self.skin;
        bodies.iter().zip(&self.built_at).any(|(b, (x, r))| {
            // (Wrapping round a periodic boundary is no move.)
            let moved = self.periodic.nearest(b.state.com - x).norm();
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
        self.find_candidates();
        let old = std::mem::take(&mut self.soft_pairs);
        let mut old_iter = old.iter().peekable();
        for &(a, b) in &self.candidates {
            let (ba, bb) = (&bodies[a as usize], &bodies[b as usize]);
            if !(ba.is_dynamic() || bb.is_dynamic()) || !self.pair_is_soft(ba, bb) {
                continue;
            }
            if let (Some(ra), Some(rb)) = (ba.shape.ball_radius(), bb.shape.ball_radius()) {
                let reach = ra + rb + skin;
                let offset = self.image_offset(bodies, a as usize, b as usize);
                if (ba.state.com - (bb.state.com + offset)).norm_squared() > reach * reach {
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
        // Kept pairs carry the shifts of the last build.
        self.images_stale = true;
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
            offset: self.image_offset(bodies, a as usize, b as usize),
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
            if self.periodic.any() && self.images_stale {
                let offsets: Vec<Vector> =
                    self.soft_pairs.par_iter().map(|p| self.image_offset(bodies, p.a as usize, p.b as usize)).collect();
                for (p, offset) in self.soft_pairs.iter_mut().zip(offsets) {
                    p.offset = offset;
                }
                self.images_stale = false;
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
        soft_loads(
            &mut self.soft_pairs,
            &self.incidence,
            bodies,
            stage,
            dt,
            weight,
            &mut self.soft_forces,
            &mut self.soft_stage,
        );
        let w = STAGE_WEIGHTS[stage.min(2)];
        // The step's contact load is the Runge–Kutta weighted sum of the stage loads: exactly
        // the momentum the contacts gave over the step, divided by Δt.
        loads
            .par_iter_mut()
            .zip(self.soft_step.par_iter_mut())
            .zip(self.soft_stage.par_iter())
            .with_min_len(256)
            .for_each(|((load, step), stage_load)| {
                load.force += stage_load.force;
                load.torque += stage_load.torque;
                step.force += stage_load.force * w;
                step.torque += stage_load.torque * w;
            });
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
            let com_b = bodies[b].state.com + self.image_offset(bodies, a, b);
            let ta: AngularVector = super::math::moment(&(r.point - bodies[a].state.com), &(-force));
            let tb: AngularVector = super::math::moment(&(r.point - com_b), &force);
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
        self.find_candidates();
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
        let this = &*self;
        let per_pair: Vec<Vec<ImpulsePoint>> = hard
            .par_iter()
            .map_init(
                || (ManifoldScratch::default(), Vec::new()),
                |(scratch, found), &(a, b)| {
                    let offset = this.image_offset(view, a as usize, b as usize);
                    let ba = &view[a as usize];
                    let bb = image_of(&view[b as usize], offset);
                    let prediction = sweep(ba) + sweep(&bb) + margin;
                    found.clear();
                    manifold_contacts(ba, &bb, prediction, scratch, found);
                    let pair = materials.pair(ba.material, bb.material);
                    let size = ba.shape.characteristic_size().min(bb.shape.characteristic_size());
                    found
                        .iter()
                        .map(|c| ImpulsePoint::new(a, b, *c, pair.restitution, pair.friction, size).across(offset))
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
        self.find_candidates();
        let mut scratch = ManifoldScratch::default();
        let mut found = Vec::new();
        let mut worst: Option<(u32, u32, f64)> = None;
        for &(a, b) in &self.candidates {
            let (ba, bb) = (&bodies[a as usize], &bodies[b as usize]);
            if ba.motion == super::body::Motion::Fixed && bb.motion == super::body::Motion::Fixed {
                continue;
            }
            found.clear();
            let image = image_of(bb, self.image_offset(bodies, a as usize, b as usize));
            manifold_contacts(ba, &image, 0.0, &mut scratch, &mut found);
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

#[cfg(test)]
mod tests {
    use super::super::body::{BodyShape, Motion, Shape};
    use super::*;
    use crate::material::Material;
    use crate::test_rng::Lcg;
    use std::sync::Arc;

    fn body(shape: Shape, at: Vector, motion: Motion) -> RigidBody {
        let shape = Arc::new(BodyShape::new(shape).unwrap());
        let density = (motion != Motion::Fixed).then_some(1000.0);
        RigidBody::new(shape, at, Rotation::identity(), density, None, motion).unwrap()
    }

    /// The broad phase with periodic images finds every pair of bodies whose boxes meet at the
    /// image of [`ContactSolver::image_offset`] (the oracle: all pairs, one by one): 300 balls
    /// and boxes of sizes 0.01–0.3 m (some longer than half the 1 m period), free ones wrapped
    /// into the period, fixed ones anywhere in −0.5–1.5 m, a fixed bar longer than the period
    /// and a floor, with every axis but the vertical one periodic.
    #[test]
    fn broad_phase_finds_every_pair_meeting_across_the_periodic_boundaries() {
        let mut rng = Lcg(7);
        let mut bodies = Vec::new();
        let mut axes = [None; DIM];
        for axis in axes.iter_mut().take(DIM - 1) {
            *axis = Some((0.0, 1.0));
        }
        let periodic = Periodicity::new(axes).unwrap();
        for i in 0..300 {
            let fixed = i % 10 == 0;
            let mut at = Vector::zeros();
            for k in 0..DIM {
                at[k] = if fixed { -0.5 + 2.0 * rng.uniform() } else { rng.uniform() };
            }
            let size = 0.01 + 0.29 * rng.uniform().powi(3);
            let shape = if i % 2 == 0 {
                Shape::Ball { radius: 0.5 * size }
            } else {
                Shape::Cuboid { half_extents: Vector::from_fn(|_, _| 0.5 * size * (0.5 + rng.uniform())) }
            };
            let motion = if fixed { Motion::Fixed } else { Motion::Dynamic };
            bodies.push(body(shape, if fixed { at } else { periodic.wrap(&at) }, motion));
        }
        let mut bar = Vector::repeat(0.05);
        bar[0] = 0.8;
        bodies.push(body(Shape::Cuboid { half_extents: bar }, Vector::repeat(0.5), Motion::Fixed));
        bodies.push(body(
            Shape::HalfSpace { normal: Vector::from_fn(|k, _| (k == DIM - 1) as u8 as f64) },
            Vector::zeros(),
            Motion::Fixed,
        ));
        let mut set = BodySet::new(Vector::zeros());
        for b in bodies {
            set.push(b);
        }
        let mut materials = MaterialTable::default();
        materials.add(Material::default()).unwrap();
        let mut solver = ContactSolver::new(materials, ContactSettings::default(), &set).unwrap();
        solver.set_periodicity(periodic);
        let bodies = &set.bodies;
        solver.fill_boxes(bodies, |_| 0.0);
        solver.find_candidates();
        let found: std::collections::HashSet<(u32, u32)> = solver.candidates.iter().copied().collect();
        assert_eq!(found.len(), solver.candidates.len(), "a pair is listed twice");
        let (mut expected, mut across) = (0, 0);
        for i in 0..bodies.len() {
            for j in i + 1..bodies.len() {
                if bodies[i].motion == Motion::Fixed && bodies[j].motion == Motion::Fixed {
                    continue;
                }
                let offset = solver.image_offset(bodies, i, j);
                let aabb = |b: &RigidBody, shift: Vector| {
                    let (lo, hi) = b.shape.aabb(&b.origin(), &b.state.rotation);
                    Aabb::new(lo + shift, hi + shift)
                };
                if aabb(&bodies[i], Vector::zeros()).intersects(&aabb(&bodies[j], offset)) {
                    expected += 1;
                    across += (offset != Vector::zeros()) as usize;
                    assert!(found.contains(&(i as u32, j as u32)), "pair {i} {j} (offset {offset:?}) missed");
                }
            }
        }
        println!("{expected} pairs, {across} across");
        assert!(across > 10 && expected > 100, "{expected} pairs, {across} across a boundary: too few to test");
    }
}
