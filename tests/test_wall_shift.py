"""Near-wall shifting (`Scene(wall_shift=α)`, an ALE transport velocity that carries a particle
left with a hole between it and a wall towards the wall; issue 5, a body entering the water
leaves such holes under it). It must leave still water next to walls exactly as it is (zero on
the lattice: the water the tests of the consistent walls check is untouched) and close a hole
next to a wall faster than the scheme does without it; hole filling (`Scene(wall_fill=F)`,
which carries the particle's neighbours into the hole) closes it further.

Reference: on the regular lattice next to a flat wall every particle's kernel sum matches the
walls' fluid fraction γ (shortfall −0.05 to 0), so the gates of the shift and of the filling are
closed there and the run must be bit-for-bit that without either."""

import numpy as np
import pytest

import floe

DEPTH, N = 0.5, 20
DX = DEPTH / N
#: The first-row particle left out in the hole tests (middle of the floor).
HOLE = np.array([10.5 * DX, 0.5 * DX])


#: Hole-filling coefficient F the README measures (off by default).
FILL = 0.15


def tank(shift, dim=2, hole=False, n=N, fill=0.0):
    """A tank of still water on the lattice (no relaxation), `hole`: without the first-row
    particle at :data:`HOLE`; `shift` and `fill` are the coefficients α and F."""
    dx = DEPTH / n
    scene = floe.Scene(dim, dx, wall_shift=shift, wall_fill=fill, threads=1)
    scene.add_box_walls([0.0] * dim, [DEPTH] * (dim - 1) + [1.3 * DEPTH])
    axis = np.arange(0.5 * dx, DEPTH, dx)
    grid = np.stack(np.meshgrid(*[axis] * dim, indexing="ij"), axis=-1).reshape(-1, dim)
    if hole:
        grid = grid[np.linalg.norm(grid - HOLE, axis=1) > 1e-9]
    scene.add_fluid(grid)
    return scene.build()


def positions_after(sim, duration):
    sim.run(duration)
    return sim.positions[np.argsort(sim.ids)]


@pytest.mark.parametrize(("dim", "n", "duration"), [(2, N, 0.3), (3, 8, 0.1)])
def test_still_water_is_left_exactly_as_it_is(dim, n, duration):
    """2D H/20 for 0.3 s and 3D H/8 for 0.1 s from the lattice: every particle where it is
    without shifting and filling, to round-off."""
    shifted = positions_after(tank(0.1, dim, n=n, fill=FILL), duration)
    plain = positions_after(tank(0.0, dim, n=n), duration)
    assert np.abs(shifted - plain).max() < 1e-12


def shortfall_at_hole(sim):
    """Largest `γ − kernel fraction` of the particles within 2 Δx of the hole."""
    x = sim.positions
    state = sim.near_wall_state()
    near = np.linalg.norm(x - HOLE, axis=1) < 2.0 * DX
    return (state["fluid_fraction"] - state["kernel_fraction"])[near].max()


def test_a_hole_at_the_floor_is_closed_faster():
    """A first-row particle left out of a 2D H/20 tank (shortfall 0.11 round it at the start):
    after 0.3 s the largest kernel-sum shortfall round the hole is at least 15% smaller with
    the default shifting (α = 0.1, no filling) than without. Measured 0.050 against 0.073 (the
    scheme closes it too, more slowly)."""
    shifted, plain = tank(0.1, hole=True), tank(0.0, hole=True)
    shifted.run(0.3)
    plain.run(0.3)
    gap_shifted, gap_plain = shortfall_at_hole(shifted), shortfall_at_hole(plain)
    print(f"hole: shortfall {gap_shifted:.3f} shifted, {gap_plain:.3f} plain")
    assert gap_shifted < 0.85 * gap_plain


def test_filling_closes_a_hole_the_shift_towards_the_wall_leaves():
    """The same hole with the shift towards the wall alone (F = 0) and with hole filling: the
    neighbours moving in close it further in 0.3 s (at least 15% smaller shortfall). Measured
    0.037 against 0.050."""
    filled, alone = tank(0.1, hole=True, fill=FILL), tank(0.1, hole=True)
    filled.run(0.3)
    alone.run(0.3)
    gap_filled, gap_alone = shortfall_at_hole(filled), shortfall_at_hole(alone)
    print(f"hole: shortfall {gap_filled:.3f} filled, {gap_alone:.3f} shift alone")
    assert gap_filled < 0.85 * gap_alone
