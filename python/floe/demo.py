"""2D dam break (the default demo of `floe demo`): the surge front of a collapsing water column.

A water column of height H and width 2H rests at x = 0 against the left wall of a closed tank
5.366 H long and 3 H high (the geometry of Colagrossi & Landrini 2003). At t = 0 it is released
and runs along the floor towards the right wall, which it hits near t·sqrt(g/H) ≈ 2.5–3 before
running up it. The run goes to t* = t·sqrt(g/H) = 6 by default and records the surge front
(the largest x of the particles within 2 Δx of the floor) over time.

Outputs in ``--out`` (default ``results/``):

* ``dam_break_2d_front.csv``: columns ``t, t_star, front, front_over_H``;
* ``dam_break_2d_final.png``: the final state coloured by pressure.

What to compare the front with (qualitatively; nothing here is fitted or hard-coded):

* Ritter's shallow-water solution for an instantaneous dam break on a dry, frictionless bed
  puts the front at ``x = 2H + 2 sqrt(gH) t``, i.e. ``x/H = 2 + 2 t*``, moving at full speed
  from the first instant. It neglects vertical accelerations and is an upper bound.
* The experiments of Martin & Moyce (1952) and later measurements (e.g. Lobovský et al. 2014)
  show a front that starts from rest, accelerates over the first t* ≈ 1 while the column
  collapses, and then advances nearly linearly but clearly more slowly than Ritter's
  2 sqrt(gH) (bed friction, the thin tip and air). SPH computations of this case usually lie
  close to or slightly ahead of the experimental fronts.

So a correct run shows ``front_over_H`` starting at 2, a curved start, a roughly straight
middle part with a slope below 2 (the ``front_speed_over_sqrt_gH`` in the summary is a
least-squares slope over t* ∈ [1, arrival]), and a plateau at the tank length once the water
reaches the right wall. First order (``--order 1``) is more dissipative and should lag second
order; finer resolutions should converge.

    floe demo                                           # H = 0.5 m, 25 particles over H
    python examples/dam_break_2d.py                      # the same
    python examples/dam_break_2d.py --resolution 50 --order 1 --out out/
    python -c "import floe.demo as d; print(d.run('results', 25, 2, 0.5, 6.0, True))"
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time

import numpy as np

import floe

#: Tank length over the column height (Colagrossi & Landrini 2003).
TANK_LENGTH = 5.366
#: Tank height over the column height.
TANK_HEIGHT = 3.0
#: Gravity [m/s²].
G = 9.81


def front_position(positions: np.ndarray, dx: float) -> float:
    """Surge front: largest x among particles within 2 Δx of the floor (all particles when
    none is that low)."""
    near_floor = positions[:, -1] < 2.0 * dx
    return float(positions[near_floor, 0].max() if near_floor.any() else positions[:, 0].max())


def front_speed(t_star: np.ndarray, front_over_h: np.ndarray, wall: float) -> dict:
    """Arrival time at the right wall (first t* where the front is within 1 % of H of it) and
    the least-squares front speed over t* ∈ [1, arrival], in units of sqrt(gH)."""
    reached = np.nonzero(front_over_h >= wall - 0.01)[0]
    arrival = float(t_star[reached[0]]) if reached.size else None
    end = arrival if arrival is not None else float(t_star[-1])
    mask = (t_star >= 1.0) & (t_star <= end)
    speed = float(np.polyfit(t_star[mask], front_over_h[mask], 1)[0]) if mask.sum() >= 3 else None
    return {"arrival_t_star": arrival, "front_speed_over_sqrt_gH": speed}


def write_csv(path: str, rows: list[tuple[float, float, float, float]]) -> None:
    """Writes the front history."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "t_star", "front", "front_over_H"])
        w.writerows(rows)


def save_picture(path: str, x: np.ndarray, z: np.ndarray, pressure: np.ndarray,
                 tank: tuple[float, float], title: str, dx: float) -> None:
    """Scatter of the particles coloured by pressure inside the tank outline."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    length, height = tank
    fig, ax = plt.subplots(figsize=(9, 9 * height / length * 0.75 + 1.2))
    ax.plot([0, 0, length, length, 0], [height, 0, 0, height, height], "k-", lw=1)
    # Marker area in points² roughly matching the spacing at this figure size.
    size = max(0.5, (72 * fig.get_size_inches()[0] * dx / length) ** 2 * 0.45)
    # Colour limits from the 1st–99th percentiles, so a few pressure spikes at impacts do not
    # wash out the rest.
    lo, hi = np.percentile(pressure, [1.0, 99.0]) if pressure.size else (0.0, 1.0)
    sc = ax.scatter(x, z, c=pressure, s=size, cmap="viridis", linewidths=0,
                    vmin=lo, vmax=max(hi, lo + 1e-9))
    fig.colorbar(sc, ax=ax, label="pressure [Pa] (1st–99th percentile)", shrink=0.8,
                 extend="both")
    ax.set_aspect("equal")
    ax.set_xlim(-0.02 * length, 1.02 * length)
    ax.set_ylim(-0.02 * height, 1.02 * height)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run(out_dir: str = "results", resolution: int = 25, order: int = 2, cfl: float = 0.5,
        until: float = 6.0, quiet: bool = False, *, height: float = 0.5,
        dx: float | None = None, threads: int = 0, samples: int = 120) -> dict:
    """Runs the 2D dam break and writes the front CSV and the final picture into ``out_dir``.

    Parameters
    ----------
    out_dir : output folder (created if missing).
    resolution : particles over the column height H (ignored when ``dx`` is given).
    order : spatial order, 1 or 2.
    cfl : CFL number of the time step.
    until : end time in units of sqrt(H/g), i.e. the run stops at t* = t·sqrt(g/H) = until.
    quiet : no progress output.
    height : column height H [m].
    dx : particle spacing [m]; default H / resolution.
    threads : worker threads (0: one per core).
    samples : number of front samples over the run.

    Returns a summary dict (particles, steps, wall time, final front, arrival time at the right
    wall, front speed over sqrt(gH), file paths, and ``error`` if the run stopped early).
    """
    if resolution < 2 and dx is None:
        raise ValueError(f"resolution must be at least 2 particles over H, got {resolution}")
    spacing = float(dx) if dx is not None else height / resolution
    os.makedirs(out_dir, exist_ok=True)
    time_scale = math.sqrt(height / G)
    tank = (TANK_LENGTH * height, TANK_HEIGHT * height)

    scene = floe.Scene(2, spacing, order=order, cfl=cfl, threads=threads)
    scene.add_box_walls([0.0, 0.0], list(tank))
    scene.fill_box([0.0, 0.0], [2.0 * height, height])
    sim = scene.build()

    if not quiet:
        print(f"2D dam break: H = {height} m, dx = {spacing:.4g} m, {sim.n_particles} particles, "
              f"order {order}, c0 = {sim.c0:.2f} m/s, {sim.threads} threads", flush=True)
    rows, wall, error = track_front(sim, height, spacing, until, samples, quiet)

    csv_path = os.path.join(out_dir, "dam_break_2d_front.csv")
    png_path = os.path.join(out_dir, "dam_break_2d_final.png")
    write_csv(csv_path, rows)
    pos = sim.positions
    save_picture(png_path, pos[:, 0], pos[:, 1], sim.pressure, tank,
                 f"2D dam break, t* = {sim.time / time_scale:.2f}, order {order}, "
                 f"H/dx = {height / spacing:.0f}", spacing)

    summary = summarise(sim, rows, wall, dim=2, height=height, spacing=spacing, order=order, cfl=cfl,
                        time_scale=time_scale, csv_path=csv_path, png_path=png_path, error=error)
    if not quiet:
        print_summary(summary)
    return summary


def track_front(sim: floe.Simulation, height: float, spacing: float, until: float, samples: int,
                quiet: bool) -> tuple[list[tuple[float, float, float, float]], float, str | None]:
    """Runs a dam break to ``until`` (in t·sqrt(g/H)) with ``samples`` outputs, recording
    (t, t*, front, front/H) at each; returns the rows, the wall time and the error message
    of a failed run (None when it finished)."""
    time_scale = math.sqrt(height / G)
    rows: list[tuple[float, float, float, float]] = []

    def record(s: floe.Simulation) -> None:
        front = front_position(s.positions, spacing)
        rows.append((s.time, s.time / time_scale, front, front / height))
        if not quiet and len(rows) % max(1, samples // 10) == 0:
            print(f"  t* = {s.time / time_scale:5.2f}  front/H = {front / height:6.3f}  "
                  f"steps = {s.step_count}", flush=True)

    record(sim)
    error = None
    start = time.perf_counter()
    try:
        sim.run(until * time_scale, output_interval=until * time_scale / samples, callback=record)
    except floe.SimulationError as e:
        error = str(e)
    return rows, time.perf_counter() - start, error


def summarise(sim: floe.Simulation, rows: list, wall: float, *, dim: int, height: float, spacing: float,
              order: int, cfl: float, time_scale: float, csv_path: str, png_path: str, error,
              **extra) -> dict:
    """The summary of a dam-break run: its settings, cost, front history and outputs."""
    hist = np.array(rows)
    return {
        "dim": dim,
        "H": height,
        **extra,
        "dx": spacing,
        "particles": sim.n_particles,
        "order": order,
        "cfl": cfl,
        "threads": sim.threads,
        "t_end": sim.time,
        "t_star_end": sim.time / time_scale,
        "steps": sim.step_count,
        "wall_s": wall,
        "particle_updates_per_s": sim.n_particles * sim.step_count / wall if wall > 0 else None,
        "final_front_over_H": float(hist[-1, 3]),
        **front_speed(hist[:, 1], hist[:, 3], TANK_LENGTH - 0.5 * spacing / height),
        "csv": csv_path,
        "png": png_path,
        "error": error,
    }


def print_summary(summary: dict) -> None:
    """Prints the summary, one item a line."""
    print("summary:")
    for k, v in summary.items():
        print(f"  {k}: {v:.4g}" if isinstance(v, float) else f"  {k}: {v}")


def argument_parser(description: str, default_resolution: int) -> argparse.ArgumentParser:
    """The command-line options shared by the dam-break scripts."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--out", default="results", help="output folder (default results/)")
    p.add_argument("--height", type=float, default=0.5, help="column height H [m] (default 0.5)")
    p.add_argument("--resolution", type=int, default=default_resolution,
                   help=f"particles over H (default {default_resolution})")
    p.add_argument("--dx", type=float, default=None, help="particle spacing [m] (overrides "
                   "--resolution)")
    p.add_argument("--order", type=int, choices=(1, 2), default=2, help="spatial order")
    p.add_argument("--cfl", type=float, default=0.5, help="CFL number (default 0.5)")
    p.add_argument("--until", type=float, default=6.0,
                   help="end time t·sqrt(g/H) (default 6)")
    p.add_argument("--threads", type=int, default=0, help="worker threads (0: one per core)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    return p


def finish(summary: dict, quiet: bool) -> int:
    """Prints a quiet run's summary; the exit status (1 when the run failed)."""
    if quiet:
        print_summary(summary)
    return 1 if summary["error"] else 0


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    args = argument_parser(__doc__.splitlines()[0], 25).parse_args(argv)
    summary = run(args.out, args.resolution, args.order, args.cfl, args.until, args.quiet,
                  height=args.height, dx=args.dx, threads=args.threads)
    return finish(summary, args.quiet)


if __name__ == "__main__":
    sys.exit(main())
