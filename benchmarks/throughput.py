"""Throughput of floe on the dam break: particle updates, pair evaluations and memory.

Measures, for a 2D dam break of about 40k particles and a 3D one of about 100k (a water column
of height H = 1 m and width 2H against the left wall of a closed tank 5.366 H long and 2H high;
in 3D the column spans the tank's depth H), for every combination of thread count and spatial
order:

* particle updates per second: particles × steps / wall-clock seconds of the timed steps;
* pair evaluations per second: the growth of ``Simulation.pair_evaluations`` over the timed
  steps (every pair counted from both of its particles, in each of the three right-hand-side
  evaluations of an RK3 step) / wall-clock seconds;
* bytes per particle (``Simulation.bytes_per_particle``: state, stage copies, derivatives,
  primitives, gradients and neighbour lists).

A few warm-up steps are taken before timing (thread pool start, first neighbour lists,
reordering of the particles along the grid). Prints a markdown table; ``--json`` also writes
the rows with the machine's description.

    python benchmarks/throughput.py                 # full sizes, 1 and 2 threads, orders 1, 2
    python benchmarks/throughput.py --quick         # small sizes, a few steps (smoke test)
    python benchmarks/throughput.py --threads 2 --orders 2 --steps 20 --json out.json
    python benchmarks/throughput.py --cases 2d,3d,tank2d,tank3d --walls consistent,fraction,conservative \
        --orders 2 --threads 2
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import floe

#: Height of the water column [m].
H = 1.0
#: Tank length over the column height (Colagrossi & Landrini 2003).
TANK_LENGTH = 5.366

#: Spacing of each case: full size (2D: 286 × 143 ≈ 40.9k, 3D: 74 × 37 × 37 ≈ 101.3k
#: particles) and --quick size (2D: 100 × 50 = 5k, 3D: 24 × 12 × 12 ≈ 3.5k particles).
SPACING = {
    "2d": {"full": 0.007, "quick": 0.02},
    "3d": {"full": 1.0 / 37.0, "quick": 1.0 / 12.0},
    # Hydrostatic tanks (the sizes): 1 m of water at H/50 in 2D, a 0.5 m cube at H/20.
    "tank2d": {"full": 0.02, "quick": 0.05},
    "tank3d": {"full": 0.025, "quick": 0.05},
}


def dam_break(case: str, dx: float, order: int, threads: int, walls: str = "consistent") -> floe.Simulation:
    """The scene of ``case`` ("2d"/"3d" dam break, "tank2d"/"tank3d" still water) at spacing
    ``dx``, built."""
    dim = 3 if case.endswith("3d") else 2
    scene = floe.Scene(dim, dx, order=order, threads=threads, walls=walls)
    if case.startswith("tank"):
        depth = 1.0 if dim == 2 else 0.5
        scene.add_box_walls([0.0] * dim, [depth] * (dim - 1) + [1.3 * depth])
        scene.fill_box([0.0] * dim, [depth] * dim)
    elif dim == 2:
        scene.add_box_walls([0.0, 0.0], [TANK_LENGTH * H, 2.0 * H])
        scene.fill_box([0.0, 0.0], [2.0 * H, H])
    else:
        scene.add_box_walls([0.0, 0.0, 0.0], [TANK_LENGTH * H, H, 2.0 * H])
        scene.fill_box([0.0, 0.0, 0.0], [2.0 * H, H, H])
    return scene.build()


def measure(case: str, dx: float, order: int, threads: int, steps: int, warmup: int,
            walls: str = "consistent") -> dict:
    """Builds the case, takes ``warmup`` steps, then times ``steps`` steps."""
    sim = dam_break(case, dx, order, threads, walls)
    sim.steps(warmup)
    pairs0, rhs0 = sim.pair_evaluations, sim.rhs_evaluations
    start = time.perf_counter()
    sim.steps(steps)
    wall = time.perf_counter() - start
    pairs = sim.pair_evaluations - pairs0
    rhs = sim.rhs_evaluations - rhs0
    n = sim.n_particles
    return {
        "case": case,
        "walls": walls,
        "dim": sim.dim,
        "dx": dx,
        "particles": n,
        "order": order,
        "threads": sim.threads,
        "steps": steps,
        "warmup_steps": warmup,
        "wall_s": wall,
        "s_per_step": wall / steps,
        "particle_updates_per_s": n * steps / wall,
        "pair_evaluations_per_s": pairs / wall,
        "pairs_per_particle_per_rhs": pairs / (n * rhs) if rhs else float("nan"),
        "bytes_per_particle": sim.bytes_per_particle,
        "simulated_time_s": sim.time,
    }


def markdown(rows: list[dict]) -> str:
    """The rows as a markdown table."""
    head = (
        "| case | walls | particles | order | threads | steps | s/step | particle updates/s "
        "| pair evaluations/s | pairs/particle/RHS | bytes/particle |"
    )
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        lines.append(
            f"| {r['case']} | {r['walls']} | {r['particles']} | {r['order']} | {r['threads']} | {r['steps']} "
            f"| {r['s_per_step']:.4f} | {r['particle_updates_per_s']:.3e} "
            f"| {r['pair_evaluations_per_s']:.3e} | {r['pairs_per_particle_per_rhs']:.1f} "
            f"| {r['bytes_per_particle']:.0f} |"
        )
    return "\n".join(lines)


def int_list(text: str) -> list[int]:
    """A comma-separated list of integers, e.g. ``1,2``."""
    try:
        return [int(v) for v in text.split(",") if v.strip()]
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"expected integers separated by commas: {text!r}") from e


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true",
                   help="small scenes (≈5k 2D, ≈3.5k 3D particles) and few steps")
    p.add_argument("--threads", type=int_list, default=[1, 2],
                   help="thread counts, comma-separated (default 1,2)")
    p.add_argument("--orders", type=int_list, default=[1, 2],
                   help="spatial orders, comma-separated (default 1,2)")
    p.add_argument("--cases", default="2d,3d",
                   help="cases among 2d, 3d (dam breaks), tank2d, tank3d, comma-separated (default 2d,3d)")
    p.add_argument("--walls", default="consistent",
                   help="wall treatments, comma-separated: consistent, conservative (default consistent)")
    p.add_argument("--steps", type=int, default=None,
                   help="timed steps per run (default 10, --quick 3)")
    p.add_argument("--warmup", type=int, default=None,
                   help="untimed steps before timing (default 3, --quick 2)")
    p.add_argument("--json", metavar="PATH", help="also write the results as JSON to PATH")
    args = p.parse_args(argv)

    size = "quick" if args.quick else "full"
    steps = args.steps if args.steps is not None else (3 if args.quick else 10)
    warmup = args.warmup if args.warmup is not None else (2 if args.quick else 3)
    cases = [c.strip().lower() for c in args.cases.split(",") if c.strip()]
    for c in cases:
        if c not in SPACING:
            p.error(f"unknown case {c!r}; choose from {sorted(SPACING)}")
    if steps < 1 or warmup < 0:
        p.error("--steps must be at least 1 and --warmup non-negative")
    if any(o not in (1, 2) for o in args.orders):
        p.error("--orders must be 1 and/or 2")
    if any(t < 1 for t in args.threads):
        p.error("--threads must be positive")

    walls = [w.strip() for w in args.walls.split(",") if w.strip()]
    if any(w not in ("consistent", "fraction", "conservative") for w in walls):
        p.error("--walls must be among consistent, fraction, conservative")
    rows = []
    for case in cases:
        for wall in walls:
            for order in args.orders:
                for threads in args.threads:
                    row = measure(case, SPACING[case][size], order, threads, steps, warmup, wall)
                    rows.append(row)
                    print(f"{case} {wall} order {order} threads {threads}: {row['particles']} particles, "
                          f"{row['s_per_step']:.4f} s/step", file=sys.stderr, flush=True)
    print(markdown(rows))
    if args.json:
        info = {
            "floe_version": floe.__version__,
            "python": platform.python_version(),
            "platform": platform.platform(),
            "processor": platform.processor(),
            "cpu_count": os.cpu_count(),
            "size": size,
            "rows": rows,
        }
        with open(args.json, "w") as f:
            json.dump(info, f, indent=2)
        print(f"wrote {args.json}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
