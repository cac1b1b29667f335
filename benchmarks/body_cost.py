"""What a body costs in the fluid (issue 5): the wedge water entry of
``examples/wedge_entry_2d.py`` next to the same tank without the wedge, same particle count
(to within the wedge's cut-out) and steps. A body's cost should follow its elements, not the
number of fluid particles: the table gives particle-updates/s (particles × steps / wall second)
of both runs and the body elements' share of the elements the fluid sees.

    python benchmarks/body_cost.py --dx 0.02 --steps 100 --threads 2
"""

from __future__ import annotations

import argparse
import importlib.util
import pathlib
import time

import floe

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "wedge_entry_2d.py"


def wedge_module():
    spec = importlib.util.spec_from_file_location("wedge_entry_2d", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def timed(sim: floe.Simulation, steps: int) -> float:
    """Particle-updates per second over `steps` steps (after one warm-up step)."""
    sim.steps(1)
    start = time.perf_counter()
    sim.steps(steps)
    return sim.n_particles * steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.02)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--threads", type=int, default=0)
    args = parser.parse_args()
    w = wedge_module()
    scene, wedge = w.wedge_scene(args.dx, args.threads)
    with_body = scene.build()
    plain = floe.Scene(2, args.dx, c0=w.C0, threads=args.threads)
    plain.add_box_walls([0.0, 0.0], [w.TANK, w.DEPTH + 1.0])
    plain.fill_box([0.0, 0.0], [w.TANK, w.DEPTH])
    fluid_only = plain.build()
    body_elements = with_body.body_elements(wedge)
    n_body = body_elements.stop - body_elements.start
    rate_body = timed(with_body, args.steps)
    rate_plain = timed(fluid_only, args.steps)
    print(f"wedge entry, dx = {args.dx}, {args.steps} steps, {with_body.threads} threads")
    print("| run | particles | elements (body) | particle-updates/s |")
    print("|---|---|---|---|")
    print(f"| fluid only | {fluid_only.n_particles} | {len(fluid_only.element_sizes)} (0) | "
          f"{rate_plain / 1e6:.3f} M |")
    print(f"| with the free wedge | {with_body.n_particles} | {len(with_body.element_sizes)} ({n_body}) | "
          f"{rate_body / 1e6:.3f} M |")


if __name__ == "__main__":
    main()
