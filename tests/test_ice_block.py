"""An ice block floating at rest in still water (issue 5): a 917 kg/m³ block of thickness
t = 0.2 m, aspect ratios (width / thickness) 1:1 and 4:1 (a rectangle in 2D, a square slab in
3D), placed at its Archimedes draft in a walled tank with 0.4 m of water and 0.4 m (2D) or
0.2 m (3D) of it on either side, relaxed for 1 s with the block free
(``Simulation.relax(free_bodies=True)``: it settles where the scheme's hydraulic force balances
its weight), then run free. Reference: Archimedes, draft / t = ρ_ice / ρ_water = 0.917; the
issue's bounds: within 1% at two resolutions (t/8 and t/16 in 2D), and no drift above 1% of its
size per second (measured here against the thickness, the smaller size)."""

import functools
import math

import numpy as np
import pytest

import floe

THICKNESS, DENSITY, DEPTH = 0.2, 917.0, 0.4
#: Water on either side of the block [m] per dimension.
MARGIN = {2: 0.4, 3: 0.2}


def ice_scene(aspect: float, per_thickness: int, lift: float = 0.0, dim: int = 2):
    """The tank, its water and the block centred at its draft (raised by ``lift`` m). Returns
    the simulation, the block's index, the tank's plan area and the block's (m or m²)."""
    width, dx = aspect * THICKNESS, THICKNESS / per_thickness
    tank = width + 2.0 * MARGIN[dim]
    plan = [tank] * (dim - 1)
    scene = floe.Scene(dim, dx, threads=2)
    scene.add_box_walls([0.0] * dim, plan + [1.3 * DEPTH])
    scene.fill_box([0.0] * dim, plan + [DEPTH])
    centre = DEPTH - 0.917 * THICKNESS + 0.5 * THICKNESS + lift
    block = scene.add_box([0.5 * width] * (dim - 1) + [0.5 * THICKNESS],
                          [0.5 * tank] * (dim - 1) + [centre], density=DENSITY)
    return scene.build(), block, tank ** (dim - 1), width ** (dim - 1)


def draft(sim, block, tank, width):
    """Draft from the water volume: tank · level = Σω + width · draft, level = bottom + draft
    (tank and width are plan areas in 3D)."""
    bottom = sim.bodies["com"][block][-1] - 0.5 * THICKNESS
    return (float(sim.weights.sum()) - tank * bottom) / (tank - width)


def tilt(sim, block):
    """The block's rotation angle [rad]: |θ| in 2D, 2 asin |q_xyz| in 3D."""
    rotation = np.atleast_1d(sim.bodies["rotation"][block])
    if rotation.size == 1:
        return abs(float(rotation[0]))
    return 2.0 * math.asin(min(1.0, float(np.linalg.norm(rotation[1:]))))


def test_relax_with_free_bodies_lets_a_block_settle_and_leaves_it_at_rest():
    """Blocks (t/8) placed 2 cm above and 2 cm below their draft: held by default they stay where
    they are; with ``free_bodies`` both move towards their draft within 1 s (measured: −10.3 and
    +8.8 mm) and are left at rest, the clock back at 0."""
    for lift in (0.02, -0.02):
        sim, block, _, _ = ice_scene(1.0, 8, lift=lift)
        z0 = sim.bodies["com"][block][1]
        sim.relax(0.05, tau=0.1)
        assert sim.bodies["com"][block][1] == z0
        sim.relax(1.0, tau=0.1, free_bodies=True)
        bodies = sim.bodies
        assert (z0 - bodies["com"][block][1]) * math.copysign(1.0, lift) > 0.005
        assert np.all(bodies["velocity"] == 0.0) and np.all(bodies["angular_velocity"] == 0.0)
        assert sim.time == 0.0


def test_relax_with_free_bodies_refuses_a_prescribed_motion():
    """A body moving at a prescribed velocity would run on while the clock is set back."""
    scene = floe.Scene(2, 0.05)
    scene.add_box_walls([0.0, 0.0], [1.0, 0.6])
    scene.fill_box([0.0, 0.0], [1.0, 0.4])
    scene.add_ball(0.05, [0.5, 0.2], motion="kinematic", velocity=[0.1, 0.0])
    sim = scene.build()
    with pytest.raises(ValueError, match=r"free_bodies = True needs every body free or fixed"):
        sim.relax(0.1, free_bodies=True)
    sim.relax(0.05)
    assert sim.time == 0.0


def floats_at_rest(aspect, per_thickness, duration, dim=2):
    """Relaxes the block free for 1 s, runs it for ``duration`` and returns the mean draft / t
    over the second half, the drift (distance moved / duration / t, per second) and the largest
    tilt."""
    sim, block, tank, width = ice_scene(aspect, per_thickness, dim=dim)
    sim.relax(1.0, tau=0.1, free_bodies=True)
    start = sim.bodies["com"][block].copy()
    drafts, tilts = [], []

    def record(s):
        drafts.append((s.time, draft(s, block, tank, width)))
        tilts.append(tilt(s, block))

    sim.run(duration, output_interval=0.05, callback=record)
    times, values = np.array(drafts).T
    late = values[times > 0.5 * duration].mean() / THICKNESS
    drift = np.linalg.norm(sim.bodies["com"][block] - start) / duration / THICKNESS
    print(f"{dim}D aspect {aspect}, t/{per_thickness}: draft/t {late:.4f} "
          f"({(late / 0.917 - 1) * 100:+.2f}%), drift {drift * 100:.3f}%/s, "
          f"largest tilt {max(tilts):.4f} rad")
    return late, drift, max(tilts)


@functools.cache
def floats_at_rest_2d(aspect, per_thickness):
    """:func:`floats_at_rest` of the 2D block for 1.5 s, once per worker (the two tests of one
    case share an `xdist_group`, so that the README's `--dist loadgroup` runs it once)."""
    return floats_at_rest(aspect, per_thickness, 1.5)


def case_2d(aspect, per_thickness):
    """A 2D case in its own `xdist_group`."""
    return pytest.param(aspect, per_thickness,
                        marks=pytest.mark.xdist_group(f"ice-{aspect:g}-{per_thickness}"))


CASES_2D = [(1.0, 8), (1.0, 16), (4.0, 8), (4.0, 16)]


@pytest.mark.slow
@pytest.mark.parametrize(("aspect", "per_thickness"), [case_2d(*c) for c in CASES_2D])
def test_ice_block_floats_at_its_archimedes_draft_and_stays_still(aspect, per_thickness):
    """2D, run 1.5 s: the draft within 1% of 0.917 t and a drift under 1% of t per second.
    Measured (draft error, drift, largest tilt) since the cut-out keeps mirror pairs (2026-12-25;
    the row under the 1:1 block at t/8 keeps 6 of its 8 particles for 5 particles' worth of
    free volume, which puts it higher): 1:1 t/8 +0.86%, 0.049%/s, 0.0000 rad; t/16
    +0.06%, 0.011%/s, 0.0000 rad; 4:1 t/8 −0.48%, 0.030%/s, 0.0000 rad; t/16 +0.38%, 0.003%/s,
    0.0000 rad. Before (the same pressure-read torque, the kept particles spread without
    symmetry and counted to the nearest whole): 1:1 t/8 −0.57%, 0.37%/s, 0.020 rad; t/16
    +0.07%, 0.009%/s, 0.0002 rad; 4:1 t/8 −0.49%, 0.032%/s, 0.0006 rad; t/16 +0.38%,
    0.002%/s, 0.0000 rad. (Before the cut-out spread the kept particles of a cut row at all,
    1:1 tilted 0.09 rad and 4:1 sank to +2.3% at both resolutions.)"""
    late, drift, _ = floats_at_rest_2d(aspect, per_thickness)
    assert late == pytest.approx(0.917, rel=0.01)
    assert drift < 0.01


@pytest.mark.slow
@pytest.mark.parametrize(("aspect", "per_thickness"), [case_2d(*c) for c in CASES_2D])
def test_ice_block_stays_upright(aspect, per_thickness):
    """2D, run 1.5 s: the block's largest tilt stays under 1° (measured: under 0.00005 rad in
    every case). The 1:1 block at t/8 tilted 0.020 rad when its cut-out kept 5 of the 8
    particles of the lattice row its bottom cuts (each cell a third inside), which no choice
    can make mirror images of each other; held upright the pressures read under it then gave
    +0.044 N·m/m. It keeps 6 of them now, in mirror pairs."""
    _, _, largest_tilt = floats_at_rest_2d(aspect, per_thickness)
    assert largest_tilt < math.radians(1.0)


@pytest.mark.slow
@pytest.mark.heavy
@pytest.mark.parametrize(("aspect", "per_thickness"), [(1.0, 8), (1.0, 10), (4.0, 6), (4.0, 8)])
def test_3d_ice_block_floats_at_its_archimedes_draft_and_stays_still(aspect, per_thickness):
    """3D slab, run 1 s (`heavy`: 10–55 min each on this project's 2-core machine, left out
    unless `python -m pytest --heavy`; 1:1 t/8 and 4:1 t/6 passed in 17–19 min side by side,
    1:1 t/10 in 42 min and 4:1 t/8 in 55 min side by side, on 2026-12-22). Measured with the
    same scene, its relaxation in five 0.2 s parts (draft error, drift, largest tilt): 1:1 t/8
    −0.72%, 0.080%/s, 0.0057 rad (8.7k particles); 1:1 t/10 +0.23%, 0.076%/s, 0.0004 rad
    (17.1k); 4:1 t/6 −0.42%, 0.27%/s, 0.0048 rad (12.4k); 4:1 t/8 −0.61%, 0.056%/s, 0.0004 rad
    (29.3k). 1:1 at t/6 reads −1.11% (0.33%/s, 0.023 rad), and with only 0.1 m (3 Δx) of water
    beside it the block heaved ±4% through the relaxation, so the 1:1 slab's two resolutions
    are t/8 and t/10."""
    late, drift, largest_tilt = floats_at_rest(aspect, per_thickness, 1.0, dim=3)
    assert late == pytest.approx(0.917, rel=0.01)
    assert drift < 0.01
    assert largest_tilt < math.radians(1.0)
