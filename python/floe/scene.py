"""Scene building: spacing, options, walls and fluid fills, checked before they reach Rust."""

from __future__ import annotations

import numbers

import numpy as np

from floe import _core
from floe._checks import _floats, choice, count, periodic_axes, point, positive, real, rows
from floe.bodies import BodyBuilder
from floe.scenefile import SceneFileMixin, recorded
from floe.simulation import Simulation

KERNELS = {"wendland", "cubic_spline"}
LIMITERS = {"minmod", "van_leer"}
GRADIENTS = {"renormalised", "plain"}
RIEMANN = {"linearised", "exact"}
TRANSPORT = {"lagrangian", "eulerian"}
WALLS = {"consistent", "fraction", "conservative"}
BODY_TORQUES = {"pressure", "loads"}
# The contact-solver settings (see floe.BodyScene); a fluid scene keeps their defaults.
CONTACT_SETTINGS = ("restitution_threshold", "max_iterations", "tolerance", "correction_fraction", "slop",
                    "max_correction", "correction_iterations", "skin", "steps_per_contact")


class Scene(BodyBuilder, SceneFileMixin):
    """A 2D or 3D scene under construction; :meth:`to_toml` / :meth:`from_toml` write and read it
    as a scene file (see :mod:`floe.scenefile`).

    Rigid bodies are added with the methods of :class:`floe.bodies.BodyBuilder` (``add_box``,
    ``add_ball``, …, ``add_material``). Every body with a volume carries boundary elements at
    spacing Δx (walls named ``body <i>`` that move with it, wall velocity v + ω × r); the
    fluid inside it is removed when the scene is built and the fluid closer than Δx/2 to its
    surface pushed out to Δx/2, so the volume the fluid leaves free is the body's. Free
    bodies move under gravity, the hydraulic load on their elements and contacts, in the same
    Runge–Kutta stages as the fluid; ``relax`` holds them where they are.

    Parameters
    ----------
    dim : 2 or 3
    dx : particle spacing [m]; walls get boundary elements at the same spacing.
    h_factor : smoothing length over spacing h/Δx (default 1.3).
    kernel : ``"wendland"`` (default, thesis eq. 3.20) or ``"cubic_spline"`` (3.19).
    c0 : speed of sound [m/s]; None gives 10·sqrt(2 g H) with H the deepest fill (eq. 3.30).
    rho0, gamma : Tait equation of state (3.28); water: 1000 kg/m³, 7.
    order : 2 (MUSCL, default) or 1.
    limiter : ``"minmod"`` (default) or ``"van_leer"``.
    gradient : ``"renormalised"`` (default, exact for linear fields) or ``"plain"``.
    riemann : ``"linearised"`` (default) or ``"exact"``.
    cfl : the CFL number K of the time step (default 0.5).
    gravity : vector [m/s²]; default 9.81 m/s² downwards along the last axis.
    threads : worker threads, 0 for one per core.
    wall_reconstruction : how far (fraction of the particle–element distance) a particle's state
        is extrapolated for the wall Riemann problem at second order (default 0.5: half-way).
    walls : ``"consistent"`` (default: semi-analytical walls with the kernel fraction γ, after
        Ferrand et al. 2013, and a renormalised pressure force next to walls that is exact for
        hydrostatic pressure, so still water stays still), ``"fraction"`` (the same walls with
        the division by γ only: water near walls creeps) or ``"conservative"`` (METHOD-NOTES
        §5–6 as written: exactly conservative, but water next to walls never comes to rest).
    gamma_floor : smallest γ the semi-analytical walls divide by (default 0.6).
    wall_contact : coefficient α of the contact pressure α·ρ0·c0²·max(0, 1 − d/0.2h)² that keeps
        particles off walls in impacts (never acts in still water; default 0.1); 0 switches it
        off.
    wall_shift : coefficient α of near-wall shifting (consistent walls): a particle left with
        a hole between it and a wall or body, as a body entering the water leaves under it, is
        carried towards the surface (never closer than Δx/4) at up to α·c0·h·|∇C| until its
        kernel sum matches the walls' fluid fraction; zero on a relaxed lattice (default 0.1);
        0 switches it off.
    wall_fill : coefficient F of hole filling, the other half of near-wall shifting: the
        neighbours of such a particle are carried into its hole at up to F·c0·h·|∇s| (s the
        hole gate, zero on a relaxed lattice). Default 0 (off); 0.15 makes a dropped light body
        float at its Archimedes draft, but slows its turning and can leave a heavy one resting
        on a row of particles (README, "Not yet right").
    domain : (lower, upper) bounds outside which a particle stops the run; default: the walls'
        bounding box grown by 4h (no bounds when there are no walls or some axis is
        periodic). Not checked along periodic axes.
    periodic : axes along which the scene wraps round, as ``{axis: (lo, hi)}`` with the axis
        named (``"x"``, ``"z"`` in 2D; ``"x"``, ``"y"``, ``"z"`` in 3D) or numbered, e.g.
        ``{"x": (0.0, 0.5)}`` for a channel periodic in x. Along a periodic axis fluid and
        bodies leaving at one end come back at the other, and particles, walls and bodies
        interact with each other's nearest images (so walls need not close the domain there:
        lay a floor over exactly ``lo..hi``). Each period must be a whole number of spacings
        ``dx`` (a fill over ``lo..hi`` then meets itself seamlessly) and at least 2.2 kernel
        supports long. Bodies touch across a periodic boundary as anywhere else (a body
        shorter than half the period meets the nearest image of another; one as long as the
        period, such as a floor, meets the others where they are).
    body_torque : where a body's hydraulic torque comes from: ``"pressure"`` (default) the
        pressures the water reads at its surface elements (the Shepard mean of the particles'
        pressures brought hydrostatically to each element, weighted by how wet the element is),
        or ``"loads"`` the elements' fluid loads, which spread each particle's load over the
        surface in a way that does not follow the water (a floating square then barely feels
        its righting moment). The force is the exact momentum exchange with the fluid either
        way.
    """

    @recorded
    def __init__(
        self,
        dim: int,
        dx: float,
        *,
        h_factor: float = 1.3,
        kernel: str = "wendland",
        c0: float | None = None,
        rho0: float = 1000.0,
        gamma: float = 7.0,
        order: int = 2,
        limiter: str = "minmod",
        gradient: str = "renormalised",
        riemann: str = "linearised",
        cfl: float = 0.5,
        gravity=None,
        threads: int = 0,
        domain=None,
        wall_reconstruction: float = 0.5,
        wall_contact: float = 0.1,
        wall_shift: float = 0.1,
        wall_fill: float = 0.0,
        walls: str = "consistent",
        gamma_floor: float = 0.6,
        periodic=None,
        body_torque: str = "pressure",
    ):
        if isinstance(dim, bool) or dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {dim!r}")
        dim = int(dim)
        self.dim = dim
        self.dx = positive("dx", dx)
        if isinstance(order, bool) or not isinstance(order, numbers.Integral) or order not in (1, 2):
            raise ValueError(f"order must be 1 or 2, got {order!r}")
        threads = count("threads", threads)
        if gravity is None:
            gravity = [0.0] * (dim - 1) + [-9.81]
        if domain is not None:
            try:
                lower, upper = domain
            except (TypeError, ValueError):
                raise ValueError(f"domain must be a (lower, upper) pair, got {domain!r}") from None
            lo, hi = point("domain lower", lower, dim), point("domain upper", upper, dim)
            if not all(h > lo_ for lo_, h in zip(lo, hi, strict=True)):
                raise ValueError(f"domain upper {hi} must exceed lower {lo} on every axis")
            domain = (lo, hi)
        self.options = dict(
            h_factor=positive("h_factor", h_factor),
            kernel=choice("kernel", kernel, KERNELS),
            c0=None if c0 is None else positive("c0", c0),
            rho0=positive("rho0", rho0),
            gamma=positive("gamma", gamma),
            order=int(order),
            limiter=choice("limiter", limiter, LIMITERS),
            gradient=choice("gradient", gradient, GRADIENTS),
            riemann=choice("riemann", riemann, RIEMANN),
            cfl=positive("cfl", cfl),
            gravity=point("gravity", gravity, dim),
            threads=threads,
            domain=domain,
            wall_reconstruction=real("wall_reconstruction", wall_reconstruction, 0.0, 1.0),
            wall_contact=real("wall_contact", wall_contact, 0.0),
            wall_shift=real("wall_shift", wall_shift, 0.0),
            wall_fill=real("wall_fill", wall_fill, 0.0),
            walls=choice("walls", walls, WALLS),
            gamma_floor=real("gamma_floor", gamma_floor, 1e-3, 1.0),
            periodic=None if periodic is None else periodic_axes(periodic, dim),
            body_torque=choice("body_torque", body_torque, BODY_TORQUES),
        )
        cls = _core.Scene2D if dim == 2 else _core.Scene3D
        self._core = cls(self.dx)
        self._core.configure(**self.options)
        self._init_bodies()

    # ----------------------------------------------------------------- walls
    @recorded
    def add_box_walls(self, lower, upper, open_top: bool = False) -> int:
        """Walls of a rectangular (2D) or box (3D) tank, normals inside; returns the wall index."""
        return self._core.add_box_walls(
            point("lower", lower, self.dim), point("upper", upper, self.dim), bool(open_top)
        )

    @recorded
    def add_wall_elements(self, positions, normals, sizes, name: str = "wall",
                          two_sided: bool = False) -> int:
        """A wall given directly as boundary elements: centres (k, dim), unit normals pointing
        into the fluid (k, dim) and sizes (k,) (lengths in 2D, areas in 3D). ``two_sided=True``
        makes a thin plate with fluid on both sides (each element acts on a particle behind it
        with its normal turned around)."""
        p = rows("positions", positions, self.dim)
        n = rows("normals", normals, self.dim)
        s = _floats("sizes", sizes, f"must be {p.shape[0]} positive finite numbers")
        if s.shape != (p.shape[0],):
            raise ValueError(f"sizes must be {p.shape[0]} positive finite numbers, got shape {s.shape}")
        bad = np.flatnonzero(~(np.isfinite(s) & (s > 0)))
        if bad.size:
            raise ValueError(
                f"sizes must be {p.shape[0]} positive finite numbers, got {s[bad[0]]} at {bad[0]}"
            )
        return self._core.add_wall_elements(name, p, n, s, bool(two_sided))

    @recorded
    def add_polyline_wall(self, points, closed: bool = False, flip: bool = False,
                          name: str = "polyline", two_sided: bool = False) -> int:
        """A 2D wall along a polyline. Fluid lies on the left of the direction of travel (so a
        counter-clockwise closed polygon holds fluid inside); ``flip=True`` swaps the side and
        ``two_sided=True`` makes a thin plate with fluid on both sides."""
        if self.dim != 2:
            raise ValueError("add_polyline_wall is for 2D scenes; use add_mesh_wall in 3D")
        pts = rows("points", points, 2, min_rows=2)
        pos, nor, size = _core.polyline_elements(pts, bool(closed), self.dx)
        return self.add_wall_elements(pos, -nor if flip else nor, size, name, two_sided)

    @recorded
    def add_mesh_wall(self, vertices, triangles=None, fluid: str = "inside",
                      name: str = "mesh") -> int:
        """A 3D wall on a triangle mesh, given as (vertices, triangles) arrays or as a pyvista
        surface (triangulated here). ``fluid``: ``"inside"`` or ``"outside"`` a closed mesh
        (orientation found from its signed volume), ``"front"``/``"back"`` of the triangles'
        own normals (b − a) × (c − a) for open meshes, or ``"both"`` for a thin sheet with fluid
        on both sides."""
        if self.dim != 3:
            raise ValueError("add_mesh_wall is for 3D scenes; use add_polyline_wall in 2D")
        if triangles is None:
            surf = vertices.triangulate()
            v = np.asarray(surf.points, dtype=float)
            triangles = np.asarray(surf.faces).reshape(-1, 4)[:, 1:]
        else:
            v = vertices
        v = rows("vertices", v, 3, min_rows=3)
        t = np.ascontiguousarray(triangles, dtype=np.int64)
        if t.ndim != 2 or t.shape[1] != 3:
            raise ValueError(f"triangles must have shape (m, 3), got {t.shape}")
        choice("fluid", fluid, {"inside", "outside", "front", "back", "both"})
        pos, nor, size = _core.mesh_elements(v, t, self.dx)
        if fluid in ("inside", "outside"):
            volume = _core.mesh_signed_volume(v, t)
            if volume == 0.0:
                raise ValueError("fluid='inside'/'outside' needs a closed mesh (signed volume is 0)")
            outward = volume > 0
            flip = outward if fluid == "inside" else not outward
        else:
            flip = fluid == "back"
        return self.add_wall_elements(pos, -nor if flip else nor, size, name, fluid == "both")

    # ----------------------------------------------------------------- fluid
    @recorded
    def fill_box(self, lower, upper, transport: str = "lagrangian") -> int:
        """Fills a box with a lattice of fluid at spacing dx, at rest in hydrostatic equilibrium
        below its own top; returns the number of particles."""
        return self._core.fill_box(
            point("lower", lower, self.dim),
            point("upper", upper, self.dim),
            choice("transport", transport, TRANSPORT),
        )

    @recorded
    def fill_polygon(self, points, transport: str = "lagrangian") -> int:
        """Fills a closed 2D polygon with a lattice of fluid (points at least dx/2 inside)."""
        if self.dim != 2:
            raise ValueError("fill_polygon is for 2D scenes; use fill_mesh in 3D")
        poly = rows("points", points, 2, min_rows=3)
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        xs = np.arange(lo[0] + 0.5 * self.dx, hi[0], self.dx)
        zs = np.arange(lo[1] + 0.5 * self.dx, hi[1], self.dx)
        grid = np.stack(np.meshgrid(xs, zs, indexing="ij"), axis=-1).reshape(-1, 2)
        inside = _points_in_polygon(grid, poly) & (_distance_to_polygon(grid, poly) >= 0.5 * self.dx - 1e-12)
        return self.add_fluid(grid[inside], transport)

    @recorded
    def fill_mesh(self, surface, transport: str = "lagrangian") -> int:
        """Fills a closed pyvista surface with a lattice of fluid at spacing dx."""
        if self.dim != 3:
            raise ValueError("fill_mesh is for 3D scenes; use fill_polygon in 2D")
        import pyvista as pv

        lo = np.array(surface.bounds[0::2])
        hi = np.array(surface.bounds[1::2])
        axes = [np.arange(lo[i] + 0.5 * self.dx, hi[i], self.dx) for i in range(3)]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        cloud = pv.PolyData(grid)
        if hasattr(cloud, "select_interior_points"):  # pyvista >= 0.47
            selected = cloud.select_interior_points(surface, check_surface=True)
            inside = np.asarray(selected.point_data["selected_points"]).astype(bool)
        else:
            selected = cloud.select_enclosed_points(surface, check_surface=True)
            inside = np.asarray(selected.point_data["SelectedPoints"]).astype(bool)
        return self.add_fluid(grid[inside], transport)

    @recorded
    def add_fluid(self, points, transport: str = "lagrangian", velocities=None) -> int:
        """Adds fluid particles of volume dx^dim at the given points (one fill, in hydrostatic
        equilibrium below its highest particle + dx/2), at rest or with the given initial
        velocities (n, dim); returns how many."""
        pts = rows("points", points, self.dim)
        vel = None
        if velocities is not None:
            vel = rows("velocities", velocities, self.dim)
            if vel.shape != pts.shape:
                raise ValueError(f"velocities must have shape {pts.shape}, got {vel.shape}")
        return self._core.add_fluid(pts, choice("transport", transport, TRANSPORT), vel)

    @property
    def particle_count(self) -> int:
        """Fluid particles added so far."""
        return self._core.particle_count()

    def build(self) -> Simulation:
        """Checks the whole scene (ValueError naming the problem) and returns the simulation."""
        if self._bodies:
            materials, pairs, bodies = self._body_data()
            self._core.set_bodies(materials, pairs, bodies, dict.fromkeys(CONTACT_SETTINGS))
        return Simulation(self._core.build())


def _points_in_polygon(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd rule, vectorised over points."""
    x, y = pts[:, 0:1], pts[:, 1:2]
    a, b = poly, np.roll(poly, -1, axis=0)
    crosses = (a[:, 1] > y) != (b[:, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xint = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return (np.count_nonzero(crosses & (x < xint), axis=1) % 2) == 1


def _distance_to_polygon(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance from every point to the polygon's boundary."""
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    ap = pts[:, None, :] - a[None, :, :]
    t = np.clip(np.sum(ap * ab, axis=2) / np.sum(ab * ab, axis=1), 0.0, 1.0)
    closest = a[None, :, :] + t[:, :, None] * ab[None, :, :]
    return np.min(np.linalg.norm(pts[:, None, :] - closest, axis=2), axis=1)
