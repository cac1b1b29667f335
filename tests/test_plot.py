"""floe.plot: off-screen pictures of 2D and 3D states (checked by size and pixel statistics),
GIF animations and matplotlib time-series plots."""

import numpy as np
import pytest

pytest.importorskip("pyvista")
Image = pytest.importorskip("PIL.Image")

import floe  # noqa: E402
from floe import output, plot  # noqa: E402

SIZE = (480, 320)


def dam_break(dim):
    """A small collapsing water column after a few steps (a few hundred particles)."""
    dx = 0.02 if dim == 2 else 0.03
    scene = floe.Scene(dim, dx, threads=2)
    scene.add_box_walls([0.0] * dim, [0.6] + [0.15] * (dim - 2) + [0.3])
    scene.fill_box([0.0] * dim, [0.2] + [0.15] * (dim - 2) + [0.2])
    sim = scene.build()
    sim.run(0.02)
    return sim


def bodies(dim):
    scene = floe.BodyScene(dim, threads=2)
    scene.add_half_space([0.0] * dim, [0.0] * (dim - 1) + [1.0])
    scene.add_box([0.05] * dim, [0.3] + [0.07] * (dim - 2) + [0.1], density=900.0,
                  rotation=0.4 if dim == 2 else [0.0, 0.4, 0.0])
    scene.add_ball(0.04, [0.45] + [0.07] * (dim - 2) + [0.15], density=1000.0)
    return scene.build()


@pytest.fixture(scope="module")
def fluid2d():
    return dam_break(2)


@pytest.fixture(scope="module")
def fluid3d():
    return dam_break(3)


def assert_picture(image, size=SIZE, min_colours=50):
    """The picture has the requested size and is not blank: varied pixels, many colours, and
    some saturated (colour-mapped) pixels besides the white background and gray walls."""
    w, h = size
    assert image.shape == (h, w, 3) and image.dtype == np.uint8
    assert image.std() > 10.0
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > min_colours
    saturation = image.max(axis=2).astype(int) - image.min(axis=2)
    assert (saturation > 60).mean() > 0.01


def assert_png(path, size=SIZE):
    with Image.open(path) as im:
        assert im.format == "PNG" and im.size == size


@pytest.mark.parametrize("free_surface", [False, True])
def test_state_2d_png(tmp_path, fluid2d, free_surface):
    path = tmp_path / "state.png"
    image = plot.state(fluid2d, "pressure", path, window_size=SIZE, free_surface=free_surface)
    assert_picture(image)
    assert_png(path)
    with Image.open(path) as im:
        np.testing.assert_array_equal(np.asarray(im.convert("RGB")), image)


@pytest.mark.parametrize("free_surface", [False, True])
def test_state_3d_png(tmp_path, fluid3d, free_surface):
    path = tmp_path / "state3d.png"
    image = plot.state(fluid3d, "speed", path, window_size=SIZE, free_surface=free_surface)
    assert_picture(image)
    assert_png(path)


def test_fields_change_the_picture(fluid2d):
    by_pressure = plot.state(fluid2d, "pressure", window_size=SIZE)
    by_id = plot.state(fluid2d, "id", window_size=SIZE)
    by_array = plot.state(fluid2d, fluid2d.positions[:, 0], window_size=SIZE, clim=(0.0, 0.3))
    assert_picture(by_array)
    assert np.abs(by_pressure.astype(int) - by_id).mean() > 1.0


@pytest.mark.parametrize("dim", [2, 3])
def test_bodies_alone_and_with_fluid(tmp_path, fluid2d, fluid3d, dim):
    sim = bodies(dim)
    sim.run(0.05)
    alone = plot.state(sim, path=tmp_path / "bodies.png", window_size=SIZE, half_space_extent=0.4)
    assert alone.shape == (SIZE[1], SIZE[0], 3) and alone.std() > 10.0
    assert_png(tmp_path / "bodies.png")
    fluid = fluid2d if dim == 2 else fluid3d
    with_fluid = plot.state(fluid, bodies=sim, window_size=SIZE, half_space_extent=0.4)
    without = plot.state(fluid, bodies=sim, window_size=SIZE, half_space_extent=0.4, show_bodies=False)
    assert_picture(with_fluid)
    assert np.abs(with_fluid.astype(int) - without).sum() > 0


def test_a_fluid_scene_draws_its_own_bodies():
    """A box floating in the dam break's water is drawn with it (show_bodies=False leaves it
    out), without passing it as bodies=."""
    scene = floe.Scene(2, 0.02, threads=2)
    scene.add_box_walls([0.0, 0.0], [0.6, 0.3])
    scene.fill_box([0.0, 0.0], [0.6, 0.15])
    scene.add_box([0.06, 0.04], [0.3, 0.15], density=500.0)
    sim = scene.build()
    drawn = plot.state(sim, window_size=SIZE)
    without = plot.state(sim, window_size=SIZE, show_bodies=False)
    assert_picture(drawn)
    assert np.abs(drawn.astype(int) - without).sum() > 0
    with pytest.raises(ValueError, match="bodies of its own"):
        plot.state(sim, bodies=bodies(2), window_size=SIZE)


def test_bad_arguments(fluid2d, tmp_path):
    with pytest.raises(ValueError, match="field"):
        plot.state(fluid2d, "vorticity")
    with pytest.raises(ValueError, match="one per particle"):
        plot.state(fluid2d, np.zeros(3))
    with pytest.raises(ValueError, match="window_size"):
        plot.state(fluid2d, window_size=(0, 600))
    with pytest.raises(ValueError, match="camera"):
        plot.state(fluid2d, camera="top")
    with pytest.raises(ValueError, match="clim"):
        plot.state(fluid2d, clim=(1.0, 0.0))
    with pytest.raises(ValueError, match="does not exist"):
        plot.state(fluid2d, path=tmp_path / "missing" / "a.png")
    with pytest.raises(ValueError, match="directory"):
        plot.state(fluid2d, path=tmp_path)
    with pytest.raises(ValueError, match="nothing to draw"):
        plot.state()
    with pytest.raises(ValueError, match="gif"):
        plot.animation([np.zeros((20, 20, 3), np.uint8)], tmp_path / "a.mp4")


def test_animation_gif(tmp_path, fluid2d):
    frames = [plot.state(fluid2d, field, window_size=(160, 120)) for field in ("pressure", "speed", "id")]
    path = plot.animation(frames, tmp_path / "run.gif", fps=5)
    with Image.open(path) as im:
        assert im.format == "GIF" and im.size == (160, 120) and im.n_frames == 3
    with pytest.raises(ValueError, match="frame 1"):
        plot.animation([frames[0], frames[0][:10]], tmp_path / "bad.gif")


def test_run_animation(tmp_path):
    sim = bodies(2)
    path = plot.run_animation(sim, tmp_path / "bodies.gif", until=0.04, interval=0.02,
                              window_size=(160, 120), half_space_extent=0.4)
    with Image.open(path) as im:
        assert im.n_frames == 3 and im.size == (160, 120)


def test_time_series_png(tmp_path):
    t = np.linspace(0.0, 1.0, 50)
    path = tmp_path / "series.png"
    image = plot.time_series(t, {"z": np.cos(3 * t), "x": t**2}, path, ylabel="position [m]",
                             reference={"z": (t, np.cos(3 * t) + 0.05)}, size=(640, 400))
    assert image.shape == (400, 640, 3) and image.std() > 5.0
    assert_png(path, (640, 400))
    with pytest.raises(ValueError, match="series 'x'"):
        plot.time_series(t, {"x": t[:3]})
    with pytest.raises(ValueError, match="reference 'z'"):
        plot.time_series(t, {"z": t}, reference={"z": 1.0})


def test_history_of_recorded_bodies(tmp_path):
    sim = bodies(2)
    rec = output.Recorder()
    rec(sim)
    sim.run(0.1, output_interval=0.01, callback=rec)
    t, z = rec.series("position", index=2)
    fall = 0.15 - 0.5 * 9.81 * t**2  # free fall of the ball until it lands
    image = plot.history(rec.states, "position", tmp_path / "ball.png", index=2,
                         reference={"body 2 z": (t, fall)}, size=(500, 300))
    assert image.shape == (300, 500, 3)
    assert_png(tmp_path / "ball.png", (500, 300))
    forces = plot.history(rec.states, "contact_force", index=[1, 2])
    assert forces.shape == (500, 800, 3)
