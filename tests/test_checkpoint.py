"""Checkpoint and restart (issue: outputs, item 6): 200 steps straight, or 100 + save + load
into a newly built simulation of the same scene + 100, give identical arrays (bit for bit, also
with another thread count); bad checkpoints raise ValueError naming the entry."""

import numpy as np
import pytest

import floe
from floe.checkpoint import load_checkpoint, read_checkpoint, save_checkpoint


def dam_break_scene(dim, threads=2):
    dx = 0.02 if dim == 2 else 0.05
    scene = floe.Scene(dim, dx, threads=threads)
    scene.add_box_walls([0.0] * dim, [0.9] + [0.3] * (dim - 2) + [0.6])
    scene.fill_box([0.0] * dim, [0.6] + [0.3] * (dim - 2) + [0.3])
    return scene


def dam_break(dim, threads=2):
    return dam_break_scene(dim, threads).build()


def bodies_in_the_dam_break(dim, threads=2, motion="dynamic"):
    """The dam break with a light ball thrown over it into the water (it moves fast enough for
    its particle–element lists to be rebuilt on their own) and a heavy ball on a hard floor (a
    contact wall) under water, whose warm-started contact impulses cross the restart (with
    ``motion="fixed"``, the same scene with both balls held)."""
    scene = dam_break_scene(dim, threads)
    up = [0.0] * (dim - 1) + [1.0]
    scene.add_half_space([0.0] * dim, up)
    held = motion == "fixed"
    scene.add_ball(0.05, [0.15] * (dim - 1) + [0.5], density=None if held else 500.0, motion=motion,
                   velocity=None if held else [3.0] + [0.0] * (dim - 1))
    scene.add_ball(0.06, [0.4] + [0.15] * (dim - 2) + [0.06001], density=None if held else 2000.0,
                   motion=motion)
    return scene.build()


def arrays(sim):
    return dict(positions=sim.positions, velocities=sim.velocities, mass=sim.mass, weights=sim.weights,
                ids=sim.ids, time=np.array(sim.time), steps=np.array(sim.step_count))


def check_restart(make, dim, advance, steps, read, path):
    """`steps` straight against `steps // 2` + checkpoint + restore (2 and 1 threads) + the rest."""
    straight, first = make(dim), make(dim)
    advance(straight, steps)
    advance(first, steps // 2)
    first.save_checkpoint(path)
    for threads in (2, 1):
        resumed = make(dim, threads)
        resumed.load_checkpoint(path)
        advance(resumed, steps - steps // 2)
        a, b = read(straight), read(resumed)
        for key in a:
            assert np.array_equal(a[key], b[key]), f"{make.__name__} {dim}D, {threads} threads: {key} differs"


@pytest.mark.parametrize("dim", [2, 3])
def test_restart_gives_the_same_trajectory(dim, tmp_path):
    check_restart(dam_break, dim, lambda s, n: s.steps(n), 200, arrays, tmp_path / "run.npz")


def test_bad_checkpoints_raise_value_error_naming_the_entry(tmp_path):
    sim = dam_break(2)
    sim.steps(3)
    path = tmp_path / "good.npz"
    save_checkpoint(sim, path)
    good = read_checkpoint(path)
    before = sim.positions.copy()
    cases = {
        "mass": dict(good, mass=good["mass"][:-1]),
        "kind": dict(good, kind="bodies"),
        "dim": dict(good, dim=3),
        "element_position": dict(good, element_position=good["element_position"][:-2]),
        "format": dict(good, format=99),
        "transport": dict(good, transport=np.full_like(good["transport"], 7)),
    }
    for name, state in cases.items():
        bad = tmp_path / f"{name}.npz"
        np.savez(bad, **{k: np.asarray(v) for k, v in state.items()})
        with pytest.raises(ValueError, match=name):
            load_checkpoint(sim, bad)
    missing = {k: v for k, v in good.items() if k != "momentum"}
    np.savez(tmp_path / "missing.npz", **{k: np.asarray(v) for k, v in missing.items()})
    with pytest.raises(ValueError, match="momentum"):
        load_checkpoint(sim, tmp_path / "missing.npz")
    assert np.array_equal(sim.positions, before)
    with pytest.raises(ValueError, match="dim 2 is not 3"):
        load_checkpoint(dam_break(3), path)


def fluid_and_body_arrays(sim):
    state = sim.bodies
    keys = ("com", "rotation", "velocity", "angular_velocity")
    return dict(arrays(sim), elements=sim.element_positions, **{f"body_{k}": state[k] for k in keys})


@pytest.mark.parametrize("dim", [2, 3])
def test_restart_with_moving_bodies_gives_the_same_trajectory(dim, tmp_path):
    """Bodies in the fluid: their states, their contacts and the particle–element lists (rebuilt
    on their own as the bodies move) cross the file."""
    check_restart(bodies_in_the_dam_break, dim, lambda s, n: s.steps(n), 300, fluid_and_body_arrays,
                  tmp_path / "bodies_in_fluid.npz")


def test_the_last_steps_loads_come_back_with_a_checkpoint(tmp_path):
    """The outputs of the last step (hydraulic and contact loads of a fluid scene, contact
    forces of a body simulation) read the same right after a restore as before the save."""
    fluid = bodies_in_the_dam_break(2)
    fluid.steps(150)
    fluid.save_checkpoint(tmp_path / "fluid.npz")
    resumed = bodies_in_the_dam_break(2)
    resumed.load_checkpoint(tmp_path / "fluid.npz")
    for name in ("body_step_loads", "body_contact_loads"):
        before, after = getattr(fluid, name)(), getattr(resumed, name)()
        assert np.abs(before[0]).max() > 0.0, name
        for a, b in zip(before, after, strict=True):
            assert np.array_equal(a, b), name
    bodies = hard_boxes(2)
    bodies.step(300)
    bodies.save_checkpoint(tmp_path / "bodies.npz")
    again = hard_boxes(2)
    again.load_checkpoint(tmp_path / "bodies.npz")
    assert np.abs(bodies.contact_forces).max() > 0.0
    assert np.array_equal(again.contact_forces, bodies.contact_forces)
    assert np.array_equal(again.contact_torques, bodies.contact_torques)


def test_body_states_in_a_checkpoint_must_fit_the_scene(tmp_path):
    """A checkpoint of the scene with its balls held has no body states, and the scene with
    them free refuses it (and the other way round); body entries of the wrong length are named."""
    moving, held = bodies_in_the_dam_break(2), bodies_in_the_dam_break(2, motion="fixed")
    moving.steps(3)
    held.steps(3)
    moving.save_checkpoint(tmp_path / "moving.npz")
    held.save_checkpoint(tmp_path / "held.npz")
    before = moving.bodies["com"].copy()
    with pytest.raises(ValueError, match="no body states"):
        load_checkpoint(moving, tmp_path / "held.npz")
    with pytest.raises(ValueError, match="no body moves"):
        load_checkpoint(held, tmp_path / "moving.npz")
    good = read_checkpoint(tmp_path / "moving.npz")
    cases = {
        "body states": dict(good, com=good["com"][:-1], rotation=good["rotation"][:-1],
                            velocity=good["velocity"][:-1], angular_velocity=good["angular_velocity"][:-1]),
        "velocity": dict(good, velocity=good["velocity"][:-1]),
        "element_list_origin": dict(good, element_list_origin=good["element_list_origin"][:-1]),
    }
    for name, state in cases.items():
        bad = tmp_path / "bad.npz"
        np.savez(bad, **{k: np.asarray(v) for k, v in state.items()})
        with pytest.raises(ValueError, match=name):
            load_checkpoint(moving, bad)
    assert np.array_equal(moving.bodies["com"], before)


def soft_column(dim, threads=2):
    from floe import granular
    counts = (6, 6) if dim == 2 else (4, 4, 4)
    return granular.column_scene(dim, counts, 0.02, 0.05, 1000.0, 30.0, threads=threads).build()


def hard_boxes(dim, threads=2):
    scene = floe.BodyScene(dim, threads=threads)
    scene.add_material(restitution=0.5, friction=0.3)
    up = np.zeros(dim)
    up[-1] = 1.0
    scene.add_half_space(np.zeros(dim), up)
    rng = np.random.default_rng(4)
    for k in range(6):
        at = np.zeros(dim)
        at[0] = 0.05 * (k % 2)
        at[-1] = 0.1 + 0.12 * k
        rotation = rng.uniform(-0.3, 0.3, 1 if dim == 2 else 3)
        scene.add_box([0.04] * dim, at, density=500.0, rotation=rotation[0] if dim == 2 else rotation)
    return scene.build()


def body_arrays(sim):
    return dict(positions=sim.positions, rotations=sim.rotations, velocities=sim.velocities,
                angular=sim.angular_velocities, impulses=sim.contact_impulses, time=np.array(sim.time),
                steps=np.array(sim.steps), peak=np.array(sim.peak_overlap))


@pytest.mark.parametrize("make", [soft_column, hard_boxes])
@pytest.mark.parametrize("dim", [2, 3])
def test_restart_of_bodies_gives_the_same_trajectory(make, dim, tmp_path):
    """Soft contacts carry tangential springs and a pair list across the restart, hard ones the
    warm start of the impulses: both must survive the file."""
    check_restart(make, dim, lambda s, n: s.step(n), 600, body_arrays, tmp_path / "bodies.npz")


def test_a_fluid_checkpoint_is_refused_by_a_body_simulation(tmp_path):
    fluid = dam_break(2)
    fluid.steps(2)
    save_checkpoint(fluid, tmp_path / "fluid.npz")
    with pytest.raises(ValueError, match="kind"):
        load_checkpoint(soft_column(2), tmp_path / "fluid.npz")
