"""VTK time series (floe.output): short 2D and 3D fluid runs and body runs write .pvd series that
pyvista reads back with the right points, fields and times; recorded histories."""

import os

import numpy as np
import pytest

pv = pytest.importorskip("pyvista")

import floe  # noqa: E402
from floe import output  # noqa: E402

FLUID_FIELDS = {"velocity", "pressure", "density", "mass", "weight", "id"}
WALL_FIELDS = {"normal", "pressure", "size", "wall"}
CENTRE_FIELDS = {"velocity", "angular_velocity", "contact_force", "contact_torque", "mass", "body"}


def small_tank(dim):
    """A few hundred particles of still water in a closed tank."""
    dx = 0.01 if dim == 2 else 0.015
    scene = floe.Scene(dim, dx, threads=2)
    scene.add_box_walls([0.0] * dim, [0.3] * (dim - 1) + [0.2])
    scene.fill_box([0.0] * dim, [0.2] + [0.09] * (dim - 2) + [0.08])
    return scene.build()


def body_scene(dim):
    """A floor, a box spinning as it falls and a ball."""
    scene = floe.BodyScene(dim, threads=2)
    zero = [0.0] * dim
    scene.add_half_space(zero, [0.0] * (dim - 1) + [1.0])
    spin = 3.0 if dim == 2 else [0.0, 3.0, 0.0]
    scene.add_box([0.05] * dim, [0.0] * (dim - 1) + [0.2], density=900.0, angular_velocity=spin)
    scene.add_ball(0.03, [0.2] + [0.0] * (dim - 2) + [0.1], density=1000.0)
    return scene.build()


def read_frames(pvd):
    """(times, [dataset at each time]) of a one-kind .pvd read through pyvista."""
    reader = pv.get_reader(pvd)
    frames = []
    for k in range(reader.number_time_points):
        reader.set_active_time_point(k)
        frames.append(reader.read()[0])
    return list(reader.time_values), frames


@pytest.mark.parametrize("dim", [2, 3])
def test_fluid_series_reads_back(tmp_path, dim):
    sim = small_tank(dim)
    recorded = []
    series = output.write_vtk_series(sim, tmp_path, until=3 * 0.004, interval=0.004,
                                     callback=lambda s: recorded.append((s.time, s.pressure)))
    assert len(series.frames) == 4 and len(recorded) == 4
    times, frames = read_frames(series.pvd_path("fluid"))
    np.testing.assert_allclose(times, [t for t, _ in recorded], rtol=0, atol=1e-12)
    for frame, (_, pressure) in zip(frames, recorded, strict=True):
        assert frame.n_points == sim.n_particles
        assert FLUID_FIELDS <= set(frame.point_data.keys())
        np.testing.assert_array_equal(frame.point_data["pressure"], pressure)
    last = frames[-1]
    expected = sim.positions if dim == 3 else np.insert(sim.positions, 1, 0.0, axis=1)
    np.testing.assert_array_equal(last.points, expected)
    assert last.point_data["velocity"].shape == (sim.n_particles, 3)
    np.testing.assert_array_equal(last.point_data["id"], sim.ids)

    wall_times, walls = read_frames(series.pvd_path("walls"))
    assert wall_times == times
    assert walls[-1].n_points == len(sim.element_positions)
    assert WALL_FIELDS <= set(walls[-1].point_data.keys())
    np.testing.assert_array_equal(walls[-1].point_data["pressure"], sim.element_pressures())


def test_every_frame_file_reads_with_pv_read(tmp_path):
    sim = small_tank(2)
    series = output.write_vtk_series(sim, tmp_path, until=0.008, interval=0.004, name="tank")
    for _, files in series.frames:
        assert set(files) == {"fluid", "walls"}
        assert files["fluid"].startswith("tank_fluid_") and files["fluid"].endswith(".vtp")
        assert pv.read(tmp_path / files["fluid"]).n_points == sim.n_particles
        assert pv.read(tmp_path / files["walls"]).n_points == len(sim.element_positions)
    combined = pv.get_reader(series.pvd_path())
    assert list(combined.time_values) == series.times
    assert combined.read().n_blocks == 2  # fluid and walls at every time


@pytest.mark.parametrize("compression", ["zlib", "lz4", "lzma"])
def test_compressed_frames_read_back(tmp_path, compression):
    sim = small_tank(2)
    paths = output.write_vtk(sim, tmp_path, step_index=3, compression=compression)
    assert paths["fluid"].endswith("floe_fluid_000003.vtp")
    np.testing.assert_array_equal(pv.read(paths["fluid"]).point_data["density"], sim.density)
    assert set(output.write_vtk(sim, tmp_path, step_index=4, walls=False)) == {"fluid"}


@pytest.mark.parametrize("dim", [2, 3])
def test_body_series_reads_back(tmp_path, dim):
    sim = body_scene(dim)
    series = output.write_vtk_series(sim, tmp_path, until=0.1, interval=0.05, half_space_extent=0.3)
    assert series.times == pytest.approx([0.0, 0.05, 0.1], abs=1e-12)
    times, surfaces = read_frames(series.pvd_path("bodies"))
    assert times == series.times
    meshes = [sim.surface_mesh(i, 24, 0.3) for i in range(sim.n_bodies)]
    surface = surfaces[-1]
    assert surface.n_points == sum(len(v) for v, _ in meshes)
    assert surface.n_cells == sum(len(f) for _, f in meshes)
    assert set(np.unique(surface.cell_data["body"])) == set(range(sim.n_bodies))
    if dim == 2:
        assert surface.n_lines == surface.n_cells and np.all(surface.points[:, 1] == 0.0)
    else:
        assert surface.n_faces == surface.n_cells
    # Rigid motion: the point velocity relative to the centre has no radial part.
    box = surface.extract_cells(np.flatnonzero(surface.cell_data["body"] == 1))
    centre = sim.positions[1] if dim == 3 else np.insert(sim.positions[1], 1, 0.0)
    v_centre = sim.velocities[1] if dim == 3 else np.insert(sim.velocities[1], 1, 0.0)
    relative = box.point_data["velocity"] - v_centre
    radial = np.einsum("ij,ij->i", relative, box.points - centre)
    assert np.abs(relative).max() > 0.05  # it spins
    np.testing.assert_allclose(radial, 0.0, atol=1e-9)

    _, centres = read_frames(series.pvd_path("body_centres"))
    assert centres[-1].n_points == sim.n_bodies
    assert CENTRE_FIELDS <= set(centres[-1].point_data.keys())
    np.testing.assert_allclose(centres[-1].point_data["contact_force"][:, -1], sim.contact_forces[:, -1])


def floating_tank(dim, motion="dynamic"):
    """The small tank with a light ball floating in it (or held there) and a hard floor (a
    contact wall)."""
    dx = 0.01 if dim == 2 else 0.015
    scene = floe.Scene(dim, dx, threads=2)
    scene.add_box_walls([0.0] * dim, [0.3] * (dim - 1) + [0.2])
    scene.fill_box([0.0] * dim, [0.3] * (dim - 1) + [0.08])
    scene.add_half_space([0.0] * dim, [0.0] * (dim - 1) + [1.0])
    scene.add_ball(0.03, [0.15] * (dim - 1) + [0.09], density=500.0 if motion == "dynamic" else None,
                   motion=motion)
    return scene.build()


@pytest.mark.parametrize("dim", [2, 3])
def test_a_fluid_scene_writes_its_bodies(tmp_path, dim):
    """The bodies of a fluid scene are written with it: their surfaces (the contact wall drawn as
    a square of half-size half_space_extent) and their centres with the hydraulic loads of the
    last step next to the contact loads."""
    sim = floating_tank(dim)
    series = output.write_vtk_series(sim, tmp_path, until=0.01, interval=0.005, half_space_extent=0.3)
    for _, files in series.frames:
        assert set(files) == {"fluid", "walls", "bodies", "body_centres"}
    _, surfaces = read_frames(series.pvd_path("bodies"))
    meshes = [sim.surface_mesh(i, 24, 0.3) for i in range(sim.n_bodies)]
    assert surfaces[-1].n_cells == sum(len(f) for _, f in meshes)
    assert set(np.unique(surfaces[-1].cell_data["body"])) == {0, 1}
    ball = surfaces[-1].extract_cells(np.flatnonzero(surfaces[-1].cell_data["body"] == 1))
    centre = sim.bodies["com"][1] if dim == 3 else np.insert(sim.bodies["com"][1], 1, 0.0)
    np.testing.assert_allclose(np.linalg.norm(ball.points - centre, axis=1), 0.03, rtol=1e-9)
    _, centres = read_frames(series.pvd_path("body_centres"))
    data = centres[-1].point_data
    assert CENTRE_FIELDS | {"hydraulic_force", "hydraulic_torque"} <= set(data.keys())
    force, torque = sim.body_step_loads()
    np.testing.assert_array_equal(data["hydraulic_force"][:, -1], force[:, -1])
    assert data["hydraulic_force"][1, -1] > 0.0  # the water holds the ball up
    np.testing.assert_array_equal(data["hydraulic_torque"], torque)
    np.testing.assert_array_equal(data["mass"], sim.bodies["mass"])
    with pytest.raises(ValueError, match="body"):
        sim.surface_mesh(2)
    with pytest.raises(ValueError, match="resolution"):
        sim.surface_mesh(1, resolution=2)


def test_series_as_run_callback_and_interrupted_index(tmp_path):
    sim = body_scene(2)
    series = output.VtkSeries(tmp_path / "new" / "folder")
    sim.run(0.02, output_interval=0.01, callback=series)
    assert len(series.frames) == 2
    # The index is rewritten after every frame, so it is complete at any point of a run.
    assert len(pv.get_reader(series.pvd_path("bodies")).time_values) == 2
    assert os.path.isfile(series.pvd_path())


def test_bad_arguments(tmp_path):
    sim = body_scene(2)
    a_file = tmp_path / "file.txt"
    a_file.write_text("not a folder")
    with pytest.raises(ValueError, match="not a directory"):
        output.VtkSeries(a_file)
    with pytest.raises(ValueError, match="name"):
        output.VtkSeries(tmp_path, name="a/b")
    with pytest.raises(ValueError, match="compression"):
        output.VtkSeries(tmp_path, compression="gzip")
    with pytest.raises(ValueError, match="step_index"):
        output.write_vtk(sim, tmp_path, step_index=-1)
    with pytest.raises(ValueError, match="sim must be"):
        output.write_vtk("nothing", tmp_path, step_index=0)
    with pytest.raises(ValueError, match="interval"):
        output.write_vtk_series(sim, tmp_path, until=0.1, interval=0.0)
    with pytest.raises(ValueError, match="kind"):
        output.VtkSeries(tmp_path).pvd_path("particles")


def test_recorded_body_histories():
    sim = body_scene(2)
    rec = output.Recorder()
    rec(sim)
    sim.run(0.1, output_interval=0.02, callback=rec)
    t, curves = rec.series("position", index=2)
    np.testing.assert_allclose(t, np.arange(6) * 0.02, atol=1e-12)
    assert set(curves) == {"body 2 x", "body 2 z"}
    assert curves["body 2 z"][-1] < curves["body 2 z"][0]  # the ball falls
    _, angles = rec.series("angle", index=[1])
    assert list(angles) == ["body 1"] and angles["body 1"][-1] > 0.1  # it turns
    with pytest.raises(ValueError, match="quantity"):
        rec.series("temperature")
    with pytest.raises(ValueError, match="not recorded"):
        rec.series("wall_force")
    with pytest.raises(ValueError, match="index 7"):
        rec.series("velocity", index=7)


def test_recorded_fluid_histories_and_probes():
    sim = small_tank(2)
    depth, rho, g = 0.08, 1000.0, 9.81
    probe = [[0.1, 0.03]]
    rec = output.Recorder(probes=probe)
    rec(sim)  # the hydrostatic start
    sim.run(0.01, output_interval=0.005, callback=rec)
    t, pressure = rec.series("probe_pressure")
    assert len(t) == 3 and np.all(np.isfinite(pressure["probe 0"]))
    assert pressure["probe 0"][0] == pytest.approx(rho * g * (depth - probe[0][1]), rel=0.1)
    _, forces = rec.series("wall_force")
    assert set(forces) == {"wall 0 x", "wall 0 z"}
    weight = rho * g * sim.weights.sum()  # the tank carries the water (per m of span)
    assert -forces["wall 0 z"][0] == pytest.approx(weight, rel=0.1)
    assert np.isnan(output.probe_pressures(sim, [[0.29, 0.19]]))[0]  # in the air


@pytest.mark.parametrize("dim", [2, 3])
def test_recorded_histories_of_bodies_in_water(dim):
    """A fluid scene with bodies records the body quantities (one row per body, the contact
    wall included) and the hydraulic load of the last step; the ball, dropped from 1 cm above
    its rest level, is held up by the water."""
    sim = floating_tank(dim)
    rec = output.Recorder()
    sim.run(0.02, output_interval=0.01, callback=rec)
    t, z = rec.series("position", index=1)
    assert len(t) == 2 and z["body 1 z"][-1] == sim.bodies["com"][1][-1]
    _, lift = rec.series("hydraulic_force", index=1)
    force, torque = sim.body_step_loads()
    assert lift["body 1 z"][-1] == force[1][-1] > 0.0
    _, turn = rec.series("hydraulic_torque", index=1)
    assert len(turn) == (1 if dim == 2 else 3)
    _, angles = rec.series("angle")
    assert len(angles) == 2 * (1 if dim == 2 else 3)
    assert output.series(rec.states, "contact_force")[1]["body 0 z"].shape == (2,)


def test_held_bodies_record_the_load_of_the_current_state():
    """A held body keeps no step loads: its recorded and written hydraulic load is that of the
    current state (body_loads), not zeros."""
    sim = floating_tank(2, motion="fixed")
    assert not sim.bodies_move
    rec = output.Recorder()
    sim.run(0.01, output_interval=0.01, callback=rec)
    _, lift = rec.series("hydraulic_force", index=1)
    force, _ = sim.body_loads()
    assert lift["body 1 z"][-1] == force[1][1] > 0.0
    data = output.body_centres_polydata(sim).point_data
    assert data["hydraulic_force"][1, 2] == force[1][1]


def test_writing_leaves_the_run_alone(tmp_path):
    """Reading the state (pressures on the walls included) for output changes nothing: a run with
    VTK frames ends bit for bit where a run that only stops at the same times ends."""
    written, plain = small_tank(2), small_tank(2)
    output.write_vtk_series(written, tmp_path, until=0.01, interval=0.002)
    plain.run(0.01, output_interval=0.002, callback=lambda s: None)
    assert written.step_count == plain.step_count
    np.testing.assert_array_equal(written.positions, plain.positions)
    np.testing.assert_array_equal(written.pressure, plain.pressure)


def test_a_series_resumed_at_a_time_keeps_the_earlier_frames_and_refuses_a_foreign_index(tmp_path):
    """``VtkSeries(resume_at=t)`` (a run restarted from a checkpoint) keeps the frames before t
    and numbers on; an index that is not a floe .pvd raises ValueError naming it."""
    from floe.output import VtkSeries, write_pvd

    write_pvd(tmp_path / "floe.pvd", [(0.0, "floe_fluid_000000.vtp", 0), (0.1, "floe_fluid_000001.vtp", 0),
                                      (0.2, "floe_fluid_000002.vtp", 0)])
    series = VtkSeries(tmp_path, resume_at=0.2)
    assert series.times == [0.0, 0.1]
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "floe.pvd").write_text("<not xml")
    with pytest.raises(ValueError, match="floe.pvd"):
        VtkSeries(tmp_path / "bad", resume_at=1.0)
