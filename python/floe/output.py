"""VTK output of a run as time series that ParaView opens directly, and recorded histories.

Every frame is one VTK XML PolyData file (``.vtp``) per kind of data, built as pyvista PolyData
and written with raw appended binary data (optionally compressed); a ``.pvd`` collection per
kind lists the frames with their times, and ``<name>.pvd`` lists all kinds together (ParaView
shows it as one multiblock data set per time):

* ``fluid``: the particles as a point cloud with point data ``velocity``, ``pressure``,
  ``density``, ``mass``, ``weight`` and ``id``;
* ``walls``: the fluid's wall boundary elements as points with ``normal``, ``pressure``,
  ``size`` (length in 2D, area in 3D) and ``wall`` (the wall index);
* ``bodies``: the surfaces of all bodies (of a :class:`floe.BodySimulation`, or of a fluid
  scene that has bodies) in their current pose (triangles in 3D, outline segments in 2D) with
  cell data ``body`` (the body index) and point data ``velocity`` (the rigid-body velocity
  v + ω × r at each vertex);
* ``body_centres``: the bodies' centres of mass as points with ``velocity``,
  ``angular_velocity``, ``contact_force``, ``contact_torque``, ``mass`` and ``body``, and in a
  fluid scene also ``hydraulic_force`` and ``hydraulic_torque`` (the fluid's load averaged
  over the last step, :meth:`floe.Simulation.body_step_loads`, or when no body moves the load
  of the current state, :meth:`floe.Simulation.body_loads`).

2D data live in the x–z plane: a point (x, z) is written as (x, 0, z) and vectors likewise;
angular velocities and torques of 2D bodies stay one number (about the −y axis, turning x
towards z). Which kinds a frame has follows from what the simulation offers: a fluid
:class:`floe.Simulation` gives ``fluid`` (and ``walls`` when it has wall elements, and
``bodies`` and ``body_centres`` when it has bodies), a body simulation ``bodies`` and
``body_centres``.

:class:`Recorder` collects small per-output states (wall loads, probe pressures, body poses and
forces) for :mod:`floe.plot`'s time-series plots; :func:`series` turns them into curves.
"""

from __future__ import annotations

import math
import os
from xml.sax.saxutils import quoteattr

import numpy as np

from floe._checks import count, positive, rows

#: Kinds of frame files, in the order of their parts in the combined ``.pvd``.
KINDS = ("fluid", "walls", "bodies", "body_centres")
COMPRESSIONS = ("zlib", "lz4", "lzma", None)


# ------------------------------------------------------------------------- geometry


def embed(values, dim: int) -> np.ndarray:
    """(n, dim) points or vectors as (n, 3) for VTK: 2D (x, z) becomes (x, 0, z)."""
    a = np.asarray(values, dtype=float).reshape(-1, dim)
    if dim == 3:
        return np.ascontiguousarray(a)
    out = np.zeros((a.shape[0], 3))
    out[:, 0], out[:, 2] = a[:, 0], a[:, 1]
    return out


def _cells(faces: np.ndarray) -> np.ndarray:
    """VTK's flat cell array ``[k, i0, .., ik-1, k, ...]`` from (m, k) vertex indices."""
    faces = np.asarray(faces, dtype=np.int64)
    k = faces.shape[1]
    return np.hstack([np.full((faces.shape[0], 1), k, dtype=np.int64), faces]).ravel()


def _is_fluid(sim) -> bool:
    return all(hasattr(sim, a) for a in ("positions", "pressure", "density", "weights"))


def _is_bodies(sim) -> bool:
    return hasattr(sim, "surface_mesh") and hasattr(sim, "n_bodies") and not _is_fluid(sim)


def _has_bodies(sim) -> bool:
    return _is_bodies(sim) or (_is_fluid(sim) and getattr(sim, "n_bodies", 0) > 0)


def _body_view(sim, loads: bool = True) -> dict[str, np.ndarray]:
    """Centre of mass, velocity, angular velocity and mass of every body of either simulation
    kind and, with ``loads``, its contact loads (and the hydraulic loads in a fluid scene), by
    point-data name."""
    if _is_fluid(sim):
        state = sim.bodies
        view = dict(com=state["com"], velocity=state["velocity"], angular_velocity=state["angular_velocity"],
                    mass=state["mass"])
        if loads:
            view["contact_force"], view["contact_torque"] = sim.body_contact_loads()
            # The step's mean load when bodies move; the current state's when none does (held
            # bodies keep no step loads, and reading body_loads() leaves the run as it is).
            hydraulic = sim.body_step_loads() if sim.bodies_move else sim.body_loads()
            view["hydraulic_force"], view["hydraulic_torque"] = hydraulic
        return view
    view = dict(com=sim.positions, velocity=sim.velocities, angular_velocity=sim.angular_velocities,
                mass=sim.masses)
    if loads:
        view.update(contact_force=sim.contact_forces, contact_torque=sim.contact_torques)
    return view


def _check_simulation(sim) -> None:
    if not (_is_fluid(sim) or _is_bodies(sim)):
        raise ValueError(f"sim must be a floe.Simulation or floe.BodySimulation, got {sim!r}")


# ----------------------------------------------------------------------- data sets


def fluid_polydata(sim):
    """The particles of a fluid simulation as a pyvista point cloud with point data
    ``velocity``, ``pressure``, ``density``, ``mass``, ``weight`` and ``id``."""
    import pyvista as pv

    cloud = pv.PolyData(embed(sim.positions, sim.dim))
    cloud.point_data["velocity"] = embed(sim.velocities, sim.dim)
    cloud.point_data["pressure"] = np.asarray(sim.pressure, dtype=float)
    cloud.point_data["density"] = np.asarray(sim.density, dtype=float)
    cloud.point_data["mass"] = np.asarray(sim.mass, dtype=float)
    cloud.point_data["weight"] = np.asarray(sim.weights, dtype=float)
    cloud.point_data["id"] = np.asarray(sim.ids, dtype=np.int64)
    return cloud


def walls_polydata(sim):
    """The wall boundary elements of a fluid simulation as points with point data ``normal``,
    ``pressure``, ``size`` and ``wall``; None when it has no walls."""
    import pyvista as pv

    positions = np.asarray(sim.element_positions, dtype=float)
    if positions.size == 0:
        return None
    cloud = pv.PolyData(embed(positions, sim.dim))
    cloud.point_data["normal"] = embed(sim.element_normals, sim.dim)
    cloud.point_data["pressure"] = np.asarray(sim.element_pressures(), dtype=float)
    cloud.point_data["size"] = np.asarray(sim.element_sizes, dtype=float)
    cloud.point_data["wall"] = np.asarray(sim.element_walls, dtype=np.int64)
    return cloud


def _point_velocities(centre, velocity, angular_velocity, vertices: np.ndarray) -> np.ndarray:
    """Rigid-body velocity v + ω × r at ``vertices`` (n, dim) of a body with centre of mass
    ``centre``, ``velocity`` and ``angular_velocity`` (one number in 2D)."""
    r = vertices - centre
    if vertices.shape[1] == 2:
        return velocity + float(angular_velocity) * np.stack([-r[:, 1], r[:, 0]], axis=1)
    return velocity + np.cross(angular_velocity, r)


def bodies_polydata(sim, resolution: int = 24, half_space_extent: float = 1.0):
    """All body surfaces of a body simulation (or of a fluid simulation's bodies) in their
    current pose as one pyvista PolyData (triangles in 3D, segments in 2D, embedded at y = 0)
    with cell data ``body`` and point data ``velocity`` (rigid-body velocity at each vertex).
    ``resolution`` and ``half_space_extent`` are passed to ``sim.surface_mesh``."""
    import pyvista as pv

    view = _body_view(sim, loads=False)
    centres, velocities, angular = view["com"], view["velocity"], view["angular_velocity"]
    points, cells, body, velocity = [], [], [], []
    offset = 0
    for i in range(sim.n_bodies):
        vertices, faces = sim.surface_mesh(i, resolution, half_space_extent)
        vertices = np.asarray(vertices, dtype=float)
        faces = np.asarray(faces, dtype=np.int64)
        points.append(vertices)
        cells.append(faces + offset)
        body.append(np.full(faces.shape[0], i, dtype=np.int64))
        velocity.append(_point_velocities(centres[i], velocities[i], angular[i], vertices))
        offset += vertices.shape[0]
    cell_array = _cells(np.vstack(cells))
    pts = embed(np.vstack(points), sim.dim)
    mesh = pv.PolyData(pts, lines=cell_array) if sim.dim == 2 else pv.PolyData(pts, faces=cell_array)
    mesh.cell_data["body"] = np.concatenate(body)
    mesh.point_data["velocity"] = embed(np.vstack(velocity), sim.dim)
    return mesh


def body_centres_polydata(sim):
    """The centres of mass of the bodies as points with point data ``velocity``,
    ``angular_velocity``, ``contact_force``, ``contact_torque``, ``mass`` and ``body``, and for
    a fluid simulation ``hydraulic_force`` and ``hydraulic_torque`` (angular quantities one
    number per body in 2D)."""
    import pyvista as pv

    view = _body_view(sim)
    centres = pv.PolyData(embed(view["com"], sim.dim))
    for name in ("velocity", "contact_force", "hydraulic_force"):
        if name in view:
            centres.point_data[name] = embed(view[name], sim.dim)
    for name in ("angular_velocity", "contact_torque", "hydraulic_torque", "mass"):
        if name in view:
            centres.point_data[name] = np.asarray(view[name], dtype=float)
    centres.point_data["body"] = np.arange(sim.n_bodies, dtype=np.int64)
    return centres


def frame_meshes(sim, resolution: int = 24, half_space_extent: float = 1.0, walls: bool = True) -> dict:
    """The data sets of one frame, by kind (see :data:`KINDS`): whatever ``sim`` offers
    (``walls=False`` leaves out the wall elements)."""
    _check_simulation(sim)
    meshes = {}
    if _is_fluid(sim):
        meshes["fluid"] = fluid_polydata(sim)
        walls = walls_polydata(sim) if walls else None
        if walls is not None:
            meshes["walls"] = walls
    if _has_bodies(sim):
        meshes["bodies"] = bodies_polydata(sim, resolution, half_space_extent)
        meshes["body_centres"] = body_centres_polydata(sim)
    return meshes


# -------------------------------------------------------------------------- writing


def _folder(folder) -> str:
    """``folder`` as a path, created when missing; ValueError when it is a file."""
    try:
        path = os.fspath(folder)
    except TypeError:
        raise ValueError(f"folder must be a path, got {folder!r}") from None
    if os.path.exists(path) and not os.path.isdir(path):
        raise ValueError(f"folder {path!r} exists and is not a directory")
    os.makedirs(path, exist_ok=True)
    return path


def _name(name) -> str:
    if not isinstance(name, str) or not name or any(c in name for c in "/\\\0") or name in (".", ".."):
        raise ValueError(f"name must be a non-empty file name without path separators, got {name!r}")
    return name


def _compression(value):
    if value not in COMPRESSIONS:
        raise ValueError(f"compression must be one of {list(COMPRESSIONS)}, got {value!r}")
    return value


def save_vtp(mesh, path: str, compression: str | None = None) -> None:
    """Writes a PolyData as VTK XML with raw appended binary data (ParaView's own layout: no
    base64, so 2–3 times faster and a quarter smaller than pyvista's default inline binary)."""
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter

    writer = vtkXMLPolyDataWriter()
    writer.SetInputData(mesh)
    writer.SetFileName(os.fspath(path))
    writer.SetDataModeToAppended()
    writer.EncodeAppendedDataOff()
    compressors = {None: writer.SetCompressorTypeToNone, "zlib": writer.SetCompressorTypeToZLib,
                   "lz4": writer.SetCompressorTypeToLZ4, "lzma": writer.SetCompressorTypeToLZMA}
    compressors[_compression(compression)]()
    if writer.Write() != 1:
        raise OSError(f"VTK could not write {path!r}")


def frame_file(name: str, kind: str, step_index: int) -> str:
    """The file name of one frame of one kind, e.g. ``floe_fluid_000012.vtp``."""
    return f"{name}_{kind}_{step_index:06d}.vtp"


def write_vtk(sim, folder, *, step_index: int, name: str = "floe", resolution: int = 24,
              half_space_extent: float = 1.0, compression: str | None = None,
              walls: bool = True) -> dict[str, str]:
    """Writes one frame of ``sim`` into ``folder`` (created when missing), one ``.vtp`` file per
    kind (see the module documentation), named ``<name>_<kind>_<step_index:06d>.vtp``. Returns
    the paths by kind. No ``.pvd`` index: :class:`VtkSeries` writes that. ``compression``:
    None (default, fastest), ``"zlib"``, ``"lz4"`` or ``"lzma"``. ``walls=False`` leaves out
    the wall elements (computing their pressures is most of a small 2D frame's cost)."""
    step_index = count("step_index", step_index)
    folder, name, compression = _folder(folder), _name(name), _compression(compression)
    paths = {}
    for kind, mesh in frame_meshes(sim, resolution, half_space_extent, bool(walls)).items():
        path = os.path.join(folder, frame_file(name, kind, step_index))
        save_vtp(mesh, path, compression)
        paths[kind] = path
    return paths


PVD_HEAD = ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
            "  <Collection>\n")
PVD_TAIL = "  </Collection>\n</VTKFile>\n"


def _dataset_line(entry) -> str:
    """One ``<DataSet>`` line of a (time, file[, part]) entry."""
    time, file = float(entry[0]), str(entry[1])
    part = int(entry[2]) if len(entry) > 2 else 0
    if not math.isfinite(time):
        raise ValueError(f"time of {file!r} must be finite, got {time!r}")
    return f'    <DataSet timestep="{time!r}" part="{part}" file={quoteattr(file)}/>\n'


def write_pvd(path, datasets) -> None:
    """Writes a ParaView collection file listing ``datasets``: (time, file[, part]) tuples with
    ``file`` relative to the ``.pvd``'s folder. The file is replaced atomically, so a reader
    never sees half of it."""
    text = PVD_HEAD + "".join(_dataset_line(e) for e in datasets) + PVD_TAIL
    path = os.fspath(path)
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def append_pvd(path, datasets) -> None:
    """Adds ``datasets`` to a collection file written by :func:`write_pvd`, in place (the cost
    does not grow with the number of frames)."""
    tail = PVD_TAIL.encode()
    with open(os.fspath(path), "r+b") as f:
        f.seek(-len(tail), os.SEEK_END)
        if f.read() != tail:
            raise ValueError(f"{os.fspath(path)!r} does not end like a floe .pvd file")
        f.seek(-len(tail), os.SEEK_END)
        f.write(("".join(_dataset_line(e) for e in datasets) + PVD_TAIL).encode())


class VtkSeries:
    """A VTK time series in ``folder``: every :meth:`write` (or call, so a series can be the
    ``callback`` of :meth:`floe.Simulation.run`) writes one frame and adds it to the ``.pvd``
    indexes ``<name>_<kind>.pvd`` and ``<name>.pvd`` (all kinds), so an interrupted run can be
    opened too. Existing files of the same name are overwritten.

    Parameters
    ----------
    folder : output folder (created when missing; ValueError when it is a file).
    name : file name prefix (default ``"floe"``).
    resolution, half_space_extent : body surface tessellation
        (:meth:`floe.BodySimulation.surface_mesh`).
    compression : None (default), ``"zlib"``, ``"lz4"`` or ``"lzma"``.
    walls : write the fluid's wall elements (default True).
    resume_at : continue the series already in ``folder`` from this simulated time [s] (a run
        restarted from a checkpoint): its frames before that time are kept and numbered on,
        later ones are dropped from the indexes. None (default) starts a new series.
    """

    def __init__(self, folder, name: str = "floe", *, resolution: int = 24,
                 half_space_extent: float = 1.0, compression: str | None = None, walls: bool = True,
                 resume_at: float | None = None):
        self.folder = _folder(folder)
        self.name = _name(name)
        if count("resolution", resolution) < 3:
            raise ValueError(f"resolution must be at least 3, got {resolution!r}")
        self.resolution = int(resolution)
        self.half_space_extent = positive("half_space_extent", half_space_extent)
        self.compression = _compression(compression)
        self.walls = bool(walls)
        #: One (time, {kind: file name}) per frame written.
        self.frames: list[tuple[float, dict[str, str]]] = []
        self._indexes: set[str] = set()
        if resume_at is not None:
            self.frames = self._earlier_frames(float(resume_at))
            self._rewrite_indexes()

    def _earlier_frames(self, before: float) -> list[tuple[float, dict[str, str]]]:
        """The frames of the existing combined index earlier than ``before`` (none when there
        is no index yet), in order."""
        path = self.pvd_path()
        if not os.path.exists(path):
            return []
        import xml.etree.ElementTree as ET

        try:
            entries = ET.parse(path).getroot().iter("DataSet")
            frames: dict[float, dict[str, str]] = {}
            for e in entries:
                time, part, file = float(e.get("timestep")), int(e.get("part", 0)), e.get("file")
                if time < before - 1e-12 * max(1.0, abs(before)):
                    frames.setdefault(time, {})[KINDS[part]] = file
        except (ET.ParseError, TypeError, ValueError, IndexError) as err:
            raise ValueError(f"{path!r} is not a floe .pvd index ({err})") from None
        return sorted(frames.items())

    def _rewrite_indexes(self) -> None:
        """Writes every index whole from :attr:`frames`."""
        for kind in KINDS:
            entries = [(t, files[kind]) for t, files in self.frames if kind in files]
            if entries:
                write_pvd(self.pvd_path(kind), entries)
                self._indexes.add(self.pvd_path(kind))
        everything = [(t, files[k], part) for t, files in self.frames
                      for part, k in enumerate(KINDS) if k in files]
        if everything:
            write_pvd(self.pvd_path(), everything)
            self._indexes.add(self.pvd_path())

    @property
    def times(self) -> list[float]:
        """Simulated times of the frames written [s]."""
        return [t for t, _ in self.frames]

    def pvd_path(self, kind: str | None = None) -> str:
        """Path of the collection of ``kind`` (one of :data:`KINDS`), or of all kinds (None)."""
        if kind is not None and kind not in KINDS:
            raise ValueError(f"kind must be one of {list(KINDS)} or None, got {kind!r}")
        suffix = "" if kind is None else f"_{kind}"
        return os.path.join(self.folder, f"{self.name}{suffix}.pvd")

    def write(self, sim) -> dict[str, str]:
        """Writes the current state of ``sim`` as the next frame; returns its paths by kind."""
        paths = write_vtk(sim, self.folder, step_index=len(self.frames), name=self.name,
                          resolution=self.resolution, half_space_extent=self.half_space_extent,
                          compression=self.compression, walls=self.walls)
        self.frames.append((float(sim.time), {k: os.path.basename(p) for k, p in paths.items()}))
        self._write_indexes()
        return paths

    __call__ = write

    def _write_indexes(self) -> None:
        """Adds the last frame to the indexes (written whole the first time, appended after)."""
        time, files = self.frames[-1]
        everything = []
        for part, kind in enumerate(KINDS):
            if kind in files:
                self._add_to_index(self.pvd_path(kind), [(time, files[kind])])
                everything.append((time, files[kind], part))
        self._add_to_index(self.pvd_path(), everything)

    def _add_to_index(self, path: str, entries: list) -> None:
        if path in self._indexes:
            append_pvd(path, entries)
        else:
            write_pvd(path, entries)
            self._indexes.add(path)


def write_vtk_series(sim, folder, until: float, interval: float, *, name: str = "floe",
                     callback=None, **options) -> VtkSeries:
    """Runs ``sim`` to ``until`` [s], writing a VTK frame now and at every multiple of
    ``interval`` [s] (and at ``until``) into ``folder``; ``callback(sim)``, when given, is
    called after each frame. ``options`` go to :class:`VtkSeries` (``resolution``,
    ``half_space_extent``, ``compression``, ``walls``). Returns the series (its ``frames`` and ``.pvd``
    paths). The solver only waits for the writing itself."""
    interval = positive("interval", interval)
    series = VtkSeries(folder, name, **options)

    def frame(s) -> None:
        series.write(s)
        if callback is not None:
            callback(s)

    frame(sim)
    sim.run(until, output_interval=interval, callback=frame)
    return series


# ------------------------------------------------------------------------ histories

#: Quantities :func:`series` knows, by the kind of simulation that records them (a fluid scene
#: with bodies records the body quantities too, and the hydraulic ones).
FLUID_QUANTITIES = ("wall_force", "wall_moment", "probe_pressure")
BODY_QUANTITIES = ("position", "angle", "velocity", "angular_velocity", "contact_force")
HYDRAULIC_QUANTITIES = ("hydraulic_force", "hydraulic_torque")


def probe_pressures(sim, points, radius: float | None = None) -> np.ndarray:
    """Pressure at probe ``points`` (k, dim) of a fluid simulation: the mean of the particle
    pressures within ``radius`` (default 2 h), weighted by particle weight and the Wendland-like
    factor (1 − r/radius)⁴(1 + 4 r/radius); NaN where no particle is that close."""
    pts = rows("points", points, sim.dim)
    radius = 2.0 * sim.h if radius is None else positive("radius", radius)
    x, p, w = sim.positions, sim.pressure, sim.weights
    out = np.full(pts.shape[0], np.nan)
    for k, q in enumerate(pts):
        r = np.linalg.norm(x - q, axis=1) / radius
        near = r < 1.0
        if near.any():
            kernel = w[near] * (1.0 - r[near]) ** 4 * (1.0 + 4.0 * r[near])
            out[k] = float(np.dot(kernel, p[near]) / kernel.sum())
    return out


def _angles(sim) -> np.ndarray:
    """Body orientations as angles: (n, 1) in 2D, (n, 3) rotation vectors in 3D [rad]."""
    rot = np.asarray(sim.bodies["rotation"] if _is_fluid(sim) else sim.rotations, dtype=float)
    if sim.dim == 2:
        return rot.reshape(-1, 1)
    w = np.clip(rot[:, 0], -1.0, 1.0)
    sign = np.where(w < 0.0, -1.0, 1.0)  # the short way round
    angle = 2.0 * np.arccos(np.abs(w))
    s = np.sqrt(np.maximum(1.0 - w * w, 0.0))
    axis = np.divide(rot[:, 1:] * sign[:, None], s[:, None], out=np.zeros((rot.shape[0], 3)),
                     where=s[:, None] > 1e-12)
    return axis * angle[:, None]


def record(sim, probes=None) -> dict:
    """One recorded state of ``sim`` for time-series plots: ``time`` and ``dim``; for a fluid
    simulation ``wall_force`` and ``wall_moment`` (from :meth:`~floe.Simulation.wall_loads`),
    ``wall_names`` and, with ``probes`` (k, dim), ``probe_pressure`` (:func:`probe_pressures`);
    for a body simulation, and a fluid simulation that has bodies, ``position`` (centre of mass),
    ``angle`` (2D angle, 3D rotation vector), ``velocity``, ``angular_velocity`` and
    ``contact_force``, one row per body, and in a fluid scene also ``hydraulic_force`` and
    ``hydraulic_torque`` (the fluid's load averaged over the last step; when no body moves, the
    load of the current state)."""
    _check_simulation(sim)
    state = {"time": float(sim.time), "dim": sim.dim}
    if _is_fluid(sim):
        forces, moments = sim.wall_loads()
        state.update(wall_force=np.asarray(forces), wall_moment=np.asarray(moments),
                     wall_names=list(sim.wall_names))
        if probes is not None:
            state["probe_pressure"] = probe_pressures(sim, probes)
    if _has_bodies(sim):
        view = _body_view(sim)
        angular = np.asarray(view["angular_velocity"], dtype=float)
        state.update(position=np.asarray(view["com"]), angle=_angles(sim),
                     velocity=np.asarray(view["velocity"]),
                     angular_velocity=angular.reshape(sim.n_bodies, -1),
                     contact_force=np.asarray(view["contact_force"]))
        if "hydraulic_force" in view:
            torque = np.asarray(view["hydraulic_torque"], dtype=float)
            state.update(hydraulic_force=np.asarray(view["hydraulic_force"]),
                         hydraulic_torque=torque.reshape(sim.n_bodies, -1))
    return state


class Recorder:
    """Collects :func:`record` states; pass it as the ``callback`` of ``run``::

        rec = floe.output.Recorder(probes=[[2.68, 0.08]])
        sim.run(1.0, output_interval=0.01, callback=rec)
        t, curves = rec.series("probe_pressure")
    """

    def __init__(self, probes=None):
        self.probes = probes
        #: The recorded states, in order.
        self.states: list[dict] = []

    def __call__(self, sim) -> None:
        """Records the current state of ``sim``."""
        self.states.append(record(sim, self.probes))

    def series(self, quantity: str, index=None):
        """:func:`series` of the recorded states."""
        return series(self.states, quantity, index)


def _components(dim: int, width: int) -> list[str]:
    if width == 1:
        return [""]
    return ["x", "z"] if dim == 2 and width == 2 else ["x", "y", "z"][:width]


def _label(quantity: str, k: int) -> str:
    if quantity.startswith("wall"):
        return f"wall {k}"
    return f"probe {k}" if quantity == "probe_pressure" else f"body {k}"


def series(states, quantity: str, index=None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Curves of ``quantity`` over recorded ``states`` (from :func:`record`): returns
    ``(times, {label: values})`` with one curve per component and per selected body, wall or
    probe (``index``: one index or a list; default all). Labels read e.g. ``"body 1 z"``,
    ``"wall 0 x"`` or ``"probe 2"``. Quantities: see :data:`FLUID_QUANTITIES`,
    :data:`BODY_QUANTITIES` and :data:`HYDRAULIC_QUANTITIES`."""
    states = list(states)
    if not states:
        raise ValueError("states is empty: record some states first")
    known = FLUID_QUANTITIES + BODY_QUANTITIES + HYDRAULIC_QUANTITIES
    if quantity not in known:
        raise ValueError(f"quantity must be one of {list(known)}, got {quantity!r}")
    if quantity not in states[0]:
        raise ValueError(f"quantity {quantity!r} was not recorded (recorded: "
                         f"{sorted(k for k in states[0] if k not in ('time', 'dim', 'wall_names'))})")
    data = np.stack([np.asarray(s[quantity], dtype=float) for s in states])  # (t, items[, comp])
    data = data.reshape(data.shape[0], data.shape[1], -1)
    items = _indices(index, data.shape[1], quantity)
    names = _components(states[0]["dim"], data.shape[2])
    curves = {}
    for k in items:
        for c, comp in enumerate(names):
            curves[f"{_label(quantity, k)} {comp}".strip()] = data[:, k, c]
    return np.array([s["time"] for s in states]), curves


def _indices(index, n: int, quantity: str) -> list[int]:
    chosen = list(range(n)) if index is None else (
        [index] if isinstance(index, (int, np.integer)) else list(index))
    for k in chosen:
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k < n:
            raise ValueError(f"index {k!r} of {quantity} is not in 0..{n}")
    return [int(k) for k in chosen]
