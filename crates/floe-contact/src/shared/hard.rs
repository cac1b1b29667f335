//! Hard-sphere contacts: instantaneous impulses between bodies of any shape (thesis
//! 4.16–4.29; METHOD-NOTES §9), applied at the end of a step.
//!
//! Every contact point gets the impulse
//! `j = −(1+ε) v_rel⁻ / [1/m_a + 1/m_b + n·(I_a⁻¹(r_a×n)×r_a + I_b⁻¹(r_b×n)×r_b)]` (4.21) while
//! approaching. Simultaneous contacts are solved by
//! sequential impulses (projected Gauss–Seidel on the accumulated impulse of each point, which
//! stays ≥ 0), so a single contact gets exactly (4.21) and a resting body gets exactly the
//! impulse that stops it. Approach slower than a threshold gets no bounce (ε = 0), so resting
//! contacts do not jitter. A point still apart but closing faster than the gap allows in one
//! step is stopped at the surface (speculative contact: no tunnelling). Remaining overlap is
//! removed by split impulses: a bounded shift and turn of the bodies from a second solve on
//! pseudo velocities that are then discarded (no energy gain). An optional
//! Coulomb impulse acts along the tangential velocity, capped by μ times the normal impulse.
//!
//! The sweeps run on a compact copy of the bodies in contact (inverse masses and world inverse
//! inertias with the locks applied, velocities) and of the points (lever arms, moments and the
//! response `K` of each point, computed once per step), so an update costs a few dozen flops;
//! the velocities go back to the bodies at the end.

use super::body::RigidBody;
use super::geometry::ContactPoint;
use super::math::{
    angular_cross, angular_dot, angular_matrix, inertia_apply, integrate_rotation, moment, AngularInertia,
    AngularVector, Matrix, Vector, DIM,
};

/// Settings of the impulse solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HardSettings {
    /// Most Gauss–Seidel sweeps per step.
    pub max_iterations: usize,
    /// Sweeps stop when no impulse changes by more than this fraction of the largest one.
    pub tolerance: f64,
    /// Approach speeds below this get no bounce, m/s (resting contact). The solver raises it
    /// to `gravity_steps · |g| · Δt`, the approach speed a resting body gains in that many steps.
    pub restitution_threshold: f64,
    /// See `restitution_threshold`.
    pub gravity_steps: f64,
    /// Fraction of the overlap (beyond `slop`) removed per step.
    pub correction_fraction: f64,
    /// Overlap tolerated without correction, as a fraction of the smaller body's size.
    pub slop: f64,
    /// Largest shift per step, as a fraction of the smaller body's size.
    pub max_correction: f64,
    /// Gauss–Seidel sweeps of the position correction (it need not converge: what a step
    /// leaves, the next removes).
    pub correction_iterations: usize,
}

impl Default for HardSettings {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            tolerance: 1e-6,
            restitution_threshold: 0.0,
            gravity_steps: 2.0,
            correction_fraction: 0.8,
            slop: 1e-3,
            max_correction: 0.2,
            correction_iterations: 10,
        }
    }
}

/// A contact point in the impulse solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpulsePoint {
    /// Body indices.
    pub a: u32,
    /// Second body.
    pub b: u32,
    /// Geometry (normal from `a` to `b`).
    pub contact: ContactPoint,
    /// Restitution ε of the pair.
    pub restitution: f64,
    /// Friction μ_f of the pair.
    pub friction: f64,
    /// Size of the smaller of the two bodies, m.
    pub size: f64,
    /// Accumulated normal impulse, N·s.
    pub normal_impulse: f64,
    /// Accumulated tangential impulse, N·s.
    pub tangential_impulse: Vector,
    /// Shift of the image of `b` that `a` touches (zero unless the two meet across a periodic
    /// boundary): the point lies at `b`'s centre of mass plus this plus its lever arm.
    pub offset: Vector,
}

impl ImpulsePoint {
    /// A point between `a` and `b` (not across a periodic boundary) with the pair's ε and μ_f.
    pub fn new(a: u32, b: u32, contact: ContactPoint, restitution: f64, friction: f64, size: f64) -> Self {
        Self {
            a,
            b,
            contact,
            restitution,
            friction,
            size,
            normal_impulse: 0.0,
            tangential_impulse: Vector::zeros(),
            offset: Vector::zeros(),
        }
    }

    /// The same point between `a` and the image of `b` shifted by `offset`.
    pub fn across(self, offset: Vector) -> Self {
        Self { offset, ..self }
    }
}

/// Statistics of one impulse solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// Gauss–Seidel sweeps done.
    pub iterations: usize,
    /// Points that took an impulse.
    pub active_points: usize,
}

/// How a body answers an impulse during one solve (its pose does not change meanwhile):
/// `Δv = inverse_mass ∘ j`, `Δω = inverse_inertia (r × j)`, with the locks applied; zero
/// unless dynamic, so fixed and kinematic bodies keep their velocities.
#[derive(Clone, Copy)]
struct Response {
    /// `1/m` along each free world axis, zero along locked ones.
    inverse_mass: Vector,
    /// World inverse inertia with locked rotations zero (the map of `solve_angular`).
    inverse_inertia: AngularInertia,
}

impl Response {
    fn of(body: &RigidBody) -> Self {
        if !body.is_dynamic() {
            return Self { inverse_mass: Vector::zeros(), inverse_inertia: AngularInertia::default() };
        }
        Self {
            inverse_mass: body.locks.linear(&Vector::repeat(body.inverse_mass())),
            inverse_inertia: angular_matrix(|e| body.solve_angular(e)),
        }
    }
}

/// Velocity and angular velocity of a body during a solve.
#[derive(Clone, Copy)]
struct Velocity {
    linear: Vector,
    angular: AngularVector,
}

impl Velocity {
    /// Velocity of the material point at lever arm `r` (4.3).
    #[inline]
    fn at(&self, r: &Vector) -> Vector {
        self.linear + angular_cross(&self.angular, r)
    }
}

/// The bodies of the points, in the order they first appear, with their responses and
/// velocities (the sweeps touch only this compact copy).
struct Members {
    /// Compact index of each body, `u32::MAX` for those not taking part.
    slot: Vec<u32>,
    /// Body index of each member.
    body: Vec<u32>,
    response: Vec<Response>,
    velocity: Vec<Velocity>,
}

impl Members {
    fn new(count: usize) -> Self {
        Self { slot: vec![u32::MAX; count], body: Vec::new(), response: Vec::new(), velocity: Vec::new() }
    }

    /// The compact index of body `i`, added on first use.
    fn slot(&mut self, bodies: &[RigidBody], i: u32) -> u32 {
        let s = &mut self.slot[i as usize];
        if *s == u32::MAX {
            let body = &bodies[i as usize];
            *s = self.body.len() as u32;
            self.body.push(i);
            self.response.push(Response::of(body));
            self.velocity.push(Velocity { linear: body.state.velocity, angular: body.state.angular_velocity });
        }
        *s
    }
}

/// The normal part of a point as the sweeps see it: lever arms, moments and the answers of
/// both bodies to a unit normal impulse, precomputed.
#[derive(Clone, Copy)]
struct NormalRow {
    normal: Vector,
    /// Lever arms `x − com`.
    arm_a: Vector,
    arm_b: Vector,
    /// `r × n`: the normal velocity is `n·(v_b − v_a) + ω_b·(r_b×n) − ω_a·(r_a×n)`.
    moment_a: AngularVector,
    moment_b: AngularVector,
    /// `Δv`, `Δω` of `a` under the unit impulse `−n` (negated) and of `b` under `n`.
    linear_a: Vector,
    angular_a: AngularVector,
    linear_b: Vector,
    angular_b: AngularVector,
    /// `1 / K` along the normal (4.21); `K = 0` (both bodies immovable) gives +∞.
    effective_mass: f64,
    /// Normal relative velocity sought, m/s.
    target: f64,
    /// Accumulated normal impulse (≥ 0).
    normal_impulse: f64,
}

impl NormalRow {
    /// The normal row of the point `p` between the members `a` and `b` (compact indices) of
    /// `members`, with lever arms from the bodies' centres of mass (`b`'s image's).
    fn new(bodies: &[RigidBody], members: &Members, (a, b): (u32, u32), p: &ImpulsePoint) -> Self {
        let (x, n) = (p.contact.point, p.contact.normal);
        let arm_a = x - bodies[members.body[a as usize] as usize].state.com;
        let arm_b = x - (bodies[members.body[b as usize] as usize].state.com + p.offset);
        let (ra, rb) = (&members.response[a as usize], &members.response[b as usize]);
        let (moment_a, moment_b) = (moment(&arm_a, &n), moment(&arm_b, &n));
        let (linear_a, linear_b) = (ra.inverse_mass.component_mul(&n), rb.inverse_mass.component_mul(&n));
        let angular_a = inertia_apply(&ra.inverse_inertia, &moment_a);
        let angular_b = inertia_apply(&rb.inverse_inertia, &moment_b);
        let inverse_mass = (linear_a.dot(&n) + angular_dot(&moment_a, &angular_a))
            + (linear_b.dot(&n) + angular_dot(&moment_b, &angular_b));
        Self {
            normal: n,
            arm_a,
            arm_b,
            moment_a,
            moment_b,
            linear_a,
            angular_a,
            linear_b,
            angular_b,
            effective_mass: 1.0 / inverse_mass,
            target: 0.0,
            normal_impulse: 0.0,
        }
    }

    /// The relative normal velocity of the point for the velocities `va`, `vb`.
    #[inline]
    fn normal_velocity(&self, va: &Velocity, vb: &Velocity) -> f64 {
        self.normal.dot(&(vb.linear - va.linear)) + angular_dot(&vb.angular, &self.moment_b)
            - angular_dot(&va.angular, &self.moment_a)
    }

    /// One projected Gauss–Seidel update of the accumulated normal impulse (kept ≥ 0) for the
    /// relative normal velocity `v_n`, applied to both velocities; returns the change.
    #[inline]
    fn normal_update(&mut self, v_n: f64, va: &mut Velocity, vb: &mut Velocity, change: &mut SweepChange) -> f64 {
        let new_impulse = (self.normal_impulse + (self.target - v_n) * self.effective_mass).max(0.0);
        let delta = new_impulse - self.normal_impulse;
        if delta != 0.0 {
            vb.linear += self.linear_b * delta;
            vb.angular += self.angular_b * delta;
            va.linear -= self.linear_a * delta;
            va.angular -= self.angular_a * delta;
            self.normal_impulse = new_impulse;
        }
        change.normal = change.normal.max(delta.abs());
        change.largest = change.largest.max(new_impulse);
        delta
    }
}

/// An active point as the velocity sweeps see it: its normal row and, for friction, the
/// point's full response.
struct Row {
    /// Index in the points.
    point: usize,
    normal: NormalRow,
    /// The point's impulse response `K` (4.21): the change of the relative velocity under a
    /// unit impulse on `b` (and its opposite on `a`), and `K n`.
    k: Matrix,
    k_normal: Vector,
    /// `Δω` of `a` (negated) and of `b` under unit impulses along the world axes.
    turn_a: [AngularVector; DIM],
    turn_b: [AngularVector; DIM],
    friction: f64,
    tangential_impulse: Vector,
}

impl Row {
    /// Starts the accumulated impulses from `(normal, tangential)` (the last step's at this
    /// point: a resting stack then needs a sweep or two instead of dozens), applied to the
    /// velocities `va`, `vb` of the bodies with responses `ra`, `rb`. The tangential part is
    /// projected onto the contact plane and capped by μ_f times the normal one.
    fn warm_start(
        &mut self,
        (normal, tangential): (f64, Vector),
        (ra, rb): (&Response, &Response),
        va: &mut Velocity,
        vb: &mut Velocity,
    ) {
        let n = self.normal.normal;
        let row = &mut self.normal;
        row.normal_impulse = normal;
        vb.linear += row.linear_b * normal;
        vb.angular += row.angular_b * normal;
        va.linear -= row.linear_a * normal;
        va.angular -= row.angular_a * normal;
        if self.friction == 0.0 {
            return;
        }
        let mut t = tangential - n * tangential.dot(&n);
        let cap = self.friction * normal;
        if t.norm_squared() > cap * cap {
            t *= cap / t.norm();
        }
        self.apply_tangential(&t, (ra, rb), va, vb);
        self.tangential_impulse = t;
    }

    /// Applies the tangential impulse `j` (on `b`, its opposite on `a`) to the velocities.
    #[inline]
    fn apply_tangential(&self, j: &Vector, (ra, rb): (&Response, &Response), va: &mut Velocity, vb: &mut Velocity) {
        vb.linear += rb.inverse_mass.component_mul(j);
        va.linear -= ra.inverse_mass.component_mul(j);
        for k in 0..DIM {
            vb.angular += self.turn_b[k] * j[k];
            va.angular -= self.turn_a[k] * j[k];
        }
    }
}

/// Consecutive rows of one pair of bodies (compact indices `a`, `b`): a sweep keeps their
/// velocities at hand while it goes through them.
struct Block {
    a: u32,
    b: u32,
    rows: std::ops::Range<usize>,
}

/// Solves the impulses of `points` on `bodies` for a step of `dt` (the new velocities drive
/// the next step, §4.6), then shifts overlapping bodies apart. The points' impulses on entry
/// are the starting guesses (warm start; zero for a cold start), on return the solution.
pub fn resolve_impulses(
    bodies: &mut [RigidBody],
    points: &mut [ImpulsePoint],
    dt: f64,
    settings: &HardSettings,
) -> SolveReport {
    let mut report = SolveReport::default();
    let mut members = Members::new(bodies.len());
    let mut rows = Vec::new();
    let mut blocks: Vec<Block> = Vec::new();
    let mut warm_starts: Vec<(usize, (f64, Vector))> = Vec::new();
    for (index, p) in points.iter_mut().enumerate() {
        let warm = (p.normal_impulse, p.tangential_impulse);
        p.normal_impulse = 0.0;
        p.tangential_impulse = Vector::zeros();
        let (a, b) = (members.slot(bodies, p.a), members.slot(bodies, p.b));
        let mut normal = NormalRow::new(bodies, &members, (a, b), p);
        let v_rel = members.velocity[b as usize].at(&normal.arm_b) - members.velocity[a as usize].at(&normal.arm_a);
        let v_n = v_rel.dot(&normal.normal);
        let gap = p.contact.distance;
        let mut active = normal.effective_mass.is_finite();
        if gap <= 0.0 {
            // Touching points that approach or separate slower than the resting threshold take
            // part: the impulses at the others can turn a body into a point that was separating
            // slowly (the clamp at zero keeps it free while it separates). Leaving those out let
            // a box resting on a box sit in a one-step cycle at 5e-3 m/s.
            normal.target = if v_n < -settings.restitution_threshold { -p.restitution * v_n } else { 0.0 };
            active &= v_n < settings.restitution_threshold;
        } else {
            // Speculative: closing by more than the gap plus half a body in one step.
            normal.target = -gap / dt;
            active &= v_n * dt + gap < -0.5 * p.size;
        }
        if !active {
            continue;
        }
        push_block(&mut blocks, (a, b), rows.len());
        let (ra, rb) = (&members.response[a as usize], &members.response[b as usize]);
        let (arm_a, arm_b) = (normal.arm_a, normal.arm_b);
        let k_normal = (normal.linear_b + angular_cross(&normal.angular_b, &arm_b))
            + (normal.linear_a + angular_cross(&normal.angular_a, &arm_a));
        let axis = |k: usize| Vector::from_fn(|i, _| if i == k { 1.0 } else { 0.0 });
        let turn_a: [AngularVector; DIM] =
            std::array::from_fn(|k| inertia_apply(&ra.inverse_inertia, &moment(&arm_a, &axis(k))));
        let turn_b: [AngularVector; DIM] =
            std::array::from_fn(|k| inertia_apply(&rb.inverse_inertia, &moment(&arm_b, &axis(k))));
        let columns: [Vector; DIM] = std::array::from_fn(|k| {
            (rb.inverse_mass.component_mul(&axis(k)) + angular_cross(&turn_b[k], &arm_b))
                + (ra.inverse_mass.component_mul(&axis(k)) + angular_cross(&turn_a[k], &arm_a))
        });
        let row = Row {
            point: index,
            normal,
            k: Matrix::from_fn(|i, k| columns[k][i]),
            k_normal,
            turn_a,
            turn_b,
            friction: p.friction,
            tangential_impulse: Vector::zeros(),
        };
        if warm.0 > 0.0 {
            warm_starts.push((rows.len(), warm));
        }
        rows.push(row);
    }
    // After every row has its target from the velocities before the solve.
    // Both lists are in row order.
    let mut block = 0;
    for &(row, warm) in &warm_starts {
        while !blocks[block].rows.contains(&row) {
            block += 1;
        }
        let (a, b) = (blocks[block].a as usize, blocks[block].b as usize);
        let [va, vb] = members.velocity.get_disjoint_mut([a, b]).expect("a pair of two bodies");
        rows[row].warm_start(warm, (&members.response[a], &members.response[b]), va, vb);
    }
    for sweep in 0..settings.max_iterations {
        report.iterations = sweep + 1;
        let change = gauss_seidel_sweep(&blocks, &mut rows, &members.response, &mut members.velocity);
        let allowed = settings.tolerance * change.largest.max(f64::MIN_POSITIVE);
        if change.normal <= allowed && change.tangential2 <= allowed * allowed {
            break;
        }
    }
    for row in &rows {
        let p = &mut points[row.point];
        p.normal_impulse = row.normal.normal_impulse;
        p.tangential_impulse = row.tangential_impulse;
    }
    report.active_points = rows.iter().filter(|r| r.normal.normal_impulse > 0.0).count();
    for (&i, v) in members.body.iter().zip(&members.velocity) {
        let body = &mut bodies[i as usize];
        if body.is_dynamic() {
            body.state.velocity = v.linear;
            body.state.angular_velocity = v.angular;
        }
    }
    correct_positions(bodies, &mut members, points, dt, settings);
    report
}

/// Appends row `row` of the pair `(a, b)` to the blocks (points of one pair are adjacent).
fn push_block(blocks: &mut Vec<Block>, (a, b): (u32, u32), row: usize) {
    match blocks.last_mut() {
        Some(block) if block.a == a && block.b == b => block.rows.end += 1,
        _ => blocks.push(Block { a, b, rows: row..row + 1 }),
    }
}

/// Changes in one sweep.
struct SweepChange {
    /// Largest change of a normal impulse.
    normal: f64,
    /// Largest change of a tangential impulse, squared.
    tangential2: f64,
    /// Largest normal impulse.
    largest: f64,
}

/// One Gauss–Seidel sweep over the rows: each takes the normal impulse that brings its
/// normal velocity to the target (the accumulated impulse staying ≥ 0), then, with friction,
/// the tangential impulse that stops its sliding, the accumulated one capped by μ_f times the
/// normal one.
fn gauss_seidel_sweep(
    blocks: &[Block],
    rows: &mut [Row],
    response: &[Response],
    velocity: &mut [Velocity],
) -> SweepChange {
    let mut change = SweepChange { normal: 0.0, tangential2: 0.0, largest: 0.0 };
    for block in blocks {
        let (a, b) = (block.a as usize, block.b as usize);
        let (ra, rb) = (&response[a], &response[b]);
        let (mut va, mut vb) = (velocity[a], velocity[b]);
        for row in &mut rows[block.rows.clone()] {
            let n = row.normal.normal;
            if row.friction > 0.0 {
                let mut v_rel = vb.at(&row.normal.arm_b) - va.at(&row.normal.arm_a);
                let v_n = v_rel.dot(&n);
                let delta = row.normal.normal_update(v_n, &mut va, &mut vb, &mut change);
                v_rel += row.k_normal * delta;
                // Along t = v_t/|v_t| the impulse is −|v_t|/K_t; with K_t = v_t·K v_t/|v_t|² that
                // is −v_t |v_t|²/(v_t·K v_t), free of square roots and normalisation.
                let v_t = v_rel - n * v_rel.dot(&n);
                let speed2 = v_t.norm_squared();
                let k_t = v_t.dot(&(row.k * v_t));
                if speed2 > 0.0 && k_t > 0.0 {
                    // `scaled` is `k_t` times the new accumulated impulse, so that the cap test
                    // need not wait for the division.
                    let scaled = row.tangential_impulse * k_t - v_t * speed2;
                    let cap = row.friction * row.normal.normal_impulse;
                    let norm2 = scaled.norm_squared();
                    let total =
                        if norm2 > (cap * k_t) * (cap * k_t) { scaled * (cap / norm2.sqrt()) } else { scaled / k_t };
                    let delta_t = total - row.tangential_impulse;
                    row.apply_tangential(&delta_t, (ra, rb), &mut va, &mut vb);
                    row.tangential_impulse = total;
                    change.tangential2 = change.tangential2.max(delta_t.norm_squared());
                }
            } else {
                let v_n = row.normal.normal_velocity(&va, &vb);
                row.normal.normal_update(v_n, &mut va, &mut vb, &mut change);
            }
        }
        velocity[a] = va;
        velocity[b] = vb;
    }
    change
}

/// Removes overlap by split impulses: a second projected Gauss–Seidel solve, on pseudo
/// velocities that start at zero, seeks at every overlapping point the normal pseudo velocity
/// `correction_fraction · (overlap − slop)/Δt` (at most `max_correction · size / Δt`; sizes of the
/// smaller body), and each dynamic body then moves and turns by its pseudo velocities over Δt.
/// The pseudo velocities are discarded, so no energy is added; because the correction turns
/// bodies as well as shifting them, a body resting unevenly (a box on a box, a corner lower
/// than the rest) is set level instead of being pushed along one normal and left to rock.
///
/// `members` are those of the velocity solve (their responses still hold: no body has moved);
/// bodies that only overlap join them.
fn correct_positions(
    bodies: &mut [RigidBody],
    members: &mut Members,
    points: &[ImpulsePoint],
    dt: f64,
    settings: &HardSettings,
) {
    if settings.correction_fraction == 0.0 {
        return;
    }
    let mut rows: Vec<NormalRow> = Vec::new();
    let mut blocks: Vec<Block> = Vec::new();
    for p in points {
        let overlap = -p.contact.distance - settings.slop * p.size;
        if overlap <= 0.0 {
            continue;
        }
        let (a, b) = (members.slot(bodies, p.a), members.slot(bodies, p.b));
        let mut row = NormalRow::new(bodies, members, (a, b), p);
        if !row.effective_mass.is_finite() {
            continue;
        }
        let shift = (settings.correction_fraction * overlap).min(settings.max_correction * p.size);
        row.target = shift / dt;
        push_block(&mut blocks, (a, b), rows.len());
        rows.push(row);
    }
    if rows.is_empty() {
        return;
    }
    let mut pseudo = vec![Velocity { linear: Vector::zeros(), angular: AngularVector::default() }; members.body.len()];
    for _ in 0..settings.correction_iterations {
        let mut change = SweepChange { normal: 0.0, tangential2: 0.0, largest: 0.0 };
        for block in &blocks {
            let (a, b) = (block.a as usize, block.b as usize);
            let (mut va, mut vb) = (pseudo[a], pseudo[b]);
            for row in &mut rows[block.rows.clone()] {
                let v_n = row.normal_velocity(&va, &vb);
                row.normal_update(v_n, &mut va, &mut vb, &mut change);
            }
            pseudo[a] = va;
            pseudo[b] = vb;
        }
        if change.normal <= settings.tolerance * change.largest.max(f64::MIN_POSITIVE) {
            break;
        }
    }
    let still = Velocity { linear: Vector::zeros(), angular: AngularVector::default() };
    for (&i, v) in members.body.iter().zip(&pseudo) {
        let body = &mut bodies[i as usize];
        // Members of the velocity solve that no overlap moved stay exactly where they are.
        if body.is_dynamic() && (v.linear != still.linear || v.angular != still.angular) {
            body.state.com += v.linear * dt;
            body.state.rotation = integrate_rotation(&body.state.rotation, &v.angular, dt);
        }
    }
}
