//! Near-wall shifting: ALE transport velocities (thesis §3.9; the ALE form of the shifting of
//! Oger et al. 2016) that close the holes a body entering the water leaves between the fluid
//! and its surface, and are zero on the lattice next to walls. Only the transport velocity
//! changes: the pair fluxes stay antisymmetric, so the fluid's mass and momentum are conserved
//! as before (the wall terms keep only the pressure, not the small convective flux
//! `ρ u (u0 − u)·n` a shifted particle would carry through an element).

use super::{Elements, FluidSolver, NeighbourList, Particles, Vector, FREE_SURFACE_BLEND};
use crate::config::Transport;
use rayon::prelude::*;

/// Shortfall `γ_a − Σ_b ω_b W_ab / S` from which near-wall shifting starts (full
/// [`FREE_SURFACE_BLEND`] above it; see [`FluidSolver::wall_shift`]): above the relaxed
/// lattice's −0.05 to 0 next to walls and the ≈ 1% by which the Tait compression of still
/// water (c0 = 10 √(gH)) shrinks the particles' volumes at the floor (from 0, interior
/// particles 2.5 Δx above a tank's floor were shifted by 1e-8 m in 0.3 s).
const SHIFT_GAP: f64 = 0.02;
/// Shortfall from which a particle counts as a hole for hole filling (full
/// [`FREE_SURFACE_BLEND`] above it; see [`FluidSolver::fill_holes`]). Filling moves the
/// particle's neighbours, not the particle, so the Tait compression at the floor (a shortfall
/// with its residual pointing at the wall, which the alignment gate closes) does not open it.
/// From 0 the lower corners of a 2D H/20 tank moved by 4e-6 m in 0.3 s (particles 1.5–4.5 Δx
/// off the side walls); from 0.005 it runs bit for bit as without filling. The first row next
/// to the dropped 500 kg/m³ square (benchmarks/falling_entry.py, Δx = a/10) is left 0.012
/// (from 0), 0.023 (from 0.01) and 0.036 (from 0.02) short of γ at 6 s.
const FILL_GAP: f64 = 0.005;
/// Distance to a wall [Δx] within which near-wall shifting stops (full from twice it): it
/// never carries a particle into the reach of the wall contact pressure (0.2 h = 0.26 Δx).
/// Measured on the dropped 500 kg/m³ square (benchmarks/falling_entry.py, Δx = a/10, α = 0.1,
/// shortfall gate from 0, no alignment gate): no distance gate 0.487 of its area under water
/// (4.5 s), from 0.25 Δx 0.484 (4.5 s), from 0.5 Δx 0.474 (3 s).
const SHIFT_CLOSEST: f64 = 0.25;
/// Cosine between a particle's kernel-sum residual and its walls' normal below which
/// near-wall shifting stops (full at 1): a free-surface particle of the top row 2.5 Δx from a
/// tank's side wall has walls in reach and a residual with a part towards them, but its
/// residual points at the free surface, not at the wall (it moved by 6e-6 m in 0.05 s
/// without this gate); a hole between a particle and a wall puts the residual along the normal.
const SHIFT_ALIGNMENT: f64 = 0.5;

/// A hole between a particle and its walls, as the kernel sums see it.
struct Hole {
    /// `n̂_a`, the direction of `Σ_k G_ak` (into the fluid).
    normal: Vector,
    /// `R_a·n̂_a > 0`, with `R_a = Σ_b ω_b ∇_a W_ab − Σ_k G_ak` the gradient of the total
    /// (particle plus wall) kernel fraction.
    along: f64,
    /// The alignment ramp: the cosine between `R_a` and `n̂_a` from [`SHIFT_ALIGNMENT`] (0) to
    /// 1 (1).
    aligned: f64,
}

impl FluidSolver {
    /// Near-wall shifting of every Lagrangian particle: [`FluidSolver::shift_towards_walls`]
    /// (`FluidConfig::wall_shift`), then [`FluidSolver::fill_holes`] (`FluidConfig::wall_fill`).
    pub(super) fn wall_shift(
        &mut self,
        particles: &Particles,
        elements: &Elements,
        wall_pairs: &NeighbourList,
        pairs: &NeighbourList,
    ) {
        self.shift_towards_walls(particles, elements, wall_pairs);
        self.fill_holes(particles, elements, wall_pairs, pairs);
    }

    /// A particle with walls in reach whose kernel sum falls short of its walls' fluid fraction
    /// (`γ_a − Σ_b ω_b W_ab / S > `[`SHIFT_GAP`], S the lattice value: a hole between it and
    /// its walls, as an entering body leaves under it) is carried towards its walls by
    /// `u0_a = u_a + α c0 h g_a min(0, −R_a·n̂_a) n̂_a` (see [`Hole`]), α =
    /// `FluidConfig::wall_shift` and the gate `g_a` the product of three ramps from 0 to 1: the
    /// shortfall from [`SHIFT_GAP`] to [`SHIFT_GAP`] + [`FREE_SURFACE_BLEND`], the distance to
    /// the nearest element plane from [`SHIFT_CLOSEST`] to twice it, and the alignment. On the
    /// lattice next to walls the gate is closed (the tank of still water runs bit for bit as
    /// without it, `tests/test_wall_shift.py`); a particle is never carried closer than
    /// [`SHIFT_CLOSEST`] to a wall.
    fn shift_towards_walls(&mut self, particles: &Particles, elements: &Elements, wall_pairs: &NeighbourList) {
        let alpha = self.config.wall_shift;
        if alpha == 0.0 {
            return;
        }
        let scale = alpha * self.config.c0 * self.config.h();
        let this = &*self;
        let shifts: Vec<Vector> = (0..particles.len())
            .into_par_iter()
            .map(|a| {
                if particles.transport[a] != Transport::Lagrangian {
                    return Vector::zeros();
                }
                let short = this.shortfall_ramp(a, SHIFT_GAP);
                if short == 0.0 {
                    return Vector::zeros();
                }
                let Some(hole) = this.hole_towards_walls(a, wall_pairs) else {
                    return Vector::zeros();
                };
                let far = this.distance_ramp(a, particles, elements, wall_pairs);
                hole.normal * (-hole.along * short * far * hole.aligned * scale)
            })
            .collect();
        self.add_to_transport(shifts);
    }

    /// Hole filling: the neighbours of a particle with a hole towards its walls are carried
    /// into it, `u0_a += F c0 h f_a Σ_b ω_b (s_b − s_a) ∇_a W_ab`, with F =
    /// `FluidConfig::wall_fill`, `s` the hole gate (the shortfall ramp from [`FILL_GAP`] times
    /// the alignment ramp of [`Hole`]; 0 without walls) and `f_a` the distance ramp of
    /// [`FluidSolver::shift_towards_walls`]. Where the first row next to a body is sparse along
    /// the surface (a body that entered the water), the shift towards the walls cannot close
    /// the hole and the water beside it has to move in. `s` is zero on the lattice next to walls,
    /// so still water is left bit for bit as it is (`tests/test_wall_shift.py`), and a scene with
    /// no hole anywhere pays one pass over its particles.
    fn fill_holes(
        &mut self,
        particles: &Particles,
        elements: &Elements,
        wall_pairs: &NeighbourList,
        pairs: &NeighbourList,
    ) {
        let fill = self.config.wall_fill;
        if fill == 0.0 {
            return;
        }
        let this = &*self;
        let holes: Vec<f64> = (0..particles.len())
            .into_par_iter()
            .map(|a| {
                let short = this.shortfall_ramp(a, FILL_GAP);
                if short == 0.0 {
                    return 0.0;
                }
                this.hole_towards_walls(a, wall_pairs).map_or(0.0, |hole| short * hole.aligned)
            })
            .collect();
        if holes.iter().all(|&s| s == 0.0) {
            return;
        }
        let scale = fill * this.config.c0 * this.config.h();
        let shifts: Vec<Vector> = (0..particles.len())
            .into_par_iter()
            .map(|a| {
                if particles.transport[a] != Transport::Lagrangian {
                    return Vector::zeros();
                }
                let xa = particles.position[a];
                let mut towards = Vector::zeros();
                for &b in pairs.of(a) {
                    let b = b as usize;
                    let rise = holes[b] - holes[a];
                    if rise != 0.0 {
                        let d = this.periodic.nearest(xa - particles.position[b]);
                        towards += this.kernel.gradient(&d) * (particles.volume[b] * rise);
                    }
                }
                if towards == Vector::zeros() {
                    return towards;
                }
                towards * (scale * this.distance_ramp(a, particles, elements, wall_pairs))
            })
            .collect();
        self.add_to_transport(shifts);
    }

    /// The ramp of particle a's shortfall `γ_a − Σ_b ω_b W_ab / S` from `gap` (0) to `gap` +
    /// [`FREE_SURFACE_BLEND`] (1).
    fn shortfall_ramp(&self, a: usize, gap: f64) -> f64 {
        ((self.support_shortfall(a) - gap) / FREE_SURFACE_BLEND).clamp(0.0, 1.0)
    }

    /// Particle a's [`Hole`], or None when it has no walls in reach or its kernel-fraction
    /// gradient does not point away from them.
    fn hole_towards_walls(&self, a: usize, wall_pairs: &NeighbourList) -> Option<Hole> {
        let base = wall_pairs.start(a);
        let wall: Vector = (0..wall_pairs.of(a).len()).map(|slot| self.wall_factors[base + slot]).sum();
        let norm = wall.norm();
        if norm == 0.0 {
            return None;
        }
        let normal = wall / norm;
        let residual = self.grads.kernel_sum[a] - wall;
        let along = residual.dot(&normal);
        if along <= 0.0 {
            return None;
        }
        let aligned = ((along / residual.norm() - SHIFT_ALIGNMENT) / (1.0 - SHIFT_ALIGNMENT)).clamp(0.0, 1.0);
        Some(Hole { normal, along, aligned })
    }

    /// The ramp of particle a's distance to the nearest plane of an element in its reach, from
    /// [`SHIFT_CLOSEST`] Δx (0) to twice that (1); 1 with no element in reach.
    fn distance_ramp(&self, a: usize, particles: &Particles, elements: &Elements, wall_pairs: &NeighbourList) -> f64 {
        let xa = particles.position[a];
        let base = wall_pairs.start(a);
        let mut nearest = f64::INFINITY;
        for (slot, &k) in wall_pairs.of(a).iter().enumerate() {
            if self.wall_factors[base + slot] == Vector::zeros() {
                continue;
            }
            let k = k as usize;
            let x = self.periodic.image_near(&elements.position[k], &xa);
            let n = elements.facing_normal(k, &x);
            nearest = nearest.min((x - elements.position[k]).dot(&n).abs());
        }
        let closest = SHIFT_CLOSEST * self.config.dx;
        ((nearest - closest) / closest).clamp(0.0, 1.0)
    }

    /// Adds `shifts` to the transport velocities of the last prepared state.
    fn add_to_transport(&mut self, shifts: Vec<Vector>) {
        for (u0, shift) in self.prims.transport.iter_mut().zip(shifts) {
            *u0 += shift;
        }
    }
}
