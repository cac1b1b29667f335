"""Failures: bad parameters raise ValueError naming the bad value before anything runs, and a
run that goes wrong stops with floe.SimulationError (naming particle, step and time) while the
last good state stays readable. Every scene here is tiny (at most a few hundred particles)."""

from __future__ import annotations

import math
import re
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import floe

DX = 0.01
NAN = float("nan")


def lattice(nx: int, nz: int, origin=(0.0, 0.0), dx: float = DX) -> np.ndarray:
    """Cell centres of an nx × nz block of spacing dx whose lower corner is `origin`."""
    xs = origin[0] + (np.arange(nx) + 0.5) * dx
    zs = origin[1] + (np.arange(nz) + 0.5) * dx
    return np.stack(np.meshgrid(xs, zs, indexing="ij"), axis=-1).reshape(-1, 2)


def tank_scene(**options) -> floe.Scene:
    """A 2D tank 0.1 m × 0.1 m, half full (50 particles)."""
    s = floe.Scene(2, DX, threads=1, **options)
    s.add_box_walls([0.0, 0.0], [0.1, 0.1])
    s.fill_box([0.0, 0.0], [0.1, 0.05])
    return s


# ------------------------------------------------------------------ bad scene parameters


@pytest.mark.parametrize("dx", [0.0, -0.01, NAN, math.inf, "0.01", None])
def test_bad_dx(dx):
    with pytest.raises(ValueError, match=r"dx must be"):
        floe.Scene(2, dx)


@pytest.mark.parametrize("c0", [0.0, -1.0, NAN, math.inf])
def test_bad_c0(c0):
    with pytest.raises(ValueError, match=rf"c0 must be .*got {re.escape(repr(c0))}"):
        floe.Scene(2, DX, c0=c0)


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("rho0", 0.0),
        ("rho0", NAN),
        ("gamma", -7.0),
        ("h_factor", 0.0),
        ("h_factor", NAN),
        ("cfl", 0.0),
        ("cfl", -0.5),
        ("cfl", NAN),
    ],
)
def test_bad_positive_options(option, value):
    with pytest.raises(ValueError, match=rf"{option} must be .*got {re.escape(repr(value))}"):
        floe.Scene(2, DX, **{option: value})


@pytest.mark.parametrize(
    ("option", "value", "pattern"),
    [
        ("cfl", 2.5, r"cfl must be <= 2"),
        ("gamma", 0.5, r"gamma must be >= 1, got 0.5"),
        ("h_factor", 10.0, r"h_factor must lie in \[0.5, 4\], got 10"),
    ],
)
def test_options_out_of_range_are_rejected_at_build(option, value, pattern):
    s = tank_scene(**{option: value})
    with pytest.raises(ValueError, match=pattern):
        s.build()


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("wall_reconstruction", NAN),
        ("wall_reconstruction", -0.1),
        ("wall_reconstruction", 1.5),
        ("wall_contact", NAN),
        ("wall_contact", -1.0),
        ("wall_contact", math.inf),
        ("wall_shift", NAN),
        ("wall_shift", -0.1),
        ("wall_shift", math.inf),
        ("wall_fill", NAN),
        ("wall_fill", -0.1),
        ("wall_fill", math.inf),
        ("gamma_floor", NAN),
        ("gamma_floor", 0.0),
        ("gamma_floor", 1.5),
    ],
)
def test_bad_wall_options(option, value):
    with pytest.raises(ValueError, match=rf"{option} must .*got {re.escape(repr(value))}"):
        floe.Scene(2, DX, **{option: value})


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("kernel", "gaussian"),
        ("limiter", "superbee"),
        ("gradient", "corrected"),
        ("riemann", "hllc"),
        ("kernel", "Wendland"),
        ("riemann", None),
        ("walls", "ghost"),
        ("body_torque", "elements"),
    ],
)
def test_bad_option_strings(option, value):
    with pytest.raises(ValueError, match=rf"{option} must be one of .*got {re.escape(repr(value))}"):
        floe.Scene(2, DX, **{option: value})


@pytest.mark.parametrize("transport", ["lagrange", "ALE", ""])
def test_bad_transport_string(transport):
    s = floe.Scene(2, DX)
    with pytest.raises(ValueError, match=rf"transport must be one of .*got {transport!r}"):
        s.fill_box([0.0, 0.0], [0.1, 0.1], transport=transport)
    with pytest.raises(ValueError, match=rf"transport must be one of .*got {transport!r}"):
        s.add_fluid(lattice(2, 2), transport=transport)
    assert s.particle_count == 0


@pytest.mark.parametrize(
    ("option", "value", "pattern"),
    [
        ("dim", 1, r"dim must be 2 or 3, got 1"),
        ("dim", 4, r"dim must be 2 or 3, got 4"),
        ("order", 3, r"order must be 1 or 2, got 3"),
        ("order", 2.5, r"order must be 1 or 2, got 2.5"),
        ("order", True, r"order must be 1 or 2, got True"),
        ("threads", -1, r"threads must be a non-negative integer, got -1"),
        ("threads", 1.5, r"threads must be a non-negative integer, got 1.5"),
        ("threads", True, r"threads must be a non-negative integer, got True"),
    ],
)
def test_bad_integer_options(option, value, pattern):
    kwargs = {"dim": 2, "dx": DX}
    kwargs[option] = value
    with pytest.raises(ValueError, match=pattern):
        floe.Scene(**kwargs)


def test_numpy_integers_are_accepted():
    s = floe.Scene(np.int64(2), DX, order=np.int32(1), threads=np.int64(1))
    s.fill_box([0.0, 0.0], [0.05, 0.05])
    sim = s.build()
    sim.steps(np.int64(2))
    assert sim.step_count == 2
    assert sim.threads == 1


@pytest.mark.parametrize(
    ("gravity", "pattern"),
    [
        ([0.0, NAN], r"gravity must be 2 finite numbers"),
        ([0.0, math.inf], r"gravity must be 2 finite numbers"),
        ([0.0, 0.0, -9.81], r"gravity must be 2 finite numbers"),
        ("down", r"gravity must be 2 finite numbers, got 'down'"),
    ],
)
def test_bad_gravity(gravity, pattern):
    with pytest.raises(ValueError, match=pattern):
        floe.Scene(2, DX, gravity=gravity)


@pytest.mark.parametrize(
    ("domain", "pattern"),
    [
        (([0.0, NAN], [1.0, 1.0]), r"domain lower must be 2 finite numbers"),
        (([0.0, 0.0], [1.0, math.inf]), r"domain upper must be 2 finite numbers"),
        (([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]), r"domain lower must be 2 finite numbers"),
        (([0.0, 1.0], [1.0, 0.5]), r"domain upper \[1.0, 0.5\] must exceed lower \[0.0, 1.0\]"),
        (([0.0, 0.0],), r"domain must be a \(lower, upper\) pair"),
        (5.0, r"domain must be a \(lower, upper\) pair"),
    ],
)
def test_bad_domain(domain, pattern):
    with pytest.raises(ValueError, match=pattern):
        floe.Scene(2, DX, domain=domain)


def test_empty_scene():
    s = floe.Scene(2, DX)
    s.add_box_walls([0.0, 0.0], [0.1, 0.1])
    with pytest.raises(ValueError, match=r"the scene is empty"):
        s.build()


def test_fluid_outside_every_wall():
    s = floe.Scene(2, DX)
    s.add_box_walls([0.0, 0.0], [0.1, 0.1])
    s.fill_box([0.0, 0.0], [0.1, 0.05])
    s.add_fluid([[0.5, 0.02]])
    with pytest.raises(ValueError, match=r"fluid particle 50 at \[0.5, 0.02\] lies outside every wall"):
        s.build()


def test_fluid_outside_the_given_domain():
    s = floe.Scene(2, DX, domain=([0.0, 0.0], [0.1, 0.1]))
    s.fill_box([0.0, 0.0], [0.1, 0.05])
    s.add_fluid([[0.05, 0.2]])
    with pytest.raises(ValueError, match=r"fluid particle 50 at \[0.05, 0.2\] lies outside the domain"):
        s.build()


def test_no_gravity_needs_c0():
    s = floe.Scene(2, DX, gravity=[0.0, 0.0])
    s.fill_box([0.0, 0.0], [0.05, 0.05])
    with pytest.raises(ValueError, match=r"c0 must be given when there is no gravity"):
        s.build()


def test_failed_build_keeps_the_scene_usable():
    s = floe.Scene(2, DX, threads=1)
    s.add_box_walls([0.0, 0.0], [0.1, 0.1])
    with pytest.raises(ValueError, match=r"empty"):
        s.build()
    s.fill_box([0.0, 0.0], [0.1, 0.05])
    sim = s.build()
    assert sim.n_particles == 50


@pytest.mark.parametrize(
    ("lower", "upper", "pattern"),
    [
        ([0.0, 0.1], [0.1, 0.0], r"fluid box: upper corner \[0.1, 0.0\] must exceed lower corner"),
        ([0.0, 0.0], [0.1, 0.004], r"thinner than one spacing dx = 0.01"),
        ([0.0, NAN], [0.1, 0.1], r"lower must be 2 finite numbers"),
        ([0.0, 0.0], [0.1, math.inf], r"upper must be 2 finite numbers"),
        ([0.0, 0.0, 0.0], [0.1, 0.1], r"lower must be 2 finite numbers"),
    ],
)
def test_bad_fill_box(lower, upper, pattern):
    s = floe.Scene(2, DX)
    with pytest.raises(ValueError, match=pattern):
        s.fill_box(lower, upper)
    assert s.particle_count == 0


@pytest.mark.parametrize(
    ("lower", "upper", "pattern"),
    [
        ([0.0, 0.1], [0.1, 0.0], r"box walls: upper corner \[0.1, 0.0\] must exceed lower corner"),
        ([NAN, 0.0], [0.1, 0.1], r"lower must be 2 finite numbers"),
        ([0.0, 0.0], [0.1], r"upper must be 2 finite numbers"),
    ],
)
def test_bad_box_walls(lower, upper, pattern):
    s = floe.Scene(2, DX)
    with pytest.raises(ValueError, match=pattern):
        s.add_box_walls(lower, upper)


@pytest.mark.parametrize(
    ("points", "pattern"),
    [
        (np.zeros((4, 3)), r"points must have shape \(n, 2\) with n >= 1, got shape \(4, 3\)"),
        (np.zeros(4), r"points must have shape \(n, 2\) with n >= 1, got shape \(4,\)"),
        (np.zeros((0, 2)), r"points must have shape \(n, 2\) with n >= 1, got shape \(0, 2\)"),
        (np.zeros((2, 2, 2)), r"points must have shape \(n, 2\)"),
        ([[0.01, 0.01], [0.02, NAN]], r"points row 1 is not finite"),
        ([[0.01, 0.01], [math.inf, 0.02]], r"points row 1 is not finite"),
        ([[0.01, 0.01], [0.02]], r"points must have shape \(n, 2\)"),
        ("abc", r"points must have shape \(n, 2\)"),
    ],
)
def test_bad_fluid_points(points, pattern):
    s = floe.Scene(2, DX)
    with pytest.raises(ValueError, match=pattern):
        s.add_fluid(points)
    assert s.particle_count == 0


@pytest.mark.parametrize(
    ("velocities", "pattern"),
    [
        (np.zeros((3, 2)), r"velocities must have shape \(4, 2\), got \(3, 2\)"),
        (np.zeros((4, 3)), r"velocities must have shape \(n, 2\)"),
        ([[0.0, 0.0]] * 3 + [[NAN, 0.0]], r"velocities row 3 is not finite"),
    ],
)
def test_bad_initial_velocities(velocities, pattern):
    s = floe.Scene(2, DX)
    with pytest.raises(ValueError, match=pattern):
        s.add_fluid(lattice(2, 2), velocities=velocities)
    assert s.particle_count == 0


def test_bad_wall_elements():
    s = floe.Scene(2, DX)
    p = np.array([[0.0, 0.0], [0.01, 0.0]])
    n = np.array([[0.0, 1.0], [0.0, 1.0]])
    with pytest.raises(ValueError, match=r"positions must have shape \(n, 2\)"):
        s.add_wall_elements(np.zeros((2, 3)), n, [0.01, 0.01])
    with pytest.raises(ValueError, match=r"normals must have shape \(n, 2\)"):
        s.add_wall_elements(p, np.zeros(2), [0.01, 0.01])
    with pytest.raises(ValueError, match=r"normals must have 2 rows like positions, got 1"):
        s.add_wall_elements(p, n[:1], [0.01, 0.01])
    with pytest.raises(ValueError, match=r"positions row 1 is not finite"):
        s.add_wall_elements([[0.0, 0.0], [NAN, 0.0]], n, [0.01, 0.01])
    with pytest.raises(ValueError, match=r"sizes must be 2 positive finite numbers"):
        s.add_wall_elements(p, n, [0.01])
    for bad in (0.0, -0.01, NAN, math.inf):
        with pytest.raises(ValueError, match=r"sizes must be 2 positive finite numbers"):
            s.add_wall_elements(p, n, [0.01, bad])
    with pytest.raises(ValueError, match=r"normal 1 of wall 'floor' is zero"):
        s.add_wall_elements(p, [[0.0, 1.0], [0.0, 0.0]], [0.01, 0.01], name="floor")
    assert s.add_wall_elements(p, n, [0.01, 0.01], name="floor") == 0


def test_bad_polyline_wall():
    s = floe.Scene(2, DX)
    with pytest.raises(ValueError, match=r"points must have shape \(n, 2\) with n >= 2"):
        s.add_polyline_wall([[0.0, 0.0]])
    with pytest.raises(ValueError, match=r"points row 1 is not finite"):
        s.add_polyline_wall([[0.0, 0.0], [NAN, 1.0]])
    with pytest.raises(ValueError, match=r"add_polyline_wall is for 2D scenes"):
        floe.Scene(3, DX).add_polyline_wall([[0.0, 0.0], [1.0, 0.0]])
    with pytest.raises(ValueError, match=r"fill_polygon is for 2D scenes"):
        floe.Scene(3, DX).fill_polygon([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])


def test_bad_mesh_wall():
    s = floe.Scene(3, DX)
    v = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]])
    with pytest.raises(ValueError, match=r"triangles must have shape \(m, 3\), got \(2, 2\)"):
        s.add_mesh_wall(v, np.zeros((2, 2), dtype=int))
    with pytest.raises(ValueError, match=r"refers to a vertex outside 0..4"):
        s.add_mesh_wall(v, [[0, 1, 7]], fluid="front")
    with pytest.raises(ValueError, match=r"vertices must have shape \(n, 3\)"):
        s.add_mesh_wall(v[:, :2], [[0, 1, 2]])
    with pytest.raises(ValueError, match=r"fluid must be one of .*got 'above'"):
        s.add_mesh_wall(v, [[0, 1, 2]], fluid="above")
    with pytest.raises(ValueError, match=r"needs a closed mesh"):
        s.add_mesh_wall(v, [[0, 1, 2]], fluid="inside")
    with pytest.raises(ValueError, match=r"add_mesh_wall is for 3D scenes"):
        floe.Scene(2, DX).add_mesh_wall(v, [[0, 1, 2]])


# -------------------------------------------------------------- bad run-time arguments


@pytest.fixture
def sim():
    return tank_scene().build()


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"until": NAN}, r"until must be a finite number, got nan"),
        ({"until": math.inf}, r"until must be a finite number, got inf"),
        ({"until": "soon"}, r"until must be a finite number, got 'soon'"),
        ({"until": -1.0}, r"until = -1.0 lies before the current time 0.0"),
        ({"until": 0.01, "output_interval": 0.0}, r"output_interval must be positive"),
        ({"until": 0.01, "output_interval": NAN}, r"output_interval must be positive"),
        ({"until": 0.01, "output_interval": -0.1}, r"output_interval must be positive"),
    ],
)
def test_bad_run_arguments(sim, kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        sim.run(**kwargs)
    assert sim.step_count == 0 and sim.time == 0.0


@pytest.mark.parametrize("n", [-1, 1.5, "3", None, True])
def test_bad_step_count(sim, n):
    with pytest.raises(ValueError, match=rf"n must be a non-negative integer, got {re.escape(repr(n))}"):
        sim.steps(n)
    assert sim.step_count == 0


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"tau": 0.0}, r"tau must be positive"),
        ({"tau": NAN}, r"tau must be positive"),
        ({"duration": -1.0}, r"duration must be >= 0, got -1.0"),
        ({"duration": NAN}, r"duration must be a finite number, got nan"),
        ({"free_bodies": "yes"}, r"free_bodies must be True or False, got 'yes'"),
    ],
)
def test_bad_relax_arguments(sim, kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        sim.relax(**kwargs)
    assert sim.time == 0.0


def test_bad_reference_point(sim):
    with pytest.raises(ValueError, match=r"reference must be 2 finite numbers"):
        sim.wall_loads([0.0, NAN])


# ------------------------------------------------------------------- run-time failures

FAILURE = re.compile(
    r"^(?P<kind>[a-z -]+): particle (?P<particle>\d+) at step (?P<step>\d+) "
    r"\(t = (?P<time>[-+0-9.eE]+) s\): (?P<detail>.*); the state before this step is kept$",
    re.DOTALL,
)


def parse(error: floe.SimulationError) -> dict:
    m = FAILURE.match(str(error))
    assert m, f"unexpected SimulationError message: {error}"
    d = m.groupdict()
    return {
        "kind": d["kind"],
        "particle": int(d["particle"]),
        "step": int(d["step"]),
        "time": float(d["time"]),
        "detail": d["detail"],
    }


def snapshot(sim: floe.Simulation) -> dict:
    """The state in creation order, with the clock."""
    order = np.argsort(sim.ids, kind="stable")
    return {
        "time": sim.time,
        "step": sim.step_count,
        "ids": sim.ids[order],
        "positions": sim.positions[order],
        "velocities": sim.velocities[order],
        "mass": sim.mass[order],
        "weights": sim.weights[order],
        "density": sim.density[order],
    }


def step_until_failure(sim: floe.Simulation, max_steps: int):
    """Single steps until one fails; returns (state before the failed step, the error)."""
    for _ in range(max_steps):
        before = snapshot(sim)
        try:
            sim.steps(1)
        except floe.SimulationError as e:
            return before, e
    pytest.fail(f"no SimulationError within {max_steps} steps (t = {sim.time})")


def assert_failure_kept_state(sim, before, error, kind):
    """The message names the kind, a particle, the step and the time of the failed step, and
    the simulation still holds (bit for bit) the state from before that step."""
    info = parse(error)
    assert info["kind"] == kind, str(error)
    assert isinstance(error, RuntimeError)
    assert 0 <= info["particle"] < sim.n_particles
    assert info["step"] == before["step"] == sim.step_count
    assert info["time"] == pytest.approx(before["time"], rel=1e-6, abs=1e-300)
    assert sim.time == before["time"]
    after = snapshot(sim)
    for key in ("ids", "positions", "velocities", "mass", "weights", "density"):
        np.testing.assert_array_equal(after[key], before[key], err_msg=key)
    np.testing.assert_array_equal(after["ids"], np.arange(sim.n_particles))
    for key in ("positions", "velocities", "mass", "weights", "density"):
        assert np.all(np.isfinite(after[key])), key
    assert np.all(after["mass"] > 0) and np.all(after["weights"] > 0)
    assert np.all(np.isfinite(sim.pressure))
    # The kept state is consistent: stepping it again fails in the same step.
    with pytest.raises(floe.SimulationError) as again:
        sim.steps(1)
    repeat = parse(again.value)
    assert (repeat["kind"], repeat["step"], repeat["time"]) == (kind, info["step"], info["time"])
    assert sim.step_count == before["step"] and sim.time == before["time"]
    return info


def inside(positions, domain) -> bool:
    lo, hi = np.asarray(domain[0]), np.asarray(domain[1])
    return bool(np.all((positions >= lo) & (positions <= hi)))


def falling_blob_scene(**options):
    """An 8 × 8 blob without walls, with one extra particle under its middle (creation id 64),
    falling freely inside a domain whose floor lies 4.5 cm below."""
    domain = ([-0.2, -0.05], [0.3, 0.2])
    s = floe.Scene(2, DX, domain=domain, threads=1, **options)
    points = np.vstack([lattice(8, 8), [[0.035, -0.005]]])
    s.add_fluid(points)
    return s, domain


def test_particle_leaving_the_domain_stops_the_run():
    s, domain = falling_blob_scene()
    sim = s.build()
    assert sim.domain == domain
    before, error = step_until_failure(sim, 400)
    info = assert_failure_kept_state(sim, before, error, "particle left the domain")
    # The lowest particle leaves first, through the floor, after the blob fell for a while.
    assert info["particle"] == 64
    assert info["step"] > 10 and sim.time > 0.05
    m = re.match(r"position \[(\S+), (\S+)\] outside the domain", info["detail"])
    assert m and float(m.group(2)) < domain[0][1]
    assert inside(sim.positions, domain)
    z = before["positions"][:, 1]
    assert z[64] == z.min()


def test_escape_through_run_keeps_outputs_up_to_the_failure():
    s, domain = falling_blob_scene()
    sim = s.build()
    seen = []
    with pytest.raises(floe.SimulationError, match=r"particle left the domain: particle 64 at step"):
        sim.run(1.0, output_interval=0.01, callback=lambda sm: seen.append(sm.time))
    assert seen == pytest.approx([0.01 * (k + 1) for k in range(len(seen))], abs=1e-12)
    assert len(seen) >= 5
    # Stopped between two outputs, at the last good time.
    assert seen[-1] < sim.time < seen[-1] + 0.01
    info = parse_error_of_next_step(sim)
    assert info["time"] == pytest.approx(sim.time, rel=1e-6)
    assert inside(sim.positions, domain)
    assert np.all(np.isfinite(sim.velocities))


def parse_error_of_next_step(sim):
    with pytest.raises(floe.SimulationError) as e:
        sim.steps(1)
    return parse(e.value)


def test_non_finite_state_in_a_head_on_collision():
    """Two 4 × 4 blobs thrown at each other at ±1 km/s (Mach 100): within the first steps some
    particle's mass turns negative (the acoustic time step of Lagrangian particles does not see
    their relative speed), which the state check reports as a non-finite state."""
    s = floe.Scene(2, DX, c0=10.0, gravity=[0.0, 0.0], threads=1)
    left, right = lattice(4, 4), lattice(4, 4, origin=(4 * DX, 0.0))
    s.add_fluid(left, velocities=np.tile([1e3, 0.0], (len(left), 1)))
    s.add_fluid(right, velocities=np.tile([-1e3, 0.0], (len(right), 1)))
    sim = s.build()
    start = snapshot(sim)
    before, error = step_until_failure(sim, 5)
    info = assert_failure_kept_state(sim, before, error, "non-finite state")
    m = re.search(r"mass (\S+), volume (\S+),", info["detail"])
    assert m and not (float(m.group(1)) > 0 and float(m.group(2)) > 0), info["detail"]
    if info["step"] == 0:
        np.testing.assert_array_equal(snapshot(sim)["positions"], start["positions"])


def test_time_step_collapse_from_an_absurd_initial_velocity():
    """A blob spinning at 1e50 m/s per m: the accelerations are finite but so large that the
    force condition 0.25·sqrt(h/|f|) puts dt far below min_dt. (At 1e200 the fluxes overflow
    instead: see test_non_finite_rates_from_an_overflowing_impact.)"""
    s = floe.Scene(2, DX, c0=10.0, gravity=[0.0, 0.0], threads=1)
    p = lattice(6, 6)
    centre = p.mean(axis=0)
    s.add_fluid(p, velocities=np.stack([centre[1] - p[:, 1], p[:, 0] - centre[0]], axis=1) * 1e50)
    sim = s.build()
    before, error = step_until_failure(sim, 1)
    info = assert_failure_kept_state(sim, before, error, "time step collapsed")
    assert info["step"] == 0 and sim.time == 0.0
    check_time_step_detail(sim, info, cfl=0.5)


def drop_scene(c0: float, **options) -> floe.Scene:
    """A 5 cm layer of fluid dropped from 0.3 m in a 0.1 m wide tank (50 particles)."""
    s = floe.Scene(2, DX, c0=c0, threads=1, **options)
    s.add_box_walls([0.0, 0.0], [0.1, 0.4])
    s.fill_box([0.0, 0.3], [0.1, 0.35])
    return s


def test_non_finite_rates_from_an_overflowing_impact():
    """Two Eulerian blobs thrown at each other at 1e200 m/s: the momentum flux ρ* u* (u* − u0)
    overflows to infinity in the first right-hand side. The run stops at step 0 with a
    non-finite state naming a particle, before any time step is taken."""
    dx = 0.05
    axis = np.arange(4) * dx
    blob = np.stack(np.meshgrid(axis, axis, indexing="ij"), axis=-1).reshape(-1, 2)
    points = np.vstack([blob, blob + [4.5 * dx, 0.0]])
    velocities = np.zeros_like(points)
    velocities[: len(blob), 0] = 1e200
    velocities[len(blob):, 0] = -1e200
    scene = floe.Scene(2, dx, c0=10.0, gravity=[0.0, 0.0])
    scene.add_fluid(points, transport="eulerian", velocities=velocities)
    sim = scene.build()
    before, error = step_until_failure(sim, 5)
    info = assert_failure_kept_state(sim, before, error, "non-finite state")
    assert "not finite" in info["detail"]
    assert info["step"] == 0 and sim.time == 0.0


def test_non_finite_state_after_a_step():
    """A fluid drop at c0 = 1 cm/s with γ = 7.5 hits the floor at about Mach 240: the scheme is
    far outside its weakly compressible range and the run stops, either with a non-finite
    state (negative stage densities make the non-integer power NaN) or with a collapsing time
    step, whichever the state reaches first; both keep the last good state."""
    sim = drop_scene(c0=0.01, gamma=7.5).build()
    before, error = step_until_failure(sim, 300)
    info = parse(error)
    kind = info["kind"]
    assert kind in ("non-finite state", "time step collapsed"), str(error)
    assert_failure_kept_state(sim, before, error, kind)
    assert info["step"] > 10 and sim.time > 0.2
    assert inside(sim.positions, sim.domain)


def test_time_step_collapse_at_the_first_step():
    """Gravity of 1e10 m/s² with c0 = 1 m/s: the hydrostatic start is so compressed that the
    sound speed (and the acceleration) give a time step far below min_dt = 1e-4 K h / c0."""
    s = tank_scene(c0=1.0, gravity=[0.0, -1e10])
    sim = s.build()
    start = snapshot(sim)
    before, error = step_until_failure(sim, 1)
    info = assert_failure_kept_state(sim, before, error, "time step collapsed")
    assert info["step"] == 0 and sim.time == 0.0
    np.testing.assert_array_equal(snapshot(sim)["positions"], start["positions"])
    check_time_step_detail(sim, info, cfl=0.5)


def check_time_step_detail(sim, info, cfl):
    m = re.match(r"dt = (\S+) s < (\S+) s \(max signal speed (\S+) m/s, max acceleration (\S+) m/s²\)",
                 info["detail"])
    assert m, info["detail"]
    dt, min_dt = float(m.group(1)), float(m.group(2))
    assert min_dt == pytest.approx(1e-4 * cfl * sim.h / sim.c0, rel=1e-3)
    assert dt < min_dt


def test_time_step_collapse_in_a_supersonic_impact():
    """With c0 = 0.3 mm/s, min_dt = 1e-4 K h / c0 is 2.2 ms: the falling layer steps at the
    gravity limit 0.25 √(h/g) ≈ 9 ms until it hits the floor, where the impact accelerations
    need far shorter steps and the time step collapses, mid-run."""
    sim = drop_scene(c0=3e-4).build()
    assert sim.c0 == 3e-4
    before, error = step_until_failure(sim, 300)
    info = assert_failure_kept_state(sim, before, error, "time step collapsed")
    assert info["step"] > 10 and sim.time > 0.2
    check_time_step_detail(sim, info, cfl=0.5)
    assert inside(sim.positions, sim.domain)


EXACT_RIEMANN_IMPACT = """
import floe
s = floe.Scene(2, 0.01, c0=0.3, riemann="exact", threads=1)
s.add_box_walls([0.0, 0.0], [0.1, 0.3])
s.fill_box([0.0, 0.2], [0.1, 0.25])
sim = s.build()
try:
    sim.steps(300)
    print("finished", sim.step_count)
except floe.SimulationError as e:
    print("SimulationError:", e)
"""


def test_exact_riemann_solver_impact_fails_cleanly():
    """The supersonic impact (c0 = 0.3 m/s, dropped 0.2 m) with the exact Riemann solver must
    end, with SimulationError or not, instead of hanging; it takes well under a second.
    (It used to hang: a non-positive extrapolated density sent the bracket search to
    infinity. The solver now returns NaN for non-physical sides and the extrapolation to a
    wall falls back to the particle's own state.)"""
    try:
        out = subprocess.run([sys.executable, "-c", EXACT_RIEMANN_IMPACT], check=False,
                             capture_output=True, text=True, timeout=30)
    except subprocess.TimeoutExpired:
        pytest.fail("the run hung for 30 s (exact Riemann solver)")
    assert out.returncode == 0, out.stderr


# --------------------------------------------------------------------------- Ctrl-C


def test_keyboard_interrupt_keeps_a_consistent_state():
    """SIGINT during a long run raises KeyboardInterrupt (the GIL is released while stepping and
    signals are checked between slices of 0.2 s) and leaves a state that can be read and run
    on."""
    sim = tank_scene().build()
    t0 = time.perf_counter()
    sim.steps(20)
    per_step = (time.perf_counter() - t0) / 20
    # Long enough to take ~10 s of wall time if the interrupt were lost.
    until = sim.time + sim.last_dt * 10.0 / max(per_step, 1e-6)
    timer = threading.Timer(0.3, signal.pthread_kill, (threading.main_thread().ident, signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.run(until)
    finally:
        timer.cancel()
    assert time.perf_counter() - t0 < 5.0
    assert 0.0 < sim.time < until
    n = sim.step_count
    assert n > 20
    assert np.all(np.isfinite(sim.positions)) and np.all(np.isfinite(sim.velocities))
    assert inside(sim.positions, sim.domain)
    np.testing.assert_array_equal(np.sort(sim.ids), np.arange(sim.n_particles))
    t = sim.time
    sim.steps(3)
    assert sim.step_count == n + 3 and sim.time > t
