"""The Python API of rigid bodies and contacts without fluid (floe.BodyScene,
floe.BodySimulation): bad input raises ValueError naming the value, bodies bounce (hard) and
come to rest (soft) in 2D and 3D, the state arrays have the documented shapes, walls, motions,
locks and rotations do what they say, and long runs release the GIL and stop on Ctrl-C. Every
scene has a handful of bodies; the whole file runs in a few seconds."""

from __future__ import annotations

import math
import signal
import threading
import time

import numpy as np
import pytest

import floe

G = 9.81
R = 0.05  # ball radius [m]


def up(dim: int, z: float) -> list[float]:
    """The point (0, …, 0, z)."""
    return [0.0] * (dim - 1) + [z]


def drop(dim: int, *, model: str = "hard", restitution: float = 0.8, height: float = 0.5,
         threads: int = 1, **scene_options) -> floe.BodyScene:
    """A ball of radius R whose bottom is `height` above a floor (a half-space at z = 0)."""
    s = floe.BodyScene(dim, threads=threads, **scene_options)
    s.add_material(restitution=restitution, friction=0.3, stiffness=1e5, model=model)
    s.add_ball(R, up(dim, height + R), density=1000.0)
    s.add_half_space(up(dim, 0.0), up(dim, 1.0))
    return s


def heights_and_peaks(sim: floe.BodySimulation, until: float, every: float = 1e-3):
    """Heights of the ball's bottom sampled every `every` s, and the local maxima among them."""
    z = []
    sim.run(until, output_interval=every, callback=lambda s: z.append(s.positions[0, -1] - R))
    z = np.array(z)
    peaks = [z[i] for i in range(1, len(z) - 1) if z[i] > z[i - 1] and z[i] >= z[i + 1]]
    return z, peaks


# ------------------------------------------------------------------- bad input


def scene(dim: int) -> floe.BodyScene:
    s = floe.BodyScene(dim)
    s.add_material()
    return s


P2, P3 = [0.0, 1.0], [0.0, 0.0, 1.0]
BAD_BODIES = [
    # (dim, call, name in the message)
    (2, lambda s: s.add_ball(0.0, P2, density=1.0), "radius"),
    (3, lambda s: s.add_ball(-1.0, P3, density=1.0), "radius"),
    (2, lambda s: s.add_ball(float("nan"), P2, density=1.0), "radius"),
    (3, lambda s: s.add_ball(float("inf"), P3, density=1.0), "radius"),
    (3, lambda s: s.add_ball("big", P3, density=1.0), "radius"),
    (2, lambda s: s.add_box([0.1, -0.1], P2, density=1.0), "half_extents"),
    (3, lambda s: s.add_box([0.1, 0.1], P3, density=1.0), "half_extents"),
    (3, lambda s: s.add_box([0.1, 0.0, 0.1], P3, density=1.0), "half_extents"),
    (2, lambda s: s.add_capsule(0.0, 0.1, P2, density=1.0), "half_height"),
    (3, lambda s: s.add_capsule(0.1, -0.1, P3, density=1.0), "radius"),
    (3, lambda s: s.add_cylinder(float("nan"), 0.1, P3, density=1.0), "half_height"),
    (3, lambda s: s.add_cylinder(0.1, 0.0, P3, density=1.0), "radius"),
    (3, lambda s: s.add_dilated_disc(0.5, 0.0, P3, density=1.0), "border_radius"),
    (3, lambda s: s.add_dilated_disc(0.5, -0.1, P3, density=1.0), "border_radius"),
    (3, lambda s: s.add_dilated_disc(-0.1, 0.1, P3, density=1.0), "core_radius"),
    (2, lambda s: s.add_convex([[0, 0], [1, 0]], P2, density=1.0), "points"),
    (3, lambda s: s.add_convex([[0, 0], [1, 0], [0, 1], [1, 1]], P3, density=1.0), "points"),
    (2, lambda s: s.add_ball(0.1, P2), "density"),
    (3, lambda s: s.add_ball(0.1, P3, density=1.0, mass=1.0), "mass"),
    (3, lambda s: s.add_ball(0.1, P3, density=1.0, mass=1.0), "density"),
    (2, lambda s: s.add_ball(0.1, P2, mass=0.0), "mass"),
    (3, lambda s: s.add_ball(0.1, P3, mass=-2.0), "mass"),
    (2, lambda s: s.add_ball(0.1, P2, density=0.0), "density"),
    (3, lambda s: s.add_ball(0.1, P3, density=float("inf")), "density"),
    (2, lambda s: s.add_ball(0.1, P3, density=1.0), "position"),
    (3, lambda s: s.add_ball(0.1, P2, density=1.0), "position"),
    (3, lambda s: s.add_ball(0.1, [0.0, 0.0, float("nan")], density=1.0), "position"),
    (2, lambda s: s.add_ball(0.1, P2, density=1.0, velocity=[1.0, 2.0, 3.0]), "velocity"),
    (3, lambda s: s.add_ball(0.1, P3, density=1.0, angular_velocity=[1.0]), "angular_velocity"),
    (2, lambda s: s.add_ball(0.1, P2, density=1.0, angular_velocity=[1.0, 2.0]), "angular_velocity"),
    (2, lambda s: s.add_ball(0.1, P2, density=1.0, rotation=[0.1, 0.2]), "rotation"),
    (3, lambda s: s.add_ball(0.1, P3, density=1.0, rotation=[0.1, 0.2]), "rotation"),
    (3, lambda s: s.add_ball(0.1, P3, density=1.0, rotation=[0.0, 0.0, 0.0, 0.0]), "rotation"),
    (3, lambda s: s.add_ball(0.1, P3, density=1.0, external_force=[1.0, 0.0]), "external_force"),
    (2, lambda s: s.add_ball(0.1, P2, density=1.0, material=1), "material"),
    (3, lambda s: s.add_ball(0.1, P3, density=1.0, material=-1), "material"),
    (3, lambda s: s.add_half_space(P3, P3, material=7), "material"),
    (2, lambda s: s.add_ball(0.1, P2, density=1.0, motion="floating"), "motion"),
    (3, lambda s: s.add_ball(0.1, P3, motion="fixed", velocity=[1.0, 0.0, 0.0]), "velocity"),
    (3, lambda s: s.add_ball(0.1, P3, motion="kinematic", locks="x"), "locks"),
    (2, lambda s: s.add_ball(0.1, P2, density=1.0, locks="y"), "locks"),
    (3, lambda s: s.add_ball(0.1, P3, density=1.0, locks="xw"), "locks"),
    (3, lambda s: s.add_ball(0.1, P3, density=1.0, locks={"translation": (True,)}), "locks"),
    (3, lambda s: s.add_ball(0.1, P3, density=1.0, locks=3), "locks"),
    (2, lambda s: s.add_ball(0.1, P2, motion="trajectory"), "trajectory"),
    (2, lambda s: s.add_ball(0.1, P2, trajectory=([0.0, 1.0], [P2, P2])), "trajectory times"),
    (2, lambda s: s.add_ball(0.1, P2, trajectory=([2.0, 1.0], [P2, P2])), "trajectory times"),
    (3, lambda s: s.add_ball(0.1, P3, trajectory=([1.0, 2.0], [P3])), "trajectory positions"),
    (3, lambda s: s.add_ball(0.1, P3, trajectory=([1.0], [P3], [[0, 0, 0, 0]])), "trajectory rotations"),
    (3, lambda s: s.add_ball(0.1, P3, density=1.0, trajectory=([1.0], [P3]), motion="dynamic"), "trajectory"),
    (2, lambda s: s.add_half_space(P2, [0.0, 0.0]), "normal"),
    (3, lambda s: s.add_half_space(P2, P3), "point"),
    (3, lambda s: s.add_mesh_wall([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 3]]), "triangles"),
    (3, lambda s: s.add_mesh_wall([[0, 0, 0], [1, 0, 0]], [[0, 1, 1]]), "vertices"),
    (2, lambda s: s.add_polyline_wall([[0.0, 0.0]]), "vertices"),
]


@pytest.mark.parametrize("dim, call, name", BAD_BODIES)
def test_bad_bodies_raise_value_error_naming_the_value(dim, call, name):
    s = scene(dim)
    with pytest.raises(ValueError, match=name):
        call(s)
    assert s.n_bodies == 0


BAD_MATERIALS = [
    (dict(restitution=1.5), "restitution"),
    (dict(restitution=-0.1), "restitution"),
    (dict(restitution=float("nan")), "restitution"),
    (dict(friction=-0.1), "friction"),
    (dict(stiffness=0.0), "stiffness"),
    (dict(stiffness=-1e5), "stiffness"),
    (dict(model="squishy"), "model"),
    (dict(model="soft", restitution=0.0), "restitution"),
    (dict(rolling_friction=-0.01), "rolling_friction"),
]


@pytest.mark.parametrize("kwargs, name", BAD_MATERIALS)
def test_bad_materials_raise_value_error_naming_the_value(kwargs, name):
    s = floe.BodyScene(2)
    with pytest.raises(ValueError, match=name):
        s.add_material(**kwargs)
    assert s.n_materials == 0
    a, b = s.add_material(), s.add_material()
    with pytest.raises(ValueError, match=name):
        s.set_pair_material(a, b, **kwargs)
    with pytest.raises(ValueError, match="b = 2"):
        s.set_pair_material(a, 2, restitution=0.3)


@pytest.mark.parametrize("kwargs, name", [
    (dict(dim=4), "dim"),
    (dict(dim=2, gravity=[0.0, 0.0, -9.81]), "gravity"),
    (dict(dim=3, dt=0.0), "dt"),
    (dict(dim=3, dt=-1e-3), "dt"),
    (dict(dim=3, threads=-1), "threads"),
    (dict(dim=3, restitution_threshold=-1.0), "restitution_threshold"),
    (dict(dim=3, max_iterations=0), "max_iterations"),
    (dict(dim=3, correction_fraction=1.5), "correction_fraction"),
    (dict(dim=3, correction_iterations=-2), "correction_iterations"),
    (dict(dim=3, skin=0.0), "skin"),
])
def test_bad_scene_options_raise_value_error_naming_the_value(kwargs, name):
    with pytest.raises(ValueError, match=name):
        floe.BodyScene(**kwargs)


def test_rust_errors_become_value_errors_naming_the_body():
    s = floe.BodyScene(2)
    s.add_ball(R, [0.0, 1.0], density=1.0)
    s.add_convex([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], [0.0, 3.0], density=1.0)  # collinear
    with pytest.raises(ValueError, match=r"body 1 \(convex\).*collinear"):
        s.build()
    s = floe.BodyScene(3)
    s.add_convex([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], [0.0, 0.0, 0.0], density=1.0)  # flat
    with pytest.raises(ValueError, match=r"body 0 \(convex\)"):
        s.build()
    with pytest.raises(ValueError, match="no bodies"):
        floe.BodyScene(3).build()


@pytest.mark.parametrize("call, name", [
    (lambda s: s.add_cylinder(0.1, 0.1, P2, density=1.0), "add_cylinder"),
    (lambda s: s.add_dilated_disc(0.1, 0.1, P2, density=1.0), "add_dilated_disc"),
    (lambda s: s.add_mesh_wall([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]), "add_mesh_wall"),
])
def test_3d_only_shapes_raise_in_2d(call, name):
    with pytest.raises(ValueError, match=f"{name} is for 3D"):
        call(floe.BodyScene(2))


def test_2d_only_shapes_raise_in_3d():
    with pytest.raises(ValueError, match="add_polyline_wall is for 2D"):
        floe.BodyScene(3).add_polyline_wall([[0.0, 0.0], [1.0, 0.0]])


# --------------------------------------------------------- bouncing and resting


@pytest.mark.parametrize("dim", [2, 3])
def test_hard_ball_bounces_to_eps_squared_of_its_height(dim):
    eps, h0 = 0.8, 0.5
    sim = drop(dim, restitution=eps, height=h0).build()
    z, peaks = heights_and_peaks(sim, 2.5)
    assert len(peaks) >= 3
    for k, peak in enumerate(peaks[:3], start=1):
        assert peak == pytest.approx(eps ** (2 * k) * h0, rel=0.02), (k, peaks)
    assert z.min() > -0.01 * R  # never sinks into the floor


@pytest.mark.parametrize("dim", [2, 3])
def test_soft_ball_comes_to_rest_on_the_floor_carrying_its_weight(dim):
    sim = drop(dim, model="soft", restitution=0.5, height=0.2).build()
    sim.run(2.0)
    n, n_rot = 2, 1 if dim == 2 else 3
    assert sim.time == pytest.approx(2.0, abs=1e-12)
    assert sim.positions.shape == (n, dim) and sim.velocities.shape == (n, dim)
    assert sim.origins.shape == (n, dim)
    assert sim.rotations.shape == ((n,) if dim == 2 else (n, 4))
    assert sim.angular_velocities.shape == ((n,) if dim == 2 else (n, 3))
    assert sim.masses.shape == (n,) and sim.kinetic_energies.shape == (n,) and sim.volumes.shape == (n,)
    assert sim.contact_forces.shape == (n, dim)
    assert sim.contact_torques.shape == ((n,) if n_rot == 1 else (n, 3))
    for name in ("positions", "velocities", "rotations", "masses", "contact_forces"):
        a = getattr(sim, name)
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and np.all(np.isfinite(a)), name
    weight = sim.masses[0] * G
    assert np.max(np.abs(sim.velocities[0])) < 1e-6
    assert sim.kinetic_energies[0] < 1e-9 * weight * R
    overlap = weight / 1e5  # k_n δ = m g
    assert sim.positions[0, -1] == pytest.approx(R - overlap, abs=1e-3 * overlap)
    np.testing.assert_allclose(sim.body_force(0), up(dim, weight), atol=1e-6 * weight)
    np.testing.assert_allclose(sim.wall_force([1]), up(dim, -weight), atol=1e-6 * weight)
    c = sim.contacts
    assert c["overlap"][0] == pytest.approx(overlap, rel=1e-3)
    # The wall has no volume and no mass.
    assert sim.masses[1] == 0.0 and sim.volumes[1] == 0.0


@pytest.mark.parametrize("dim", [2, 3])
def test_hard_ball_comes_to_rest_and_contacts_have_the_documented_shapes(dim):
    sim = drop(dim, restitution=0.3, height=0.1).build()
    c = sim.contacts  # before any step: no contacts
    assert set(c) == {"a", "b", "point", "normal", "normal_force", "tangential_force", "overlap"}
    assert c["point"].shape == (0, dim) and c["a"].shape == (0,)
    sim.run(1.5)
    c = sim.contacts
    m = len(c["a"])
    assert m >= 1
    assert c["a"].shape == c["b"].shape == (m,) and np.issubdtype(c["a"].dtype, np.integer)
    assert c["point"].shape == c["normal"].shape == c["tangential_force"].shape == (m, dim)
    assert c["normal_force"].shape == c["overlap"].shape == (m,)
    assert {int(c["a"][0]), int(c["b"][0])} == {0, 1}
    np.testing.assert_allclose(np.linalg.norm(c["normal"], axis=1), 1.0)
    assert abs(sim.velocities[0, -1]) < 1e-6
    # The impulses carry the weight on average over the step.
    assert sim.body_force(0)[-1] == pytest.approx(sim.masses[0] * G, rel=1e-6)
    assert sim.steps > 0 and 0.0 < sim.dt <= sim.time_step * (1 + 1e-12)


def test_pair_material_overrides_the_mean_of_the_two_materials():
    def rebound(pair_restitution):
        s = floe.BodyScene(2, threads=1)
        rubber = s.add_material(restitution=0.9)
        steel = s.add_material(restitution=0.1)
        assert (rubber, steel) == (0, 1)
        if pair_restitution is not None:
            s.set_pair_material(steel, rubber, restitution=pair_restitution)
        s.add_ball(R, [0.0, 0.5 + R], density=1000.0, material=rubber)
        s.add_half_space([0.0, 0.0], [0.0, 1.0], material=steel)
        return heights_and_peaks(s.build(), 0.9)[1][0]

    assert rebound(None) == pytest.approx(0.5**2 * 0.5, rel=0.02)  # ε = mean = 0.5
    assert rebound(1.0) == pytest.approx(0.5, rel=0.02)


def test_a_scene_without_materials_uses_the_default():
    s = floe.BodyScene(3)
    s.add_ball(R, [0.0, 0.0, 0.5 + R], density=1000.0)
    s.add_half_space([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    assert s.n_materials == 0
    peaks = heights_and_peaks(s.build(), 0.9)[1]
    assert peaks[0] == pytest.approx(0.25 * 0.5, rel=0.02)  # restitution 0.5


def bounce_on_wall(dim: int, flat: bool, until: float = 1.0):
    """A ball dropped 0.2 m onto a polyline (2D) or mesh (3D) floor at z = 0 with ε = 1; unless
    `flat`, the wall also has a vertex below the floor (a bin's side), so that its bounding box
    is not flat. Returns the heights of the ball's bottom and its peaks."""
    s = floe.BodyScene(dim, threads=1)
    s.add_material(restitution=1.0)
    s.add_ball(R, [0.3] + [0.0] * (dim - 2) + [0.2 + R], density=1000.0)
    if dim == 2:
        s.add_polyline_wall([[-1.0, 1.0], [-1.0, 0.0], [1.0, 0.0]] if not flat else [[-1.0, 0.0], [1.0, 0.0]])
    else:
        v = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0], [-1, -1, 1]]
        t = [[0, 1, 2], [0, 2, 3]] + ([] if flat else [[0, 3, 4]])
        s.add_mesh_wall(v, t)
    return heights_and_peaks(s.build(), until)


@pytest.mark.parametrize("dim", [2, 3])
def test_ball_bounces_off_polyline_and_mesh_walls(dim):
    z, peaks = bounce_on_wall(dim, flat=False)
    assert z.min() > -0.01 * R
    assert len(peaks) >= 2 and peaks[0] == pytest.approx(0.2, rel=0.01)


@pytest.mark.parametrize("dim", [2, 3])
def test_ball_bounces_off_flat_polyline_and_mesh_walls(dim):
    z, peaks = bounce_on_wall(dim, flat=True)
    assert z.min() > -0.01 * R
    assert len(peaks) >= 2 and peaks[0] == pytest.approx(0.2, rel=0.01)


# ------------------------------------------------------------------ overlaps


@pytest.mark.parametrize("dim", [2, 3])
def test_bodies_overlapping_at_the_start_raise_naming_both(dim):
    s = floe.BodyScene(dim)
    s.add_half_space(up(dim, 0.0), up(dim, 1.0))
    s.add_ball(0.1, up(dim, 1.0), density=1.0)
    s.add_box([0.1] * dim, up(dim, 1.15), density=1.0)  # 0.05 deep: 25% of 0.2
    with pytest.raises(ValueError, match=r"bodies 1 \(ball\) and 2 \(box\) overlap.*25%"):
        s.build()
    assert s.build(max_overlap=0.3).n_bodies == 3
    # Less than 1% (and touching) is fine.
    s = floe.BodyScene(dim)
    s.add_half_space(up(dim, 0.0), up(dim, 1.0))
    s.add_ball(0.1, up(dim, 0.0995), density=1.0)
    s.add_ball(0.1, up(dim, 0.2995), density=1.0)
    s.build()


def test_fixed_bodies_may_overlap_each_other():
    s = floe.BodyScene(3)
    s.add_half_space([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    s.add_box([0.5, 0.5, 0.5], [0.0, 0.0, 0.0], motion="fixed")
    s.build()


# ----------------------------------------------- motions, locks and rotations


@pytest.mark.parametrize("dim", [2, 3])
def test_fixed_kinematic_and_trajectory_bodies_move_as_prescribed(dim):
    s = floe.BodyScene(dim, dt=1e-3)
    n_rot = 1 if dim == 2 else 3
    fixed = s.add_box([0.1] * dim, up(dim, 5.0), motion="fixed")
    w = 0.5 if dim == 2 else [0.0, 0.0, 0.5]
    kin = s.add_box([0.1] * dim, up(dim, 10.0), motion="kinematic",
                    velocity=[1.0] + [0.0] * (dim - 1), angular_velocity=w)
    end = [2.0] + [0.0] * (dim - 2) + [20.0]
    path = s.add_ball(0.1, up(dim, 20.0), trajectory=([2.0], [end]))
    sim = s.build()
    sim.run(1.0)
    x = sim.positions
    np.testing.assert_allclose(x[fixed], up(dim, 5.0), atol=1e-12)
    np.testing.assert_allclose(x[kin], [1.0] + [0.0] * (dim - 2) + [10.0], atol=1e-9)
    np.testing.assert_allclose(x[path], [1.0] + [0.0] * (dim - 2) + [20.0], atol=1e-9)
    np.testing.assert_allclose(sim.velocities[path], [1.0] + [0.0] * (dim - 1), atol=1e-9)
    assert np.allclose(sim.angular_velocities[kin], w)
    if dim == 2:
        assert sim.rotations[kin] == pytest.approx(0.5, abs=1e-9)
    else:
        np.testing.assert_allclose(sim.rotations[kin], [math.cos(0.25), 0, 0, math.sin(0.25)], atol=1e-9)
    sim.run(3.0)
    np.testing.assert_allclose(sim.positions[path], end, atol=1e-9)
    np.testing.assert_allclose(sim.velocities[path], [0.0] * dim, atol=1e-12)
    assert sim.angular_velocities.shape[1:] == (() if n_rot == 1 else (3,))


def test_trajectory_rotations_and_body_frame_origins():
    s = floe.BodyScene(2, gravity=[0.0, 0.0])
    # A right triangle: its centroid (1/3, 1/3) is off the body-frame origin.
    i = s.add_convex([[0, 0], [1, 0], [0, 1]], [0.0, 0.0], trajectory=([1.0], [[1.0, 0.0]], [math.pi / 2]))
    sim = s.build()
    np.testing.assert_allclose(sim.origins[i], [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(sim.positions[i], [1 / 3, 1 / 3], atol=1e-12)
    sim.run(1.0)
    assert sim.rotations[i] == pytest.approx(math.pi / 2, abs=1e-9)
    np.testing.assert_allclose(sim.origins[i], [1.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(sim.positions[i], [1.0 - 1 / 3, 1 / 3], atol=1e-9)


def test_3d_rotation_vectors_and_quaternions_agree():
    s = floe.BodyScene(3, gravity=[0.0, 0.0, 0.0])
    s.add_box([0.1, 0.2, 0.3], [0.0, 0.0, 0.0], density=1.0, rotation=[0.0, 0.0, math.pi / 2])
    s.add_box([0.1, 0.2, 0.3], [5.0, 0.0, 0.0], density=1.0, rotation=[2.0, 0.0, 0.0, 2.0])
    s.add_ball(0.1, [10.0, 0.0, 0.0], density=1.0)
    q = s.build().rotations
    h = math.sqrt(0.5)
    np.testing.assert_allclose(q, [[h, 0, 0, h], [h, 0, 0, h], [1, 0, 0, 0]], atol=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_locks_hold_translations_and_rotations(dim):
    s = floe.BodyScene(dim, threads=1)
    s.add_material(restitution=0.0, friction=0.5)
    # A box sliding off-centre onto the floor: with rotations locked it must not turn.
    v = [1.0] + [0.0] * (dim - 1)
    w = 3.0 if dim == 2 else [0.0, 3.0, 0.0]
    a = s.add_box([0.1] * dim, up(dim, 0.3), density=500.0, velocity=v, angular_velocity=w, locks="rot")
    b = s.add_ball(R, [1.0] + [0.0] * (dim - 2) + [0.3], density=500.0, locks="z")
    c = s.add_ball(R, [2.0] + [0.0] * (dim - 2) + [0.3], density=500.0, velocity=v,
                   locks={"translation": [True] + [False] * (dim - 1)})
    s.add_half_space(up(dim, 0.0), up(dim, 1.0))
    sim = s.build()
    assert np.all(sim.angular_velocities[a] == 0.0)  # the initial spin is locked away
    sim.run(0.5)
    rot = sim.rotations[a]
    assert (rot == 0.0) if dim == 2 else np.allclose(rot, [1, 0, 0, 0])
    assert sim.positions[b, -1] == 0.3 and sim.velocities[b, -1] == 0.0
    assert sim.positions[c, 0] == 2.0 and sim.positions[c, -1] < 0.3
    assert sim.positions[a, 0] > 0.1  # it slid


def test_external_force_accelerates_a_body():
    s = floe.BodyScene(3, gravity=[0.0, 0.0, 0.0])
    s.add_ball(R, [0.0, 0.0, 0.0], mass=2.0, external_force=[4.0, 0.0, 0.0])
    sim = s.build()
    sim.run(1.0)
    np.testing.assert_allclose(sim.velocities[0], [2.0, 0.0, 0.0], rtol=1e-9)
    np.testing.assert_allclose(sim.positions[0], [1.0, 0.0, 0.0], rtol=1e-9)
    assert sim.masses[0] == pytest.approx(2.0)


def test_dilated_discs_stack_softly():
    s = floe.BodyScene(3, threads=1)
    s.add_material(restitution=0.3, stiffness=1e5, model="soft")
    s.add_half_space([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    s.add_dilated_disc(0.2, 0.05, [0.0, 0.0, 0.05], density=900.0)
    s.add_dilated_disc(0.2, 0.05, [0.05, 0.0, 0.16], density=900.0)
    sim = s.build()
    sim.run(0.5)
    m = sim.masses
    assert m[1] == pytest.approx(900.0 * (2 * math.pi * 0.2**2 * 0.05 + math.pi**2 * 0.2 * 0.05**2
                                          + 4 / 3 * math.pi * 0.05**3), rel=1e-9)
    assert np.max(np.abs(sim.velocities)) < 0.05
    assert sim.positions[2, 2] == pytest.approx(0.15, abs=0.005)
    assert sim.wall_force([0])[2] == pytest.approx(-(m[1] + m[2]) * G, rel=0.05)


# -------------------------------------------------------------- stepping API


def test_step_advance_and_run_with_outputs():
    sim = drop(2).build()
    assert (sim.time, sim.steps, sim.dt) == (0.0, 0, 0.0)
    dt0 = sim.time_step
    sim.step()
    assert sim.steps == 1 and sim.dt == dt0 and sim.time == dt0
    sim.step(4)
    assert sim.steps == 5
    sim.advance(0.1)
    assert sim.time == pytest.approx(0.1, abs=1e-15)
    times = []
    sim.run(0.3, output_interval=0.05, callback=lambda s: times.append(s.time))
    np.testing.assert_allclose(times, [0.15, 0.2, 0.25, 0.3], atol=1e-12)
    with pytest.raises(ValueError, match="until"):
        sim.run(0.1)
    with pytest.raises(ValueError, match="output_interval"):
        sim.run(1.0, output_interval=0.0)
    with pytest.raises(ValueError, match="n must"):
        sim.step(-1)
    with pytest.raises(ValueError, match="body index"):
        sim.body_force(2)
    arr = sim.positions
    arr[:] = 99.0
    assert np.all(sim.positions < 99.0)  # copies


def test_same_scene_gives_bit_identical_results():
    def final(threads):
        s = floe.BodyScene(2, threads=threads)
        s.add_material(restitution=0.6, friction=0.4)
        s.add_half_space([0.0, 0.0], [0.0, 1.0])
        s.add_box([0.1, 0.05], [0.0, 0.3], density=900.0, angular_velocity=2.0)
        s.add_ball(R, [0.02, 0.6], density=1000.0)
        sim = s.build()
        sim.run(0.6, output_interval=0.1)
        return sim.positions, sim.rotations, sim.velocities

    for x, y in zip(final(1), final(1), strict=True):
        np.testing.assert_array_equal(x, y)
    for x, y in zip(final(1), final(2), strict=True):
        np.testing.assert_array_equal(x, y)


def test_a_scene_builds_again_after_changes():
    s = drop(3)
    assert s.build().n_bodies == 2
    s.add_ball(R, [1.0, 0.0, 1.0], density=1000.0)
    assert s.build().n_bodies == 3


# ----------------------------------------------------------- GIL and Ctrl-C


def long_scene():
    """A soft ball resting on a floor: a few µs per step at Δt ≈ 1.5e-4 s, so a run of many
    simulated seconds takes a long time."""
    return drop(3, model="soft", restitution=0.5, height=0.0).build()


def test_keyboard_interrupt_stops_a_run_and_keeps_a_consistent_state():
    sim = long_scene()
    t0 = time.perf_counter()
    sim.step(200)
    per_step = (time.perf_counter() - t0) / 200
    # Far more than 0.3 s of wall time (a run steps faster than step(n), which enters the pool
    # once per step, so allow for that).
    until = sim.time + sim.dt * 100.0 / max(per_step, 1e-7)
    timer = threading.Timer(0.3, signal.pthread_kill, (threading.main_thread().ident, signal.SIGINT))
    t0 = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.run(until)
    finally:
        timer.cancel()
    assert time.perf_counter() - t0 < 3.0  # 0.3 s + at most one 0.2 s slice, with margin
    assert 0.0 < sim.time < until
    n = sim.steps
    assert n > 200
    assert np.all(np.isfinite(sim.positions)) and np.all(np.isfinite(sim.velocities))
    t = sim.time
    sim.step(3)
    assert sim.steps == n + 3 and sim.time > t


class _Stop(Exception):
    pass


def test_runs_release_the_gil():
    """While a run steps in another thread, this thread keeps running Python code at close to
    its normal speed (it would get the GIL only between outputs if stepping held it)."""
    sim = long_scene()
    t0 = time.perf_counter()
    sim.step(200)
    per_step = (time.perf_counter() - t0) / 200
    chunk = sim.dt * 0.2 / max(per_step, 1e-7)  # ~0.2 s of wall time between outputs
    stop = threading.Event()

    def callback(s):
        if stop.is_set():
            raise _Stop

    def count(seconds):
        n, end = 0, time.perf_counter() + seconds
        while time.perf_counter() < end:
            n += 1  # pure Python: needs the GIL
        return n

    errors = []

    def work():
        try:
            sim.run(sim.time + 1e6 * chunk, output_interval=chunk, callback=callback)
        except _Stop:
            pass
        except BaseException as e:  # pragma: no cover - reported below
            errors.append(e)

    baseline = count(0.3)
    worker = threading.Thread(target=work)
    worker.start()
    time.sleep(0.05)
    ticks = count(0.3)
    alive = worker.is_alive()
    stop.set()
    worker.join(timeout=5.0)
    assert not errors and alive and not worker.is_alive()
    assert ticks > 0.25 * baseline, (ticks, baseline)


def test_readme_bodies_example_runs():
    """The README's bodies example runs as written and the floor carries the resting balls."""
    import pathlib

    text = (pathlib.Path(__file__).parent.parent / "README.md").read_text()
    start = text.index("```python\nimport floe\n\nscene = floe.BodyScene")
    code = text[start + len("```python\n"):text.index("```", start + 10)]
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    sim = namespace["sim"]
    balls = sim.masses[1:11].sum() * 9.81
    box = sim.masses[11] * 9.81
    # Balls rest; the box (ε = 0.1) has landed too by t = 2 s. Hard contacts give an impulse per
    # step, so the floor load is read as a mean over a second (contact impulses).
    impulse, t = sim.contact_impulses[0].copy(), sim.time
    sim.advance(t + 1.0)
    mean = (sim.contact_impulses[0] - impulse) / (sim.time - t)
    assert -mean[2] == pytest.approx(balls + box, rel=1e-4)
    assert np.linalg.norm(mean[:2]) < 1e-4 * (balls + box)


def test_rolling_friction_stops_a_rolling_ball():
    """A soft ball rolling on a floor with rolling friction μ_r slows at (5/7) μ_r g (the Rust
    suite checks this to 1%); without it, it keeps rolling."""
    speeds = {}
    for mu_r in (0.0, 0.05):
        s = floe.BodyScene(3)
        s.add_material(restitution=0.5, friction=0.5, model="soft", rolling_friction=mu_r)
        s.add_half_space([0, 0, 0], [0, 0, 1])
        s.add_ball(0.05, [0, 0, 0.05 - 0.5236 * 9.81 / 1e5], density=1000.0, velocity=[0.5, 0, 0],
                   angular_velocity=[0, 10.0, 0])
        sim = s.build()
        sim.advance(0.5)
        speeds[mu_r] = sim.velocities[1][0]
    assert speeds[0.0] == pytest.approx(0.5, rel=1e-3)
    assert speeds[0.05] == pytest.approx(0.5 - 5 / 7 * 0.05 * 9.81 * 0.5, rel=0.02)


def test_surface_meshes_follow_the_pose_and_enclose_the_volume():
    """Meshes for pictures: a turned, moved box's mesh encloses its volume (divergence theorem)
    and its vertices sit at the box's corners in the world frame; 2D outlines are closed."""
    s = floe.BodyScene(3, gravity=[0.0, 0.0, 0.0])
    s.add_box([0.1, 0.2, 0.3], [1.0, 2.0, 3.0], density=1.0, rotation=[0.3, -0.2, 0.5])
    sim = s.build()
    v, f = sim.surface_mesh(0)
    volume = np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6.0
    assert volume == pytest.approx(0.2 * 0.4 * 0.6, rel=1e-12)
    assert np.allclose(v.mean(axis=0), [1.0, 2.0, 3.0])
    s2 = floe.BodyScene(2)
    s2.add_ball(0.1, [0.0, 1.0], density=1.0)
    v2, f2 = s2.build().surface_mesh(0, resolution=32)
    assert f2.shape == (32, 2) and np.allclose(np.linalg.norm(v2 - [0.0, 1.0], axis=1), 0.1)
    with pytest.raises(ValueError, match="resolution"):
        sim.surface_mesh(0, resolution=2)
    with pytest.raises(ValueError, match="index"):
        sim.surface_mesh(5)
