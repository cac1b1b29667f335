//! Film closure for bodies touching walls or each other (issue 5). Where a body rests on a
//! wall, the gap between the two surfaces near the contact is thinner than a particle can
//! fill: the fluid cut-out and the particles' size leave a dry wedge a few Δx wide
//! (√(2RΔx) on each side for a ball of radius R), and the particles next to it see a free
//! surface. The elements there carry almost no load, so the body misses the pressure
//! `ρ0 g H` under it over that width: at Δx = R/8 under 0.5 m of water a disc resting on the
//! floor feels 0.1% of its buoyancy instead of all of it. In the real flow that gap holds a
//! film of water at the pressure of the water around it.
//!
//! The closure reads a body with an element in a film by the particles' pressures instead of
//! its element loads. An element within a gap g of a facing surface (a wall element or an
//! element of another body, with normals within 60° of opposite) has the film weight `w(g)`
//! (1 up to [`FULL_GAP`] Δx, 0 from [`NO_GAP`] Δx, linear between); with `W` the largest of
//! its body, every element k of that body takes the load `(1 − W) L_k + W λ p_k s_k n_k` (the
//! fluid's `L_k`, METHOD-NOTES §6). `p_k` is the Shepard mean of the nearby particles'
//! pressures brought hydrostatically to the element,
//! `Σ_a ω_a W_ka (P_a + ρ0 g·(x_k − x_a)) / Σ_a ω_a W_ka`; an element with no particle in reach
//! takes that of the nearest element of its body that has one, brought to it the same way (a
//! film continues the pressure of the water it opens into). λ is the bulk lattice moment
//! ([`FluidSolver::lattice_moment`], 0.974 in 2D and 0.979 in 3D at h = 1.3 Δx): the scheme's
//! pressure force reads λ of a linear pressure gradient, so water at rest carries its weight
//! with particle pressures rising by ρ0 g / λ per metre, and `λ Σ_k p_k s_k n_k` over a closed
//! surface is its buoyancy.
//!
//! The difference `c_k = W (λ p_k s_k n_k − L_k)` is a force between two solids, not with the
//! fluid: the fluid keeps exchanging exactly `L_k` with the body; the surface element k faces
//! (or, for an element facing nothing, the surface most of the body's film faces) receives
//! `+c_k` at the element when it is a body, so momentum and angular momentum stay exact; a
//! facing wall takes it like a contact force (it is not in the walls' fluid loads).
//!
//! The particles' pressures leave out the acoustic part of the wall Riemann problem
//! (`P*_ak − P_a`, of order ρ0 c0 times the approach speed), so a body driven fast into a
//! surface feels less of the water it squeezes out once within [`NO_GAP`] Δx of it; there
//! the contact takes over.
//!
//! Why the whole body: a buoyancy is the small difference of large pressures (here ρ0 g H
//! under the body against ρ0 g V / width), and an element's load is not a local reading (the
//! consistent walls share each particle's renormalisation among its elements: single element
//! pressures of a resting disc range from −5 to +7 times the hydrostatic one, though they add
//! up right). Replacing the loads of the film's elements only, by their Shepard pressures
//! (`(1 − w_k) L_k + w_k p_k s_k n_k`), gave hydraulic forces over ρ0 g V of 0.947 and 1.16
//! (disc of radius 8 Δx and 16 Δx resting on the floor under 0.5 m of water, 2000 kg/m³) and
//! 0.979 and 1.06 (box of 16 × 8 Δx and 32 × 16 Δx); adding `(1 − σ_k/σ_ref) p_k s_k n_k` for
//! the fluid each element misses (`σ_k = Σ_a ω_a |G_ak| / s_k` ahead of it) 1.037, 1.171, 0.924
//! and 1.031. Reading the whole body gives 1.006 and 0.982 (disc), 1.010 and 1.008 (box), the
//! mean over 0.5 s after a 0.5 s relaxation.

use super::body::bodies::Load;
use super::body::math::moment;
use super::coupling::BodyCoupling;
use super::element_pressure::{pressure_torque, read_elements, Reading};
use super::math::{AngularVector, Vector};
use super::sph::elements::Elements;
use super::sph::neighbours::NeighbourList;
use super::sph::particles::Particles;
use super::sph::rhs::FluidSolver;
use floe_sph::BodyTorque;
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

/// The film pressures of the elements of one body (from element `first` on, whose
/// [`Reading`]s are `readings`, at least one of them Some): the Shepard pressure of each
/// element with particles in reach, and for the others that of the nearest element that has
/// some, brought hydrostatically to it (a film continues the pressure of the water it opens
/// into).
fn film_pressures(elements: &Elements, solver: &FluidSolver, first: usize, readings: &[Option<Reading>]) -> Vec<f64> {
    let wetted: Vec<usize> = (0..readings.len()).filter(|&i| readings[i].is_some()).collect();
    let rho_g = solver.gravity * solver.eos.rho0;
    let position = |i: usize| elements.position[first + i];
    (0..readings.len())
        .into_par_iter()
        .map(|i| match readings[i] {
            Some(r) => r.pressure,
            None => {
                let offset = |j: usize| solver.periodic.nearest(position(i) - position(j));
                let source = *wetted
                    .iter()
                    .min_by(|&&a, &&b| offset(a).norm_squared().total_cmp(&offset(b).norm_squared()))
                    .expect("wetted is not empty");
                readings[source].expect("wetted").pressure + rho_g.dot(&offset(source))
            }
        })
        .collect()
}

/// Applies the film closure to the momentum rates `rates` the body elements give the fluid
/// (element `coupling.first_element + i` in row i, as are the rows of `near_particles`, the
/// particles within reach of every body element, and of `near_elements`, the scene elements
/// within reach), of the state `particles` the solver was last evaluated at;
/// returns the bodies' loads (hydraulic plus film, 3.74 and 4.9).
///
/// A body with an element in a film (weight `W`, the largest [`film_weight`] of its
/// elements) is read by the particles' pressures: each of its elements takes the load
/// `(1 − W) L_k + W λ p_k s_k n_k`, with `p_k` its film pressure (`film_pressures`) and λ
/// the bulk lattice moment ([`FluidSolver::lattice_moment`]; the particle pressures of water
/// at rest rise by ρ g / λ per metre, of which the scheme's pressure force reads λ). The
/// difference from `L_k` goes to the surface that element faces, or, for an element facing
/// nothing, to the surface most of the body's film faces (a wall takes it like a contact
/// force), at the element.
///
/// With [`BodyTorque::PressureReading`] (the default) a wet body's own hydraulic torque is then
/// that of the pressures read at its elements ([`pressure_torque`]; an element in a film is
/// wet to its film weight at least, at its film pressure), not that of its loads; the torques
/// of the film reactions on the surfaces facing it are added as before.
#[allow(clippy::too_many_arguments)]
pub fn closed_hydraulic_loads(
    coupling: &BodyCoupling,
    elements: &Elements,
    solver: &FluidSolver,
    particles: &Particles,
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
    let read_torque = solver.config.body_torque == BodyTorque::PressureReading;
    if !read_torque && gaps.iter().all(Option::is_none) {
        return coupling.hydraulic_loads(elements, &rates); // nothing to read
    }
    let readings = read_elements(solver, particles, elements, coupling.elements(), near_particles);
    let lambda = solver.lattice_moment();
    let mut torques: Vec<Option<AngularVector>> = vec![None; coupling.bodies.len()];
    let mut reactions = Vec::new();
    for (body, range) in coupling.element_ranges.iter().enumerate() {
        let rows = range.start - first..range.end - first;
        let body_readings = &readings[rows.clone()];
        if body_readings.iter().all(Option::is_none) {
            continue; // a dry body: no water for a film to open into, no pressure to read
        }
        let in_film = &gaps[rows.clone()];
        let blend = in_film.iter().flatten().map(|(w, _)| *w).fold(0.0, f64::max);
        let pressures = (blend > 0.0).then(|| film_pressures(elements, solver, range.start, body_readings));
        if let Some(pressures) = &pressures {
            // The surface most of the film faces (None: a wall), for the elements facing nothing.
            let mut weights: Vec<(Option<usize>, f64)> = Vec::new();
            for (w, other) in in_film.iter().flatten() {
                match weights.iter_mut().find(|(o, _)| o == other) {
                    Some(entry) => entry.1 += w,
                    None => weights.push((*other, *w)),
                }
            }
            let principal = weights.iter().max_by(|a, b| a.1.total_cmp(&b.1)).and_then(|(o, _)| *o);
            for (i, row) in rows.clone().enumerate() {
                let k = first + row;
                let read = elements.normal[k] * (lambda * pressures[i] * elements.size[k]);
                let correction = (read - rates[row]) * blend;
                rates[row] += correction;
                if let Some(facing) = gaps[row].map_or(principal, |(_, other)| other) {
                    reactions.push(Reaction { body: facing, force: correction, point: elements.position[k] });
                }
            }
        }
        if read_torque {
            // An element in a film is wet to its film weight, at the film pressure.
            let wet_pressures = body_readings.iter().zip(in_film).enumerate().map(|(i, (reading, film))| {
                let wetness = reading.map_or(0.0, |r| r.wetness());
                match &pressures {
                    Some(p) => (p[i], wetness.max(film.map_or(0.0, |(w, _)| w))),
                    None => (reading.map_or(0.0, |r| r.pressure), wetness),
                }
            });
            let com = coupling.bodies.bodies[body].state.com;
            torques[body] = Some(pressure_torque(elements, range.clone(), &com, lambda, wet_pressures));
        }
    }
    let mut loads = coupling.hydraulic_loads(elements, &rates);
    for (load, torque) in loads.iter_mut().zip(torques) {
        if let Some(torque) = torque {
            load.torque = torque;
        }
    }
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
