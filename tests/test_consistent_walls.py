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


def late_body_load(sim, centre, duration=1.0):
    """Runs to `duration` and returns the horizontal and vertical force on wall 1 (the body)
    and its moment about `centre`, averaged over the second half of the run."""
    samples = []

    def record(s):
        forces, moments = s.wall_loads(centre)
        samples.append((s.time, *forces[1], moments[1, 0]))

    sim.run(duration, output_interval=0.02, callback=record)
    r = np.array(samples)
    late = r[:, 0] > 0.5 * duration
    return r[late, 1].mean(), r[late, 2].mean(), r[late, 3].mean()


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
    fx, fz, moment = late_body_load(sim, centre)
    print(f"box at z = {centre_z}: Fz / (ρ g V) = {fz / buoyancy:.4f}")
    assert abs(fz / buoyancy - 1.0) < 0.005
    assert abs(fx) < 1e-6 * buoyancy
    assert abs(moment) < 1e-6 * buoyancy * half


def test_force_on_a_fixed_disc_is_the_buoyancy():
    """A disc of radius 0.15 m (a polygon of elements at spacing ≈ Δx) held at mid-depth in a
    1 m tank at H/40: vertical force = ρ0 g V within 0.5% (V the polygon's area; measured
    0.9998), averaged over the second half of 1 s. The fluid is cut out so that the volume it
    leaves free equals the body's: lattice points outside the disc are kept (those within Δx/2
    of it pushed out to Δx/2), since the force follows that free volume (a plain Δx/2 clearance
    leaves 10% more free than the disc at H/40, and the force read 1.05)."""
    n_depth = 40
    dx = 1.0 / n_depth
    radius = 0.15
    centre = np.array([0.5, 0.5])
    m = int(round(2 * np.pi * radius / dx))
    theta = np.linspace(0.0, 2 * np.pi, m, endpoint=False)
    polygon = centre + radius * np.stack([np.cos(theta), np.sin(theta)], axis=1)
    volume = 0.5 * m * radius**2 * np.sin(2 * np.pi / m)
    scene = floe.Scene(2, dx)
    scene.add_box_walls([0.0, 0.0], [1.0, 1.3])
    scene.add_polyline_wall(polygon, closed=True, flip=True, name="body")
    axis = np.arange(0.5 * dx, 1.0, dx)
    grid = np.stack(np.meshgrid(axis, axis, indexing="ij"), axis=-1).reshape(-1, 2)
    points = grid[np.linalg.norm(grid - centre, axis=1) >= radius]
    r = np.linalg.norm(points - centre, axis=1)
    near = r < radius + 0.5 * dx
    points[near] = centre + (points[near] - centre) * ((radius + 0.5 * dx) / r[near])[:, None]
    scene.add_fluid(points)
    sim = scene.build()
    free = 1.0 - sim.n_particles * dx**2
    assert abs(free / volume - 1.0) < 0.01
    buoyancy = 1000.0 * G * volume
    fx, fz, _ = late_body_load(sim, centre)
    print(f"disc, H/{n_depth}: free volume / V = {free / volume:.4f}, Fz / (ρ g V) = {fz / buoyancy:.4f}")
    assert abs(fz / buoyancy - 1.0) < 0.005
    assert abs(fx) < 1e-3 * buoyancy


def tank_with_half_submerged_cube(n_depth):
    """A 0.5 m cube of still water (tank 0.5 × 0.5 × 0.65 m) with a fixed 0.25 m cube, a closed
    mesh wall, with its faces on lattice cell boundaries (`n_depth` a multiple of 4) and its
    centre on the free surface (so the fluid it displaces is exactly half its volume).
    Returns (simulation, centre, submerged volume). The fully submerged cube and sphere are
    bodies in test_bodies_in_fluid."""
    import pyvista as pv

    depth = 0.5
    dx = depth / n_depth
    side = 0.25
    assert n_depth % 4 == 0
    scene = floe.Scene(3, dx)
    scene.add_box_walls([0.0] * 3, [depth, depth, 1.3 * depth])
    axis = np.arange(0.5 * dx, depth, dx)
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    half = 0.5 * side
    centre = np.array([0.25, 0.25, depth])
    surface = pv.Cube(center=centre, x_length=side, y_length=side, z_length=side)
    scene.add_mesh_wall(surface, fluid="outside", name="body")
    scene.add_fluid(grid[np.abs(grid - centre).max(axis=1) >= half + 0.5 * dx - 1e-12])
    return scene.build(), centre, 0.5 * side**3


def late_body_load_3d(sim, centre, duration=0.6):
    """Force and moment about `centre` on wall 1 (the body), averaged over the second half of
    the run (0.6 s: 1 s changes the averages by 0.1%, e.g. the cube's 1.0024 to 1.0027)."""
    samples = []

    def record(s):
        forces, moments = s.wall_loads(centre)
        samples.append(np.r_[s.time, forces[1], moments[1]])

    sim.run(duration, output_interval=0.02, callback=record)
    r = np.array(samples)
    late = r[:, 0] > 0.5 * duration
    return r[late, 1:4].mean(axis=0), r[late, 4:7].mean(axis=0)


@pytest.mark.slow
def test_force_on_a_half_submerged_fixed_3d_box_is_the_buoyancy():
    """A 0.25 m cube (8 Δx at H/16, 4 Δx under water) held with its centre on the free
    surface, relaxed for 0.5 s (`Simulation.relax`, as the still tanks) and then averaged over
    the second half of 0.6 s: vertical force = ρ0 g V within 0.5% (measured 1.0017; H/20
    1.0031, `benchmarks/fixed_bodies.py --dim 3 --shapes half`), horizontal force and moment
    about the centre negligible (the scene is symmetric). H/24 gives 1.0034; without the
    relaxation 1.0031, 1.0050 and 1.0055 at H/16, H/20 and H/24. A cube of 6 Δx (3 Δx under
    water) read 1.0134 at H/16 without relaxation (the 2% this test allowed before)."""
    sim, centre, volume = tank_with_half_submerged_cube(16)
    sim.relax(0.5)
    buoyancy = 1000.0 * G * volume
    force, moment = late_body_load_3d(sim, centre)
    print(f"3D box (half), H/16: Fz / (ρ g V) = {force[2] / buoyancy:.4f}")
    assert abs(force[2] / buoyancy - 1.0) < 0.005
    assert np.abs(force[:2]).max() < 1e-4 * buoyancy
    assert np.abs(moment).max() < 1e-4 * buoyancy * 0.1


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


def test_near_wall_state_tells_wall_rows_from_free_surface_rows():
    """`near_wall_state` of a still 2D tank at H/20 as built (regular lattice): away from walls
    γ = 1; in the bottom row the particles' kernel fraction matches the walls' γ within 0.05
    (lattice values −0.05 to 0, rhs.rs) and the pressure force is renormalised; in the top row
    the kernel fraction falls short of γ (the free surface: +0.09 to +0.2 on the lattice) and the
    force is conservative. With the conservative walls γ = 1 and nothing is renormalised, and at
    first order with them the kernel fraction is not computed (NaN)."""
    from conftest import tank_scene

    scene, _ = tank_scene(2, 0.2, 20)
    sim = scene.build()
    dx, reach = 0.01, 2.6 * 0.01
    x, z = sim.positions.T
    state = sim.near_wall_state()
    gamma, kernel, weight = (state[k] for k in ("fluid_fraction", "kernel_fraction", "renormalised_weight"))
    assert gamma.shape == kernel.shape == weight.shape == (sim.n_particles,)
    interior = (x > reach) & (x < 0.2 - reach) & (z > reach)
    np.testing.assert_allclose(gamma[interior], 1.0, atol=1e-12)
    bottom = (z < dx) & (x > reach) & (x < 0.2 - reach)
    assert np.all(gamma[bottom] < 0.9)
    assert np.all(np.abs(gamma[bottom] - kernel[bottom]) <= 0.05)
    np.testing.assert_allclose(weight[bottom], 1.0)
    top = z > 0.2 - dx
    assert np.all(gamma[top] - kernel[top] > 0.06)
    np.testing.assert_allclose(weight[top], 0.0)

    scene, _ = tank_scene(2, 0.2, 20, walls="conservative")
    state = scene.build().near_wall_state()
    np.testing.assert_allclose(state["fluid_fraction"], 1.0)
    np.testing.assert_allclose(state["renormalised_weight"], 0.0)
    assert np.all(np.isfinite(state["kernel_fraction"]))

    scene, _ = tank_scene(2, 0.2, 20, walls="conservative", order=1)
    sim = scene.build()
    state = sim.near_wall_state()
    assert state["kernel_fraction"].shape == (sim.n_particles,)
    assert np.all(np.isnan(state["kernel_fraction"]))


def test_element_forces_add_up_to_the_wall_loads():
    """`element_forces` of a fixed square half submerged after 0.05 s: over each wall they sum
    to its `wall_loads` force (to round-off), their normal part over the element size is
    `element_pressures` with the sign of a pressure (positive pushes into the wall, the normals
    pointing into the fluid), and on the square the part along the faces is not zero, which is
    why pressures alone do not give a body's force with the consistent walls."""
    centre = np.array([0.5, 1.0])
    box = centre + 0.15 * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    sim = tank_with_body(box, n_depth=20)
    sim.run(0.05)
    forces = sim.element_forces()
    walls = sim.element_walls
    totals, _ = sim.wall_loads(centre)
    for w in range(len(sim.wall_names)):
        np.testing.assert_allclose(forces[walls == w].sum(axis=0), totals[w], rtol=1e-9,
                                   atol=1e-9 * np.abs(totals[w]).max())
    normals, sizes = sim.element_normals, sim.element_sizes
    normal_part = np.einsum("kd,kd->k", forces, normals)
    np.testing.assert_allclose(-normal_part / sizes, sim.element_pressures(), rtol=1e-9, atol=1e-6)
    tangential = forces - normal_part[:, None] * normals
    assert np.abs(tangential[walls == 1]).sum() > 1e-3 * np.abs(forces[walls == 1]).sum()
