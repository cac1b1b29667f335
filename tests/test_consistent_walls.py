"""Consistent (semi-analytical) walls, issue 3: loads on fixed bodies, impermeability in
violent flows and at a thin two-sided plate.

References: Archimedes (the hydrostatic force on a fixed body is ρ0 g V upwards, V its
submerged volume); a wall must not let fluid through (the kinematic condition u·n = u_wall·n
that the partial Riemann problem imposes)."""

import numpy as np
import pytest
from conftest import G, outside_box

import floe
from floe.scene import _distance_to_polygon, _points_in_polygon


def tank_with_body(polygon, depth=1.0, n_depth=40):
    """A 1 m wide tank of still water with a fixed polygonal body (fluid outside it)."""
    dx = depth / n_depth
    scene = floe.Scene(2, dx)
    scene.add_box_walls([0.0, 0.0], [1.0, 1.3 * depth])
    scene.add_polyline_wall(polygon, closed=True, flip=True, name="body")
    xs = np.arange(0.5 * dx, 1.0, dx)
    zs = np.arange(0.5 * dx, depth, dx)
    grid = np.stack(np.meshgrid(xs, zs, indexing="ij"), axis=-1).reshape(-1, 2)
    keep = ~_points_in_polygon(grid, polygon) & (_distance_to_polygon(grid, polygon) >= 0.5 * dx - 1e-12)
    scene.add_fluid(grid[keep])
    return scene.build()


@pytest.mark.parametrize(
    "centre_z, half, submerged_fraction",
    [(0.5, 0.15, 1.0),   # a fully submerged square
     (1.0, 0.15, 0.5)],  # a square held fixed with its centre on the free surface
)
def test_force_on_a_fixed_box_is_the_buoyancy(centre_z, half, submerged_fraction):
    """Time-averaged over the second half of 1 s: vertical force = ρ0 g V within 0.5%,
    horizontal force and moment about the centre negligible."""
    centre = np.array([0.5, centre_z])
    box = centre + half * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    sim = tank_with_body(box)
    volume = (2 * half) ** 2 * submerged_fraction
    buoyancy = 1000.0 * G * volume
    samples = []

    def record(s):
        forces, moments = s.wall_loads(centre)
        samples.append((s.time, *forces[1], moments[1, 0]))

    sim.run(1.0, output_interval=0.02, callback=record)
    r = np.array(samples)
    late = r[:, 0] > 0.5
    fz = r[late, 2].mean() / buoyancy
    print(f"box at z = {centre_z}: Fz / (ρ g V) = {fz:.4f}")
    assert abs(fz - 1.0) < 0.005
    assert abs(r[late, 1].mean()) < 1e-6 * buoyancy
    assert abs(r[late, 3].mean()) < 1e-6 * buoyancy * half


def test_jet_at_10_m_per_s_does_not_cross_a_wall():
    """A block of water thrown head-on at a wall at 10 m/s (no gravity, c0 = 150 m/s) splashes
    along it; no particle may pass the wall at any output."""
    dx = 0.01
    scene = floe.Scene(2, dx, c0=150.0, gravity=[0.0, 0.0])
    scene.add_box_walls([0.0, 0.0], [1.0, 1.0])
    axis_x = np.arange(0.6, 0.8, dx) + 0.5 * dx
    axis_z = np.arange(0.45, 0.55, dx) + 0.5 * dx
    block = np.stack(np.meshgrid(axis_x, axis_z, indexing="ij"), axis=-1).reshape(-1, 2)
    velocity = np.tile([10.0, 0.0], (len(block), 1))
    scene.add_fluid(block, velocities=velocity)
    sim = scene.build()
    worst = [0.0]

    def check(s):
        worst[0] = max(worst[0], outside_box(s.positions, np.array([1.0, 1.0])))

    sim.run(0.06, output_interval=0.0005, callback=check)
    x = sim.positions
    assert worst[0] == 0.0
    # The jet did hit the wall and spread along it.
    assert x[:, 0].max() > 1.0 - dx and np.ptp(x[x[:, 0] > 0.9, 1]) > 0.2


def test_thin_two_sided_plate_is_impermeable():
    """A single sheet of two-sided elements (a vertical plate from z = 0.2 to 1.1 at x = 1)
    separates water 0.6 m deep from water 0.3 m deep; the water flows under the plate but no
    particle may cross the sheet itself. Crossings are tracked particle by particle."""
    dx = 0.02
    scene = floe.Scene(2, dx)
    scene.add_box_walls([0.0, 0.0], [2.0, 1.2])
    plate = np.array([[1.0, 0.2], [1.0, 1.1]])
    scene.add_polyline_wall(plate, two_sided=True, name="plate")
    scene.fill_box([0.0, 0.0], [1.0, 0.6])
    scene.fill_box([1.0, 0.0], [2.0, 0.3])
    sim = scene.build()
    previous = dict(zip(sim.ids.tolist(), sim.positions.tolist(), strict=True))
    crossings = 0
    moved = 0.0
    for _ in range(60):
        sim.run(sim.time + 0.01)
        for i, (x, z) in zip(sim.ids.tolist(), sim.positions.tolist(), strict=True):
            x0, z0 = previous[i]
            if (x0 - 1.0) * (x - 1.0) < 0 and min(z, z0) > 0.2:
                crossings += 1
            moved = max(moved, abs(x - x0))
            previous[i] = (x, z)
    forces, _ = sim.wall_loads()
    assert crossings == 0
    assert moved > 0.0
    # The deeper side pushes the plate towards the shallow side (+x).
    assert forces[1, 0] > 0.0


@pytest.mark.parametrize("cfl", [0.8, 1.0])
def test_dam_break_impermeable_at_large_cfl(cfl):
    """The 2D dam break of test_dam_break at K = 0.8 and 1.0: no particle through a wall."""
    from test_dam_break import dam_break

    sim, m0, outside, height = dam_break(2, 2, cfl, 20)
    assert outside == 0.0
    assert abs(sim.total_mass() - m0) / m0 < 1e-12
