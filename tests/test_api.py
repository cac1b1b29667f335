"""The Python API: state arrays (shapes, dtypes, ids), stepping and outputs, one build per scene,
and bit-identical results for the same inputs, with one thread or two. Scenes are tiny."""

from __future__ import annotations

import math

import numpy as np
import pytest

import floe

G = 9.81


def tank(dim: int, threads: int = 1, **options) -> floe.Scene:
    """A small tank, its lower part full of water at rest: 2D 0.1 × 0.1 m half full at
    dx = 1 cm (50 particles); 3D 0.1 × 0.1 × 0.1 m at dx = 2 cm, 4 cm deep (50 particles)."""
    if dim == 2:
        s = floe.Scene(2, 0.01, threads=threads, **options)
        s.add_box_walls([0.0, 0.0], [0.1, 0.1])
        s.fill_box([0.0, 0.0], [0.1, 0.05])
    else:
        s = floe.Scene(3, 0.02, threads=threads, **options)
        s.add_box_walls([0.0, 0.0, 0.0], [0.1, 0.1, 0.1])
        s.fill_box([0.0, 0.0, 0.0], [0.1, 0.1, 0.04])
    return s


def dam_break(dim: int, threads: int) -> floe.Scene:
    """A water column collapsing in a tank, with enough particles that two threads split the
    work: 2D 20 × 20 columns of 1 cm (400 particles), 3D 6 × 6 × 8 of 2 cm (288 particles)."""
    if dim == 2:
        s = floe.Scene(2, 0.01, threads=threads)
        s.add_box_walls([0.0, 0.0], [0.4, 0.25])
        s.fill_box([0.0, 0.0], [0.2, 0.2])
    else:
        s = floe.Scene(3, 0.02, threads=threads)
        s.add_box_walls([0.0, 0.0, 0.0], [0.24, 0.12, 0.2])
        s.fill_box([0.0, 0.0, 0.0], [0.12, 0.12, 0.16])
    return s


def by_id(sim: floe.Simulation, name: str) -> np.ndarray:
    return getattr(sim, name)[np.argsort(sim.ids)]


STATE = ("positions", "velocities", "pressure", "density", "mass", "weights", "ids")


# ------------------------------------------------------------------------ state arrays


@pytest.mark.parametrize("dim", [2, 3])
def test_state_arrays_have_the_documented_shapes_and_dtypes(dim):
    sim = tank(dim).build()
    n = sim.n_particles
    assert n == 50 and sim.dim == dim
    for name in ("positions", "velocities"):
        a = getattr(sim, name)
        assert isinstance(a, np.ndarray) and a.shape == (n, dim) and a.dtype == np.float64, name
        assert a.flags.c_contiguous
    for name in ("pressure", "density", "mass", "weights"):
        a = getattr(sim, name)
        assert a.shape == (n,) and a.dtype == np.float64, name
    assert sim.ids.shape == (n,) and sim.ids.dtype == np.uint32
    for name in STATE:
        assert np.all(np.isfinite(getattr(sim, name))), name

    k = len(sim.element_sizes)
    assert k > 0
    assert sim.element_positions.shape == (k, dim) and sim.element_positions.dtype == np.float64
    assert sim.element_normals.shape == (k, dim)
    np.testing.assert_allclose(np.linalg.norm(sim.element_normals, axis=1), 1.0, rtol=1e-12)
    assert sim.element_sizes.shape == (k,) and np.all(sim.element_sizes > 0)
    assert sim.element_walls.shape == (k,) and sim.element_walls.dtype == np.uint32
    assert np.all(sim.element_walls == 0) and sim.wall_names == ["tank"]
    assert sim.element_pressures().shape == (k,)
    assert sim.element_forces().shape == (k, dim)

    assert sim.total_momentum().shape == (dim,)
    assert sim.total_mass() == pytest.approx(sim.mass.sum(), rel=1e-12)
    forces, moments = sim.wall_loads()
    assert forces.shape == (1, dim)
    assert moments.shape == (1, 1 if dim == 2 else 3)
    dx_dt, dw_dt, dm_dt, dmu_dt = sim.derivatives()
    assert dx_dt.shape == (n, dim) and dmu_dt.shape == (n, dim)
    assert dw_dt.shape == (n,) and dm_dt.shape == (n,)

    sim.steps(3)
    for name in STATE:
        a = getattr(sim, name)
        assert a.shape[0] == n and np.all(np.isfinite(a)), name


@pytest.mark.parametrize("dim", [2, 3])
def test_initial_state_is_hydrostatic_water_at_rest(dim):
    s = tank(dim)
    sim = s.build()
    dx, depth = (0.01, 0.05) if dim == 2 else (0.02, 0.04)
    assert sim.h == pytest.approx(1.3 * dx)
    # c0 = 10 sqrt(2 g H) with H the depth of the fill.
    assert 10 * math.sqrt(2 * G * (depth - dx)) <= sim.c0 <= 10 * math.sqrt(2 * G * depth)
    np.testing.assert_array_equal(sim.velocities, 0.0)
    np.testing.assert_allclose(sim.weights, dx**dim, rtol=1e-12)
    np.testing.assert_allclose(sim.mass, sim.density * sim.weights, rtol=1e-12)
    z = sim.positions[:, -1]
    assert np.all(sim.density >= 1000.0)
    deeper = np.argsort(z)
    assert np.all(np.diff(sim.pressure[deeper]) <= 1e-9)
    # Pressure ≈ ρ0 g (surface − z).
    np.testing.assert_allclose(sim.pressure, 1000.0 * G * (depth - z), rtol=1e-2)
    # Default domain: the walls' bounding box grown by 4h.
    lo, hi = sim.domain
    np.testing.assert_allclose(lo, [-4 * sim.h] * dim, rtol=1e-12)
    np.testing.assert_allclose(hi, np.array([0.1] * dim) + 4 * sim.h, rtol=1e-12)


def test_no_walls_means_no_domain_unless_given():
    s = floe.Scene(2, 0.01, threads=1)
    s.fill_box([0.0, 0.0], [0.05, 0.05])
    assert s.build().domain is None
    s = floe.Scene(2, 0.01, threads=1, domain=([-1.0, -2.0], [1.0, 2.0]))
    s.fill_box([0.0, 0.0], [0.05, 0.05])
    assert s.build().domain == ([-1.0, -2.0], [1.0, 2.0])


def test_state_arrays_are_copies():
    sim = tank(2).build()
    p = sim.positions
    p[:] = 123.0
    sim.mass[:] = -1.0
    assert np.all(sim.positions < 1.0) and np.all(sim.mass > 0)
    sim.steps(1)
    assert np.all(p == 123.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_ids_are_a_permutation_of_creation_order(dim):
    sim = dam_break(dim, threads=1).build() if dim == 2 else tank(3).build()
    n = sim.n_particles
    np.testing.assert_array_equal(sim.ids, np.arange(n))
    first = sim.positions.copy()
    for _ in range(3):
        sim.steps(7)
        ids = sim.ids
        assert ids.dtype == np.uint32 and ids.shape == (n,)
        np.testing.assert_array_equal(np.sort(ids), np.arange(n))
    # The particles are reordered internally, but each id keeps following its particle.
    moved = np.linalg.norm(by_id(sim, "positions") - first, axis=1)
    assert np.all(moved < 10 * sim.h)


def test_ids_of_several_fills_follow_the_order_they_were_added():
    s = floe.Scene(2, 0.01, threads=1)
    s.add_box_walls([0.0, 0.0], [0.2, 0.1])
    assert s.fill_box([0.0, 0.0], [0.05, 0.05]) == 25
    assert s.add_fluid([[0.15, 0.005], [0.165, 0.005]]) == 2
    assert s.particle_count == 27
    sim = s.build()
    sim.steps(20)
    x = by_id(sim, "positions")
    assert np.all(x[:25, 0] < 0.1) and np.all(x[25:, 0] > 0.1)


# ---------------------------------------------------------------------------- stepping


def test_steps_advances_step_count_and_time():
    sim = tank(2).build()
    assert sim.step_count == 0 and sim.time == 0.0 and sim.last_dt == 0.0
    sim.steps(0)
    assert sim.step_count == 0 and sim.time == 0.0
    sim.steps(1)
    assert sim.step_count == 1 and sim.time == sim.last_dt > 0
    for n in (1, 5, 12):
        count, t = sim.step_count, sim.time
        sim.steps(n)
        assert sim.step_count == count + n
        assert sim.time > t
    t = sim.time
    sim.steps(1)
    assert sim.time == t + sim.last_dt
    assert sim.rhs_evaluations == 3 * sim.step_count


def test_run_calls_back_at_every_output_time():
    sim = tank(2).build()
    seen = []

    def record(s):
        assert s is sim
        seen.append((s.time, s.step_count))

    sim.run(0.02, output_interval=0.005, callback=record)
    times = [t for t, _ in seen]
    assert times == pytest.approx([0.005, 0.01, 0.015, 0.02], abs=1e-12)
    steps = [c for _, c in seen]
    assert steps == sorted(steps) and steps[0] > 0
    # Continuing: the next outputs are the next multiples, the last one is `until`.
    sim.run(0.032, output_interval=0.005, callback=record)
    times = [t for t, _ in seen[4:]]
    assert times == pytest.approx([0.025, 0.03, 0.032], abs=1e-12)
    assert sim.time == pytest.approx(0.032, abs=1e-12)


def test_run_with_an_interval_that_does_not_divide_the_span():
    sim = tank(2).build()
    seen = []
    sim.run(0.01, output_interval=0.003, callback=lambda s: seen.append(s.time))
    assert seen == pytest.approx([0.003, 0.006, 0.009, 0.01], abs=1e-12)


def test_run_without_interval_calls_back_once_at_the_end():
    sim = tank(2).build()
    seen = []
    sim.run(0.012, callback=lambda s: seen.append(s.time))
    assert seen == pytest.approx([0.012], abs=1e-12)
    n = sim.step_count
    sim.run(sim.time, callback=lambda s: seen.append(s.time))
    assert sim.step_count == n and len(seen) == 2
    sim.run(0.02)
    assert sim.time == pytest.approx(0.02, abs=1e-12) and sim.step_count > n


def test_run_with_interval_and_no_callback():
    sim = tank(2).build()
    sim.run(0.01, output_interval=0.004)
    assert sim.time == pytest.approx(0.01, abs=1e-12)


def test_run_hits_output_times_by_shortening_steps():
    """Outputs every half step: every step is cut at an output time."""
    sim = tank(2).build()
    sim.steps(1)
    dt = sim.last_dt
    start, n = sim.time, sim.step_count
    seen = []
    sim.run(start + 2 * dt, output_interval=dt / 2, callback=lambda s: seen.append(s.time))
    k0 = math.floor(start / (dt / 2) + 1e-9) + 1
    expected = [k * dt / 2 for k in range(k0, k0 + 10) if k * dt / 2 < start + 2 * dt]
    assert seen == pytest.approx(expected + [start + 2 * dt], abs=1e-12)
    assert sim.step_count - n >= len(seen)


def test_relax_returns_to_rest_at_the_same_time():
    sim = tank(2).build()
    sim.relax(0.01, 0.005)
    assert sim.time == 0.0
    np.testing.assert_array_equal(sim.velocities, 0.0)
    assert np.all(np.isfinite(sim.positions))


def test_wall_moments_move_with_the_reference_point():
    sim = tank(2).build()
    sim.steps(2)
    f0, m0 = sim.wall_loads()
    r = np.array([0.3, -0.2])
    f1, m1 = sim.wall_loads(r)
    np.testing.assert_array_equal(f0, f1)
    # M(r) = M(0) − r × F.
    cross = r[0] * f0[0, 1] - r[1] * f0[0, 0]
    assert m1[0, 0] == pytest.approx(m0[0, 0] - cross, rel=1e-9, abs=1e-9 * abs(cross))
    # The walls carry the weight of the water.
    assert f0[0, 1] == pytest.approx(-G * sim.total_mass(), rel=0.1)


# ----------------------------------------------------------------------- one build only


def test_a_scene_builds_once():
    s = tank(2)
    sim = s.build()
    with pytest.raises(ValueError, match=r"this scene was already built"):
        s.build()
    with pytest.raises(ValueError, match=r"this scene was already built"):
        s.fill_box([0.0, 0.05], [0.1, 0.06])
    with pytest.raises(ValueError, match=r"this scene was already built"):
        s.add_fluid([[0.05, 0.07]])
    with pytest.raises(ValueError, match=r"this scene was already built"):
        s.add_box_walls([0.0, 0.0], [0.2, 0.2])
    # The simulation is unaffected.
    assert sim.n_particles == 50
    sim.steps(1)
    assert sim.step_count == 1


def test_wall_indices_and_names():
    s = floe.Scene(2, 0.01, threads=1)
    assert s.add_box_walls([0.0, 0.0], [0.2, 0.1], open_top=True) == 0
    assert s.add_polyline_wall([[0.05, 0.03], [0.15, 0.03]], name="shelf", flip=True) == 1
    s.fill_box([0.0, 0.0], [0.2, 0.02])
    sim = s.build()
    assert sim.wall_names == ["tank", "shelf"]
    walls = sim.element_walls
    assert set(walls.tolist()) == {0, 1}
    shelf = walls == 1
    # flip=True: the shelf's normals point down, towards the water below it.
    np.testing.assert_allclose(sim.element_normals[shelf], [[0.0, -1.0]] * shelf.sum(), atol=1e-12)
    np.testing.assert_allclose(sim.element_sizes[shelf].sum(), 0.1, rtol=1e-9)
    # Open top: no element lies on the top edge.
    assert np.all(sim.element_positions[~shelf, 1] < 0.1 - 1e-9)


def test_closed_mesh_wall_normals_point_into_the_fluid():
    s = floe.Scene(3, 0.02, threads=1)
    v = np.array([[x, y, z] for x in (0.0, 0.1) for y in (0.0, 0.1) for z in (0.0, 0.1)])
    # A cube made of 12 triangles (orientation deliberately mixed: found from the volume).
    t = np.array([
        [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
        [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],
    ])
    assert s.add_mesh_wall(v, t, fluid="inside", name="cube") == 0
    s.fill_box([0.0, 0.0, 0.0], [0.1, 0.1, 0.04])
    sim = s.build()
    inward = np.einsum("ij,ij->i", np.array([0.05, 0.05, 0.05]) - sim.element_positions,
                       sim.element_normals)
    assert np.all(inward > 0)
    assert sim.element_sizes.sum() == pytest.approx(6 * 0.01, rel=1e-9)


def test_fill_polygon_counts_lattice_points_inside():
    s = floe.Scene(2, 0.01, threads=1)
    n = s.fill_polygon([[0.0, 0.0], [0.1, 0.0], [0.1, 0.05], [0.0, 0.05]])
    assert n == 50 == s.particle_count


def test_threads_setting():
    assert tank(2, threads=1).build().threads == 1
    assert tank(2, threads=2).build().threads == 2
    assert tank(2, threads=0).build().threads >= 1


# ------------------------------------------------------------------------- determinism


def run_dam_break(dim: int, threads: int, steps: int) -> floe.Simulation:
    sim = dam_break(dim, threads).build()
    assert sim.threads == threads
    sim.steps(steps)
    return sim


def assert_bit_identical(a: floe.Simulation, b: floe.Simulation):
    assert a.step_count == b.step_count
    assert a.time == b.time and a.last_dt == b.last_dt
    for name in STATE:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@pytest.mark.parametrize("threads", [1, 2])
def test_same_inputs_give_bit_identical_results(threads):
    a = run_dam_break(2, threads, 40)
    b = run_dam_break(2, threads, 40)
    # The column has started to collapse: the test compares a moving flow.
    assert np.abs(a.velocities).max() > 0.05
    assert_bit_identical(a, b)


@pytest.mark.parametrize(("dim", "steps"), [(2, 40), (3, 4)])
def test_one_and_two_threads_give_bit_identical_results(dim, steps):
    one = run_dam_break(dim, 1, steps)
    two = run_dam_break(dim, 2, steps)
    assert one.n_particles >= 256
    assert_bit_identical(one, two)
    np.testing.assert_array_equal(one.element_pressures(), two.element_pressures())
    np.testing.assert_array_equal(one.wall_loads()[0], two.wall_loads()[0])


def test_outputs_do_not_change_the_results():
    """Stopping at output times shortens steps, so compare two runs with the same outputs,
    one of which also reads the state at every output."""
    a = tank(2).build()
    b = tank(2).build()
    a.run(0.02, output_interval=0.004)
    read = []
    b.run(0.02, output_interval=0.004, callback=lambda s: read.append(s.positions))
    assert len(read) == 5
    assert_bit_identical(a, b)


def test_fill_polygon_and_fill_mesh_place_lattices_inside():
    """A 2D triangle and a pyvista box are filled with lattices at spacing dx whose particle
    count matches the enclosed area/volume (every point at least dx/2 inside the polygon)."""
    import pyvista as pv

    scene = floe.Scene(2, 0.02)
    scene.add_polyline_wall(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), closed=True)
    n = scene.fill_polygon(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.5]]))
    area = 0.25
    assert 0.9 * area / 0.02**2 < n <= area / 0.02**2
    sim = scene.build()
    x = sim.positions
    assert np.all(x[:, 1] <= 0.5 * (1.0 - x[:, 0]) + 1e-12)

    scene3 = floe.Scene(3, 0.05)
    tank = pv.Cube(center=(0.25, 0.25, 0.25), x_length=0.5, y_length=0.5, z_length=0.5).triangulate()
    scene3.add_mesh_wall(tank, fluid="inside")
    water = pv.Cube(center=(0.25, 0.25, 0.2), x_length=0.5, y_length=0.5, z_length=0.4)
    assert scene3.fill_mesh(water) == 800  # 10 × 10 × 8 lattice points of the box
    sim3 = scene3.build()
    normals, positions = sim3.element_normals, sim3.element_positions
    assert np.all(np.einsum("ij,ij->i", normals, np.array([0.25, 0.25, 0.25]) - positions) > 0)
