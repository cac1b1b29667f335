"""Falling solids of three densities (thesis §6.3.2, issue 5): a 0.1 m square dropped into a
0.5 m deep, 0.5 m wide column of water, periodic along x, free in x, z and rotation, at
Δx = 0.01 m for 3 s (4 s for the floating and the sinking one, see :data:`DURATION`);
the rest state is judged
on the mean over the last 0.5 s.

References: Archimedes' principle (a floating square displaces its own mass) and the
righting-moment analysis in :mod:`floe.falling` (at 500 kg/m³ the upright square has GM =
−a/12 < 0 and the corner-down one GM = a√2/6 > 0, so it floats at 45°)."""

import functools

import pytest

from floe import falling

pytestmark = pytest.mark.slow


#: Run length per density [s]. The 2000 kg/m³ square reaches the floor at about 1.7 s and may
#: tip over a corner before it settles on a face (2026-12-21: on the floor from 2.0 s; before
#: the renormalised force was limited to well-conditioned particles it bounced 11 cm off a
#: squeezed layer of particles at 1.8 s and settled only by 3.3 s): 4 s leave the last 0.5 s at
#: rest with a margin. The 500 kg/m³ square, released at 10°, overshoots to 51° by 1 s and is
#: within 1° of 45° from 2.5 s on (2026-12-25, with the torque of the pressures read at its
#: elements, `Scene(body_torque="pressure")`; with its element loads' torque it crept towards
#: 45° ever more slowly, 39.7° at 3 s and 42.6° at 6 s): 4 s.
DURATION = {500.0: 4.0, 1000.0: 3.0, 2000.0: 4.0}


@functools.cache
def rest(density):
    """The rest state of the square of `density` (each case runs once per worker; the tests of
    one density share an `xdist_group`, so that the README's `--dist loadgroup` runs it once)."""
    result = falling.run(density, dx=0.01, duration=DURATION[density])
    state = falling.rest_state(result)
    print(f"\n{density:g} kg/m³: {state} ({result['particles']} particles, {result['steps']} steps, "
          f"{result['wall']:.0f} s)")
    return state


@pytest.mark.xdist_group("falling-500")
def test_light_square_floats_corner_down():
    """500 kg/m³: the rest angle is 45° within 3° (the analysis in floe.falling), and it floats
    (part of it above, part below the surface). Measured 45.7° over 3.5–4 s and 45.2° over
    5.5–6 s (2026-12-25)."""
    state = rest(500.0)
    assert abs(state["angle"] - 45.0) < 3.0
    assert 0.0 < state["submerged"] < 1.0


# A dropped square floats higher than Archimedes says: at Δx = a/10 the 500 kg/m³ one keeps
# 0.46 of its area under water (0.39 before near-wall shifting, `Scene(wall_shift=...)`),
# while a square placed at rest half submerged keeps 0.49-0.52 for 6 s and a fixed one reads
# ρgV within 0.5%. It is the entry, however gentle, with every wall treatment: the first row of
# particles next to the square is left sparse (kernel fraction 0.12-0.19 short of γ, so taken
# for free surface) and carries more head than the water beside it (benchmarks/
# falling_entry.py; README, "Not yet right"). Near-wall shifting closes part of that hole
# (it took the 1000 kg/m³ square from 12% out of the water to 5%). Hole filling
# (`Scene(wall_fill=0.15)`, off by default) gave 0.491-0.497, but with the element loads'
# torque this square then stopped short of 45°; with the pressure-read torque one 6 s run with
# filling gave 44.9° and 0.484 (README).
# Open in issue 5; this check is expected to fail until that is fixed.
FLOATS_HIGH = "a dropped square floats high (issue 5): 0.46 of a 500 kg/m³ square submerged"


@pytest.mark.xfail(strict=True, reason=FLOATS_HIGH)
@pytest.mark.xdist_group("falling-500")
def test_light_square_floats_half_submerged():
    """500 kg/m³: half its area under the surface within 2% (Archimedes)."""
    assert abs(rest(500.0)["submerged"] / 0.5 - 1.0) < 0.02


@pytest.mark.xdist_group("falling-1000")
def test_neutral_square_stays_off_the_floor():
    """1000 kg/m³: it does not sink to the floor (lowest corner above Δx/2)."""
    assert rest(1000.0)["lowest"] > 0.005


@pytest.mark.xdist_group("falling-1000")
def test_neutral_square_stays_submerged():
    """1000 kg/m³: at most 10% of its area above the surface (suspended, not floating).
    Measured 0.946 submerged over the last 0.5 s (2026-12-24; 0.88 before near-wall shifting)."""
    assert rest(1000.0)["submerged"] > 0.9


def test_heavy_square_rests_on_the_floor():
    """2000 kg/m³: on the floor over the last 0.5 s (mean height of its lowest corner within 1%
    of its size of the floor) with no corner more than 1% of its size into it. (Where it lands
    is chaotic: it may still roll over a corner at 3 s, so no drift bound.)"""
    state = rest(2000.0)
    assert abs(state["lowest"]) < 0.01 * falling.SIZE
    assert state["penetration"] < 0.01 * falling.SIZE
