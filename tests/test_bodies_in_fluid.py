"""Rigid bodies in the fluid, issue 5: bodies added to a fluid scene carry boundary elements
that move with them, the fluid is cut out of them when the scene is built, and the hydraulic
load on their elements drives free bodies in the same Runge–Kutta stages as the fluid.

References: Archimedes (a fixed body in still water feels ρ0 g V upwards and no torque about
its centre when the body is symmetric); Newton's third law (the force the elements give the
fluid is exactly minus the force on the body, so without walls and gravity the momentum of
fluid plus body is conserved to round-off: tested in a periodic box in test_periodic.py)."""

import numpy as np
import pytest
from conftest import G

import floe

RHO = 1000.0


def tank_with_fixed_body(dim, shape, n_depth, depth=1.0):
    """A tank of still water (width = depth, 2D; a cube, 3D) with a fixed body at mid-depth:
    a box of half-size 6 Δx (2D) / 3 Δx (3D) with its faces on lattice cell boundaries, or a
    disc / sphere of radius 0.15 depth (2D) / 0.2 depth (3D) centred on a lattice cell corner.
    Returns (simulation, body index, centre, volume, size)."""
    dx = depth / n_depth
    scene = floe.Scene(dim, dx)
    scene.add_box_walls([0.0] * dim, [depth] * (dim - 1) + [1.3 * depth])
    scene.fill_box([0.0] * dim, [depth] * dim)
    centre = np.full(dim, 0.5 * depth)
    if shape == "box":
        half = (6 if dim == 2 else 3) * dx
        body = scene.add_box([half] * dim, centre, motion="fixed")
        volume, size = (2 * half) ** dim, 2 * half
    else:
        radius = 0.15 * depth if dim == 2 else 0.2 * depth
        body = scene.add_ball(radius, centre, motion="fixed")
        volume = np.pi * radius**2 if dim == 2 else 4.0 / 3.0 * np.pi * radius**3
        size = 2 * radius
    return scene.build(), body, centre, volume, size


def late_mean_load(sim, body, duration):
    """Hydraulic force and torque on `body` averaged over the second half of `duration`."""
    samples = []

    def record(s):
        force, torque = s.body_loads()
        samples.append(np.r_[s.time, force[body], np.atleast_1d(torque[body])])

    sim.run(duration, output_interval=0.02, callback=record)
    r = np.array(samples)
    late = r[r[:, 0] > 0.5 * duration]
    dim = sim.dim
    return late[:, 1 : 1 + dim].mean(axis=0), late[:, 1 + dim :].mean(axis=0)


@pytest.mark.parametrize("shape", ["box", "disc"])
def test_fixed_body_in_still_water_feels_the_buoyancy_2d(shape):
    """2D at H/40, 1 s, averaged over the second half: vertical force = ρ0 g V within 0.5%
    (issue 3's bound; issue 5 asks 1%; measured 1.0030 box, 0.9969 disc), horizontal force and
    torque about the centre under 1% of ρ0 g V (times the size for the torque; that of the
    pressures read at the elements, the default, measured −5e-15 for the box and 0 for the disc,
    whose normals all pass through its centre). The fluid the scene cuts out leaves the body's
    own volume free to within a particle's: the disc's ring of 8 cells cut alike, of which 7
    particles' worth is free, keeps all 8 (mirror pairs need an even count; 1.05 particles
    over, 1.0% of V). With 7 of them, one side's missing, the disc read 1.0021."""
    sim, body, centre, volume, size = tank_with_fixed_body(2, shape, 40)
    free = 1.0 - sim.n_particles * sim.weights.mean()
    buoyancy = RHO * G * volume
    force, torque = late_mean_load(sim, body, 1.0)
    print(f"2D {shape}, H/40: free volume / V = {free / volume:.4f}, "
          f"Fz / (ρ g V) = {force[1] / buoyancy:.4f}, "
          f"torque / (ρ g V size) = {torque[0] / (buoyancy * size):.1e}")
    # A particle from the even count of a mirror-paired run, and the sub-lattice's sampling.
    assert abs(free - volume) < 1.2 * sim.weights.mean()
    assert abs(force[1] / buoyancy - 1.0) < 0.005
    assert abs(force[0]) < 0.01 * buoyancy
    assert abs(torque[0]) < 0.01 * buoyancy * size


@pytest.mark.slow
@pytest.mark.parametrize("shape, n_depth", [("box", 16), ("sphere", 24)])
def test_fixed_body_in_still_water_feels_the_buoyancy_3d(shape, n_depth):
    """3D (a 0.5 m cube of water), 0.6 s, averaged over the second half: vertical force =
    ρ0 g V within 0.5% (issue 3's bound; measured 1.0021 for the cube at H/16, 1.0022 for the
    sphere of radius 0.1 m at H/24, where it is 4.8 Δx; at H/16, 3.2 Δx, it reads 0.9936),
    horizontal force and torque about the centre under 1% of ρ0 g V (times the size for the
    torque; measured 0.18% horizontal for the sphere, whose element layout is not symmetric)."""
    sim, body, centre, volume, size = tank_with_fixed_body(3, shape, n_depth, depth=0.5)
    buoyancy = RHO * G * volume
    force, torque = late_mean_load(sim, body, 0.6)
    print(f"3D {shape}, H/{n_depth}: Fz / (ρ g V) = {force[2] / buoyancy:.4f}, "
          f"|F_h| / (ρ g V) = {np.abs(force[:2]).max() / buoyancy:.1e}, "
          f"|τ| / (ρ g V size) = {np.abs(torque).max() / (buoyancy * size):.1e}")
    assert abs(force[2] / buoyancy - 1.0) < 0.005
    assert np.abs(force[:2]).max() < 0.01 * buoyancy
    assert np.abs(torque).max() < 0.01 * buoyancy * size


def test_bodies_read_out_and_move_their_elements():
    """A kinematic ball moving at constant velocity through water: its state, its element
    slice and its elements' positions follow it, and the hydraulic loads come back as arrays
    of the documented shapes; a fixed box beside it stays put."""
    dx = 0.05
    scene = floe.Scene(2, dx)
    scene.add_box_walls([0.0, 0.0], [1.0, 1.3])
    scene.fill_box([0.0, 0.0], [1.0, 1.0])
    ball = scene.add_ball(0.1, [0.3, 0.5], motion="kinematic", velocity=[0.2, 0.0])
    box = scene.add_box([0.1, 0.1], [0.75, 0.5], motion="fixed")
    sim = scene.build()
    first = sim.element_positions[sim.body_elements(ball)].mean(axis=0)
    assert sim.n_bodies == 2 and sim.wall_names[-2:] == ["body 0", "body 1"]
    sim.run(0.1)
    state = sim.bodies
    assert np.allclose(state["com"][ball], [0.3 + 0.2 * sim.time, 0.5])
    assert np.allclose(state["com"][box], [0.75, 0.5])
    moved = sim.element_positions[sim.body_elements(ball)].mean(axis=0) - first
    assert np.allclose(moved, [0.2 * sim.time, 0.0], atol=1e-12)
    force, torque = sim.body_loads()
    assert force.shape == (2, 2) and torque.shape == (2,)
    assert np.isfinite(force).all()
    # No fluid was left inside either body.
    x = sim.positions
    assert np.linalg.norm(x - state["com"][ball], axis=1).min() > 0.1
    assert (np.abs(x - state["com"][box]).max(axis=1) > 0.1).all()
    with pytest.raises(ValueError, match="body"):
        sim.body_elements(2)


def test_element_readings_are_hydrostatic_under_water_and_dry_above():
    """What the water reads at the elements of a fixed box held half out of still water
    (2D, Δx = 0.02 m, 0.3 s): under water every element is wholly wet and reads the
    hydrostatic pressure of its depth within 1% of ρ0 g H (λ p with λ = 0.974 the bulk
    lattice moment: the particles' pressure rises by ρ0 g / λ per metre; measured 0.12%);
    elements more than 2h above the water read nothing (NaN, wetness 0). Hydrostatics:
    p = ρ0 g (level − z), the level Δx/2 above the top particles."""
    dx, depth, lam = 0.02, 0.6, 0.974
    scene = floe.Scene(2, dx, threads=1)
    scene.add_box_walls([0.0, 0.0], [0.8, 1.0], open_top=True)
    scene.fill_box([0.0, 0.0], [0.8, depth])
    box = scene.add_box([0.1, 0.1], [0.4, depth], motion="fixed")
    sim = scene.build()
    sim.run(0.3)
    pressure, wetness = sim.element_readings()
    assert pressure.shape == wetness.shape == (len(sim.element_sizes),)
    elements = sim.body_elements(box)
    z = np.asarray(sim.element_positions)[elements, 1]
    p, w = pressure[elements], wetness[elements]
    level = sim.positions[:, 1].max() + 0.5 * dx  # the top particles sit Δx/2 under the surface
    below = z < level - 2 * sim.h
    above = z > level + 2 * sim.h
    assert below.sum() >= 10 and above.sum() >= 10
    assert (w[below] == 1.0).all()
    error = np.abs(lam * p[below] - RHO * G * (level - z[below])) / (RHO * G * depth)
    print(f"\nunder water: largest error {error.max():.2%} of ρ0 g H")
    assert error.max() < 0.01
    assert np.isnan(p[above]).all() and (w[above] == 0.0).all()
