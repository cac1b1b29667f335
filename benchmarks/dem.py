"""DEM throughput: grain-steps and contacts per wall second for
- a dense 3D pile of 27³ = 19,683 soft spheres (R = 1 cm, touching on a cubic lattice, μ_f = tan 40°,
  tangential history on),
- the same 3D pile periodic in x and y over its width (an endless layer: the grains at its sides
  touch the images of those at the other side, found through the broad phase's periodic images),
- a dense 2D pile of 141² = 19,881 soft discs, likewise,
- 10³ = 1000 boxes with hard contacts (ε = 0.5, μ_f = 0.3) piling onto a floor (after 40× the
  settling steps, 0.85 s, so that most are in contact),
with 1 and 2 threads. Each scene first settles (`--settle` steps), then `--steps` steps are timed.

    python benchmarks/dem.py [--steps 200] [--settle 100] [--threads 1,2] [--json out.json]

The same scenes are in `cargo bench -p floe-step --bench dem` (Rust, no Python in the loop).
"""

import argparse
import json
import time

import numpy as np

import floe
from floe import granular


def sphere_pile(dim, threads, periodic=False):
    counts = (27, 27, 27) if dim == 3 else (141, 141)
    scene = granular.column_scene(dim, counts, 0.01, 0.02, 2500.0, 40.0, jitter=0.0, threads=threads,
                                  periodic=periodic)
    return scene.build()


def box_pile(threads):
    rng = np.random.default_rng(777)
    scene = floe.BodyScene(3, threads=threads)
    scene.add_material(restitution=0.5, friction=0.3, model="hard")
    scene.add_half_space([0, 0, 0], [0, 0, 1])
    half = np.array([0.05, 0.03, 0.02])
    lift = np.linalg.norm(half)
    for i in range(10):
        for j in range(10):
            for k in range(10):
                at = [(i - 4.5) * 0.13, (j - 4.5) * 0.13, lift + k * 0.13]
                scene.add_box(half, at, density=500.0, rotation=rng.uniform(-0.3, 0.3, 3))
    return scene.build()


def measure(name, make, threads, settle, steps):
    sim = make(threads)
    sim.step(settle)
    grains = sim.n_bodies - 1
    start = time.perf_counter()
    sim.step(steps)
    wall = time.perf_counter() - start
    contacts = len(sim.contacts["a"])
    row = {
        "case": name, "threads": threads, "grains": grains, "steps": steps, "wall_s": wall,
        "grain_steps_per_s": grains * steps / wall, "contacts": contacts,
        "contacts_per_s": contacts * steps / wall, "dt": sim.dt,
    }
    print(f"{name:28s} threads {threads}: {row['grain_steps_per_s'] / 1e6:6.3f} M grain-steps/s, "
          f"{row['contacts_per_s'] / 1e6:6.3f} M contacts/s ({contacts} contacts, dt {sim.dt:.2e} s)")
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--settle", type=int, default=100)
    parser.add_argument("--threads", default="1,2")
    parser.add_argument("--json", default=None)
    parser.add_argument("--cases", default="spheres,periodic,discs,boxes", help="comma-separated subset")
    args = parser.parse_args()
    cases = {
        "spheres": ("3d sphere pile 19683 (soft)", lambda t: sphere_pile(3, t), 1),
        "periodic": ("3d periodic layer 19683 (soft)", lambda t: sphere_pile(3, t, periodic=True), 1),
        "discs": ("2d disc pile 19881 (soft)", lambda t: sphere_pile(2, t), 1),
        "boxes": ("3d boxes 1000 (hard)", box_pile, 40),
    }
    chosen = args.cases.split(",")
    unknown = [c for c in chosen if c not in cases]
    if unknown:
        parser.error(f"unknown cases {unknown}; choose from {sorted(cases)}")
    rows = []
    for threads in [int(t) for t in args.threads.split(",")]:
        for key in chosen:
            name, make, settle_factor = cases[key]
            rows.append(measure(name, make, threads, settle_factor * args.settle, args.steps))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
