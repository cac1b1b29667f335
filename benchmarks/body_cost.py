"""What a body costs in the fluid (issue 5): the wedge water entry of :mod:`floe.wedge`, or
the falling square of :mod:`floe.falling` (2000 kg/m³, timed once it is in the water, after
0.3 s), next to the same tank or column without the body, same particle count (to within the
body's cut-out) and steps. A body's cost should follow its elements, not the number of fluid
particles: the table gives particle-updates/s (particles × steps / wall second) of both runs
and the body elements' share of the elements the fluid sees.

    python benchmarks/body_cost.py --case wedge --dx 0.02 --steps 100 --threads 2
    python benchmarks/body_cost.py --case falling --dx 0.01 --steps 200 --threads 2 [--body-torque loads]

``--body-torque`` (falling case) picks where the square's torque comes from (``Scene(body_torque=...)``):
the pressures read at its elements (default) or its element loads.
"""

from __future__ import annotations

import argparse
import time

import floe
from floe import falling, wedge


def timed(sim: floe.Simulation, steps: int) -> float:
    """Particle-updates per second over `steps` steps (after one warm-up step)."""
    sim.steps(1)
    start = time.perf_counter()
    sim.steps(steps)
    return sim.n_particles * steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", choices=["wedge", "falling"], default="wedge")
    parser.add_argument("--dx", type=float, default=0.02)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--threads", type=int, default=0)
    parser.add_argument("--body-torque", choices=["pressure", "loads"], default="pressure")
    args = parser.parse_args()
    if args.case == "wedge":
        scene, body = wedge.wedge_scene(args.dx, args.threads)
        with_body = scene.build()
        plain = floe.Scene(2, args.dx, c0=wedge.C0, threads=args.threads)
        plain.add_box_walls([0.0, 0.0], [wedge.TANK, wedge.DEPTH + 1.0])
        plain.fill_box([0.0, 0.0], [wedge.TANK, wedge.DEPTH])
        label = "the free wedge"
    else:
        scene, body = falling.falling_scene(2000.0, args.dx, args.threads, body_torque=args.body_torque)
        with_body = scene.build()
        with_body.run(0.3)
        plain = floe.Scene(2, args.dx, threads=args.threads, periodic={"x": (0.0, falling.WIDTH)})
        plain.add_polyline_wall([[0.0, 0.0], [falling.WIDTH, 0.0]], name="floor")
        plain.fill_box([0.0, 0.0], [falling.WIDTH, falling.DEPTH])
        label = "the sinking square"
    fluid_only = plain.build()
    body_elements = with_body.body_elements(body)
    n_body = body_elements.stop - body_elements.start
    rate_body = timed(with_body, args.steps)
    rate_plain = timed(fluid_only, args.steps)
    print(f"{args.case}, dx = {args.dx}, {args.steps} steps, {with_body.threads} threads")
    print("| run | particles | elements (body) | particle-updates/s |")
    print("|---|---|---|---|")
    print(f"| fluid only | {fluid_only.n_particles} | {len(fluid_only.element_sizes)} (0) | "
          f"{rate_plain / 1e6:.3f} M |")
    print(f"| with {label} | {with_body.n_particles} | {len(with_body.element_sizes)} ({n_body}) | "
          f"{rate_body / 1e6:.3f} M |")


if __name__ == "__main__":
    main()
