"""Scene files (floe.scenefile): exact TOML round trips of every scene option and builder call,
bit-identical simulations from a file and from code, and errors naming the key and the bad
value for malformed files. Scenes are tiny."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import floe
from floe import scenefile

FLUID_STATE = ("positions", "velocities", "pressure", "density", "mass", "weights", "ids")
BODY_STATE = ("positions", "origins", "velocities", "rotations", "angular_velocities",
              "contact_forces", "contact_impulses")


def body_calls() -> set[str]:
    """The body builder methods a fluid scene shares with floe.BodyScene (tested on both)."""
    return set(scenefile.builder_methods(floe.BodyScene)) - {"add_mesh_wall", "add_polyline_wall"}


def constructor_options(cls) -> set[str]:
    """Names of a scene class's constructor arguments."""
    return set(inspect.signature(cls.__init__).parameters) - {"self"}


def calls_in(scene) -> set[str]:
    """The builder methods a scene file of ``scene`` calls."""
    return {entry["call"] for entry in scenefile.to_dict(scene).get("build", [])}


def round_trip(scene, tmp_path, cls):
    """Writes ``scene`` to a file, reads it back with ``cls.from_toml`` and checks that the file
    of the copy is the same text; returns the copy."""
    path = tmp_path / "scene.toml"
    scene.to_toml(path)
    copy = cls.from_toml(path)
    assert type(copy) is type(scene)
    assert scenefile.dumps(copy) == path.read_text()
    assert scenefile.to_dict(copy) == scenefile.to_dict(scene)
    return copy


def assert_same_state(a, b, names) -> None:
    """Bit-identical arrays of two simulations."""
    for name in names:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


# ----------------------------------------------------------------------- fluid scenes


FLUID_OPTIONS_2D = dict(
    h_factor=1.25, kernel="cubic_spline", c0=12.5, rho0=1020.0, gamma=7.5, order=1,
    limiter="van_leer", gradient="plain", riemann="exact", cfl=0.4, gravity=[0.5, -9.7],
    threads=1, domain=([-0.5, -0.5], [1.0, 1.0]), wall_reconstruction=0.25, wall_contact=0.01,
    wall_shift=0.05, wall_fill=0.1, walls="conservative", gamma_floor=0.55, periodic={"x": (0.0, 0.4)},
    body_torque="loads",
)


def every_2d_call(scene: floe.Scene) -> None:
    """Every 2D builder method, with non-default arguments."""
    scene.add_box_walls([0.0, 0.0], [0.4, 0.3], open_top=True)
    scene.add_polyline_wall(np.array([[0.3, 0.0], [0.3, 0.05]]), closed=False, flip=True,
                            name="weir", two_sided=True)
    scene.add_wall_elements([[0.35, 0.1]], [[-1.0, 0.0]], [0.01], name="plate", two_sided=False)
    scene.fill_box([0.0, 0.0], [0.1, 0.1], transport="eulerian")
    scene.fill_polygon([[0.12, 0.0], [0.2, 0.0], [0.16, 0.06]])
    scene.add_fluid(np.array([[0.05, 0.2], [0.06, 0.2]]), transport="lagrangian",
                    velocities=np.array([[0.1, -0.2], [0.0, -0.1]]))


def test_every_2d_option_and_builder_call_round_trips(tmp_path):
    assert set(FLUID_OPTIONS_2D) | {"dim", "dx"} == constructor_options(floe.Scene)
    scene = floe.Scene(2, 0.01, **FLUID_OPTIONS_2D)
    every_2d_call(scene)
    copy = round_trip(scene, tmp_path, floe.Scene)
    assert copy.options == scene.options and copy.particle_count == scene.particle_count
    a, b = scene.build(), copy.build()
    assert (a.c0, a.h, a.domain, a.periodic, a.wall_names) == (b.c0, b.h, b.domain, b.periodic, b.wall_names)
    for name in ("element_positions", "element_normals", "element_sizes", "element_walls"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert_same_state(a, b, FLUID_STATE)


def test_every_3d_builder_call_round_trips(tmp_path):
    pv = pytest.importorskip("pyvista")
    scene = floe.Scene(3, 0.02, threads=1)
    scene.add_box_walls([0.0, 0.0, 0.0], [0.3, 0.2, 0.2])
    scene.add_mesh_wall(pv.Cube(center=(0.22, 0.1, 0.05), x_length=0.04, y_length=0.04,
                                z_length=0.04), fluid="outside", name="block")
    vertices = np.array([[0.26, 0.0, 0.0], [0.26, 0.2, 0.0], [0.26, 0.0, 0.1]])
    scene.add_mesh_wall(vertices, np.array([[0, 1, 2]]), fluid="both", name="sheet")
    scene.fill_mesh(pv.Sphere(radius=0.05, center=(0.08, 0.1, 0.06)))
    scene.fill_box([0.0, 0.0, 0.0], [0.04, 0.04, 0.04])
    called = calls_in(scene) | {"add_wall_elements", "add_fluid"} | body_calls()  # covered elsewhere
    assert called == set(scenefile.builder_methods(floe.Scene)) - {"add_polyline_wall", "fill_polygon"}
    copy = round_trip(scene, tmp_path, floe.Scene)
    a, b = scene.build(), copy.build()
    assert np.array_equal(a.element_positions, b.element_positions)
    assert np.array_equal(a.element_normals, b.element_normals)
    assert_same_state(a, b, FLUID_STATE)


def test_every_fluid_builder_method_is_recorded():
    scene = floe.Scene(2, 0.01, threads=1)
    every_2d_call(scene)
    expected = set(scenefile.builder_methods(floe.Scene)) - {"add_mesh_wall", "fill_mesh"} - body_calls()
    assert calls_in(scene) == expected


def test_a_scene_from_a_file_steps_bit_identically(tmp_path):
    scene = floe.Scene(2, 0.01, threads=1)
    scene.add_box_walls([0.0, 0.0], [0.4, 0.25])
    scene.fill_box([0.0, 0.0], [0.2, 0.2])
    copy = round_trip(scene, tmp_path, floe.Scene)
    a, b = scene.build(), copy.build()
    a.steps(20)
    b.steps(20)
    assert a.step_count == b.step_count == 20 and a.time == b.time
    assert_same_state(a, b, FLUID_STATE)
    assert np.array_equal(a.wall_loads()[0], b.wall_loads()[0])


def test_a_fluid_scene_with_bodies_round_trips_and_steps_bit_identically(tmp_path):
    """Bodies in a fluid scene are recorded like the rest: the copy builds the same elements
    and cut-out, and steps to the same fluid and body state."""
    scene = floe.Scene(2, 0.02, threads=1)
    scene.add_box_walls([0.0, 0.0], [0.6, 0.4])
    scene.fill_box([0.0, 0.0], [0.6, 0.3])
    ice = scene.add_material(restitution=0.2, friction=0.3)
    scene.add_box([0.06, 0.04], [0.2, 0.28], density=917.0, material=ice, rotation=0.1)
    scene.add_ball(0.04, [0.45, 0.12], motion="fixed", material=ice)
    copy = round_trip(scene, tmp_path, floe.Scene)
    assert copy._body_data() == scene._body_data()
    a, b = scene.build(), copy.build()
    assert np.array_equal(a.element_positions, b.element_positions)
    a.steps(20)
    b.steps(20)
    assert_same_state(a, b, FLUID_STATE)
    for key, value in a.bodies.items():
        assert np.array_equal(value, b.bodies[key]), key


def test_floats_round_trip_bit_for_bit(rng):
    """Points of every magnitude (and -0.0) come back as the same float64 values."""
    points = rng.standard_normal((200, 2)) * 10.0 ** rng.integers(-200, 200, size=(200, 2))
    points[0] = [-0.0, 5e-324]
    points[1] = [np.nextafter(1.0, 2.0), 1.0 / 3.0]
    scene = floe.Scene(2, 0.01)
    scene.add_fluid(points)
    copy = scenefile.loads(scenefile.dumps(scene))
    back = np.array(scenefile.to_dict(copy)["build"][0]["points"])
    assert back.dtype == np.float64 and np.array_equal(back, points)
    assert np.array_equal(np.signbit(back), np.signbit(points))


def test_the_record_is_a_copy_of_the_arguments():
    points = np.array([[0.05, 0.05], [0.06, 0.05]])
    scene = floe.Scene(2, 0.01)
    scene.add_fluid(points)
    before = scenefile.dumps(scene)
    points[:] = 99.0
    assert scenefile.dumps(scene) == before


def test_nested_and_failed_calls_are_not_recorded():
    scene = floe.Scene(2, 0.01)
    scene.add_polyline_wall([[0.0, 0.0], [1.0, 0.0]])            # calls add_wall_elements
    scene.fill_polygon([[0.0, 0.0], [0.1, 0.0], [0.05, 0.1]])     # calls add_fluid
    with pytest.raises(ValueError, match="upper"):
        scene.fill_box([0.0, 0.0], [0.1])
    assert [e["call"] for e in scenefile.to_dict(scene)["build"]] == ["add_polyline_wall", "fill_polygon"]
    copy = scenefile.loads(scenefile.dumps(scene))
    assert copy.particle_count == scene.particle_count


# ------------------------------------------------------------------------ body scenes


BODY_OPTIONS = dict(
    gravity=[0.0, 0.0, -9.8], dt=2e-4, threads=1, restitution_threshold=0.01, max_iterations=40,
    tolerance=1e-5, correction_fraction=0.7, slop=2e-3, max_correction=0.1,
    correction_iterations=8, skin=0.25, steps_per_contact=40.0, periodic={"y": (-1.0, 1.0)},
)


def every_body_call(scene: floe.BodyScene) -> None:
    """Every 3D body builder method, with non-default arguments."""
    soft = scene.add_material(restitution=0.8, friction=0.3, stiffness=2e5, model="soft",
                              rolling_friction=0.01)
    hard = scene.add_material(restitution=0.2, friction=0.5)
    scene.set_pair_material(soft, hard, restitution=0.4, friction=0.2, stiffness=1.5e5,
                            model="hard", rolling_friction=0.0)
    scene.add_half_space([0, 0, 0], [0, 0, 1], material=hard)
    scene.add_mesh_wall(np.array([[2.0, -1, 0], [2.0, 1, 0], [2.0, 0, 1]]), [[0, 1, 2]])
    scene.add_ball(0.05, [0.0, 0.0, 0.3], density=1000.0, material=soft, velocity=[0.1, 0, 0],
                   angular_velocity=[0, 1.0, 0], locks={"translation": (False, True, False)})
    scene.add_box([0.05, 0.04, 0.03], [0.3, 0, 0.3], mass=2.0, rotation=[0.3, 0.0, 0.0],
                  locks="y, rx", external_force=[0.1, 0, 0], external_torque=[0, 0, 0.01])
    scene.add_convex(np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]), [0.6, 0, 0.3],
                     density=900.0, rotation=[1.0, 0.0, 0.0, 0.0])
    scene.add_capsule(0.05, 0.02, [0.9, 0, 0.3], density=800.0, motion="kinematic",
                      velocity=[0, 0, -0.1])
    scene.add_cylinder(0.03, 0.04, [1.2, 0, 0.3], motion="fixed")
    scene.add_dilated_disc(0.05, 0.01, [1.5, 0, 0.3], density=917.0,
                           trajectory=([0.5, 1.0], [[1.5, 0, 0.4], [1.6, 0, 0.4]],
                                       [[0.0, 0.0, 0.1], [0.0, 0.0, 0.2]]))


def test_every_body_option_and_builder_call_round_trips(tmp_path):
    assert set(BODY_OPTIONS) | {"dim"} == constructor_options(floe.BodyScene)
    scene = floe.BodyScene(3, **BODY_OPTIONS)
    every_body_call(scene)
    assert calls_in(scene) | {"add_polyline_wall"} == set(scenefile.builder_methods(floe.BodyScene))
    copy = round_trip(scene, tmp_path, floe.BodyScene)
    assert copy.settings == scene.settings and copy._body_data() == scene._body_data()
    assert (copy.gravity, copy.dt, copy.threads) == (scene.gravity, scene.dt, scene.threads)
    assert copy.periodic == scene.periodic == [None, (-1.0, 1.0), None]


def test_a_body_scene_from_a_file_steps_bit_identically(tmp_path):
    scene = floe.BodyScene(2, threads=1)
    grain = scene.add_material(restitution=0.7, friction=0.4, model="soft")
    scene.add_half_space([0, 0], [0, 1], material=grain)
    scene.add_polyline_wall([[-1.0, 0.0], [-1.0, 1.0]], material=grain)
    for k in range(4):
        scene.add_ball(0.02, [0.001 * k, 0.021 + 0.05 * k], density=1000.0, material=grain)
    scene.add_box([0.03, 0.02], [0.2, 0.05], density=917.0, rotation=0.2)
    copy = round_trip(scene, tmp_path, floe.BodyScene)
    a, b = scene.build(), copy.build()
    a.step(20)
    b.step(20)
    assert a.steps == b.steps == 20 and a.time == b.time
    assert_same_state(a, b, BODY_STATE)


def test_load_returns_the_kind_the_file_describes(tmp_path):
    fluid, bodies = tmp_path / "fluid.toml", tmp_path / "bodies.toml"
    floe.Scene(2, 0.01).to_toml(fluid)
    body_scene = floe.BodyScene(2)
    body_scene.add_ball(0.1, [0, 0], density=1.0)
    body_scene.to_toml(bodies)
    assert type(scenefile.load(fluid)) is floe.Scene
    assert type(scenefile.load(bodies)) is floe.BodyScene
    assert scenefile.load(fluid, threads=3).options["threads"] == 3
    with pytest.raises(ValueError, match="kind = 'bodies'.*not a Scene"):
        floe.Scene.from_toml(bodies)
    with pytest.raises(ValueError, match="kind = 'fluid'.*not a BodyScene"):
        floe.BodyScene.from_toml(fluid)
    with pytest.raises(ValueError, match="options: unknown key 'thread'"):
        scenefile.load(fluid, thread=2)


def test_what_toml_cannot_hold_fails_on_writing():
    scene = floe.BodyScene(2)
    scene.add_ball(0.1, [0, 0], density=1.0, trajectory=([1.0], [[0.0, 1.0]], None))
    with pytest.raises(ValueError, match=r"entry 1 \(add_ball\).*None"):
        scenefile.dumps(scene)


# -------------------------------------------------------------------- malformed files


GOOD = """kind = "fluid"
version = 1

[scene]
dim = 2
dx = 0.01

[[build]]
call = "add_box_walls"
lower = [0.0, 0.0]
upper = [0.2, 0.2]

[[build]]
call = "fill_box"
lower = [0.0, 0.0]
upper = [0.1, 0.1]
"""


def test_the_reference_file_is_good():
    scene = scenefile.loads(GOOD)
    assert scene.particle_count == 100 and scenefile.dumps(scene) == GOOD


@pytest.mark.parametrize("old, new, message", [
    # unknown keys
    ('version = 1', 'version = 1\ncolour = "blue"', "unknown top-level key 'colour'.*'blue'"),
    ('dx = 0.01', 'dx = 0.01\nspacing = 0.02', r"\[scene\]: unknown key 'spacing'.*0.02"),
    ('upper = [0.1, 0.1]', 'upper = [0.1, 0.1]\ndepth = 3',
     r"entry 2 \(fill_box\): unknown key 'depth' \(= 3\)"),
    # wrong types
    ('dx = 0.01', 'dx = "0.01"', r"\[scene\]: dx must be a number, got '0.01'"),
    ('upper = [0.2, 0.2]', 'upper = [0.2, 0.2]\nopen_top = 1',
     r"entry 1 \(add_box_walls\): open_top must be true or false, got 1"),
    ('upper = [0.1, 0.1]', 'upper = [0.1, 0.1]\ntransport = 2',
     r"entry 2 \(fill_box\): transport must be a string, got 2"),
    ('upper = [0.1, 0.1]\n', 'upper = "top"\n',
     r"entry 2 \(fill_box\): upper must be 2 finite numbers, got 'top'"),
    ('dim = 2', 'dim = 2.5', r"\[scene\]: dim must be 2 or 3, got 2.5"),
    ('kind = "fluid"', 'kind = 1', "kind must be one of.*got 1"),
    ('version = 1', 'version = "1"', "version must be 1, got '1'"),
    ('call = "fill_box"', 'call = 7', r"entry 2: call = 7 is not a builder method"),
    # bad values
    ('dx = 0.01', 'dx = -0.01', r"\[scene\]: dx must be positive and finite, got -0.01"),
    ('dx = 0.01', 'dx = 0.01\ncfl = 0.0', r"\[scene\]: cfl must be positive and finite, got 0.0"),
    ('kind = "fluid"', 'kind = "gas"', "kind must be one of.*got 'gas'"),
    ('call = "fill_box"', 'call = "add_moon"',
     r"entry 2: call = 'add_moon' is not a builder method of Scene"),
    ('call = "fill_box"', 'call = "build"', r"entry 2: call = 'build' is not a builder method"),
    # missing keys
    ('kind = "fluid"\n', '', "missing required top-level key 'kind'"),
    ('dim = 2\n', '', r"\[scene\]: missing required key 'dim'"),
    ('call = "fill_box"\n', '', "entry 2: missing required key 'call'"),
    ('upper = [0.1, 0.1]\n', '', r"entry 2 \(fill_box\): missing required key 'upper'"),
    # not TOML
    ('dx = 0.01', 'dx = 0.01 0.02', "not valid TOML"),
])
def test_a_malformed_file_names_the_key_and_the_value(tmp_path, old, new, message):
    assert old in GOOD
    path = tmp_path / "bad.toml"
    path.write_text(GOOD.replace(old, new, 1))
    with pytest.raises(ValueError, match=message) as err:
        scenefile.load(path)
    assert str(err.value).startswith(str(path))


@pytest.mark.parametrize("text, message", [
    ('kind = "fluid"\nscene = 3', "scene must be a table of constructor arguments, got 3"),
    ('kind = "fluid"\n[scene]\ndim = 2\ndx = 0.01\n[build]\ncall = "fill_box"',
     r"build must be an array of tables \(\[\[build\]\]\), got \{'call': 'fill_box'\}"),
    ('kind = "fluid"\nbuild = [1]\n[scene]\ndim = 2\ndx = 0.01', r"entry 1 must be a table, got 1"),
    ('kind = "fluid"\n', "missing required top-level key 'scene'"),
    ('kind = "bodies"\n[scene]\ndim = 2\n[[build]]\ncall = "fill_box"',
     r"call = 'fill_box' is not a builder method of BodyScene"),
    ('kind = "bodies"\n[scene]\ndim = 2\n[[build]]\ncall = "add_ball"\nradius = -1.0\nposition = [0, 0]',
     r"entry 1 \(add_ball\): radius must be positive and finite, got -1.0"),
    ('kind = "bodies"\n[scene]\ndim = 2\n[[build]]\ncall = "add_ball"\nradius = 0.1\nposition = [0, 0]'
     '\ndensity = 1.0\nlocks = "q"', r"entry 1 \(add_ball\): locks token 'q'"),
])
def test_malformed_structure_fails_with_the_key(text, message):
    with pytest.raises(ValueError, match=message):
        scenefile.loads(text)
