//! Building a scene: fluid fills, walls and settings, validated before anything runs.

use super::body::BodySet;
use super::contact::{ContactSettings, ContactSolver};
use super::coupling::BodyCoupling;
use super::fill::{hydrostatic_pressure, lattice_in_box};
use super::math::{Vector, DIM};
use super::simulation::{Simulation, WallInfo};
use super::sph::elements::Elements;
use super::sph::neighbours::bounding_box;
use super::sph::particles::Particles;
use super::sph::periodic::Periodicity;
use super::sph::wall_shapes;
use floe_contact::MaterialTable;
use floe_sph::{FluidConfig, Tait, Transport};
use std::ops::Range;

/// A scene under construction. Fills are put in hydrostatic equilibrium (with the exact Tait
/// hydrostatic law) below their own free surface when the scene is built.
#[derive(Clone, Debug)]
pub struct SceneBuilder {
    /// Fluid settings; `c0` is replaced by the automatic value when [`SceneBuilder::c0`] is None.
    pub config: FluidConfig,
    /// Speed of sound; None: `10 √(2 g H)` with H the deepest fill (METHOD-NOTES §2).
    pub c0: Option<f64>,
    /// Gravity [m/s²]; default −9.81 along the last (vertical) axis.
    pub gravity: Vector,
    /// Domain bounds; a particle outside them stops the run (not checked along periodic
    /// axes). None: the walls' bounding box enlarged by two kernel supports (unbounded when
    /// there are no walls or some axis is periodic).
    pub domain: Option<(Vector, Vector)>,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Periodic axes (none by default): along each, the fluid, the walls and the bodies wrap
    /// round the period, which must be a whole number of particle spacings (so that lattice
    /// fills meet seamlessly) and at least twice the neighbour-search radius.
    pub periodic: Periodicity,
    particles: Particles,
    fills: Vec<(Range<usize>, f64)>,
    elements: Elements,
    walls: Vec<WallInfo>,
    initial_velocity: Vec<Vector>,
    bodies: Option<(BodySet, MaterialTable, ContactSettings)>,
}

/// A fluid particle kept closer than this fraction of Δx to a body's surface when the scene is
/// built is pushed out to it (issue 5, item 3; see `SceneBuilder::cut_out_bodies`).
pub const BODY_CLEARANCE: f64 = 0.5;
/// Points per axis of the sub-lattice on which the part of a particle's cell outside a body
/// is measured (8² in 2D, 8³ in 3D).
pub const CELL_SAMPLES: usize = 8;

/// Whether the cut-out keeps the particles of a run of cells cut alike in mirror pairs about
/// the body's vertical axis ([`choose_kept`]): in 2D, where without them a square tilted
/// (0.020 rad in 1.5 s, the 1:1 ice block at t/8) and a square held at 45° felt a torque. Not
/// in 3D (point reflections about the axis; particle order there): there the pairs, with
/// their even count, moved the sphere's force in still water from 1.0022 to 1.0053 of ρgV
/// (H/24, past issue 3's 0.5%), while the slabs stayed upright without them (under 0.006 rad).
const MIRROR_PAIRS: bool = DIM == 2;

/// A point closer than this many Δx to a body's surface lies on it (round-off): a sample
/// point of the cut-out there counts half outside, a kept particle there is pushed out along
/// the nearest element's normal.
const ON_SURFACE: f64 = 1e-9;

impl SceneBuilder {
    /// An empty scene of particle spacing `dx` with the default settings.
    pub fn new(dx: f64) -> Self {
        let mut gravity = Vector::zeros();
        gravity[DIM - 1] = -floe_math::STANDARD_GRAVITY;
        Self {
            config: FluidConfig::new(dx, f64::NAN),
            c0: None,
            gravity,
            domain: None,
            threads: 0,
            periodic: Periodicity::none(),
            particles: Particles::default(),
            fills: Vec::new(),
            elements: Elements::default(),
            walls: Vec::new(),
            initial_velocity: Vec::new(),
            bodies: None,
        }
    }

    /// Puts `bodies` (with their contact `materials` and `settings`) in the scene. Every body
    /// with a volume gets boundary elements at spacing Δx, a wall named `body <i>`, when the
    /// scene is built; bodies without one (contact walls) act only through contacts. The
    /// bodies take the scene's gravity.
    pub fn set_bodies(&mut self, bodies: BodySet, materials: MaterialTable, settings: ContactSettings) {
        self.bodies = Some((bodies, materials, settings));
    }

    /// Number of fluid particles so far.
    pub fn particle_count(&self) -> usize {
        self.particles.len()
    }

    /// Adds a wall made of `elements`; returns its index.
    pub fn add_wall(&mut self, name: &str, elements: Elements) -> Result<usize, String> {
        if elements.is_empty() {
            return Err(format!("wall '{name}' has no elements"));
        }
        for k in 0..elements.len() {
            let ok = (0..DIM).all(|i| elements.position[k][i].is_finite() && elements.normal[k][i].is_finite())
                && elements.size[k].is_finite()
                && elements.size[k] > 0.0;
            if !ok {
                return Err(format!(
                    "wall '{name}': element {k} has a non-finite position/normal or a non-positive size"
                ));
            }
        }
        let index = self.walls.len();
        let start = self.elements.len();
        self.elements.append(elements, index as u32);
        self.walls.push(WallInfo { name: name.to_string(), elements: start..self.elements.len() });
        Ok(index)
    }

    /// Adds the walls of a box tank (normals inside); returns the wall index.
    pub fn add_box_walls(&mut self, lower: Vector, upper: Vector, open_top: bool) -> Result<usize, String> {
        check_box("box walls", &lower, &upper)?;
        let elements = wall_shapes::box_walls(lower, upper, self.config.dx, open_top);
        self.add_wall("tank", elements)
    }

    /// Adds fluid particles of volume Δx^d at `points` as one fill; returns how many.
    pub fn add_fluid(&mut self, points: &[Vector], transport: Transport) -> Result<usize, String> {
        self.add_moving_fluid(points, None, transport)
    }

    /// Adds fluid particles at `points` with initial `velocities` (None: at rest) as one fill.
    pub fn add_moving_fluid(
        &mut self,
        points: &[Vector],
        velocities: Option<&[Vector]>,
        transport: Transport,
    ) -> Result<usize, String> {
        if let Some(v) = velocities {
            if v.len() != points.len() {
                return Err(format!("velocities must have {} rows like the points, got {}", points.len(), v.len()));
            }
            if let Some(k) = v.iter().position(|u| !(0..DIM).all(|i| u[i].is_finite())) {
                return Err(format!("velocity {k} is not finite: {:?}", v[k].as_slice()));
            }
        }
        if points.is_empty() {
            return Err("a fluid fill needs at least one particle".into());
        }
        for (k, p) in points.iter().enumerate() {
            if !(0..DIM).all(|i| p[i].is_finite()) {
                return Err(format!("fluid point {k} is not finite: {:?}", p.as_slice()));
            }
        }
        if self.particles.len() + points.len() > u32::MAX as usize / 2 {
            return Err(format!("a scene holds at most {} particles", u32::MAX / 2));
        }
        let volume = self.config.dx.powi(DIM as i32);
        let start = self.particles.len();
        for (k, p) in points.iter().enumerate() {
            self.particles.push(*p, volume, 1.0, transport);
            self.initial_velocity.push(velocities.map_or(Vector::zeros(), |v| v[k]));
        }
        let up = self.up();
        let surface = points.iter().map(|p| p.dot(&up)).fold(f64::NEG_INFINITY, f64::max) + 0.5 * self.config.dx;
        self.fills.push((start..self.particles.len(), surface));
        Ok(points.len())
    }

    /// Fills the box `lower`–`upper` with a lattice of spacing Δx; returns how many particles.
    pub fn fill_box(&mut self, lower: Vector, upper: Vector, transport: Transport) -> Result<usize, String> {
        check_box("fluid box", &lower, &upper)?;
        let points = lattice_in_box(&lower, &upper, self.config.dx)?;
        if points.is_empty() {
            return Err(format!(
                "fluid box {:?}–{:?} is thinner than one spacing dx = {}",
                lower.as_slice(),
                upper.as_slice(),
                self.config.dx
            ));
        }
        self.add_fluid(&points, transport)
    }

    /// Unit vector against gravity (the last axis when there is no gravity).
    fn up(&self) -> Vector {
        let g = self.gravity.norm();
        if g > 0.0 {
            -self.gravity / g
        } else {
            let mut up = Vector::zeros();
            up[DIM - 1] = 1.0;
            up
        }
    }

    /// Validates everything, sets c0, the hydrostatic state and the domain, and returns the
    /// simulation. Errors name the bad value.
    pub fn build(mut self) -> Result<Simulation, String> {
        if self.particles.is_empty() {
            return Err("the scene is empty: add fluid before building it".into());
        }
        if !(0..DIM).all(|i| self.gravity[i].is_finite()) {
            return Err(format!("gravity must be finite, got {:?}", self.gravity.as_slice()));
        }
        let g = self.gravity.norm();
        let up = self.up();
        let deepest = self
            .fills
            .iter()
            .map(|(r, s)| self.particles.position[r.clone()].iter().map(|p| s - p.dot(&up)).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        self.config.c0 = match self.c0 {
            Some(c0) => c0,
            None if g > 0.0 => 10.0 * (2.0 * g * deepest).sqrt(),
            None => return Err("c0 must be given when there is no gravity (no fill depth to scale it from)".into()),
        };
        self.config.validate()?;
        self.check_periods()?;
        let periodic = self.periodic;
        let open = |i: usize| periodic.axis(i).is_none();
        // Walls close a tank, not a periodic domain (a periodic channel may have a floor only).
        if !self.elements.is_empty() && !periodic.any() {
            let (lo, hi) = bounding_box(&self.elements.position);
            for (a, p) in self.particles.position.iter().enumerate() {
                if (0..DIM).any(|i| open(i) && (p[i] < lo[i] - 1e-9 || p[i] > hi[i] + 1e-9)) {
                    return Err(format!(
                        "fluid particle {a} at {:?} lies outside every wall (walls span {:?} to {:?})",
                        p.as_slice(),
                        lo.as_slice(),
                        hi.as_slice()
                    ));
                }
            }
        }
        if let Some((lo, hi)) = &self.domain {
            check_box("domain", lo, hi)?;
        }
        let domain = self.domain.or_else(|| {
            (!self.elements.is_empty() && !periodic.any()).then(|| {
                let (lo, hi) = bounding_box(&self.elements.position);
                let margin = Vector::from_element(4.0 * self.config.h());
                (lo - margin, hi + margin)
            })
        });
        if let Some((lo, hi)) = &domain {
            if let Some(a) =
                self.particles.position.iter().position(|p| (0..DIM).any(|i| open(i) && (p[i] < lo[i] || p[i] > hi[i])))
            {
                return Err(format!(
                    "fluid particle {a} at {:?} lies outside the domain",
                    self.particles.position[a].as_slice()
                ));
            }
        }
        let coupling = match self.bodies.take() {
            Some((mut bodies, materials, settings)) => {
                bodies.gravity = self.gravity;
                for body in &mut bodies.bodies {
                    body.state.com = periodic.wrap(&body.state.com);
                }
                let mut contacts = ContactSolver::new(materials, settings, &bodies)?;
                contacts.set_periodicity(periodic);
                Some(self.add_body_elements(bodies, contacts)?)
            }
            None => None,
        };
        let removed = match &coupling {
            Some(c) => self.cut_out_bodies(c),
            None => Vec::new(),
        };
        let eos = Tait::new(self.config.rho0, self.config.c0, self.config.gamma);
        for (range, surface) in &self.fills {
            for a in range.clone() {
                let depth = (surface - self.particles.position[a].dot(&up)).max(0.0);
                let rho = eos.density(hydrostatic_pressure(depth, g, &eos));
                self.particles.mass[a] = rho * self.particles.volume[a];
                self.particles.momentum[a] = self.initial_velocity[a] * self.particles.mass[a];
            }
        }
        if !removed.is_empty() {
            let kept: Vec<u32> = (0..self.particles.len() as u32).filter(|&a| !removed[a as usize]).collect();
            if kept.is_empty() {
                return Err("every fluid particle lies inside a body".into());
            }
            self.particles.permute(&kept);
            self.particles.id = (0..kept.len() as u32).collect();
        }
        for x in &mut self.particles.position {
            *x = periodic.wrap(x);
        }
        let mut sim = Simulation::new(
            self.config,
            self.gravity,
            domain,
            periodic,
            self.threads,
            self.particles,
            self.elements,
            self.walls,
        )?;
        if let Some(c) = coupling {
            sim.attach_bodies(c)?;
        }
        Ok(sim)
    }

    /// Every period must be a whole number of particle spacings: a lattice fill across it then
    /// meets its own image at the seam at spacing Δx, not with a gap or an overlap.
    fn check_periods(&self) -> Result<(), String> {
        let dx = self.config.dx;
        for axis in 0..DIM {
            if let Some((_, period)) = self.periodic.axis(axis) {
                let cells = period / dx;
                if (cells - cells.round()).abs() > 1e-6 * cells.max(1.0) {
                    return Err(format!(
                        "the period {period} m along axis {axis} is not a whole number of particle spacings \
                         (dx = {dx} m, {cells:.4} spacings): the fluid would have a gap or an overlap at the seam"
                    ));
                }
            }
        }
        Ok(())
    }

    /// Lays boundary elements at spacing Δx over every body with a volume, appends them (as
    /// walls `body <i>`) after every other element, and returns the coupling.
    fn add_body_elements(&mut self, bodies: BodySet, contacts: ContactSolver) -> Result<BodyCoupling, String> {
        let first = self.elements.len();
        let mut locals = Vec::with_capacity(bodies.len());
        for (i, body) in bodies.bodies.iter().enumerate() {
            let mut local = Elements::default();
            if body.shape.unit_mass_properties().is_some() {
                let surface = body.shape.surface_elements(self.config.dx).map_err(|e| format!("body {i}: {e}"))?;
                for k in 0..surface.len() {
                    local.push(surface.position[k], surface.normal[k], surface.size[k], 0);
                }
                let index = self.walls.len() as u32;
                let start = self.elements.len();
                let mut world = local.clone();
                let rotation = body.state.rotation;
                for k in 0..world.len() {
                    world.position[k] = body.origin() + rotation * local.position[k];
                    world.normal[k] = rotation * local.normal[k];
                }
                self.elements.append(world, index);
                self.walls.push(WallInfo { name: format!("body {i}"), elements: start..self.elements.len() });
            }
            locals.push(local);
        }
        Ok(BodyCoupling::new(bodies, contacts, locals, first))
    }

    /// Cuts the fluid out of the bodies (issue 5, item 3) so that the volume it leaves free is
    /// the bodies' own to within a particle's: the part of each particle's lattice cell
    /// (Δx^d around it) outside a body is measured on a sub-lattice of [`CELL_SAMPLES`] points
    /// per axis, and of the particles whose cells the surface cuts, the round(Σ outside parts)
    /// with the largest outside parts are kept, in mirror pairs where a run of cells is cut
    /// alike, whose count may then be one more or one less ([`choose_kept`]); the rest are
    /// marked for removal (the returned flags). The kept particles keep their volume Δx^d:
    /// scaling the volumes so that the fluid's volume was the free volume exactly moved a fixed
    /// disc's force by more than the one particle's volume is worth (by 0.9% sharing it among
    /// the particles of the cut cells, by −0.24% among all the fill's). A kept particle closer
    /// than [`BODY_CLEARANCE`] Δx to the surface is pushed out along the surface normal to that
    /// distance. (The hydraulic force on a body follows the volume the fluid leaves free, so a
    /// plain clearance, or the lattice count of the points outside, would be off by a few %
    /// for a body of a few Δx.)
    fn cut_out_bodies(&mut self, coupling: &BodyCoupling) -> Vec<bool> {
        let dx = self.config.dx;
        let clearance = BODY_CLEARANCE * dx;
        let half_diagonal = 0.5 * dx * (DIM as f64).sqrt();
        let mut removed = vec![false; self.particles.len()];
        for (i, body) in coupling.bodies.bodies.iter().enumerate() {
            if coupling.element_ranges[i].is_empty() {
                continue;
            }
            let (origin, rotation) = (body.origin(), body.state.rotation);
            let (lo, hi) = body.shape.aabb(&origin, &rotation);
            let periodic = self.periodic;
            let outside_part = |x: &Vector| -> f64 {
                let (inside, nearest) = body.shape.project_point(&origin, &rotation, x);
                if (x - nearest).norm() > half_diagonal {
                    return if inside { 0.0 } else { 1.0 };
                }
                let n = CELL_SAMPLES;
                let mut outside = 0.0;
                let mut index = [0usize; DIM];
                loop {
                    let mut p = *x;
                    for d in 0..DIM {
                        p[d] += ((index[d] as f64 + 0.5) / n as f64 - 0.5) * dx;
                    }
                    // A sample on the surface (a face through the sub-lattice, as a square's
                    // at 45° is) counts half: its side by round-off made mirror cells differ.
                    let (inside, nearest) = body.shape.project_point(&origin, &rotation, &p);
                    if (p - nearest).norm() <= ON_SURFACE * dx {
                        outside += 0.5;
                    } else if !inside {
                        outside += 1.0;
                    }
                    let mut axis = 0;
                    loop {
                        if axis == DIM {
                            return outside / (n as f64).powi(DIM as i32);
                        }
                        index[axis] += 1;
                        if index[axis] < n {
                            break;
                        }
                        index[axis] = 0;
                        axis += 1;
                    }
                }
            };
            // (outside part, (place about the centre, particle)) of every particle whose cell
            // the surface may cut.
            let mut cut: Vec<(f64, ([i64; DIM + 1], usize))> = Vec::new();
            for (a, x) in self.particles.position.iter().enumerate() {
                // Across a periodic boundary the particle's image nearest the body counts.
                let x = &periodic.image_near(&body.state.com, x);
                if removed[a] || (0..DIM).any(|d| x[d] < lo[d] - dx || x[d] > hi[d] + dx) {
                    continue;
                }
                let part = outside_part(x);
                if part < 1.0 {
                    let order = if MIRROR_PAIRS { mirror_order(&(x - body.state.com), dx) } else { [0; DIM + 1] };
                    cut.push((part, (order, a)));
                }
            }
            let free = cut.iter().map(|c| c.0).sum::<f64>();
            cut.sort_by(|p, q| q.0.total_cmp(&p.0).then(p.1.cmp(&q.1)));
            let keep = choose_kept(&mut cut, free, MIRROR_PAIRS);
            for &(_, (_, a)) in &cut[keep..] {
                removed[a] = true;
            }
            for &(_, (_, a)) in &cut[..keep] {
                let mut image = periodic.image_near(&body.state.com, &self.particles.position[a]);
                let x = &mut image;
                let (inside, nearest) = body.shape.project_point(&origin, &rotation, x);
                let away = *x - nearest;
                let distance = away.norm();
                if distance <= ON_SURFACE * dx {
                    // On the surface to round-off, `away` has no direction: along the normal
                    // of the nearest element (with `away`'s, the lattice points that lie on a
                    // square's faces at 45° went in directions that broke its mirror image).
                    let normal = match coupling.element_ranges[i].clone().min_by(|&k, &l| {
                        let dk = (self.elements.position[k] - nearest).norm_squared();
                        let dl = (self.elements.position[l] - nearest).norm_squared();
                        dk.total_cmp(&dl)
                    }) {
                        Some(k) => self.elements.normal[k],
                        None => continue,
                    };
                    *x = nearest + normal * clearance;
                } else if inside {
                    // A kept particle whose centre lies in the body (its cell mostly outside):
                    // out through the nearest point of the surface.
                    *x = nearest - away * (clearance / distance);
                } else if distance < clearance {
                    *x = nearest + away * (clearance / distance);
                }
                self.particles.position[a] = image;
            }
        }
        removed
    }
}

/// Chooses the particles of `cut` that stay: `cut` is sorted by outside part, largest first,
/// then by [`mirror_order`], so that in a run of equal parts (cells a face cuts alike) place j
/// and place g − 1 − j are mirror images about the body's centre. The first round(`free`)
/// stay, reordered so that where they end inside such a run the kept ones of the run are
/// mirror pairs spread evenly over it ([`mirrored_spread`]) instead of its first k. Keeping,
/// say, 20 of the 32 particles under a wide block from one end left the other side empty, and
/// the block tilted in still water; 5 of the 8 under a square, which cannot be mirror pairs,
/// tilted it too (0.020 rad in 1.5 s). So an odd count over an even run moves to the nearer
/// even one (the larger on a tie). Without `mirror_pairs` ([`MIRROR_PAIRS`] in 3D) the kept
/// ones of the run are every (g/k)-th in `cut`'s order ([`even_spread`]) and the count stays.
/// Returns how many are kept; the rest (`cut[keep..]`) go.
fn choose_kept<T: Copy>(cut: &mut [(f64, T)], free: f64, mirror_pairs: bool) -> usize {
    let keep = (free.round() as usize).min(cut.len());
    if keep == 0 || keep >= cut.len() || cut[keep].0 != cut[keep - 1].0 {
        return keep;
    }
    let part = cut[keep].0;
    let start = cut.iter().position(|c| c.0 == part).unwrap_or(0);
    let end = cut.iter().rposition(|c| c.0 == part).map_or(cut.len(), |i| i + 1);
    let g = end - start;
    let mut k = keep - start;
    if mirror_pairs && g.is_multiple_of(2) && !k.is_multiple_of(2) {
        let wanted = free - start as f64;
        k = if (k + 1) as f64 - wanted <= wanted - (k - 1) as f64 { k + 1 } else { k - 1 };
    }
    let kept = if mirror_pairs { mirrored_spread(g, k) } else { even_spread(g, k) };
    let run = cut[start..end].to_vec();
    let order = (0..g).filter(|&j| kept[j]).chain((0..g).filter(|&j| !kept[j]));
    for (slot, j) in cut[start..end].iter_mut().zip(order) {
        *slot = run[j];
    }
    start + k
}

/// The key that orders a run of equally cut cells for [`choose_kept`]: from the cell's
/// `offset` from the body's centre, in units of [`ON_SURFACE`] Δx (so that round-off cannot
/// order two mirror images differently), its side of the vertical axis s (the sign of the
/// first non-zero horizontal coordinate, 0 on the axis), then its height (its depth where
/// s < 0), then its horizontal coordinates. Reversing the order then maps every cell to its
/// mirror image about the vertical axis (2D) or to its point reflection about it (3D), so
/// that a choice of mirror pairs puts no moment of a vertical load about the centre; and the
/// pairs come from the top down, so that spreading them evenly over the run spreads them over
/// its height too.
fn mirror_order(offset: &Vector, dx: f64) -> [i64; DIM + 1] {
    let place = |v: f64| (v / (ON_SURFACE * dx)).round() as i64;
    let mut key = [0i64; DIM + 1];
    for d in 0..DIM - 1 {
        key[2 + d] = place(offset[d]);
    }
    let side = key[2..].iter().find(|&&k| k != 0).map_or(0, |k| k.signum());
    key[0] = side;
    key[1] = if side < 0 { -1 } else { 1 } * place(offset[DIM - 1]);
    key
}

/// Which `k` of `g` places in a row to take, every (g/k)-th: place j when
/// round((j + 1) k / g) > round(j k / g).
fn even_spread(g: usize, k: usize) -> Vec<bool> {
    let rounded = |j: usize| (2 * j * k + g) / (2 * g);
    (0..g).map(|j| rounded(j + 1) > rounded(j)).collect()
}

/// Which `k` of `g` places in a row to take so that the choice is its own mirror image
/// (place j taken with place g − 1 − j; `k` even unless `g` is odd, whose middle place is
/// taken when `k` is odd): the k/2 pairs are spread evenly over the g/2 pairs in the row's
/// order ([`even_spread`] of the pairs).
fn mirrored_spread(g: usize, k: usize) -> Vec<bool> {
    debug_assert!(k <= g && (!g.is_multiple_of(2) || k.is_multiple_of(2)));
    let mut taken = vec![false; g];
    for (j, pair) in even_spread(g / 2, k / 2).into_iter().enumerate() {
        taken[j] = pair;
        taken[g - 1 - j] = pair;
    }
    if g % 2 == 1 {
        taken[g / 2] = k % 2 == 1;
    }
    taken
}

fn check_box(what: &str, lower: &Vector, upper: &Vector) -> Result<(), String> {
    if (0..DIM).all(|i| lower[i].is_finite() && upper[i].is_finite() && upper[i] > lower[i]) {
        Ok(())
    } else {
        Err(format!(
            "{what}: upper corner {:?} must exceed lower corner {:?} on every axis",
            upper.as_slice(),
            lower.as_slice()
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::{choose_kept, mirror_order, mirrored_spread, Vector, DIM};

    #[test]
    fn every_mirrored_choice_of_cells_in_mirror_order_is_its_own_mirror_image() {
        // Cells of a lattice about a centre through a column of cells, mirrored as the scene's
        // cut-out sees them: its own positions, round-off apart.
        let dx = 0.01;
        let mut cells: Vec<Vector> = Vec::new();
        for i in -3..=3 {
            for j in 0..3 {
                for l in 0..(if DIM == 3 { 3 } else { 1 }) {
                    let coordinate = [i as f64 * dx, (l as f64 - 1.0) * dx, (j as f64 + 0.5) * dx];
                    let mut cell = Vector::zeros();
                    for d in 0..DIM - 1 {
                        cell[d] = coordinate[d];
                    }
                    cell[DIM - 1] = coordinate[2];
                    cells.push(cell);
                }
            }
        }
        let mirror = |x: &Vector| {
            let mut image = -*x * (1.0 + 1e-15);
            image[DIM - 1] = x[DIM - 1];
            mirror_order(&image, dx)
        };
        let mut order: Vec<[i64; DIM + 1]> = cells.iter().map(|x| mirror_order(x, dx)).collect();
        order.sort();
        let images: Vec<[i64; DIM + 1]> = cells.iter().map(mirror).collect();
        assert!(images.iter().all(|k| order.contains(k)), "round-off moved an image");
        let g = order.len();
        for k in (0..=g).filter(|k| g % 2 == 1 || k % 2 == 0) {
            let taken = mirrored_spread(g, k);
            let chosen: Vec<usize> = (0..g).filter(|&j| taken[j]).collect();
            for &j in &chosen {
                let x = cells.iter().find(|x| mirror_order(x, dx) == order[j]).unwrap();
                let image = order.iter().position(|o| *o == mirror(x)).unwrap();
                assert!(taken[image], "{k} of {g}: place {j} taken, its image {image} not");
            }
        }
    }

    #[test]
    fn a_mirrored_spread_takes_k_places_symmetric_about_the_middle() {
        for g in 1..14 {
            for k in (0..=g).filter(|k| g % 2 == 1 || k % 2 == 0) {
                let taken = mirrored_spread(g, k);
                assert_eq!(taken.iter().filter(|&&t| t).count(), k, "{k} of {g}");
                assert!((0..g).all(|j| taken[j] == taken[g - 1 - j]), "{k} of {g}: {taken:?}");
            }
        }
        let places = |taken: Vec<bool>| (0..taken.len()).filter(|&j| taken[j]).collect::<Vec<_>>();
        assert_eq!(places(mirrored_spread(8, 4)), vec![0, 2, 5, 7]);
        assert_eq!(places(mirrored_spread(8, 6)), vec![0, 1, 3, 4, 6, 7]);
        assert_eq!(places(mirrored_spread(5, 3)), vec![0, 2, 4]);
    }

    #[test]
    fn an_odd_count_over_an_even_tied_row_moves_to_the_nearer_even_one() {
        // Two particles cut less (kept first), then a row of 8 cut alike: 5.0 of its particles'
        // worth is free, so 6 are kept (4 and 6 are as near; the larger wins), mirror images.
        let row = |cut: &mut Vec<(f64, usize)>| cut.extend((0..8).map(|i| (0.625, i)));
        let mut cut: Vec<(f64, usize)> = vec![(0.9, 100), (0.9, 101)];
        row(&mut cut);
        assert_eq!(choose_kept(&mut cut, 7.0, true), 8);
        assert_eq!(&cut[..2], &[(0.9, 100), (0.9, 101)]);
        let mut kept: Vec<usize> = cut[2..8].iter().map(|c| c.1).collect();
        kept.sort();
        assert_eq!(kept, vec![0, 1, 3, 4, 6, 7]);
        let mut all: Vec<usize> = cut[2..].iter().map(|c| c.1).collect();
        all.sort();
        assert_eq!(all, (0..8).collect::<Vec<_>>());
        // 4.6 of the row's worth: 4 (nearer than 6).
        let mut cut: Vec<(f64, usize)> = vec![(0.9, 100), (0.9, 101)];
        row(&mut cut);
        assert_eq!(choose_kept(&mut cut, 6.6, true), 6);
        let mut kept: Vec<usize> = cut[2..6].iter().map(|c| c.1).collect();
        kept.sort();
        assert_eq!(kept, vec![0, 2, 5, 7]);
    }

    #[test]
    fn without_mirror_pairs_the_kept_particles_of_a_tied_row_are_spread_along_it() {
        let mut cut: Vec<(f64, usize)> = vec![(0.9, 100), (0.9, 101)];
        cut.extend((0..8).map(|i| (0.625, i)));
        assert_eq!(choose_kept(&mut cut, 7.0, false), 7);
        assert_eq!(&cut[..2], &[(0.9, 100), (0.9, 101)]);
        let mut kept: Vec<usize> = cut[2..7].iter().map(|c| c.1).collect();
        kept.sort();
        assert_eq!(kept, vec![0, 2, 3, 5, 7]);
    }

    #[test]
    fn a_choice_that_ends_between_parts_is_left_alone() {
        for mirror_pairs in [true, false] {
            let before = vec![(0.9, 3), (0.5, 1), (0.5, 2)];
            let mut cut = before.clone();
            assert_eq!(choose_kept(&mut cut, 1.2, mirror_pairs), 1);
            assert_eq!(cut, before);
            assert_eq!(choose_kept(&mut cut, 2.9, mirror_pairs), 3);
            assert_eq!(cut, before);
        }
    }
}
