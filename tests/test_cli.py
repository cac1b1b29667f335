"""The command line (``floe run``, ``floe --help``) and progress bars of runs: output files
with a row per output time, the final state bit-identical to the same run in code, quiet
mode, bad input, and the ``--vtk`` hook. Scenes are tiny."""

from __future__ import annotations

import csv
import math
import subprocess
import sys
import types

import numpy as np
import pytest

import floe
from floe import runner


def fluid_scene() -> floe.Scene:
    """A 2D dam break of 300 particles (20 × 15 at 1 cm) in a 0.4 × 0.25 m tank."""
    scene = floe.Scene(2, 0.01, threads=1)
    scene.add_box_walls([0.0, 0.0], [0.4, 0.25])
    scene.fill_box([0.0, 0.0], [0.2, 0.15])
    return scene


def floating_scene() -> floe.Scene:
    """The dam break of :func:`fluid_scene` with a light disc floating on it and a hard floor
    (a contact wall, without elements)."""
    scene = fluid_scene()
    scene.add_half_space([0.0, 0.0], [0.0, 1.0])
    scene.add_ball(0.03, [0.1, 0.15], density=500.0)
    return scene


def body_scene() -> floe.BodyScene:
    """A disc and a box falling onto a floor (2D)."""
    scene = floe.BodyScene(2, threads=1)
    scene.add_half_space([0.0, 0.0], [0.0, 1.0])
    scene.add_ball(0.05, [0.0, 0.2], density=1000.0)
    scene.add_box([0.05, 0.03], [0.3, 0.1], density=500.0, rotation=0.1)
    return scene


def floe_cli(*args, cwd=None) -> subprocess.CompletedProcess:
    """Runs ``python -m floe ARGS``."""
    return subprocess.run([sys.executable, "-m", "floe", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=120)


def read_series(path) -> tuple[list[str], np.ndarray]:
    """(header, rows) of a series CSV."""
    with open(path, newline="") as f:
        table = list(csv.reader(f))
    return table[0], np.array(table[1:], dtype=float)


def output_times(until: float, interval: float) -> list[float]:
    """The start, every multiple of ``interval`` before ``until``, and ``until``."""
    n = math.ceil(until / interval - 1e-9)
    return [0.0] + [k * interval for k in range(1, n)] + [until]


def test_floe_run_writes_the_fluid_series_and_final_state(tmp_path):
    path, out = tmp_path / "tank.toml", tmp_path / "out"
    fluid_scene().to_toml(path)
    until, interval = 0.02, 0.004
    done = floe_cli("run", path, "--until", until, "--interval", interval, "--out", out, "--quiet")
    assert done.returncode == 0, done.stderr
    assert done.stdout == "" and done.stderr == ""
    header, rows = read_series(out / "tank_series.csv")
    assert header[:5] == ["time", "steps", "total_mass", "kinetic_energy", "max_speed"]
    assert header[5:] == ["wall0_tank_fx", "wall0_tank_fz"]
    np.testing.assert_allclose(rows[:, 0], output_times(until, interval), rtol=0, atol=1e-12)
    assert rows[0, 1] == 0 and np.all(np.diff(rows[:, 1]) > 0)
    # The same run in code gives the same last row and final state (reading the wall loads at
    # the output times, as the CLI does, does not change the run).
    sim = fluid_scene().build()
    sim.run(until, output_interval=interval)
    assert rows[-1, 1] == sim.step_count
    assert rows[-1, 2] == sim.total_mass()
    assert rows[-1, 3] == 0.5 * np.dot(sim.mass, np.sum(sim.velocities ** 2, axis=1))
    assert rows[-1, 4] == np.linalg.norm(sim.velocities, axis=1).max() > 0
    np.testing.assert_array_equal(rows[-1, 5:], sim.wall_loads()[0].ravel())
    final = np.load(out / "tank_final.npz")
    assert final["time"] == sim.time and final["steps"] == sim.step_count
    for name in ("positions", "velocities", "pressure", "density", "mass", "weights", "ids"):
        np.testing.assert_array_equal(final[name], getattr(sim, name), err_msg=name)
    assert list(final["wall_names"]) == sim.wall_names


@pytest.mark.parametrize("make", [fluid_scene, floating_scene, body_scene])
def test_floe_run_resumes_from_its_checkpoint_bit_for_bit(make, tmp_path):
    """0 → 0.012 s, then --resume to 0.02 s, ends in the state of one run 0 → 0.02 s (the same
    output times, so the same steps), and nothing of the first part is lost: the series CSV and
    the VTK series continue (the same text and the same frames as the uninterrupted run's)."""
    path = tmp_path / "scene.toml"
    make().to_toml(path)
    whole, part = tmp_path / "whole", tmp_path / "part"
    for until, out in ((0.02, whole), (0.03, part)):
        done = floe_cli("run", path, "--until", until, "--interval", 0.004, "--out", out, "--quiet", "--vtk")
        assert done.returncode == 0, done.stderr
    # The part run went past 0.012 s; resume from a checkpoint at 0.012 s drops its later rows.
    early = tmp_path / "early"
    done = floe_cli("run", path, "--until", 0.012, "--interval", 0.004, "--out", early, "--quiet")
    assert done.returncode == 0, done.stderr
    resumed = floe_cli("run", path, "--until", 0.02, "--interval", 0.004, "--out", part, "--quiet", "--vtk",
                       "--resume", early / "scene_checkpoint.npz")
    assert resumed.returncode == 0, resumed.stderr
    a, b = np.load(whole / "scene_final.npz"), np.load(part / "scene_final.npz")
    assert sorted(a.files) == sorted(b.files)
    for key in a.files:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert (whole / "scene_series.csv").read_text() == (part / "scene_series.csv").read_text()
    import pyvista as pv
    ra, rb = pv.get_reader(str(whole / "scene.pvd")), pv.get_reader(str(part / "scene.pvd"))
    assert ra.time_values == rb.time_values and len(ra.time_values) == 6
    for reader in (ra, rb):
        reader.set_active_time_value(reader.time_values[-1])
    la, lb = ra.read(), rb.read()
    np.testing.assert_array_equal(la[0].points, lb[0].points)
    too_late = floe_cli("run", path, "--until", 0.01, "--out", part, "--quiet", "--resume",
                        part / "scene_checkpoint.npz")
    assert too_late.returncode == 2 and "--until" in too_late.stderr


def test_floe_run_of_a_floating_body_writes_its_motion(tmp_path):
    """A fluid scene with bodies: the series holds the centre of mass and velocity of the body
    in the water (not of the contact wall), the final state the bodies' state, as in code."""
    path = tmp_path / "float.toml"
    floating_scene().to_toml(path)
    done = floe_cli("run", path, "--until", 0.01, "--interval", 0.005, "--out", tmp_path, "--quiet")
    assert done.returncode == 0, done.stderr
    header, rows = read_series(tmp_path / "float_series.csv")
    assert header[-4:] == ["body1_x", "body1_z", "body1_vx", "body1_vz"]
    assert not any(h.startswith("body0_") for h in header)
    sim = floating_scene().build()
    sim.run(0.01, output_interval=0.005)
    state = sim.bodies
    np.testing.assert_array_equal(rows[-1, -4:], np.concatenate([state["com"][1], state["velocity"][1]]))
    assert rows[-1, -1] != rows[0, -1]
    final = np.load(tmp_path / "float_final.npz")
    for key, value in state.items():
        np.testing.assert_array_equal(final[f"body_{key}"], value, err_msg=key)


def test_floe_run_writes_the_body_series_with_the_default_interval(tmp_path):
    path = tmp_path / "drop.toml"
    body_scene().to_toml(path)
    until = 0.3
    done = floe_cli("run", path.name, "--until", until, "--threads", 2, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "drop.toml: 2D, 3 bodies" in done.stdout
    assert "body-steps/s" in done.stderr and "t = 0.3/0.3 s" in done.stderr
    header, rows = read_series(tmp_path / "results" / "drop_series.csv")   # default --out
    assert header == ["time", "steps"] + [f"body{i}_{a}" for i in (1, 2) for a in ("x", "z", "vx", "vz")]
    np.testing.assert_allclose(rows[:, 0], output_times(until, until / 100), rtol=0, atol=1e-12)
    sim = body_scene().build()
    sim.run(until, output_interval=until / 100)
    final = np.load(tmp_path / "results" / "drop_final.npz")
    np.testing.assert_array_equal(final["positions"], sim.positions)
    np.testing.assert_array_equal(final["velocities"], sim.velocities)
    assert list(final["kinds"]) == ["half_space", "ball", "box"]
    last = dict(zip(header, rows[-1], strict=True))
    assert last["body1_z"] == sim.positions[1, 1] and last["body2_vx"] == sim.velocities[2, 0]


def test_floe_run_rejects_bad_input_with_status_2(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('kind = "fluid"\n[scene]\ndim = 2\ndx = -0.01\n')
    done = floe_cli("run", path, "--until", 0.1, "--out", tmp_path / "out")
    assert done.returncode == 2 and "dx must be positive and finite, got -0.01" in done.stderr
    fluid_scene().to_toml(path)
    done = floe_cli("run", path, "--until", -1, "--out", tmp_path / "out")
    assert done.returncode == 2 and "--until must be positive" in done.stderr
    assert floe_cli("run", path).returncode == 2            # --until is required (argparse)
    assert not (tmp_path / "out").exists()


def test_floe_help_lists_the_commands():
    done = floe_cli("--help")
    assert done.returncode == 0 and "floe demo" in done.stdout and "floe run" in done.stdout
    done = floe_cli("fly")
    assert done.returncode == 2 and "demo, run" in done.stderr


def test_floe_run_vtk_without_floe_output_says_so(tmp_path, monkeypatch, capsys):
    """A broken install without floe.output (simulated: importing it fails) gives status 2 and
    a message naming what is missing, before anything runs."""
    path = tmp_path / "tank.toml"
    fluid_scene().to_toml(path)
    monkeypatch.setitem(sys.modules, "floe.output", None)
    status = runner.main([str(path), "--until", "0.001", "--vtk", "--out", str(tmp_path / "out"), "--quiet"])
    assert status == 2 and "--vtk needs floe.output.VtkSeries" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_the_vtk_hook_writes_a_frame_at_every_output(tmp_path, monkeypatch):
    """``--vtk`` makes a ``floe.output.VtkSeries(folder, name)`` and calls it with the
    simulation at the start and at every output time (a stand-in module records the calls)."""
    seen = []

    class VtkSeries:
        def __init__(self, folder, name):
            seen.append((folder, name))

        def __call__(self, sim):
            seen.append(sim.time)

    monkeypatch.setitem(sys.modules, "floe.output", types.SimpleNamespace(VtkSeries=VtkSeries))
    path = tmp_path / "drop.toml"
    body_scene().to_toml(path)
    out = str(tmp_path / "out")
    assert runner.main([str(path), "--until", "0.1", "--interval", "0.05", "--out", out, "--vtk",
                        "--quiet"]) == 0
    assert seen[0] == (out, "drop")
    np.testing.assert_allclose(seen[1:], [0.0, 0.05, 0.1], rtol=0, atol=1e-12)


# --------------------------------------------------------------------------- progress


def test_progress_bar_shows_time_and_particle_updates(capsys):
    sim = fluid_scene().build()
    sim.run(0.004, output_interval=0.001, progress=True)
    err = capsys.readouterr().err
    assert "t = 0.004/0.004 s" in err and "particle-updates/s" in err and "100%" in err
    sim.run(0.006, output_interval=0.001)
    assert capsys.readouterr().err == ""


def test_progress_bar_of_bodies_and_advance(capsys):
    sim = body_scene().build()
    sim.advance(0.05, progress=True)
    err = capsys.readouterr().err
    assert "body-steps/s" in err and "t = 0.05/0.05 s" in err
    sim.run(0.1, progress=True)
    assert "t = 0.1/0.1 s" in capsys.readouterr().err
    with pytest.raises(ValueError, match="progress must be True or False, got 'yes'"):
        sim.run(0.2, progress="yes")


def test_progress_does_not_change_the_results():
    a, b = fluid_scene().build(), fluid_scene().build()
    a.run(0.005, output_interval=0.001)
    b.run(0.005, output_interval=0.001, progress=True)
    assert a.step_count == b.step_count
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.velocities, b.velocities)
