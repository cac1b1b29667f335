"""Granular collapses of the thesis §6.2 (Robb 2012, tables 6.3–6.6), as ready-made scenes.

A column of soft grains (linear spring–dashpots with Coulomb friction, METHOD-NOTES §10) is
released from rest onto a floor and forms a pile. Once at rest the floor carries the bulk weight
of the grains; the run-out r∞ and the height h∞ of the deposit are compared with table 6.4.
Grains here have no rolling resistance, so some discs roll away from the deposit for ever
(METHOD-NOTES §10): r∞ is the distance from the axis within which 95% of the grains lie, and the
"at rest" floor force is a time average.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from floe.bodies import BodyScene, BodySimulation

#: Table 6.4 of the thesis: φ [°] → (r∞ [m], h∞ [m]) of the 2D collapse (a = 2, r0 = 1.25 m).
THESIS_TABLE_6_4 = {40.0: (2.9, 1.1), 30.0: (3.4, 1.0), 20.0: (4.3, 0.94)}


def _lattice(counts, pitch, radius, jitter, seed):
    """Centres of a column of grains on a square (cubic) lattice, centred on x = 0 (and y = 0),
    resting on z = 0, each moved by up to ``jitter·pitch`` (upwards only along z)."""
    rng = np.random.default_rng(seed)
    axes = []
    for k, n in enumerate(counts):
        if k == len(counts) - 1:
            axes.append(radius + pitch * np.arange(n))
        else:
            axes.append(pitch * (np.arange(n) - 0.5 * (n - 1)))
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(counts))
    wiggle = rng.uniform(-1.0, 1.0, grid.shape)
    wiggle[:, -1] = 0.5 * (wiggle[:, -1] + 1.0)
    return grid + jitter * pitch * wiggle


def stiffness_for_overlap(mass: float, impact_speed: float, overlap: float) -> float:
    """Normal stiffness k_n [N/m] that keeps the overlap of a grain of (effective) ``mass`` hitting
    at ``impact_speed`` under ``overlap``: an undamped linear spring stops it within
    δ = v √(m/k_n) (energy: ½ m v² = ½ k_n δ²), so k_n = m v² / δ²; the dashpot only shortens it.
    The usual DEM rule for choosing k_n; Δt ∝ 1/√k_n follows (4.45)."""
    for name, value in (("mass", mass), ("impact_speed", impact_speed), ("overlap", overlap)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return mass * impact_speed**2 / overlap**2


def column_scene(dim: int, counts, radius: float, pitch: float, density: float, friction_angle: float,
                 restitution: float = 0.8, stiffness: float = 1e5, jitter: float = 0.05,
                 threads: int = 0, seed: int = 1, periodic: bool = False) -> BodyScene:
    """A column of ``counts`` soft balls (discs in 2D) of ``radius`` and ``density`` on a lattice of
    ``pitch``, on a floor at height 0 (body 0); μ_f = tan(friction_angle°). ``periodic=True``
    makes the horizontal axes periodic over exactly the lattice's width (``counts[k]·pitch``,
    centred on 0), so that the column is one cell of an endless layer."""
    spans = {k: (-0.5 * n * pitch, 0.5 * n * pitch) for k, n in enumerate(counts[:-1])} if periodic else None
    scene = BodyScene(dim, threads=threads, periodic=spans)
    scene.add_material(restitution=restitution, friction=math.tan(math.radians(friction_angle)),
                       stiffness=stiffness, model="soft")
    up = np.zeros(dim)
    up[-1] = 1.0
    scene.add_half_space(np.zeros(dim), up)
    for centre in _lattice(counts, pitch, radius, jitter, seed):
        scene.add_ball(radius, centre, density=density)
    return scene


def collapse_2d(friction_angle: float, threads: int = 0) -> BodyScene:
    """Table 6.3: 1024 discs, R = 0.03 m, ρ = 1000 kg/m³ (2.83 kg/m each), k_n = 1e5 N/m, ε = 0.8,
    in a column 2.5 m wide and 2.5 m high (32 × 32 lattice of pitch 2.5/32 m)."""
    return column_scene(2, (32, 32), 0.03, 2.5 / 32, 1000.0, friction_angle, threads=threads)


def collapse_3d(friction_angle: float = 40.0, threads: int = 0, stiffness: float = 1e5) -> BodyScene:
    """Table 6.5: 1000 spheres, R = 0.02 m, 0.0335 kg each (ρ = 1000 kg/m³), k_n = 1e5 N/m, ε = 0.8,
    in a cubic column 0.6 m wide and high (r0 = 0.3 m, h0 = 0.6 m; 10³ lattice of pitch 0.06 m).
    ``stiffness`` overrides k_n (see :func:`stiffness_for_overlap`)."""
    return column_scene(3, (10, 10, 10), 0.02, 0.06, 1000.0, friction_angle, stiffness=stiffness,
                        threads=threads)


@dataclass
class CollapseResult:
    """What a collapse measured."""

    #: Mean floor force over the averaging window [N] (per metre in 2D).
    floor_force: np.ndarray
    #: Bulk weight of the grains [N].
    weight: float
    #: Run-out: the distance from the axis within which 95% of the grains lie, plus a radius [m]
    #: (the front of the deposit; the few discs that roll away on their own do not count).
    run_out: float
    #: Farthest reach of the largest cluster of grains in contact [m].
    cluster_reach: float
    #: Height of the deposit within one pitch of the axis [m].
    height: float
    #: Largest overlap of any contact during the run over the smaller body's size.
    peak_overlap: float
    #: Wall time of the run [s].
    wall_time: float
    #: Grain-steps per wall second.
    grain_steps_per_second: float


def largest_cluster(n: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Indices of the largest set of bodies among ``0..n`` linked by the contacts ``(a, b)``."""
    parent = np.arange(n)

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in zip(a.tolist(), b.tolist(), strict=True):
        if i < n and j < n:
            ri, rj = root(i), root(j)
            if ri != rj:
                parent[ri] = rj
    roots = np.array([root(i) for i in range(n)])
    values, counts = np.unique(roots, return_counts=True)
    return np.flatnonzero(roots == values[np.argmax(counts)])


def run_collapse(sim: BodySimulation, radius: float, duration: float = 6.0,
                 average: float = 1.0) -> CollapseResult:
    """Runs a column scene of grains of ``radius`` (floor = body 0, grains after it) for
    ``duration`` seconds and measures the floor force averaged over the last ``average`` seconds,
    the run-out and the height of the deposit within two radii of the axis."""
    start = time.perf_counter()
    sim.advance(duration - average)
    impulse0, t0 = sim.contact_impulses[0].copy(), sim.time
    sim.advance(duration)
    wall = time.perf_counter() - start
    force = (sim.contact_impulses[0] - impulse0) / (sim.time - t0)
    grains = np.arange(1, sim.n_bodies)
    weight = float(sim.masses[grains].sum() * 9.81)
    contacts = sim.contacts
    # Bodies renumbered so that grain g is g − 1.
    cluster = largest_cluster(len(grains), contacts["a"] - 1, contacts["b"] - 1) + 1
    pos = sim.positions
    horizontal = np.linalg.norm(pos[:, :-1], axis=1)
    cluster_reach = float(horizontal[cluster].max() + radius)
    run_out = float(np.percentile(horizontal[grains], 95) + radius)
    near_axis = grains[horizontal[grains] < 2 * radius]
    height = float(pos[near_axis, -1].max() + radius) if len(near_axis) else 0.0
    return CollapseResult(force, weight, run_out, cluster_reach, height, float(sim.peak_overlap), wall,
                          len(grains) * sim.steps / wall)


def disc_pile(threads: int = 0, seed: int = 3, stiffness: float = 1e5) -> BodyScene:
    """Table 6.6: 54 dilated circular discs (outer radius 0.125 m, thickness 0.05 m, so a core of
    radius 0.1 m dilated by 0.025 m; 2.06 kg each), k_n = 1e5 N/m, ε = 0.5, φ = 20°, as a
    staggered 3 × 3 × 6 array 1 m high in a 1 m × 1 m box with walls. Each disc lies flat, tilted
    by up to 0.3 rad at random, alternate layers shifted by 3 cm. Body 0 is the floor, 1–4 the
    walls. ``stiffness`` overrides k_n (see :func:`stiffness_for_overlap`)."""
    rng = np.random.default_rng(seed)
    scene = BodyScene(3, threads=threads)
    scene.add_material(restitution=0.5, friction=math.tan(math.radians(20.0)), stiffness=stiffness,
                       model="soft")
    scene.add_half_space([0, 0, 0], [0, 0, 1])
    for axis in range(2):
        for side in (-1.0, 1.0):
            point, normal = np.zeros(3), np.zeros(3)
            point[axis] = 0.5 * side
            normal[axis] = -side
            scene.add_half_space(point, normal)
    for layer in range(6):
        shift = 0.03 if layer % 2 else -0.03
        for i in range(3):
            for j in range(3):
                at = [(i - 1) / 3 + shift, (j - 1) / 3 + shift, 0.09 + layer / 6]
                scene.add_dilated_disc(0.1, 0.025, at, mass=2.06, rotation=rng.uniform(-0.3, 0.3, 3))
    return scene
