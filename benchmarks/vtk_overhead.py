"""Cost of VTK output: the README's 2D dam break (``floe demo``), reduced to run in well under
a minute, timed without outputs, stopping every ``--interval`` seconds with a no-op callback, and
writing a VTK frame (particles and walls, and the .pvd indexes) at every stop.

    python benchmarks/vtk_overhead.py                      # H/dx = 25, 0.4 s, a frame every 0.01 s
    python benchmarks/vtk_overhead.py --resolution 40 --compression zlib

Each run is repeated (``--repeat``, alternating) and the fastest kept, since other work on the
machine spreads the times. Prints the wall times, the overhead per frame against the plain run,
the time spent inside the writing callbacks (the writing itself) and the size of a frame.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import floe
from floe import output
from floe.demo import TANK_HEIGHT, TANK_LENGTH


def dam_break(resolution: int, height: float, threads: int) -> floe.Simulation:
    """The demo's dam break: a column H high and 2H wide in a tank 5.366 H by 3 H."""
    scene = floe.Scene(2, height / resolution, order=2, cfl=0.5, threads=threads)
    scene.add_box_walls([0.0, 0.0], [TANK_LENGTH * height, TANK_HEIGHT * height])
    scene.fill_box([0.0, 0.0], [2.0 * height, height])
    return scene.build()


def run_plain(args) -> dict:
    """A run without outputs."""
    sim = dam_break(args.resolution, args.height, args.threads)
    start = time.perf_counter()
    sim.run(args.until)
    return {"wall": time.perf_counter() - start, "steps": sim.step_count, "particles": sim.n_particles}


def run_stops(args) -> dict:
    """A run that stops at every output time and does nothing there."""
    sim = dam_break(args.resolution, args.height, args.threads)
    start = time.perf_counter()
    sim.run(args.until, output_interval=args.interval, callback=lambda s: None)
    return {"wall": time.perf_counter() - start, "steps": sim.step_count}


def run_vtk(args) -> dict:
    """A run writing VTK frames through :func:`floe.output.write_vtk_series`, timing the writes."""
    sim = dam_break(args.resolution, args.height, args.threads)
    writing = [0.0]
    with tempfile.TemporaryDirectory(dir=args.folder) as folder:
        series = output.VtkSeries(folder, compression=args.compression, walls=not args.no_walls)

        def frame(s) -> None:
            t0 = time.perf_counter()
            series.write(s)
            writing[0] += time.perf_counter() - t0

        start = time.perf_counter()
        frame(sim)
        sim.run(args.until, output_interval=args.interval, callback=frame)
        wall = time.perf_counter() - start
        size = sum(os.path.getsize(os.path.join(folder, f)) for f in os.listdir(folder))
    frames = len(series.frames)
    return {"wall": wall, "steps": sim.step_count, "frames": frames, "writing": writing[0],
            "bytes_per_frame": size / frames}


def fastest(results: list[dict]) -> dict:
    """The repetition with the smallest wall time."""
    return min(results, key=lambda r: r["wall"])


def main(argv=None) -> None:
    """Command-line entry point."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--resolution", type=int, default=25, help="particles over H (default 25)")
    p.add_argument("--height", type=float, default=0.5, help="column height H [m] (default 0.5)")
    p.add_argument("--until", type=float, default=0.4, help="simulated time [s] (default 0.4)")
    p.add_argument("--interval", type=float, default=0.01, help="output interval [s] (default 0.01)")
    p.add_argument("--compression", default=None, choices=["zlib", "lz4", "lzma"],
                   help="VTK compression (default none)")
    p.add_argument("--no-walls", action="store_true", help="leave the wall elements out of the frames")
    p.add_argument("--threads", type=int, default=0, help="worker threads (0: one per core)")
    p.add_argument("--folder", default=None, help="where the frames go (a temporary folder inside; "
                   "default the system's temporary folder)")
    p.add_argument("--repeat", type=int, default=3, help="repetitions of each run (default 3)")
    args = p.parse_args(argv)
    runs = {"plain": [], "stops": [], "vtk": []}
    for _ in range(max(1, args.repeat)):
        runs["plain"].append(run_plain(args))
        runs["stops"].append(run_stops(args))
        runs["vtk"].append(run_vtk(args))
    plain, stops, vtk = (fastest(runs[k]) for k in ("plain", "stops", "vtk"))
    n = vtk["frames"]
    print(f"2D dam break (floe demo scene), H/dx = {args.resolution}, {plain['particles']} particles, "
          f"t = 0 to {args.until} s, {n} VTK frames every {args.interval} s "
          f"({'particles' if args.no_walls else 'particles and walls'}, compression {args.compression}); "
          f"fastest of {max(1, args.repeat)}")
    print(f"  without outputs:          {plain['wall']:7.2f} s  ({plain['steps']} steps)")
    print(f"  stopping at every output: {stops['wall']:7.2f} s  ({stops['steps']} steps)")
    print(f"  with VTK output:          {vtk['wall']:7.2f} s  ({vtk['steps']} steps)")
    extra = vtk["wall"] - plain["wall"]
    print(f"  overhead against no outputs: {extra:.2f} s ({100 * extra / plain['wall']:.1f}%), "
          f"{1e3 * extra / n:.1f} ms per frame")
    print(f"  writing itself (inside the callbacks): {1e3 * vtk['writing'] / n:.1f} ms per frame, "
          f"{vtk['bytes_per_frame'] / 1024:.0f} KiB per frame")


if __name__ == "__main__":
    main()
