"""Periodic boundaries (issue 5, item 4): along a periodic axis the fluid and the bodies wrap
round, and particles, walls and bodies interact with each other's nearest images.

References: a uniform stream over a flat, frictionless floor is a steady solution of the Euler
equations (Galilean invariance of hydrostatics), so in a channel periodic along the stream it
must stay uniform and level, with its mass exact and its momentum along the stream unchanged
up to what the floor takes; Newton's third law for the momentum of fluid plus body in a fully
periodic box (nothing else can take momentum)."""

import numpy as np
import pytest
from conftest import G

import floe


def lattice(lower, upper, dx):
    """Cell centres of the lattice of spacing dx filling the box lower–upper."""
    axes = [np.arange(lo + 0.5 * dx, hi - 0.25 * dx, dx) for lo, hi in zip(lower, upper, strict=True)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(lower))


def floor_elements(length, dx, dim):
    """Boundary elements of a floor z = 0 over exactly the period [0, length] (per horizontal
    axis), one per lattice cell, normals up."""
    centres = lattice([0.0] * (dim - 1), [length] * (dim - 1), dx)
    positions = np.hstack([centres, np.zeros((len(centres), 1))])
    normals = np.tile([0.0] * (dim - 1) + [1.0], (len(centres), 1))
    return positions, normals, np.full(len(centres), dx ** (dim - 1))


@pytest.mark.parametrize("dim", [2, 3])
def test_uniform_stream_in_a_periodic_channel_stays_uniform_and_level(dim):
    """A layer of water 0.1 m deep streaming at 0.5 m/s over a floor, periodic along the
    horizontal axes (0.2 m in 2D, 0.1 m in 3D), Δx = H/10, until every particle has gone round
    the period twice (0.8 s, 0.4 s).
    The stream stays uniform (largest deviation of the horizontal velocity under 0.1% of
    √(gH)), the surface level within 0.1 Δx, the mass exact, the momentum along the stream
    within 1e-5 of itself (the floor's semi-analytical terms may take a little), and every
    particle travels u·t (so it did cross the periodic boundary, twice)."""
    depth, length, speed = 0.1, (0.2 if dim == 2 else 0.1), 0.5
    duration = 2 * length / speed
    dx = depth / 10
    scene = floe.Scene(dim, dx, periodic={axis: (0.0, length) for axis in range(dim - 1)})
    scene.add_wall_elements(*floor_elements(length, dx, dim), name="floor")
    points = lattice([0.0] * dim, [length] * (dim - 1) + [depth], dx)
    stream = np.zeros(dim)
    stream[0] = speed
    scene.add_fluid(points, velocities=np.tile(stream, (len(points), 1)))
    sim = scene.build()
    assert sim.periodic == [(0.0, length)] * (dim - 1) + [None]
    start = dict(zip(sim.ids, sim.positions, strict=True))
    mass0, momentum0 = sim.total_mass(), sim.total_momentum()[0]
    sim.run(duration)
    x, u = sim.positions, sim.velocities
    scale = np.sqrt(G * depth)
    deviation = np.abs(u[:, : dim - 1] - stream[: dim - 1]).max() / scale
    columns = np.floor(x[:, : dim - 1] / dx).astype(int) @ (1000 ** np.arange(dim - 1))
    tops = np.array([x[columns == c, dim - 1].max() for c in np.unique(columns)])
    travel = np.array([x[i, 0] - start[pid][0] for i, pid in enumerate(sim.ids)])
    wrapped = np.mod(travel - speed * duration + 0.5 * length, length) - 0.5 * length
    change = sim.total_momentum()[0] / momentum0 - 1
    print(f"{dim}D: velocity deviation {deviation:.2e} √(gH), surface spread {np.ptp(tops) / dx:.4f} Δx, "
          f"momentum change {change:.2e}, travel error {np.abs(wrapped).max():.2e} m")
    assert deviation < 1e-3
    assert np.ptp(tops) < 0.1 * dx
    assert abs(sim.total_mass() / mass0 - 1.0) < 1e-12
    assert abs(change) < 1e-5
    assert np.abs(wrapped).max() < 0.01 * dx
    assert x[:, 0].min() >= 0.0 and x[:, 0].max() < length


@pytest.mark.parametrize("dim", [2, 3])
def test_fluid_and_free_body_in_a_periodic_box_conserve_momentum(dim):
    """The issue's momentum test: a box periodic along every axis (0.4 m), no walls, no
    gravity, water streaming at −0.5 m/s and a free square/cube of 500 kg/m³ (size 0.12 m)
    started at (1, 0.3) m/s next to the periodic boundary, 1000 steps (2D; 300 in 3D): the
    body crosses the boundary (2D) and the total momentum of fluid plus body stays what it was
    to 1e-10 of itself."""
    dx = 0.02 if dim == 2 else 0.04
    length = 0.4
    periodic = {axis: (0.0, length) for axis in range(dim)}
    scene = floe.Scene(dim, dx, c0=20.0, gravity=[0.0] * dim, periodic=periodic)
    points = lattice([0.0] * dim, [length] * dim, dx)
    scene.add_fluid(points, velocities=np.tile([-0.5] + [0.0] * (dim - 1), (len(points), 1)))
    start = np.full(dim, 0.2)
    start[0] = 0.36
    velocity = [1.0, 0.3] + [0.0] * (dim - 2)
    body = scene.add_box([0.06] * dim, start, density=500.0, velocity=velocity)
    sim = scene.build()

    def body_momentum():
        state = sim.bodies
        return state["mass"][body] * state["velocity"][body]

    total0 = sim.total_momentum() + body_momentum()
    fluid0 = np.array(sim.total_momentum())
    sim.steps(1000 if dim == 2 else 300)
    fluid = np.array(sim.total_momentum())
    drift = np.abs(fluid + body_momentum() - total0).max() / np.abs(total0).max()
    com = sim.bodies["com"][body]
    print(f"{dim}D: exchanged {np.abs(fluid - fluid0).max():.3e}, drift {drift:.2e}, body at {com}")
    assert np.abs(fluid - fluid0).max() > 1e-3 * np.abs(fluid0).max()  # the body did push water
    assert drift < 1e-10
    assert np.all((com >= 0.0) & (com < length))
    if dim == 2:
        assert com[0] < start[0] - 0.1  # it went through x = 0.4 and came back at x = 0


def two_discs_in_a_periodic_box(shift=0.0):
    """The film scene: a box of water periodic along both axes (0.4 m, Δx = 0.02 m, no
    gravity) with two free discs (radius 0.06 m, 800 kg/m³, hard contact), one 0.2 Δx from the
    other and driven into it at 0.5 m/s, in the middle of the box, or with the whole scene moved
    by `shift` along x. Returns (simulation, left, right)."""
    dx, length, radius = 0.02, 0.4, 0.06
    periodic = {axis: (0.0, length) for axis in range(2)}
    scene = floe.Scene(2, dx, c0=20.0, gravity=[0.0, 0.0], periodic=periodic)
    scene.add_fluid(lattice([0.0, 0.0], [length, length], dx) + [shift, 0.0])
    material = scene.add_material(restitution=0.5, friction=0.3)
    left = scene.add_ball(radius, [0.2 - radius - 0.1 * dx + shift, 0.2], density=800.0, material=material,
                          velocity=[0.5, 0.0])
    right = scene.add_ball(radius, [0.2 + radius + 0.1 * dx + shift, 0.21], density=800.0, material=material)
    return scene.build(), left, right


def test_film_between_two_bodies_keeps_the_momentum_of_fluid_and_bodies():
    """Two free discs in the periodic box without gravity, one 0.2 Δx from the other and driven
    into it at 0.5 m/s (hard contact): the film closure reads both by the particles' pressures
    and hands each element's difference to the disc it faces, at the element, so it is a force
    between the two bodies and the total momentum of fluid plus bodies stays what it was to
    1e-10 over 300 steps (Newton's third law)."""
    sim, left, right = two_discs_in_a_periodic_box()

    def momentum():
        state = sim.bodies
        bodies = (state["mass"][:, None] * state["velocity"]).sum(axis=0)
        return np.array(sim.total_momentum()) + bodies

    # The closure is on: each disc's hydraulic force is not the sum of its element loads.
    forces = sim.element_forces()
    closed, _ = sim.body_loads()
    raw = [forces[sim.body_elements(b)].sum(axis=0) for b in (left, right)]
    film = max(np.abs(closed[b] - raw[i]).max() for i, b in enumerate((left, right)))
    total0 = momentum()
    start = sim.bodies["com"][right][0]
    sim.steps(300)
    drift = np.abs(momentum() - total0).max() / np.abs(total0).max()
    print(f"\nfilm share of the load {film:.3e} N/m, momentum drift {drift:.2e}, right disc at "
          f"{sim.bodies['com'][right]}")
    assert film > 1e-3 * np.abs(raw[0]).max()
    # It was pushed (by 43 mm; its velocity swings between 0.005 and 0.37 m/s as the discs
    # bounce and spin, so it is its way along x that is checked).
    assert sim.bodies["com"][right][0] - start > 0.02
    assert drift < 1e-10


def test_periodic_settings_are_checked():
    with pytest.raises(ValueError, match="unknown axis 'y'"):
        floe.Scene(2, 0.01, periodic={"y": (0.0, 1.0)})
    with pytest.raises(ValueError, match="hi > lo"):
        floe.Scene(2, 0.01, periodic={"x": (1.0, 0.0)})
    with pytest.raises(ValueError, match="periodic must map axes"):
        floe.Scene(2, 0.01, periodic=[(0.0, 1.0)])
    scene = floe.Scene(2, 0.01, periodic={"x": (0.0, 0.405)})
    scene.fill_box([0.0, 0.0], [0.4, 0.1])
    with pytest.raises(ValueError, match="not a whole number of particle spacings"):
        scene.build()
    scene = floe.Scene(2, 0.01, periodic={"x": (0.0, 0.05)})
    scene.fill_box([0.0, 0.0], [0.05, 0.1])
    with pytest.raises(ValueError, match="shorter than twice the neighbour search radius"):
        scene.build()


def test_bodies_collide_across_the_periodic_boundary_as_inside_the_period():
    """The two discs of the film test meeting across the periodic boundary (the whole scene
    moved by half the period, 10 Δx, so that the fluid's lattice maps onto itself and the
    discs touch at x = 0 ≡ 0.4 m) move as they do meeting in the middle (translation
    invariance): after 300 steps their positions (as nearest images), velocities and angular
    velocities agree within 1e-9 (m, m/s, rad/s; the runs differ by the order of the sums
    only), and the right disc was pushed at least Δx along x, so the contact and the film
    acted across the boundary."""
    runs = []
    for shift in (0.0, 0.2):
        sim, left, right = two_discs_in_a_periodic_box(shift)
        sim.steps(300)
        state = sim.bodies
        runs.append((state["com"][[left, right]] - [shift, 0.0], state["velocity"][[left, right]],
                     state["angular_velocity"][[left, right]]))
    (x0, u0, w0), (x1, u1, w1) = runs
    gap = x1 - x0
    gap[:, 0] -= 0.4 * np.round(gap[:, 0] / 0.4)
    difference = max(np.abs(gap).max(), np.abs(u1 - u0).max(), np.abs(w1 - w0).max())
    print(f"\nright disc {u0[1]} m/s inside, {u1[1]} across; largest difference {difference:.1e}")
    assert x0[1][0] - 0.262 > 0.02  # pushed along x from its start (see the film test)
    assert difference < 1e-9


@pytest.mark.parametrize("model", ["hard", "soft"])
def test_a_body_scene_wraps_round_and_its_bodies_collide_across_the_boundary(model):
    """A DEM scene periodic in x (1 m), no gravity: a ball at 1 m/s meets an equal one at rest
    across the boundary; after (thesis 6.1) u_a' = u(1−ε)/2, u_b' = u(1+ε)/2 (ε = 0.6), within
    1e-6 for the hard impulse and 1% for the soft spring–dashpot (whose ε is exact for the
    linear model, 4.45, but a contact of finite duration), and both stay in the period."""
    eps, radius = 0.6, 0.05
    scene = floe.BodyScene(2, gravity=[0.0, 0.0], periodic={"x": (0.0, 1.0)})
    material = scene.add_material(restitution=eps, friction=0.0, model=model, stiffness=1e5)
    a = scene.add_ball(radius, [0.9, 0.3], density=1000.0, material=material, velocity=[1.0, 0.0])
    b = scene.add_ball(radius, [0.08, 0.3], density=1000.0, material=material)
    sim = scene.build()
    assert sim.periodic == [(0.0, 1.0), None]
    sim.run(0.5)
    u, x = sim.velocities, sim.positions
    tolerance = 1e-6 if model == "hard" else 1e-2
    print(f"\n{model}: u_a {u[a]}, u_b {u[b]}, x {x[:, 0]}")
    assert abs(u[a][0] - (1 - eps) / 2) < tolerance and abs(u[b][0] - (1 + eps) / 2) < tolerance
    assert np.abs(u[:, 1]).max() < 1e-12
    assert np.all((x[:, 0] >= 0.0) & (x[:, 0] < 1.0))
    assert x[b][0] > 0.08 + 0.3  # it was pushed on from its place


def test_body_scene_periodic_settings_are_checked():
    with pytest.raises(ValueError, match="unknown axis 'y'"):
        floe.BodyScene(2, periodic={"y": (0.0, 1.0)})
    with pytest.raises(ValueError, match="hi > lo"):
        floe.BodyScene(3, periodic={"z": (1.0, 1.0)})
    with pytest.raises(ValueError, match="periodic must map axes"):
        floe.BodyScene(2, periodic=(0.0, 1.0))


def test_a_periodic_scene_round_trips_through_a_scene_file(tmp_path):
    scene = floe.Scene(2, 0.02, periodic={"x": (0.0, 0.4)})
    scene.add_polyline_wall([[0.0, 0.0], [0.4, 0.0]])
    scene.fill_box([0.0, 0.0], [0.4, 0.1])
    path = tmp_path / "channel.toml"
    scene.to_toml(path)
    copy = floe.Scene.from_toml(path)
    assert copy.build().periodic == [(0.0, 0.4), None]
