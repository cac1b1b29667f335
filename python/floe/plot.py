"""Pictures of a state or a run, rendered off-screen, and time-series plots.

* :func:`state`: one pyvista picture of a simulation: particles coloured by a field, walls,
  bodies as their surface meshes; camera presets ``"xz"`` (2D, and the 3D free-surface slice)
  and ``"iso"`` (3D); returns the image as an (h, w, 3) uint8 array and writes it when ``path``
  is given.
* :func:`animation` writes pictures as an animated GIF; :func:`run_animation` runs a
  simulation and animates it. (GIF only: MP4 needs ffmpeg, which floe does not depend on.)
* :func:`time_series` plots curves against time with matplotlib (Agg, no display), reference
  curves dashed; :func:`history` plots a quantity recorded by :class:`floe.output.Recorder`
  (body positions, angles and forces, wall forces, probe pressures).

Everything renders without a display: pyvista plotters are created off-screen, which VTK
serves through EGL (Debian: ``libegl1 libegl-mesa0 libgl1-mesa-dri``) or OSMesa
(``libosmesa6``) on a headless machine.
"""

from __future__ import annotations

import contextlib
import os

import numpy as np

from floe import output
from floe._checks import count, image_path, image_size, positive
from floe.timeseries import history, time_series  # noqa: F401  (part of floe.plot)

#: Per-particle fields :func:`state` can colour by (or give an array).
FIELDS = ("pressure", "speed", "density", "mass", "weight", "id")
UNITS = {"pressure": "pressure [Pa]", "speed": "speed [m/s]", "density": "density [kg/m³]",
         "mass": "mass [kg]", "weight": "weight ω", "id": "id"}
#: Camera presets of :func:`state` (pyvista camera positions are taken as well): direction from
#: the focal point to the camera, view up, parallel projection.
PRESETS = {
    "xz": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0), True),
    "iso": ((1.0, -1.0, 0.8), (0.0, 0.0, 1.0), False),
    "xy": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), True),
    "yz": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), True),
}
CAMERAS = tuple(PRESETS)
WALL_COLOUR, BODY_COLOUR, EDGE_COLOUR = "dimgray", "lightgray", "black"


# ----------------------------------------------------------------------------- checks


def _clim(value, values: np.ndarray) -> tuple[float, float]:
    """Colour limits: given (low, high), or the 1st–99th percentiles of ``values`` (so a few
    pressure spikes at impacts do not wash out the rest)."""
    if value is None:
        lo, hi = np.percentile(values, [1.0, 99.0]) if values.size else (0.0, 1.0)
        lo, hi = float(lo), float(hi)
        return (lo, hi) if hi > lo else (lo - 0.5 * (abs(lo) + 1e-12), hi + 0.5 * (abs(hi) + 1e-12))
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"clim must be (low, high), got {value!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
        raise ValueError(f"clim must be finite with low < high, got {value!r}")
    return lo, hi


def field_values(sim, field) -> np.ndarray:
    """The per-particle values :func:`state` colours by: one of :data:`FIELDS` or an array of
    one finite number per particle."""
    if isinstance(field, str):
        if field not in FIELDS:
            raise ValueError(f"field must be one of {list(FIELDS)} or an array, got {field!r}")
        if field == "speed":
            return np.linalg.norm(sim.velocities, axis=1)
        attribute = {"weight": "weights", "id": "ids"}.get(field, field)
        return np.asarray(getattr(sim, attribute), dtype=float)
    try:
        values = np.asarray(field, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"field must be a name in {list(FIELDS)} or an array, got {field!r}") from None
    if values.shape != (sim.n_particles,) or not np.all(np.isfinite(values)):
        raise ValueError(f"a field array must hold {sim.n_particles} finite numbers (one per particle), "
                         f"got shape {values.shape}")
    return values


def _split(sim, bodies):
    """(fluid simulation or None, body simulation or None) from ``state``'s arguments."""
    fluid = sim if sim is not None and output._is_fluid(sim) else None
    if fluid is not None and output._has_bodies(sim):
        if bodies is not None:
            raise ValueError("sim has bodies of its own, which are drawn with it: leave out bodies=")
        bodies = sim  # a simulation of fluid and bodies draws both
    elif sim is not None and fluid is None:
        if not output._is_bodies(sim):
            raise ValueError(f"sim must be a floe.Simulation or floe.BodySimulation, got {sim!r}")
        if bodies is not None:
            raise ValueError("give bodies either as sim or as bodies=, not both")
        bodies = sim
    if bodies is not None and bodies is not sim and not output._is_bodies(bodies):
        raise ValueError(f"bodies must be a floe.BodySimulation, got {bodies!r}")
    if fluid is None and bodies is None:
        raise ValueError("nothing to draw: give a simulation (sim) and/or bodies")
    if fluid is not None and bodies is not None and fluid.dim != bodies.dim:
        raise ValueError(f"the fluid is {fluid.dim}D but the bodies are {bodies.dim}D")
    return fluid, bodies


# --------------------------------------------------------------------------- geometry


def spacing(sim) -> float:
    """Typical particle spacing of a fluid simulation: the median weight to the power 1/dim."""
    w = np.asarray(sim.weights, dtype=float)
    return float(np.median(w) ** (1.0 / sim.dim)) if w.size else float(sim.h)


def _tangent_frame(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents t1, t2 with t1 × t2 = n for each unit normal (k, 3)."""
    helper = np.where(np.abs(normals[:, [0]]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t1 = np.cross(normals, helper)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return t1, np.cross(normals, t1)


def _segments(centres: np.ndarray, tangents: np.ndarray, lengths: np.ndarray):
    """Line segments (x–z plane, y = 0) of the given centres (k, 2), tangents and lengths."""
    import pyvista as pv

    half = 0.5 * lengths[:, None] * tangents
    pts = output.embed(np.vstack([centres - half, centres + half]), 2)
    k = centres.shape[0]
    return pv.PolyData(pts, lines=output._cells(np.stack([np.arange(k), np.arange(k) + k], axis=1)))


def wall_mesh(sim, slab: tuple[float, float] | None = None):
    """The fluid's wall elements as geometry: 2D segments; 3D squares wound so that their front
    faces the fluid (drawn with back faces culled, the near walls of a tank vanish); with
    ``slab`` = (y, half-width) in 3D, the segments where walls cut the plane y. None without
    walls."""
    import pyvista as pv

    x = np.asarray(sim.element_positions, dtype=float)
    if x.size == 0:
        return None
    n, size = np.asarray(sim.element_normals, dtype=float), np.asarray(sim.element_sizes, dtype=float)
    if sim.dim == 2:
        return _segments(x, np.stack([-n[:, 1], n[:, 0]], axis=1), size)
    if slab is not None:
        keep = (np.abs(x[:, 1] - slab[0]) <= slab[1]) & (np.abs(n[:, 1]) < 0.5)
        if not keep.any():
            return None
        t = np.stack([-n[keep, 2], n[keep, 0]], axis=1)
        t /= np.linalg.norm(t, axis=1, keepdims=True)
        mesh = _segments(x[keep][:, [0, 2]], t, np.sqrt(size[keep]))
        mesh.points[:, 1] = slab[0]
        return mesh
    t1, t2 = _tangent_frame(n)
    a = 0.5 * np.sqrt(size)[:, None]
    corners = np.stack([x - a * t1 - a * t2, x + a * t1 - a * t2, x + a * t1 + a * t2, x - a * t1 + a * t2],
                       axis=1).reshape(-1, 3)
    quads = np.arange(4 * x.shape[0]).reshape(-1, 4)
    return pv.PolyData(corners, faces=output._cells(quads))


def _outline_loop(faces: np.ndarray) -> np.ndarray | None:
    """The vertex order of a closed outline given as segments, or None when it is not one loop."""
    nxt = {}
    for a, b in faces:
        if a in nxt:
            return None
        nxt[int(a)] = int(b)
    start = int(faces[0, 0])
    loop, v = [start], nxt.get(start)
    while v is not None and v != start and len(loop) <= len(faces):
        loop.append(v)
        v = nxt.get(v)
    return np.array(loop) if v == start and len(loop) == len(faces) else None


def body_meshes(bodies, resolution: int = 24, half_space_extent: float = 1.0) -> tuple[list, list]:
    """(surfaces, outlines) of every body in its current pose: in 3D triangle surfaces and no
    outlines; in 2D filled polygons for closed outlines and their segments as outlines. Of a
    fluid simulation only the bodies in the water are drawn (its contact walls, such as a floor
    half-space, lie on its walls, which are drawn anyway)."""
    import pyvista as pv

    surfaces, outlines = [], []
    for i in bodies.wet_bodies() if output._is_fluid(bodies) else range(bodies.n_bodies):
        vertices, faces = bodies.surface_mesh(i, resolution, half_space_extent)
        vertices, faces = np.asarray(vertices, dtype=float), np.asarray(faces, dtype=np.int64)
        pts = output.embed(vertices, bodies.dim)
        if bodies.dim == 3:
            surfaces.append(pv.PolyData(pts, faces=output._cells(faces)))
            continue
        outlines.append(pv.PolyData(pts, lines=output._cells(faces)))
        loop = _outline_loop(faces) if faces.shape[0] >= 3 else None
        if loop is not None:
            surfaces.append(pv.PolyData(pts, faces=output._cells(loop[None, :])).triangulate())
    return surfaces, outlines


def free_surface_mesh(points: np.ndarray, dx: float, values=None, alpha: float = 1.5):
    """The water of an (x, z) point set as a surface: the alpha shape (Delaunay triangles of
    circumradius below ``alpha``·``dx``) in the plane y = 0, with point data ``field`` =
    ``values`` when given. Its boundary edges are the free surface and the wetted walls."""
    import pyvista as pv

    flat = np.zeros((points.shape[0], 3))
    flat[:, :2] = points
    cloud = pv.PolyData(flat)
    if values is not None:
        cloud.point_data["field"] = values
    surface = cloud.delaunay_2d(alpha=alpha * dx)
    pts = np.asarray(surface.points)
    surface.points = np.stack([pts[:, 0], np.zeros(len(pts)), pts[:, 1]], axis=1)
    return surface


# -------------------------------------------------------------------------- rendering


@contextlib.contextmanager
def _quiet_window():
    """Silences VTK's warning about a missing X server while it falls back to EGL/OSMesa."""
    import pyvista as pv

    verbosity = getattr(pv, "vtk_verbosity", None)  # pyvista >= 0.45
    if verbosity is None or os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        yield
        return
    with verbosity("error"):
        yield


def _plotter(window_size: tuple[int, int]):
    import pyvista as pv

    with _quiet_window():
        plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
    plotter.set_background("white")
    return plotter


def _set_camera(plotter, camera, dim: int, free_surface: bool) -> str:
    """Applies a preset or a pyvista camera position; returns ``"parallel"``, ``"perspective"``
    (presets, fitted to the scene afterwards) or ``"custom"`` (left as given)."""
    if camera is None:
        camera = "xz" if dim == 2 or free_surface else "iso"
    if isinstance(camera, str):
        if camera not in PRESETS:
            raise ValueError(f"camera must be one of {list(CAMERAS)} or a pyvista camera position, "
                             f"got {camera!r}")
        direction, up, parallel = PRESETS[camera]
        plotter.view_vector(direction, viewup=up)
        if parallel:
            plotter.enable_parallel_projection()
        return "parallel" if parallel else "perspective"
    try:
        plotter.camera_position = camera
    except Exception as e:  # pyvista raises several kinds for malformed positions
        raise ValueError(f"camera must be one of {list(CAMERAS)} or a pyvista camera position "
                         f"[position, focal point, view up], got {camera!r}") from e
    return "custom"


#: Where presets put the scene: the window's height between 17% (above the colour bar) and
#: 92% (below the title), and 94% of its width.
REGION_BOTTOM, REGION_TOP, REGION_WIDTH = 0.17, 0.92, 0.94


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _fit(plotter, mode: str, window_size: tuple[int, int]) -> float:
    """Fits a preset view so that the scene lies between the title and the colour bar; returns
    pixels per metre at the focal point."""
    camera = plotter.camera
    w, h = window_size
    if mode == "custom":
        if camera.parallel_projection:
            return h / (2.0 * camera.parallel_scale)
        distance = np.linalg.norm(np.subtract(camera.focal_point, camera.position))
        return h / (2.0 * distance * np.tan(np.radians(0.5 * camera.view_angle)))
    plotter.reset_camera()
    up = _unit(camera.up)
    if mode == "parallel":
        right = _unit(np.cross(np.subtract(camera.focal_point, camera.position), up))
        lo, hi = np.array(plotter.bounds).reshape(3, 2).T
        extent = np.abs(hi - lo)
        half_w, half_h = 0.5 * np.dot(extent, np.abs(right)), 0.5 * np.dot(extent, np.abs(up))
        region = REGION_TOP - REGION_BOTTOM
        camera.parallel_scale = max(half_h / region, half_w * h / (w * REGION_WIDTH), 1e-9)
        visible = 2.0 * camera.parallel_scale
    else:
        camera.zoom(0.9)
        distance = np.linalg.norm(np.subtract(camera.focal_point, camera.position))
        visible = 2.0 * distance * np.tan(np.radians(0.5 * camera.view_angle))
    shift = up * visible * (0.5 * (REGION_BOTTOM + REGION_TOP) - 0.5)
    camera.focal_point = tuple(np.subtract(camera.focal_point, shift))
    camera.position = tuple(np.subtract(camera.position, shift))
    return h / visible


def _lifted(mesh, dy: float):
    """``mesh`` moved by ``dy`` along y: towards the "xz" camera for dy < 0, so that lines drawn
    in the plane of the particles stay in front of them."""
    if dy:
        mesh.points[:, 1] += dy
    return mesh


def _slab(fluid) -> tuple[float, float]:
    """(y of the middle plane, half-width 0.75 Δx) of a 3D fluid's free-surface view."""
    y = np.asarray(fluid.positions)[:, 1]
    return (0.5 * (y.min() + y.max()) if y.size else 0.0), 0.75 * spacing(fluid)


def _add_free_surface(plotter, fluid, values, style: dict, slab, lift: float) -> None:
    """Adds the water as its alpha shape (in the slab in 3D) and its outline."""
    pts = output.embed(fluid.positions, fluid.dim)
    keep = np.ones(len(pts), dtype=bool) if slab is None else np.abs(pts[:, 1] - slab[0]) <= slab[1]
    if keep.sum() < 3:
        return
    surface = free_surface_mesh(pts[keep][:, [0, 2]], spacing(fluid), values[keep])
    surface.points[:, 1] = 0.0 if slab is None else slab[0]
    plotter.add_mesh(surface, **{**style, "scalars": "field"})
    edges = surface.extract_feature_edges(boundary_edges=True, feature_edges=False, manifold_edges=False,
                                          non_manifold_edges=False)
    if edges.n_points:
        plotter.add_mesh(_lifted(edges, lift), color=EDGE_COLOUR, line_width=2)


def _add_fluid(plotter, fluid, values, style: dict, free_surface: bool, slab, lift: float):
    """Adds the particles, or the free-surface view; returns the particles' actor (or None)."""
    import pyvista as pv

    if free_surface:
        _add_free_surface(plotter, fluid, values, style, slab, lift)
        return None
    cloud = pv.PolyData(output.embed(fluid.positions, fluid.dim))
    return plotter.add_mesh(cloud, render_points_as_spheres=True, point_size=3,
                            **{**style, "scalars": values})


def _add_walls(plotter, fluid, slab, lift: float) -> None:
    mesh = wall_mesh(fluid, slab)
    if mesh is None:
        return
    if fluid.dim == 3 and slab is None:
        plotter.add_mesh(mesh, color=WALL_COLOUR, opacity=0.35, culling="back")
    else:
        plotter.add_mesh(_lifted(mesh, lift), color=EDGE_COLOUR, line_width=2)


def _add_bodies(plotter, bodies, slab, lift: float, resolution: int, half_space_extent: float) -> None:
    surfaces, outlines = body_meshes(bodies, resolution, half_space_extent)
    for surface in surfaces:
        if slab is None:
            plotter.add_mesh(_lifted(surface, 0.5 * lift), color=BODY_COLOUR, smooth_shading=bodies.dim == 3)
            continue
        cut = surface.slice(normal="y", origin=(0.0, slab[0], 0.0))
        if cut.n_points:
            plotter.add_mesh(_lifted(cut, lift), color=EDGE_COLOUR, line_width=3)
    for outline in outlines:
        plotter.add_mesh(_lifted(outline, lift), color=EDGE_COLOUR, line_width=2)


def _scalar_style(field, values: np.ndarray, clim, cmap: str, width: int) -> dict:
    label = UNITS.get(field, "field") if isinstance(field, str) else "field"
    bar = {"title": label, "color": "black", "vertical": False, "position_x": 0.2, "position_y": 0.01,
           "width": 0.6, "height": 0.13, "title_font_size": 14, "label_font_size": 12, "fmt": "%.4g",
           "n_labels": 5 if width >= 640 else 3}
    return {"cmap": cmap, "clim": _clim(clim, values), "scalar_bar_args": bar}


def _particle_size(actor, fluid, pixels_per_metre: float, point_size) -> None:
    if actor is None:
        return
    auto = float(np.clip(1.1 * pixels_per_metre * spacing(fluid), 1.0, 50.0))
    actor.prop.point_size = auto if point_size is None else positive("point_size", point_size)


def state(sim=None, field="pressure", path=None, *, bodies=None, window_size=(800, 600), camera=None,
          clim=None, show_bodies: bool = True, show_walls: bool = True, free_surface: bool = False,
          cmap: str = "viridis", point_size: float | None = None, title: str | None = None,
          resolution: int = 24, half_space_extent: float = 1.0) -> np.ndarray:
    """Renders a state off-screen; returns the picture as an (h, w, 3) uint8 array and writes
    it to ``path`` (PNG, JPEG, BMP or TIFF by suffix) when given.

    sim : a :class:`floe.Simulation` (particles, walls and the bodies in the water) or a
        :class:`floe.BodySimulation`.
    field : what colours the particles: one of :data:`FIELDS` or an array, one value each.
    bodies : a :class:`floe.BodySimulation` whose bodies are drawn with the fluid (only when
        ``sim`` has none of its own).
    window_size : (width, height) in pixels.
    camera : ``"xz"`` (default in 2D: x to the right, z up, seen from −y, parallel projection),
        ``"iso"`` (default in 3D), ``"xy"``, ``"yz"``, or a pyvista camera position
        ``[position, focal point, view up]``.
    clim : colour limits (low, high); default the 1st–99th percentiles of the field.
    show_bodies, show_walls : draw the bodies / the fluid's walls (3D walls are seen from the
        fluid's side only, so the near walls of a tank do not hide the water).
    free_surface : draw the water as a continuous surface (the alpha shape of the particles)
        with its outline (free surface and wetted walls) in black; in 3D of the particles within
        0.75 Δx of the middle plane y = mid, seen from −y, with the walls and bodies cut there.
    cmap : matplotlib colour map name.
    point_size : particle size in pixels; default about one particle spacing.
    title : text at the top left; default the time.
    resolution, half_space_extent : body tessellation (:meth:`floe.BodySimulation.surface_mesh`).
    """
    fluid, bodies = _split(sim, bodies)
    size, path = image_size("window_size", window_size), image_path(path)
    dim = (fluid or bodies).dim
    planar = dim == 2 or bool(free_surface)
    slab = None
    if dim == 3 and free_surface:
        slab = _slab(fluid) if fluid is not None else (float(np.mean(bodies.positions[:, 1])), 0.0)
    lift = -spacing(fluid) if fluid is not None and planar else 0.0
    plotter = _plotter(size)
    try:
        actor = None
        if fluid is not None:
            values = field_values(fluid, field)
            style = _scalar_style(field, values, clim, cmap, size[0])
            actor = _add_fluid(plotter, fluid, values, style, bool(free_surface), slab, lift)
            if show_walls:
                _add_walls(plotter, fluid, slab, lift)
        if bodies is not None and show_bodies:
            _add_bodies(plotter, bodies, slab, lift, resolution, half_space_extent)
        for bar in plotter.scalar_bars.values():
            bar.SetTextPositionToPrecedeScalarBar()  # tick labels and title below the bar
        mode = _set_camera(plotter, camera, dim, bool(free_surface))
        _particle_size(actor, fluid, _fit(plotter, mode, size), point_size)
        time = (fluid or bodies).time
        text = f"t = {time:.4g} s" if title is None else str(title)
        plotter.add_text(text, position=(10, size[1] - 26), font_size=11, color="black")
        image = plotter.screenshot(path, return_img=True) if path else plotter.screenshot(return_img=True)
    finally:
        plotter.close()
    return np.asarray(image)


# -------------------------------------------------------------------------- animation


def animation(frames, path, *, fps: float = 10.0, loop: int = 0) -> str:
    """Writes ``frames`` (an iterable or generator of (h, w, 3) uint8 images of one size, e.g.
    from :func:`state`) as an animated GIF at ``fps`` frames per second (``loop`` = 0 repeats
    forever); returns ``path``. Only GIF: MP4 would need ffmpeg (imageio-ffmpeg), which is not
    a floe dependency."""
    from PIL import Image

    path = _gif_path(path)
    fps = positive("fps", fps)
    pictures, shape = [], None
    for k, frame in enumerate(frames):
        a = np.asarray(frame)
        if a.ndim != 3 or a.shape[2] not in (3, 4) or a.dtype != np.uint8:
            raise ValueError(f"frame {k} must be an (h, w, 3) uint8 image, got {a.dtype} {a.shape}")
        if shape is not None and a.shape != shape:
            raise ValueError(f"frame {k} has shape {a.shape}, the first frame {shape}")
        shape = a.shape
        pictures.append(Image.fromarray(a[:, :, :3]).convert("P", palette=Image.Palette.ADAPTIVE))
    if not pictures:
        raise ValueError("frames is empty: nothing to animate")
    pictures[0].save(path, save_all=True, append_images=pictures[1:], duration=int(round(1000 / fps)),
                     loop=count("loop", loop))
    return path


def _gif_path(path) -> str:
    if not str(path).lower().endswith(".gif"):
        raise ValueError(f"path {path!r}: animations are written as .gif only (MP4 needs "
                         f"ffmpeg/imageio-ffmpeg, not a floe dependency)")
    return image_path(path, (".gif",))


def run_animation(sim, path, until: float, interval: float, *, fps: float = 10.0, **options) -> str:
    """Runs ``sim`` to ``until`` [s], rendering :func:`state` (with ``options``) now and at every
    multiple of ``interval`` [s], and writes the pictures as a GIF to ``path``."""
    path = _gif_path(path)
    pictures = [state(sim, **options)]
    sim.run(until, output_interval=positive("interval", interval),
            callback=lambda s: pictures.append(state(s, **options)))
    return animation(pictures, path, fps=fps)
