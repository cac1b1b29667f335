"""3D dam break: the surge front of a collapsing water column in a closed box tank.

The 3D version of ``dam_break_2d.py``: a water column of height H, length 2H (along x) and
width W (the whole tank width, default W = H) stands against the wall x = 0 of a closed tank
5.366 H long, W wide and 3 H high, and is released at t = 0. Because the column spans the tank
width the flow is nearly two-dimensional, and the front (the largest x of the particles within
2 Δx of the floor) should follow the 2D one, slowed a little by the side walls' boundary
treatment at this coarse default resolution (10 particles over H, so that it runs in about a
minute on two cores).

Outputs in ``--out`` (default ``results/``):

* ``dam_break_3d_front.csv``: columns ``t, t_star, front, front_over_H``;
* ``dam_break_3d_final.png``: the particles of a slab two spacings thick around the mid-plane
  y = W/2, seen along y (an x–z section), coloured by pressure.

Comparison, qualitatively (nothing is fitted or hard-coded): Ritter's shallow-water solution
``x/H = 2 + 2 t*`` is an upper bound that moves at full speed from the start; the experiments
of Martin & Moyce (1952) show a front that accelerates from rest over t* ≈ 1 and then
advances almost linearly, more slowly than 2 sqrt(gH). At ten particles over H expect a
visibly slower, more diffuse front than at finer resolution; raise ``--resolution`` to see it
converge towards the 2D result.

    python examples/dam_break_3d.py                       # H = 0.5 m, 10 particles over H
    python examples/dam_break_3d.py --resolution 16 --until 3 --out out/

The plotting and front helpers come from ``floe.demo`` (the 2D dam break).
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np

import floe
from floe.demo import (
    TANK_HEIGHT,
    TANK_LENGTH,
    G,
    argument_parser,
    finish,
    print_summary,
    save_picture,
    summarise,
    track_front,
    write_csv,
)


def run(out_dir: str = "results", resolution: int = 10, order: int = 2, cfl: float = 0.5,
        until: float = 6.0, quiet: bool = False, *, height: float = 0.5,
        width: float | None = None, dx: float | None = None, threads: int = 0,
        samples: int = 60) -> dict:
    """Runs the 3D dam break and writes the front CSV and the final picture into ``out_dir``.

    Parameters are those of ``dam_break_2d.run`` plus ``width``, the tank (and column) width W
    [m] (default H). Returns the same summary dict.
    """
    if resolution < 2 and dx is None:
        raise ValueError(f"resolution must be at least 2 particles over H, got {resolution}")
    spacing = float(dx) if dx is not None else height / resolution
    w = float(width) if width is not None else height
    os.makedirs(out_dir, exist_ok=True)
    time_scale = math.sqrt(height / G)
    length, top = TANK_LENGTH * height, TANK_HEIGHT * height

    scene = floe.Scene(3, spacing, order=order, cfl=cfl, threads=threads)
    scene.add_box_walls([0.0, 0.0, 0.0], [length, w, top])
    scene.fill_box([0.0, 0.0, 0.0], [2.0 * height, w, height])
    sim = scene.build()

    if not quiet:
        print(f"3D dam break: H = {height} m, W = {w} m, dx = {spacing:.4g} m, "
              f"{sim.n_particles} particles, order {order}, c0 = {sim.c0:.2f} m/s, "
              f"{sim.threads} threads", flush=True)
    rows, wall, error = track_front(sim, height, spacing, until, samples, quiet)

    csv_path = os.path.join(out_dir, "dam_break_3d_front.csv")
    png_path = os.path.join(out_dir, "dam_break_3d_final.png")
    write_csv(csv_path, rows)
    pos, pressure = sim.positions, sim.pressure
    slab = np.abs(pos[:, 1] - 0.5 * w) < spacing
    if not slab.any():
        slab = np.ones(len(pos), dtype=bool)
    save_picture(png_path, pos[slab, 0], pos[slab, 2], pressure[slab], (length, top),
                 f"3D dam break, slab |y − W/2| < Δx, t* = {sim.time / time_scale:.2f}, "
                 f"order {order}, H/dx = {height / spacing:.0f}", spacing)

    summary = summarise(sim, rows, wall, dim=3, height=height, spacing=spacing, order=order, cfl=cfl,
                        time_scale=time_scale, csv_path=csv_path, png_path=png_path, error=error, W=w)
    if not quiet:
        print_summary(summary)
    return summary


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    p = argument_parser(__doc__.splitlines()[0], 10)
    p.add_argument("--width", type=float, default=None, help="tank width W [m] (default H)")
    args = p.parse_args(argv)
    summary = run(args.out, args.resolution, args.order, args.cfl, args.until, args.quiet,
                  height=args.height, width=args.width, dx=args.dx, threads=args.threads)
    return finish(summary, args.quiet)


if __name__ == "__main__":
    sys.exit(main())
