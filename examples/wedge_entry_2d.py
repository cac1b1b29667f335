"""2D wedge water entry (thesis §6.3.1; Zhao, Faltinsen & Aarsnes 1997): a wedge 0.5 m wide
with a 30° deadrise angle, released with its apex just above calm water at 6.15 m/s, falls into
a tank 4 m wide and 2 m deep (c0 = 80 m/s), moving vertically only, with the drop mass of the
experiment's rig (241 kg for its 1 m long wedge, so 241 kg per metre of span). Writes the
vertical hydraulic force per metre of span, step by step, to CSV and prints the impulse
balance: the impulse of the recorded force plus that of gravity equals the wedge's momentum
change (to round-off, since the recorded force is each step's Runge–Kutta weighted mean of the
stage loads that moved the wedge).

    python examples/wedge_entry_2d.py --dx 0.02 --out out/
"""

import argparse
import csv
import math
import pathlib
import time

import numpy as np

import floe

WIDTH, DEADRISE, SPEED, MASS = 0.5, math.radians(30.0), 6.15, 241.0
TANK, DEPTH, C0, DURATION = 4.0, 2.0, 80.0, 0.025


def wedge_scene(dx: float, threads: int = 0) -> tuple[floe.Scene, int]:
    """The tank, the water and the wedge (apex Δx/2 above the surface)."""
    height = 0.5 * WIDTH * math.tan(DEADRISE)
    scene = floe.Scene(2, dx, c0=C0, threads=threads)
    scene.add_box_walls([0.0, 0.0], [TANK, DEPTH + 1.0])
    scene.fill_box([0.0, 0.0], [TANK, DEPTH])
    apex = DEPTH + 0.5 * dx
    outline = [[-0.5 * WIDTH, height], [0.5 * WIDTH, height], [0.0, 0.0]]
    wedge = scene.add_convex(outline, [0.5 * TANK, apex], mass=MASS, velocity=[0.0, -SPEED],
                             locks=dict(translation=[True, False], rotation=[True]))
    return scene, wedge


def run(dx: float) -> dict:
    """Runs to 0.025 s; returns the force history and the impulse balance."""
    scene, wedge = wedge_scene(dx)
    sim = scene.build()
    v0 = sim.bodies["velocity"][wedge, 1]
    times, forces, impulse = [0.0], [0.0], 0.0
    start = time.perf_counter()
    while sim.time < DURATION * (1.0 - 1e-12):
        sim.steps(1, max_dt=DURATION - sim.time)
        force = sim.body_step_loads()[0][wedge, 1]
        impulse += force * sim.last_dt
        times.append(sim.time)
        forces.append(force)
    wall = time.perf_counter() - start
    gravity = -9.81 * MASS * sim.time
    change = MASS * (sim.bodies["velocity"][wedge, 1] - v0)
    return dict(times=np.array(times), forces=np.array(forces), impulse=impulse, gravity=gravity,
                change=change, particles=sim.n_particles, steps=sim.step_count, wall=wall)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.02, help="particle spacing [m]")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out"))
    args = parser.parse_args()
    r = run(args.dx)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"wedge_force_dx{args.dx:g}.csv"
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["time_s", "vertical_force_N_per_m"])
        writer.writerows(zip(r["times"], r["forces"], strict=True))
    balance = (r["impulse"] + r["gravity"] - r["change"]) / abs(r["change"])
    print(f"dx = {args.dx}: {r['particles']} particles, {r['steps']} steps in {r['wall']:.1f} s "
          f"({r['particles'] * r['steps'] / r['wall'] / 1e6:.2f} M particle-updates/s)")
    print(f"peak force {r['forces'].max():.0f} N/m at t = {r['times'][r['forces'].argmax()]:.4f} s; "
          f"impulse {r['impulse']:.2f} N·s/m, gravity {r['gravity']:.2f}, momentum change "
          f"{r['change']:.2f}: balance {balance:.1e}")
    print(f"force history: {path}")


if __name__ == "__main__":
    main()
