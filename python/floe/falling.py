"""Falling solids of three densities, thesis §6.3.2 (after Lee et al. 2010), as a ready-made
scene: a 0.1 m square released from rest above a water column 0.5 m deep and 0.5 m wide,
periodic along x, with a floor; the square is free in x, z and rotation. Depending on its
density it floats, stays suspended or sinks to the floor.

Expected rest states (Archimedes, and a righting-moment analysis for the floating one):

* 500 kg/m³ floats with half its area submerged. Upright, its draft is a/2, so (side a)
  KB = a/4, BM = I/V = (a³/12)/(a²/2) = a/6 and KG = a/2: GM = a/4 + a/6 − a/2 = −a/12 < 0,
  unstable. Corner down (45°), the waterline is a diagonal (length a√2) and the submerged part
  the triangle below it: V = a²/2, I = (a√2)³/12, BM = a√2/3, KB = (2/3)(a/√2) = a√2/3 and
  KG = a/√2, so GM = a√2 (2/3 − 1/2) = a√2/6 > 0: it floats at 45° (as the thesis reports).
  The square is released tilted by :data:`TILT` so that the upright state, an equilibrium kept
  by symmetry alone, is left.
* 1000 kg/m³ stays suspended in the water (neither rests on the floor nor floats out).
* 2000 kg/m³ sinks and rests on the floor.

:func:`run` returns the time series of the centre, the angle and the submerged fraction (the
part of the square's area under the free surface, whose level follows from the water's volume:
``W·level = Σ ω + submerged area``, solved by bisection).
"""

from __future__ import annotations

import math
import time

import numpy as np

from floe.scene import Scene

WIDTH, DEPTH, SIZE = 0.5, 0.5, 0.1
DENSITIES = (500.0, 1000.0, 2000.0)
#: Gap between the square's lowest corner and the water at release [m].
DROP = 0.05
#: Tilt at release [rad].
TILT = math.radians(10.0)


def falling_scene(density: float, dx: float, threads: int = 0, drop: float = DROP, tilt: float = TILT,
                  **options) -> tuple[Scene, int]:
    """The periodic column, its floor (boundary elements for the water, a half-space for
    contacts) and the square; returns the scene and the square's body index. ``drop`` is the
    height of its lowest corner above the water [m] (negative: released that deep in it, the
    water cut out round it), ``tilt`` its angle [rad]; ``options`` (e.g. ``walls``,
    ``wall_shift``) go to :class:`floe.Scene`."""
    scene = Scene(2, dx, threads=threads, periodic={"x": (0.0, WIDTH)}, **options)
    scene.add_polyline_wall([[0.0, 0.0], [WIDTH, 0.0]], name="floor")
    scene.fill_box([0.0, 0.0], [WIDTH, DEPTH])
    material = scene.add_material(restitution=0.3, friction=0.5)
    scene.add_half_space([0.0, 0.0], [0.0, 1.0], material=material)
    half_height = 0.5 * SIZE * (abs(math.cos(tilt)) + abs(math.sin(tilt)))
    square = scene.add_box([0.5 * SIZE] * 2, [0.5 * WIDTH, DEPTH + drop + half_height],
                           density=density, material=material, rotation=tilt)
    return scene, square


def corners(centre, angle: float) -> np.ndarray:
    """The square's corners (counter-clockwise) at `centre` turned by `angle`."""
    c, s = math.cos(angle), math.sin(angle)
    local = 0.5 * SIZE * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    return np.asarray(centre) + local @ np.array([[c, s], [-s, c]])


def clip_below(polygon: np.ndarray, level: float) -> np.ndarray:
    """The part of the convex `polygon` ((n, 2), counter-clockwise) below the height `level`."""
    kept = []
    for p, q in zip(polygon, np.roll(polygon, -1, axis=0), strict=True):
        if p[1] <= level:
            kept.append(p)
        if (p[1] <= level) != (q[1] <= level):
            kept.append(p + (level - p[1]) / (q[1] - p[1]) * (q - p))
    return np.array(kept).reshape(-1, 2)


def area_below(polygon: np.ndarray, level: float) -> float:
    """Area of the convex `polygon` below the height `level` (clipped, shoelace formula)."""
    kept = clip_below(polygon, level)
    if len(kept) < 3:
        return 0.0
    x, z = kept.T
    return 0.5 * abs(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))


def submerged_fraction(water_volume: float, centre, angle: float) -> tuple[float, float]:
    """(fraction of the square's area under the surface, surface level) for `water_volume`
    (per metre of span) in the column: the level solves ``W·level = water + area below``."""
    polygon = corners(centre, angle)
    low, high = 0.0, 2.0 * DEPTH + SIZE
    for _ in range(60):
        mid = 0.5 * (low + high)
        if water_volume + area_below(polygon, mid) > WIDTH * mid:
            low = mid
        else:
            high = mid
    return area_below(polygon, low) / SIZE**2, low


def run(density: float, dx: float = 0.01, duration: float = 3.0, interval: float = 0.01,
        threads: int = 0, at_end=None, **release) -> dict:
    """Runs the case; returns arrays ``times``, ``centres`` (n, 2), ``angles`` [rad],
    ``submerged`` (fraction), ``levels`` [m], ``lowest`` (lowest corner height [m]) and the
    particle count, steps and wall time. ``release`` (``drop``, ``tilt`` and Scene
    options such as ``walls``, ``wall_shift``) goes to
    :func:`falling_scene`; ``at_end(simulation, square)``, when given, is called after the run."""
    scene, square = falling_scene(density, dx, threads, **release)
    sim = scene.build()
    rows = []

    def record(s):
        state = s.bodies
        centre, angle = state["com"][square], float(state["rotation"][square])
        fraction, level = submerged_fraction(float(s.weights.sum()), centre, angle)
        rows.append((s.time, *centre, angle, fraction, level, corners(centre, angle)[:, 1].min()))

    start = time.perf_counter()
    record(sim)
    sim.run(duration, output_interval=interval, callback=record)
    wall = time.perf_counter() - start
    if at_end is not None:
        at_end(sim, square)
    r = np.array(rows)
    return dict(times=r[:, 0], centres=r[:, 1:3], angles=r[:, 3], submerged=r[:, 4], levels=r[:, 5],
                lowest=r[:, 6], particles=sim.n_particles, steps=sim.step_count, wall=wall)


def rest_state(result: dict, window: float = 0.5) -> dict:
    """Means over the last `window` seconds: submerged fraction, angle (degrees, folded into
    [0°, 90°) by the square's symmetry), lowest corner height; the deepest penetration of a
    corner below the floor (z = 0) and the drift of the centre [m/s] over the window."""
    late = result["times"] >= result["times"][-1] - window
    angle = np.degrees(result["angles"][late]) % 90.0
    centres = result["centres"][late]
    drift = np.linalg.norm(centres[-1] - centres[0]) / window
    return dict(submerged=result["submerged"][late].mean(), angle=angle.mean(),
                lowest=result["lowest"][late].mean(), penetration=max(0.0, -result["lowest"][late].min()),
                drift=drift)
