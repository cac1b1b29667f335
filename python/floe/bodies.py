"""Rigid bodies and contacts: scenes of bodies without fluid (DEM) and their simulation.

:class:`BodyBuilder` holds the materials and bodies of a scene as plain Python data, checked as
they are added (ValueError naming the bad value); :class:`BodyScene` adds gravity, the time
step and the contact-solver settings and builds a :class:`BodySimulation` in Rust. The fluid
:class:`floe.Scene` can reuse :class:`BodyBuilder` as a mixin for bodies in water.

Conventions
-----------
* 2D scenes are in the x–z plane; angles turn counter-clockwise from x towards z, angular
  velocities and torques are one number per body. Sizes, masses and forces are per metre of
  span (areas, kg/m, N/m).
* ``position`` is where the body frame's origin is (the points of :meth:`~BodyBuilder.add_convex`
  are given in that frame); for balls, boxes, capsules, cylinders and discs it is the centre of
  mass. :attr:`BodySimulation.positions` reports centres of mass, :attr:`~BodySimulation.origins`
  the body-frame origins.
* ``rotation``: in 2D an angle [rad]; in 3D either a rotation vector (3 numbers: the unit axis
  times the angle in rad) or a unit quaternion (4 numbers ``[w, x, y, z]``; normalised here).
  Capsules, cylinders and dilated discs have their axis along the local z (upright when not
  rotated).
* ``motion``: ``"dynamic"`` (default: moved by gravity, contacts and ``external_force``),
  ``"fixed"`` (never moves), ``"kinematic"`` (constant ``velocity`` and ``angular_velocity``
  whatever hits it) or ``"trajectory"`` (given with ``trajectory=(times, positions[,
  rotations])``: the body starts at ``position``/``rotation`` at t = 0 and moves linearly
  between that and the samples at ``times`` (strictly increasing, all > 0), turning the short
  way between samples, then rests at the last one; ``positions`` are body-frame origins,
  ``rotations`` as for ``rotation``, by default the start rotation throughout). Passing
  ``trajectory`` alone implies ``motion="trajectory"``. Non-dynamic bodies have infinite mass in
  contacts; their density and mass are optional (their ``masses`` are then nominal).
* ``locks`` (dynamic bodies only): degrees of freedom that stay at zero velocity and take no
  force, along/about the world axes. Either a string of comma- or space-separated tokens — axis
  letters for translations (``"x"``, ``"xz"``; 2D axes are x and z, 3D x, y and z), ``"rot"``
  for every rotation, and in 3D ``"r"`` followed by axis letters for some rotations (``"rz"``,
  ``"rxy"``) — e.g. ``"x, rot"``; or a dict ``{"translation": (bool,) * dim, "rotation":
  (bool,) * (1 in 2D, 3 in 3D)}`` (either key may be left out).
* Materials: ``add_material`` returns ids 0, 1, … in order; ``material=0`` (the default) is the
  first one added, and a scene without materials uses the default material (restitution 0.5,
  friction 0, stiffness 1e5, hard). A pair of bodies takes the mean restitution and friction of
  its two materials and the harmonic mean of their stiffnesses, and is soft when both materials
  are soft and one of the bodies is a ball (2D, 3D) or a dilated disc (3D); otherwise its
  contacts are hard impulses. :meth:`~BodyBuilder.set_pair_material` overrides a pair.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from floe import _core
from floe._checks import choice, count, mesh_arguments, periodic_axes, point, positive, real, rows
from floe.checkpoint import CheckpointMixin
from floe.scenefile import SceneFileMixin, recorded
from floe.simulation import run_with_outputs

MODELS = {"hard", "soft"}
MOTIONS = {"dynamic", "fixed", "kinematic", "trajectory"}
_AXES = {2: "xz", 3: "xyz"}


# ------------------------------------------------------------------------------ checks


def _dim_of(dim) -> int:
    if isinstance(dim, bool) or dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    return int(dim)


def _angular_len(dim: int) -> int:
    return 1 if dim == 2 else 3


def _angular(name: str, value, dim: int) -> list[float]:
    """An angular vector: one number in 2D, three in 3D."""
    if dim == 2:
        if isinstance(value, numbers.Real) and not isinstance(value, bool):
            return [real(name, value)]
        return point(name, value, 1)
    return point(name, value, 3)


def _rotation(name: str, value, dim: int) -> list[float]:
    """`value` as the core's rotation: [angle] in 2D, a unit quaternion [w, x, y, z] in 3D."""
    if dim == 2:
        if isinstance(value, numbers.Real) and not isinstance(value, bool):
            return [real(name, value)]
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            arr = None
        if arr is not None and arr.shape == (1,):
            return [real(name, float(arr[0]))]
        raise ValueError(f"{name} must be an angle in radians (one number) in 2D, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape not in ((3,), (4,)) or not np.all(np.isfinite(arr)):
        raise ValueError(
            f"{name} must be a rotation vector (3 finite numbers) or a quaternion [w, x, y, z] "
            f"(4 finite numbers) in 3D, got {value!r}"
        )
    if arr.shape == (4,):
        norm = float(np.linalg.norm(arr))
        if norm == 0.0 or not math.isfinite(norm):
            raise ValueError(f"{name} quaternion must be non-zero, got {value!r}")
        return [float(x) for x in arr / norm]
    angle = float(np.linalg.norm(arr))
    if angle == 0.0:
        return [1.0, 0.0, 0.0, 0.0]
    axis = arr / angle
    s = math.sin(0.5 * angle)
    return [math.cos(0.5 * angle)] + [float(s * a) for a in axis]


def _locks(value, dim: int) -> tuple[list[bool], list[bool]]:
    """(translation flags, rotation flags) from a lock string or dict (see the module doc)."""
    n_rot = _angular_len(dim)
    translation, rotation = [False] * dim, [False] * n_rot
    if value is None:
        return translation, rotation
    if isinstance(value, dict):
        unknown = set(value) - {"translation", "rotation"}
        if unknown:
            raise ValueError(f"locks keys must be 'translation' and/or 'rotation', got {sorted(unknown)}")
        for key, n, out in (("translation", dim, translation), ("rotation", n_rot, rotation)):
            if key in value:
                flags = value[key]
                try:
                    flags = list(flags)
                except TypeError:
                    raise ValueError(f"locks['{key}'] must be {n} booleans, got {flags!r}") from None
                if len(flags) != n or not all(isinstance(f, (bool, np.bool_)) for f in flags):
                    raise ValueError(f"locks['{key}'] must be {n} booleans, got {value[key]!r}")
                out[:] = [bool(f) for f in flags]
        return translation, rotation
    if not isinstance(value, str):
        raise ValueError(f"locks must be a string such as 'x, rot' or a dict, got {value!r}")
    axes = _AXES[dim]
    tokens = value.replace(",", " ").split()
    if not tokens:
        raise ValueError(f"locks must name at least one axis or 'rot', got {value!r}")
    for token in tokens:
        t = token.lower()
        if t == "rot":
            rotation = [True] * n_rot
        elif dim == 3 and t.startswith("r") and len(t) > 1 and all(c in axes for c in t[1:]):
            for c in t[1:]:
                rotation[axes.index(c)] = True
        elif all(c in axes for c in t):
            for c in t:
                translation[axes.index(c)] = True
        else:
            need = "axis letters x, z and 'rot'" if dim == 2 else "axis letters x, y, z, 'rot' and 'rx'…"
            raise ValueError(f"locks token {token!r} is not one of the {need} ({dim}D), in locks={value!r}")
    return translation, rotation


def _triangles(value, n_vertices: int) -> list[list[int]]:
    try:
        t = np.asarray(value)
    except (TypeError, ValueError):
        t = None
    if t is None or t.ndim != 2 or t.shape[1] != 3 or t.shape[0] < 1:
        shape = None if t is None else t.shape
        raise ValueError(f"triangles must have shape (m, 3) with m >= 1, got {shape}")
    if not np.issubdtype(t.dtype, np.integer):
        if not (np.issubdtype(t.dtype, np.floating) and np.all(t == np.round(t))):
            raise ValueError(f"triangles must be vertex indices (integers), got dtype {t.dtype}")
        t = t.astype(np.int64)
    bad = np.flatnonzero(np.any((t < 0) | (t >= n_vertices), axis=1))
    if bad.size:
        raise ValueError(
            f"triangles row {bad[0]} = {t[bad[0]].tolist()} refers to a vertex outside 0..{n_vertices}"
        )
    return t.astype(np.int64).tolist()


# ----------------------------------------------------------------------------- builder


class BodyBuilder:
    """Materials and rigid bodies of a scene, as plain data checked on the way in.

    A mixin: the class using it sets ``self.dim`` and calls :meth:`_init_bodies` in its
    ``__init__``; :meth:`_body_data` gives what the core needs. Every ``add_*`` returns the
    body's index (bodies are numbered in the order they are added, walls included)."""

    dim: int

    def _init_bodies(self) -> None:
        self._materials: list[tuple[float, float, float, str]] = []
        self._pairs: dict[tuple[int, int], tuple[float, float, float, str, float]] = {}
        self._bodies: list[dict] = []

    # ------------------------------------------------------------------- materials
    @recorded
    def add_material(self, restitution: float = 0.5, friction: float = 0.0, stiffness: float = 1e5,
                     model: str = "hard", rolling_friction: float = 0.0) -> int:
        """A contact material; returns its id (0, 1, … in order).

        restitution : coefficient of restitution ε in [0, 1] (soft contacts need ε > 0).
        friction : Coulomb friction coefficient μ ≥ 0.
        stiffness : normal spring stiffness k_n > 0 [N/m; N/m per m of span in 2D], soft only.
        model : ``"hard"`` (impulses at the end of each step, any shapes) or ``"soft"``
            (spring–dashpot with friction history; balls and dilated discs).
        rolling_friction : rolling friction μ_r ≥ 0, soft only: a torque μ_r R* |F_n| against
            relative rolling (not in the thesis; 0 lets balls roll freely)."""
        self._materials.append(_material(restitution, friction, stiffness, model, rolling_friction))
        return len(self._materials) - 1

    @recorded
    def set_pair_material(self, a: int, b: int, restitution: float | None = None,
                          friction: float | None = None, stiffness: float | None = None,
                          model: str | None = None, rolling_friction: float | None = None) -> None:
        """Contact parameters between materials ``a`` and ``b`` (in either order); a value left
        None is what the pair would get anyway (means, harmonic mean of stiffnesses, soft when
        both are soft)."""
        a, b = self._material_id("a", a), self._material_id("b", b)
        ma, mb = self._material_list()[a], self._material_list()[b]
        if restitution is None:
            restitution = 0.5 * (ma[0] + mb[0])
        if friction is None:
            friction = 0.5 * (ma[1] + mb[1])
        if stiffness is None:
            stiffness = 2.0 * ma[2] * mb[2] / (ma[2] + mb[2])
        if model is None:
            model = "soft" if ma[3] == mb[3] == "soft" else "hard"
        if rolling_friction is None:
            rolling_friction = 0.5 * (ma[4] + mb[4])
        pair = _material(restitution, friction, stiffness, model, rolling_friction)
        self._pairs[(min(a, b), max(a, b))] = pair

    @property
    def n_materials(self) -> int:
        """Materials defined so far (a scene without any uses one default material)."""
        return len(self._materials)

    def _material_list(self) -> list[tuple[float, float, float, str, float]]:
        return self._materials or [(0.5, 0.0, 1e5, "hard", 0.0)]

    def _material_id(self, name: str, value) -> int:
        n = len(self._material_list())
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not 0 <= value < n:
            have = f"{n} defined" if self._materials else "none defined yet, only the default 0"
            raise ValueError(f"{name} = {value!r} is not a material id ({have}; add_material returns them)")
        return int(value)

    # ---------------------------------------------------------------------- bodies
    # Every solid takes the same keywords (see add_box for their meaning):
    #   density=None, mass=None, material=0, velocity=None, angular_velocity=None, motion=None,
    #   trajectory=None, locks=None, rotation=None, external_force=None, external_torque=None

    @recorded
    def add_ball(self, radius: float, position, *, density: float | None = None,
                 mass: float | None = None, material: int = 0, velocity=None, angular_velocity=None,
                 motion: str | None = None, trajectory=None, locks=None, rotation=None,
                 external_force=None, external_torque=None) -> int:
        """A ball (a disc in 2D) of ``radius`` centred at ``position``. Keywords: see
        :meth:`add_box`."""
        size = [positive("radius", radius)]
        return self._add_solid("ball", size, [], position, locals())

    @recorded
    def add_box(self, half_extents, position, *, density: float | None = None,
                mass: float | None = None, material: int = 0, velocity=None, angular_velocity=None,
                motion: str | None = None, trajectory=None, locks=None, rotation=None,
                external_force=None, external_torque=None) -> int:
        """A box (a rectangle in 2D) of ``half_extents`` (dim numbers) along its local axes,
        centred at ``position``.

        The keywords, shared by every solid body:

        density, mass : give exactly one for a dynamic body (optional otherwise) [kg/m³ or kg;
            kg/m² or kg/m in 2D].
        material : material id (from :meth:`add_material`; 0 by default).
        velocity, angular_velocity : initial values for a dynamic body, the constant ones for a
            kinematic body (dim numbers; one number in 2D, three in 3D for the angular one).
        motion : ``"dynamic"`` (default), ``"fixed"``, ``"kinematic"`` or ``"trajectory"``.
        trajectory : ``(times, positions[, rotations])`` (implies ``motion="trajectory"``).
        locks : e.g. ``"x"``, ``"xz"``, ``"rot"``, ``"x, rot"``, ``"rz"`` (3D) or a dict
            ``{"translation": (bools), "rotation": (bools)}``.
        rotation : 2D an angle [rad]; 3D a rotation vector (3) or a quaternion [w, x, y, z].
        external_force, external_torque : constant load besides gravity (dynamic bodies).

        See the module documentation for the details."""
        he = point("half_extents", half_extents, self.dim)
        for k, h in enumerate(he):
            if not h > 0.0:
                raise ValueError(f"half_extents must be positive, got {h} at index {k} in {half_extents!r}")
        return self._add_solid("box", he, [], position, locals())

    @recorded
    def add_convex(self, points, position, *, density: float | None = None,
                   mass: float | None = None, material: int = 0, velocity=None, angular_velocity=None,
                   motion: str | None = None, trajectory=None, locks=None, rotation=None,
                   external_force=None, external_torque=None) -> int:
        """The convex hull of ``points`` ((n, dim), n ≥ dim + 1, in the body frame whose origin is
        at ``position``; the centre of mass is the hull's centroid). Keywords: see
        :meth:`add_box`."""
        pts = rows("points", points, self.dim, min_rows=self.dim + 1)
        return self._add_solid("convex", [], pts.tolist(), position, locals())

    @recorded
    def add_capsule(self, half_height: float, radius: float, position, *,
                    density: float | None = None, mass: float | None = None, material: int = 0,
                    velocity=None, angular_velocity=None, motion: str | None = None,
                    trajectory=None, locks=None, rotation=None, external_force=None,
                    external_torque=None) -> int:
        """A capsule: a segment of half-length ``half_height`` along the local z, dilated by
        ``radius`` (a stadium in 2D). Keywords: see :meth:`add_box`."""
        size = [positive("half_height", half_height), positive("radius", radius)]
        return self._add_solid("capsule", size, [], position, locals())

    @recorded
    def add_cylinder(self, half_height: float, radius: float, position, *,
                     density: float | None = None, mass: float | None = None, material: int = 0,
                     velocity=None, angular_velocity=None, motion: str | None = None,
                     trajectory=None, locks=None, rotation=None, external_force=None,
                     external_torque=None) -> int:
        """A circular cylinder of ``radius`` about the local z, ``2·half_height`` long (3D only;
        in 2D use :meth:`add_box`). Keywords: see :meth:`add_box`."""
        if self.dim != 3:
            raise ValueError("add_cylinder is for 3D scenes; a 2D cylinder cut is a box (add_box)")
        size = [positive("half_height", half_height), positive("radius", radius)]
        return self._add_solid("cylinder", size, [], position, locals())

    @recorded
    def add_dilated_disc(self, core_radius: float, border_radius: float, position, *,
                         density: float | None = None, mass: float | None = None, material: int = 0,
                         velocity=None, angular_velocity=None, motion: str | None = None,
                         trajectory=None, locks=None, rotation=None, external_force=None,
                         external_torque=None) -> int:
        """A dilated disc (3D only): a flat circular core of ``core_radius`` ≥ 0 in the local x–y
        plane dilated by a ball of ``border_radius`` > 0 (thickness 2·border_radius, outer radius
        core_radius + border_radius): the shape of an ice floe. Soft contacts work for it.
        Keywords: see :meth:`add_box`."""
        if self.dim != 3:
            raise ValueError("add_dilated_disc is for 3D scenes; in 2D use add_ball or add_capsule")
        size = [real("core_radius", core_radius, 0.0), positive("border_radius", border_radius)]
        return self._add_solid("dilated_disc", size, [], position, locals())

    @recorded
    def add_half_space(self, point_on_plane, normal, material: int = 0) -> int:
        """A fixed wall: the half-space through ``point_on_plane`` that is solid on the side
        opposite to ``normal`` (so ``normal`` points out of the wall, into the scene)."""
        p = point("point", point_on_plane, self.dim)
        n = point("normal", normal, self.dim)
        if not np.linalg.norm(n) > 0.0:
            raise ValueError(f"normal must be non-zero, got {normal!r}")
        return self._add_wall("half_space", n, [], [], p, material)

    def _add_mesh_contact_wall(self, vertices, triangles, material: int = 0) -> int:
        """A fixed triangle-mesh wall (3D) for contacts; see BodyScene.add_mesh_wall."""
        if self.dim != 3:
            raise ValueError("add_mesh_wall is for 3D scenes; use add_polyline_wall in 2D")
        v = rows("vertices", vertices, 3, min_rows=3)
        t = _triangles(triangles, v.shape[0])
        return self._add_wall("mesh", [], v.tolist(), t, [0.0, 0.0, 0.0], material)

    def _add_polyline_contact_wall(self, vertices, material: int = 0) -> int:
        """A fixed polyline wall (2D) for contacts; see BodyScene.add_polyline_wall."""
        if self.dim != 2:
            raise ValueError("add_polyline_wall is for 2D scenes; use add_mesh_wall in 3D")
        v = rows("vertices", vertices, 2, min_rows=2)
        return self._add_wall("polyline", [], v.tolist(), [], [0.0, 0.0], material)

    @property
    def n_bodies(self) -> int:
        """Bodies added so far (walls included)."""
        return len(self._bodies)

    # -------------------------------------------------------------------- internals
    def _identity(self) -> list[float]:
        return [0.0] if self.dim == 2 else [1.0, 0.0, 0.0, 0.0]

    def _add_wall(self, kind, size, points, triangles, position, material) -> int:
        dim, n_rot = self.dim, _angular_len(self.dim)
        return self._push(dict(
            kind=kind, size=[float(x) for x in size], points=points, triangles=triangles,
            position=position, rotation=self._identity(), density=None, mass=None, motion="fixed",
            velocity=[0.0] * dim, angular_velocity=[0.0] * n_rot, trajectory=None,
            lock_translation=[False] * dim, lock_rotation=[False] * n_rot,
            material=self._material_id("material", material), external_force=[0.0] * dim,
            external_torque=[0.0] * n_rot,
        ))

    def _add_solid(self, kind: str, size, points, position, o: dict) -> int:
        """Checks the keywords `o` shared by the solids (the caller's locals) and stores the body."""
        dim, n_rot = self.dim, _angular_len(self.dim)
        trajectory, motion = o["trajectory"], o["motion"]
        if motion is None:
            motion = "trajectory" if trajectory is not None else "dynamic"
        choice("motion", motion, MOTIONS)
        if motion == "trajectory" and trajectory is None:
            raise ValueError("motion='trajectory' needs trajectory=(times, positions[, rotations])")
        if trajectory is not None and motion != "trajectory":
            raise ValueError(
                f"trajectory is given but motion = {motion!r}; leave motion out or use 'trajectory'"
            )
        pos = point("position", position, dim)
        rot = self._identity() if o["rotation"] is None else _rotation("rotation", o["rotation"], dim)
        density, mass = o["density"], o["mass"]
        if density is not None and mass is not None:
            raise ValueError(f"give density or mass, not both (got density={density!r}, mass={mass!r})")
        if motion == "dynamic" and density is None and mass is None:
            raise ValueError("a dynamic body needs a density or a mass (got neither)")
        density = None if density is None else positive("density", density)
        mass = None if mass is None else positive("mass", mass)
        for name in ("velocity", "angular_velocity"):
            if o[name] is not None and motion not in ("dynamic", "kinematic"):
                raise ValueError(f"{name} is for dynamic and kinematic bodies, not motion={motion!r}")
        for name in ("locks", "external_force", "external_torque"):
            if o[name] is not None and motion != "dynamic":
                raise ValueError(f"{name} is for dynamic bodies, not motion={motion!r}")
        velocity = [0.0] * dim if o["velocity"] is None else point("velocity", o["velocity"], dim)
        omega = ([0.0] * n_rot if o["angular_velocity"] is None
                 else _angular("angular_velocity", o["angular_velocity"], dim))
        lock_t, lock_r = _locks(o["locks"], dim)
        force = ([0.0] * dim if o["external_force"] is None
                 else point("external_force", o["external_force"], dim))
        torque = ([0.0] * n_rot if o["external_torque"] is None
                  else _angular("external_torque", o["external_torque"], dim))
        path = None if trajectory is None else _trajectory(trajectory, dim, rot)
        return self._push(dict(
            kind=kind, size=[float(x) for x in size], points=points, triangles=[], position=pos,
            rotation=rot, density=density, mass=mass, motion=motion, velocity=velocity,
            angular_velocity=omega, trajectory=path, lock_translation=lock_t, lock_rotation=lock_r,
            material=self._material_id("material", o["material"]), external_force=force,
            external_torque=torque,
        ))

    def _push(self, spec: dict) -> int:
        self._bodies.append(spec)
        return len(self._bodies) - 1

    def _body_data(self):
        """(materials, pairs, bodies) for the core: plain lists, tuples and dicts."""
        pairs = [(a, b, *p) for (a, b), p in self._pairs.items()]
        return list(self._materials), pairs, [dict(b) for b in self._bodies]


def _material(restitution, friction, stiffness, model,
              rolling_friction=0.0) -> tuple[float, float, float, str, float]:
    e = real("restitution", restitution, 0.0, 1.0)
    f = real("friction", friction, 0.0)
    k = positive("stiffness", stiffness)
    m = choice("model", model, MODELS)
    r = real("rolling_friction", rolling_friction, 0.0)
    if m == "soft" and e == 0.0:
        raise ValueError("restitution = 0 is not possible with model='soft' (infinite damping); use ε > 0")
    return (e, f, k, m, r)


def _trajectory(value, dim: int, start_rotation: list[float]):
    """(times, origins, rotations) of a trajectory, checked; rotations default to the start."""
    try:
        parts = tuple(value)
    except TypeError:
        parts = ()
    if len(parts) not in (2, 3):
        raise ValueError(
            f"trajectory must be (times, positions) or (times, positions, rotations), got {value!r}"
        )
    times = np.asarray(parts[0], dtype=float) if not isinstance(parts[0], str) else np.array([np.nan])
    if times.ndim != 1 or times.size < 1 or not np.all(np.isfinite(times)):
        raise ValueError(f"trajectory times must be a 1-D array of finite numbers, got {parts[0]!r}")
    if times[0] <= 0.0:
        raise ValueError(f"trajectory times must be > 0 (the body starts at its position at t = 0), "
                         f"got times[0] = {times[0]}")
    steps = np.diff(times)
    if np.any(steps <= 0.0):
        k = int(np.flatnonzero(steps <= 0.0)[0]) + 1
        raise ValueError(
            f"trajectory times must increase strictly: times[{k}] = {times[k]} after {times[k - 1]}"
        )
    positions = rows("trajectory positions", parts[1], dim)
    if positions.shape[0] != times.size:
        raise ValueError(
            f"trajectory positions must have {times.size} rows like times, got {positions.shape[0]}"
        )
    if len(parts) == 3 and parts[2] is not None:
        rots = parts[2]
        try:
            n = len(rots)
        except TypeError:
            n = -1
        if n != times.size:
            raise ValueError(f"trajectory rotations must have {times.size} entries like times, got {rots!r}")
        rotations = [_rotation(f"trajectory rotations[{k}]", r, dim) for k, r in enumerate(rots)]
    else:
        rotations = [list(start_rotation) for _ in range(times.size)]
    return (times.tolist(), positions.tolist(), rotations)


# ------------------------------------------------------------------------------- scene


SETTINGS_DOC = """restitution_threshold : approach speeds below this get no bounce [m/s] (default 0; the
        solver raises it to 2 |g| Δt, what a resting body gains in two steps).
    max_iterations : most impulse-solver sweeps per step (default 50; warm-started from the
        last step's impulses).
    tolerance : the sweeps stop when no impulse changes by more than this fraction of the
        largest (1e-6).
    correction_fraction : fraction of an overlap (beyond ``slop``) removed per step by split
        impulses, which shift and turn the bodies (0.8).
    slop : overlap left alone, fraction of the smaller body's size (1e-3).
    max_correction : largest position correction per step, fraction of that size (0.2).
    correction_iterations : sweeps of the position correction per step (10).
    skin : soft pair-list skin, fraction of the smallest soft body's size (0.2).
    steps_per_contact : soft contacts take Δt ≤ t_c / this (50)."""


class BodyScene(BodyBuilder, SceneFileMixin):
    """A scene of rigid bodies and contacts without fluid (DEM); :meth:`to_toml` /
    :meth:`from_toml` write and read it as a scene file (see :mod:`floe.scenefile`).

    Parameters
    ----------
    dim : 2 or 3.
    gravity : vector [m/s²]; default 9.81 m/s² downwards along the last axis.
    dt : time step cap [s]; default automatic (1% of the smallest moving body's size per
        fastest speed, or per √(g·size) at rest); soft contacts cap it at t_c / 50 in any case.
    threads : worker threads, 0 for one per core.
    periodic : axes along which the scene wraps round, as ``{axis: (lo, hi)}`` with the axis
        named (``"x"``, ``"z"`` in 2D; ``"x"``, ``"y"``, ``"z"`` in 3D) or numbered, e.g.
        ``{"x": (0.0, 2.0)}``. Free bodies leaving at one end come back at the other (their
        centres of mass are kept in the period), and bodies touch each other's nearest images
        across the boundary: a body shorter than half the period meets the nearest image of
        another, one as long as the period (a floor) meets the others where they are.
    restitution_threshold, max_iterations, tolerance, correction_fraction, slop, max_correction,
    correction_iterations, skin, steps_per_contact : contact-solver settings; None keeps the
    solver's default:
    """

    __doc__ += "\n    " + SETTINGS_DOC

    @recorded
    def __init__(self, dim: int, gravity=None, dt: float | None = None, threads: int = 0, *,
                 periodic=None, restitution_threshold: float | None = None, max_iterations: int | None = None,
                 tolerance: float | None = None, correction_fraction: float | None = None,
                 slop: float | None = None, max_correction: float | None = None,
                 correction_iterations: int | None = None,
                 skin: float | None = None, steps_per_contact: float | None = None):
        self.dim = _dim_of(dim)
        if gravity is None:
            gravity = [0.0] * (self.dim - 1) + [-9.81]
        self.gravity = point("gravity", gravity, self.dim)
        self.dt = None if dt is None else positive("dt", dt)
        self.threads = count("threads", threads)
        self.periodic = None if periodic is None else periodic_axes(periodic, self.dim)

        def opt(check, name, value, *args):
            return None if value is None else check(name, value, *args)

        if max_iterations is not None and (count("max_iterations", max_iterations) < 1):
            raise ValueError(f"max_iterations must be at least 1, got {max_iterations!r}")
        self.settings = dict(
            restitution_threshold=opt(real, "restitution_threshold", restitution_threshold, 0.0),
            max_iterations=None if max_iterations is None else int(max_iterations),
            tolerance=opt(positive, "tolerance", tolerance),
            correction_fraction=opt(real, "correction_fraction", correction_fraction, 0.0, 1.0),
            slop=opt(real, "slop", slop, 0.0),
            max_correction=opt(real, "max_correction", max_correction, 0.0),
            correction_iterations=opt(count, "correction_iterations", correction_iterations),
            skin=opt(positive, "skin", skin),
            steps_per_contact=opt(real, "steps_per_contact", steps_per_contact, 1.0),
        )
        self._init_bodies()

    @recorded
    def add_mesh_wall(self, vertices, triangles, material: int = 0) -> int:
        """A fixed wall on a 3D triangle mesh: ``vertices`` (n, 3), ``triangles`` (m, 3) vertex
        indices (open or closed; bodies collide with its surface from either side)."""
        return self._add_mesh_contact_wall(vertices, triangles, material)

    @recorded
    def add_polyline_wall(self, vertices, material: int = 0) -> int:
        """A fixed wall along a 2D polyline through ``vertices`` (n, 2), n ≥ 2 (bodies collide
        with it from either side)."""
        return self._add_polyline_contact_wall(vertices, material)

    def build(self, max_overlap: float = 0.01) -> BodySimulation:
        """Builds the simulation. ValueError when a body cannot be made (naming it) or when two
        bodies (not both fixed) overlap at the start by more than ``max_overlap`` (default 1%) of
        the smaller one's size. The scene can be changed and built again."""
        max_overlap = real("max_overlap", max_overlap, 0.0)
        if not self._bodies:
            raise ValueError("the scene has no bodies")
        materials, pairs, bodies = self._body_data()
        cls = _core.BodySimulation2D if self.dim == 2 else _core.BodySimulation3D
        core = cls(self.gravity, materials, pairs, bodies, dict(self.settings), self.dt, self.threads,
                   self.periodic)
        worst = core.deepest_overlap()
        if worst is not None and worst[2] > max_overlap:
            a, b, depth = worst
            raise ValueError(
                f"bodies {a} ({bodies[a]['kind']}) and {b} ({bodies[b]['kind']}) overlap at the start by "
                f"{100 * depth:.3g}% of the smaller one's size (at most {100 * max_overlap:g}% allowed)"
            )
        return BodySimulation(core, [b["kind"] for b in bodies])


# -------------------------------------------------------------------------- simulation


class BodySimulation(CheckpointMixin):
    """A running scene of bodies. Arrays are copies of the current state, one row per body in
    the order the bodies were added (walls included)."""

    def __init__(self, core, kinds: list[str]):
        self._core = core
        self.dim = core.dim
        self.kinds = list(kinds)

    def run(self, until: float, output_interval: float | None = None, callback=None,
            progress: bool = False) -> None:
        """Advances to time ``until`` [s] (the last step is shortened to land on it). With
        ``output_interval``, stops at every multiple of it and calls ``callback(simulation)``
        (without, calls it once at the end). ``progress=True`` shows a progress bar on stderr
        (simulated time, wall time, ETA, body-steps/s), moved at the output times. The GIL is
        released while stepping; Ctrl-C raises KeyboardInterrupt and a failed step raises
        :class:`floe.SimulationError`, both leaving the last good state readable."""
        run_with_outputs(self, until, output_interval, callback, progress)

    def advance(self, t: float, progress: bool = False) -> None:
        """Advances to time ``t`` [s] (no callback); ``progress=True`` shows a progress bar."""
        t = real("t", t)
        if t < self.time:
            raise ValueError(f"t = {t} lies before the current time {self.time}")
        run_with_outputs(self, t, None, None, progress)

    def _work(self) -> tuple[int, str]:
        """Body steps so far (bodies × steps) and their unit, for the progress bar."""
        return self.n_bodies * self.steps, "body-steps/s"

    def step(self, n: int = 1) -> None:
        """Takes exactly ``n`` time steps."""
        self._core.step(count("n", n))

    # --------------------------------------------------------------------- state
    n_bodies = property(lambda self: self._core.n_bodies, doc="Number of bodies (walls included).")
    time = property(lambda self: self._core.time, doc="Simulated time [s].")
    steps = property(lambda self: self._core.steps, doc="Completed steps.")
    dt = property(lambda self: self._core.last_dt, doc="The last step's Δt [s] (0 before the first).")
    time_step = property(lambda self: self._core.time_step, doc="The Δt the next step will take [s].")
    positions = property(lambda self: self._core.positions, doc="(n, dim) centres of mass [m].")
    origins = property(lambda self: self._core.origins, doc="(n, dim) body-frame origins [m].")
    velocities = property(lambda self: self._core.velocities, doc="(n, dim) velocities [m/s].")
    rotations = property(lambda self: self._core.rotations,
                         doc="Orientations: (n,) angles [rad] in 2D, (n, 4) quaternions [w, x, y, z] in 3D.")
    angular_velocities = property(lambda self: self._core.angular_velocities,
                                  doc="Angular velocities [rad/s]: (n,) in 2D, (n, 3) in 3D.")
    masses = property(lambda self: self._core.masses,
                      doc="(n,) masses [kg; kg/m in 2D]; 0 for walls, nominal for other non-dynamic bodies.")
    volumes = property(lambda self: self._core.volumes, doc="(n,) volumes [m³; m² in 2D]; 0 for walls.")
    kinetic_energies = property(lambda self: self._core.kinetic_energies, doc="(n,) kinetic energies [J].")
    contact_forces = property(lambda self: self._core.contact_forces,
                              doc="(n, dim) contact force on every body, averaged over the last step [N].")
    contact_impulses = property(lambda self: self._core.contact_impulses,
                                doc="Contact impulse ∫F dt each body received since the start, (n, dim) "
                                    "[N·s]; the mean contact force over an interval is the difference of two "
                                    "readings divided by its length.")
    peak_overlap = property(lambda self: self._core.peak_overlap,
                            doc="Largest overlap of any contact since the start, over the size of the "
                                "smaller body (diameter of a sphere, thickness of a dilated disc).")
    contact_torques = property(lambda self: self._core.contact_torques,
                               doc="Contact torque about every centre of mass, last-step average: "
                                   "(n,) in 2D, (n, 3) in 3D [N·m].")

    @property
    def periodic(self) -> list:
        """Per axis, the periodic range ``(lo, hi)`` or None."""
        return self._core.periodic

    @property
    def contacts(self) -> dict[str, np.ndarray]:
        """The contacts of the last step: ``a``, ``b`` (m,) body indices; ``point`` (m, dim);
        ``normal`` (m, dim) unit normals from a to b; ``normal_force`` (m,) on b along the normal
        (positive pushes b away from a); ``tangential_force`` (m, dim) on b; ``overlap`` (m,)
        [m] (positive when overlapping). Forces are averaged over the last step."""
        keys = ("a", "b", "point", "normal", "normal_force", "tangential_force", "overlap")
        return dict(zip(keys, self._core.contacts(), strict=True))

    def body_force(self, i: int) -> np.ndarray:
        """Contact force on body ``i`` (dim,), averaged over the last step [N]."""
        return self.contact_forces[self._index(i)]

    def wall_force(self, indices) -> np.ndarray:
        """Total contact force (dim,) on the bodies ``indices`` (an index or a list: e.g. the
        walls of a bin), averaged over the last step [N]."""
        idx = [indices] if isinstance(indices, numbers.Integral) else list(indices)
        return self.contact_forces[[self._index(i) for i in idx]].sum(axis=0)

    def surface_mesh(self, i: int, resolution: int = 24, half_space_extent: float = 1.0):
        """Surface of body ``i`` in its current pose, for pictures and VTK output: world-frame
        ``vertices`` (n, dim) [m] and ``faces`` (m, dim) vertex indices (triangles in 3D,
        segments of the closed outline in 2D), with ``resolution`` segments around curved parts
        (parry's tessellations). A half-space is drawn as a square (a segment in 2D) of half-size
        ``half_space_extent`` [m] around its origin."""
        return self._core.surface_mesh(self._index(i), *mesh_arguments(resolution, half_space_extent))

    def _index(self, i) -> int:
        n = self.n_bodies
        if isinstance(i, bool) or not isinstance(i, numbers.Integral) or not 0 <= i < n:
            raise ValueError(f"body index must be an integer in 0..{n}, got {i!r}")
        return int(i)
