//! Film closure for bodies touching walls or each other (issue 5). Where a body rests on a
//! wall, the gap between the two surfaces near the contact is thinner than a particle can
//! fill: the fluid cut-out and the particles' size leave a dry wedge a few Δx wide
//! (√(2RΔx) on each side for a ball of radius R), and the particles next to it see a free
//! surface. The elements there carry almost no load, so the body misses the pressure
//! `ρ0 g H` under it over that width: at Δx = R/8 under 0.5 m of water a disc resting on the
//! floor feels 0.1% of its buoyancy instead of all of it. In the real flow that gap holds a
//! film of water at the pressure of the water around it.
//!
//! The closure gives a body element within a gap g of a facing surface (a wall element or an
//! element of another body, with normals within 60° of opposite) the film pressure `p_f`
//! with weight `w(g)` (1 up to [`FULL_GAP`] Δx, 0 from [`NO_GAP`] Δx, linear between): its
//! load becomes `(1 − w) L_k + w p_f s_k n_k` (the fluid's `L_k`, METHOD-NOTES §6). The
//! difference `c_k = w (p_f s_k n_k − L_k)` is a force between the two solids, not with the
//! fluid: the fluid keeps exchanging exactly `L_k` with the body, the facing body (when it is
//! one) receives `+c_k` at the same point, so momentum and angular momentum stay exact; a
//! facing wall takes it like a contact force (it is not in the walls' fluid loads).
//!
//! `p_f` is the Shepard mean of the nearby particles' pressures brought hydrostatically to the
//! element, `Σ_a ω_a W_ka (P_a + ρ0 g·(x_k − x_a)) / Σ_a ω_a W_ka`; an element with no
//! particle in reach takes that of the nearest element of its body that has one, brought to
//! it the same way (a film continues the pressure of the water it opens into).
//!
//! Measured (2D, 0.5 m of water, 2000 kg/m³, hydraulic force over ρ0 g V): a disc of radius
//! 8 Δx 0.947 and 16 Δx 1.16; a box of 16 × 8 Δx 0.979 and 32 × 16 Δx 1.06 (the finer two
//! before the renormalised force was limited to well-conditioned particles). A buoyancy is the
//! small difference of large pressures (here ρ0 g H under the body against ρ0 g V / width), and
//! the particles' pressures read the water 1–4% differently from the elements' loads near a
//! wall, depending on resolution: the closure does not converge yet (issue 5). Shifting `p_f`
//! by the body's mean difference between the two over its wetted elements made the box 0.995
//! and 1.009 but the finer disc 1.70, so it was left out.

use super::body::bodies::Load;
use super::body::math::moment;
use super::coupling::BodyCoupling;
use super::math::Vector;
use super::sph::elements::Elements;
use super::sph::neighbours::NeighbourList;
use super::sph::rhs::FluidSolver;
use rayon::prelude::*;

/// Gap (in Δx) up to which a body element takes the film pressure entirely: the particles,
/// cut out half a spacing from every surface, do not enter gaps this thin.
pub const FULL_GAP: f64 = 0.5;
/// Gap (in Δx) from which a body element keeps its fluid load entirely. Measured on a disc
/// of radius 8 Δx resting on the floor: the elements' loads fall short of the hydrostatic
/// pressure where the gap is under about 1 Δx and match it beyond 1.5 Δx.
pub const NO_GAP: f64 = 1.5;
/// Two elements face each other when the cosine between their normals is below this (60°
/// from opposite, so the sides of a ball near its contact point count).
const FACING_COS: f64 = -0.5;

/// Weight of the film pressure at gap `gap` (in Δx): 1 up to [`FULL_GAP`], 0 from
/// [`NO_GAP`], linear between.
pub fn film_weight(gap: f64) -> f64 {
    ((NO_GAP - gap) / (NO_GAP - FULL_GAP)).clamp(0.0, 1.0)
}

/// The closure's force on a facing body: `force` applied at `point`.
#[derive(Clone, Copy, Debug)]
struct Reaction {
    body: usize,
    force: Vector,
    point: Vector,
}

/// Gap (in Δx) between body element `k` and the nearest surface facing it among `candidates`
/// (scene elements near it, its own body's left out), and that surface's body (None for a
/// wall); None when nothing faces it.
fn facing_gap(
    coupling: &BodyCoupling,
    elements: &Elements,
    solver: &FluidSolver,
    k: usize,
    candidates: &[u32],
) -> Option<(f64, Option<usize>)> {
    let own = coupling.owner_of(k);
    let (xk, nk) = (elements.position[k], elements.normal[k]);
    let dx = solver.config.dx;
    let mut best: Option<(f64, usize)> = None;
    for &j in candidates {
        let j = j as usize;
        let owner = coupling.owner_of(j);
        if owner.is_some() && owner == own {
            continue;
        }
        let nj = elements.normal[j];
        if nk.dot(&nj) > FACING_COS {
            continue;
        }
        let d = solver.periodic.nearest(xk - elements.position[j]);
        // k in front of j's plane (or barely behind it: a contact may overlap a little).
        if d.dot(&nj) < -FULL_GAP * dx {
            continue;
        }
        let r2 = d.norm_squared();
        if best.is_none_or(|(b, _)| r2 < b) {
            best = Some((r2, j));
        }
    }
    best.map(|(_, j)| {
        let d = solver.periodic.nearest(xk - elements.position[j]);
        ((d.dot(&elements.normal[j]) / dx).max(0.0), coupling.owner_of(j))
    })
}

/// A body element with particles in reach: its row and the Shepard pressure brought to it.
#[derive(Clone, Copy, Debug)]
struct Wetted {
    row: usize,
    pressure: f64,
}

/// Shepard mean of the pressures of the particles `near` a body element at `xk`, brought
/// hydrostatically to it; None when no particle is in reach.
fn shepard_pressure(solver: &FluidSolver, positions: &[Vector], volumes: &[f64], xk: &Vector, near: &[u32]) -> Option<f64> {
    let (mut sum, mut weight) = (0.0, 0.0);
    let rho_g = solver.gravity * solver.eos.rho0;
    for &a in near {
        let a = a as usize;
        let d = solver.periodic.nearest(xk - positions[a]);
        let w = volumes[a] * solver.kernel.value(d.norm());
        sum += w * (solver.prims.pressure[a] + rho_g.dot(&d));
        weight += w;
    }
    (weight > 0.0).then(|| sum / weight)
}

/// Applies the film closure to the momentum rates `rates` the body elements give the fluid
/// (element `coupling.first_element + i` in row i, as are the rows of `near_particles`, the
/// particles within reach of every body element, and of `near_elements`, the scene elements
/// within reach), of the state at `positions`/`volumes` the solver was last evaluated at;
/// returns the bodies' loads (hydraulic plus film, 3.74 and 4.9).
#[allow(clippy::too_many_arguments)]
pub fn closed_hydraulic_loads(
    coupling: &BodyCoupling,
    elements: &Elements,
    solver: &FluidSolver,
    positions: &[Vector],
    volumes: &[f64],
    near_particles: &NeighbourList,
    near_elements: &NeighbourList,
    mut rates: Vec<Vector>,
) -> Vec<Load> {
    let first = coupling.first_element;
    // Per row: the film weight (> 0) and the facing body, None outside any film.
    let gaps: Vec<Option<(f64, Option<usize>)>> = (0..rates.len())
        .into_par_iter()
        .map(|i| {
            facing_gap(coupling, elements, solver, first + i, near_elements.of(i))
                .map(|(gap, other)| (film_weight(gap), other))
                .filter(|(w, _)| *w > 0.0)
        })
        .collect();
    let rho_g = solver.gravity * solver.eos.rho0;
    let distance = |k: usize, row: usize| solver.periodic.nearest(elements.position[k] - elements.position[first + row]);
    let mut reactions = Vec::new();
    for range in &coupling.element_ranges {
        let rows = range.start - first..range.end - first;
        if !gaps[rows.clone()].iter().any(Option::is_some) {
            continue;
        }
        let wetted: Vec<Wetted> = rows
            .clone()
            .into_par_iter()
            .filter_map(|row| {
                let k = first + row;
                shepard_pressure(solver, positions, volumes, &elements.position[k], near_particles.of(row))
                    .map(|pressure| Wetted { row, pressure })
            })
            .collect();
        if wetted.is_empty() {
            continue; // a dry body: no water for a film to open into
        }
        for row in rows {
            let Some((w, other)) = gaps[row] else { continue };
            let k = first + row;
            let source = wetted
                .iter()
                .min_by(|a, b| distance(k, a.row).norm_squared().total_cmp(&distance(k, b.row).norm_squared()))
                .expect("wetted is not empty");
            let p_film = source.pressure + rho_g.dot(&distance(k, source.row));
            let correction = (elements.normal[k] * (p_film * elements.size[k]) - rates[row]) * w;
            rates[row] += correction;
            if let Some(facing) = other {
                reactions.push(Reaction { body: facing, force: correction, point: elements.position[k] });
            }
        }
    }
    let mut loads = coupling.hydraulic_loads(elements, &rates);
    for r in reactions {
        let com = coupling.bodies.bodies[r.body].state.com;
        loads[r.body].force += r.force;
        loads[r.body].torque += moment(&solver.periodic.nearest(r.point - com), &r.force);
    }
    loads
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn film_weight_is_one_in_thin_gaps_and_zero_in_resolved_ones() {
        assert_eq!(film_weight(0.0), 1.0);
        assert_eq!(film_weight(FULL_GAP), 1.0);
        assert_eq!(film_weight(NO_GAP), 0.0);
        assert_eq!(film_weight(10.0), 0.0);
        assert!((film_weight(0.5 * (FULL_GAP + NO_GAP)) - 0.5).abs() < 1e-15);
    }
}
