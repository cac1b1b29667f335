"""Wedge water entry of the thesis §6.3.1 (Zhao, Faltinsen & Aarsnes 1997), as a ready-made
scene: a wedge 0.5 m wide with a 30° deadrise angle, released with its apex just above calm
water at 6.15 m/s, falls into a tank 4 m wide and 2 m deep (c0 = 80 m/s), moving vertically
only, with the drop mass of the experiment's rig (241 kg for its 1 m long wedge, so 241 kg per
metre of span). :func:`run` records the vertical hydraulic force per metre of span step by step
(each step's Runge–Kutta weighted stage load, so its impulse plus gravity's is the wedge's
momentum change to round-off). ``examples/wedge_entry_2d.py`` writes it to CSV.
"""

from __future__ import annotations

import math
import time

import numpy as np

from floe.scene import Scene

WIDTH, DEADRISE, SPEED, MASS = 0.5, math.radians(30.0), 6.15, 241.0
TANK, DEPTH, C0, DURATION = 4.0, 2.0, 80.0, 0.025


def wedge_scene(dx: float, threads: int = 0) -> tuple[Scene, int]:
    """The tank, the water and the wedge (apex Δx/2 above the surface)."""
    height = 0.5 * WIDTH * math.tan(DEADRISE)
    scene = Scene(2, dx, c0=C0, threads=threads)
    scene.add_box_walls([0.0, 0.0], [TANK, DEPTH + 1.0])
    scene.fill_box([0.0, 0.0], [TANK, DEPTH])
    apex = DEPTH + 0.5 * dx
    outline = [[-0.5 * WIDTH, height], [0.5 * WIDTH, height], [0.0, 0.0]]
    wedge = scene.add_convex(outline, [0.5 * TANK, apex], mass=MASS, velocity=[0.0, -SPEED],
                             locks=dict(translation=[True, False], rotation=[True]))
    return scene, wedge


def run(dx: float) -> dict:
    """Runs to 0.025 s; returns the force history and the impulse balance."""
    scene, wedge = wedge_scene(dx)
    sim = scene.build()
    v0 = sim.bodies["velocity"][wedge, 1]
    times, forces, impulse = [0.0], [0.0], 0.0
    start = time.perf_counter()
    while sim.time < DURATION * (1.0 - 1e-12):
        sim.steps(1, max_dt=DURATION - sim.time)
        force = sim.body_step_loads()[0][wedge, 1]
        impulse += force * sim.last_dt
        times.append(sim.time)
        forces.append(force)
    wall = time.perf_counter() - start
    gravity = -9.81 * MASS * sim.time
    change = MASS * (sim.bodies["velocity"][wedge, 1] - v0)
    return dict(times=np.array(times), forces=np.array(forces), impulse=impulse, gravity=gravity,
                change=change, particles=sim.n_particles, steps=sim.step_count, wall=wall)
