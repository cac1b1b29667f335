"""Hydrostatic loads on fixed bodies (consistent walls, issue 3): the force on a body held in
still water must be the buoyancy ρ0 g V (Archimedes), whatever its shape.

Cases: a square fully submerged, a square held with its centre on the free surface (half
submerged) and a disc (a polygon of elements at spacing ≈ Δx) in 2D; a cube and a sphere
(a pyvista sphere) submerged in 3D, and a 0.25 m cube held with its centre on the free surface
(``half``; its faces lie on lattice cell boundaries at H/16, H/20 and H/24, and the fluid is cut
out so that it displaces exactly half its volume). Each runs for ``--duration`` seconds, after
``--relax`` seconds of :meth:`floe.Simulation.relax` (default none), and reports the vertical
force averaged over the second half, over ρ0 g V, with its range, the horizontal force and the
moment about the body's centre.

    python benchmarks/fixed_bodies.py                       # 2D cases at H/20, H/40, H/80
    python benchmarks/fixed_bodies.py --dim 3 --resolutions 16
    python benchmarks/fixed_bodies.py --dim 3 --shapes half --resolutions 16,20,24 --duration 0.6 --relax 0.5
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

import floe
from floe.scene import _distance_to_polygon, _points_in_polygon

G = 9.81
RHO = 1000.0


def body_2d(shape: str, dx: float):
    """(scene, centre, submerged area) for a 2D body in a 1 m × 1 m column of water."""
    scene = floe.Scene(2, dx)
    scene.add_box_walls([0.0, 0.0], [1.0, 1.3])
    half = 0.15
    if shape == "disc":
        centre = np.array([0.5, 0.5])
        m = int(round(2 * np.pi * half / dx))
        theta = np.linspace(0.0, 2 * np.pi, m, endpoint=False)
        polygon = centre + half * np.stack([np.cos(theta), np.sin(theta)], axis=1)
        volume = 0.5 * m * half**2 * np.sin(2 * np.pi / m)
    else:
        centre = np.array([0.5, 0.5 if shape == "box" else 1.0])
        polygon = centre + half * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
        volume = (2 * half) ** 2 * (1.0 if shape == "box" else 0.5)
    scene.add_polyline_wall(polygon, closed=True, flip=True, name="body")
    axis = np.arange(0.5 * dx, 1.0, dx)
    grid = np.stack(np.meshgrid(axis, axis, indexing="ij"), axis=-1).reshape(-1, 2)
    keep = ~_points_in_polygon(grid, polygon) & (_distance_to_polygon(grid, polygon) >= 0.5 * dx - 1e-12)
    scene.add_fluid(grid[keep])
    return scene, centre, volume


def body_3d(shape: str, dx: float):
    """(scene, centre, volume) for a 3D body in a 0.5 m cube of water."""
    import pyvista as pv

    scene = floe.Scene(3, dx)
    scene.add_box_walls([0.0] * 3, [0.5, 0.5, 0.65])
    axis = np.arange(0.5 * dx, 0.5, dx)
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    if shape == "half":
        centre, half = np.array([0.25, 0.25, 0.5]), 0.125
        scene.add_mesh_wall(pv.Cube(center=centre, x_length=2 * half, y_length=2 * half, z_length=2 * half),
                            fluid="outside", name="body")
        scene.add_fluid(grid[np.abs(grid - centre).max(axis=1) >= half + 0.5 * dx - 1e-12])
        return scene, centre, 0.5 * (2 * half) ** 3
    centre = np.array([0.25, 0.25, 0.25])
    radius = 0.1
    if shape == "sphere":
        n = max(16, int(round(2 * np.pi * radius / dx)))
        surface = pv.Sphere(radius=radius, center=centre, theta_resolution=n, phi_resolution=n).triangulate()
        volume = surface.volume
    else:
        side = 2 * radius
        surface = pv.Cube(center=centre, x_length=side, y_length=side, z_length=side).triangulate()
        volume = (2 * radius) ** 3
    scene.add_mesh_wall(surface, fluid="outside", name="body")
    distance = np.abs(np.asarray(pv.PolyData(grid).compute_implicit_distance(surface)["implicit_distance"]))
    inside = np.asarray(pv.PolyData(grid).select_interior_points(surface)["selected_points"]).astype(bool)
    scene.add_fluid(grid[~inside & (distance >= 0.5 * dx)])
    return scene, centre, volume


def measure(dim: int, shape: str, n_depth: int, duration: float, relax: float = 0.0) -> dict:
    depth = 1.0 if dim == 2 else 0.5
    dx = depth / n_depth
    scene, centre, volume = (body_2d if dim == 2 else body_3d)(shape, dx)
    sim = scene.build()
    if relax > 0.0:
        sim.relax(relax)
    samples = []

    def record(s):
        forces, moments = s.wall_loads(centre)
        samples.append((s.time, forces[1], moments[1]))

    start = time.perf_counter()  # the run only, not the relaxation
    sim.run(duration, output_interval=duration / 50, callback=record)
    late = [row for row in samples if row[0] > duration / 2]
    fz = np.array([f[-1] for _, f, _ in late]) / (RHO * G * volume)
    fx = np.array([f[0] for _, f, _ in late]) / (RHO * G * volume)
    mom = np.array([np.linalg.norm(m) for _, _, m in late]) / (RHO * G * volume * 0.15)
    return {"dim": dim, "shape": shape, "H/dx": n_depth, "particles": sim.n_particles,
            "Fz/(rho g V)": fz.mean(), "min": fz.min(), "max": fz.max(), "Fx/(rho g V)": fx.mean(),
            "|M|/(rho g V L)": mom.mean(), "wall_s": time.perf_counter() - start}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dim", type=int, choices=(2, 3), default=2)
    p.add_argument("--shapes", default=None, help="comma-separated (2D: box,half,disc; 3D: box,sphere,half)")
    p.add_argument("--resolutions", default=None, help="particles over the depth, comma-separated")
    p.add_argument("--duration", type=float, default=1.0, help="simulated seconds (default 1)")
    p.add_argument("--relax", type=float, default=0.0, help="seconds of Simulation.relax first (default 0)")
    args = p.parse_args(argv)
    shapes = (args.shapes or ("box,half,disc" if args.dim == 2 else "box,sphere")).split(",")
    resolutions = [int(r) for r in (args.resolutions or ("20,40,80" if args.dim == 2 else "16")).split(",")]
    print("| dim | shape | H/dx | particles | Fz/(ρgV) | range | Fx/(ρgV) | moment/(ρgV·0.15 m) | wall s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for shape in shapes:
        for n in resolutions:
            r = measure(args.dim, shape, n, args.duration, args.relax)
            print(f"| {r['dim']} | {shape} | {n} | {r['particles']} | {r['Fz/(rho g V)']:.4f} "
                  f"| {r['min']:.3f}–{r['max']:.3f} | {r['Fx/(rho g V)']:.1e} | {r['|M|/(rho g V L)']:.1e} "
                  f"| {r['wall_s']:.0f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
