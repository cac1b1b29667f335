"""Why a dropped body floats high (issue 5): the 500 kg/m³ square of :mod:`floe.falling`
released 5 cm above the water (``dropped``, the test case), with its lowest corner touching it
(``touching``), or placed half submerged at 45° with the water cut out round it (``placed``),
optionally with another density, wall treatment, near-wall shifting, hole filling or spacing.
Prints the submerged fraction over time (Archimedes: 0.5), the mean over the last 0.5 s, and at
the end the head ``p/(ρ0 g) + z`` of the particles within 1.25 Δx of the square above that of
the water at the same height away from it (|x − x_c| > 0.15 m), which is what holds a dropped
square up, and how the consistent walls see
the first row of particles below the square's centre (within Δx of it): its kernel fraction's
shortfall γ − Σ_b ω_b W_ab (lattice value about −0.05 to 0 at a wall, +0.09 to +0.2 under a free
surface) and the weight of its renormalised pressure force.

    python benchmarks/falling_entry.py dropped touching placed --dx 0.01 --duration 3 --threads 2
    python benchmarks/falling_entry.py dropped --wall-fill 0.15 --duration 6 --threads 1
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from floe import falling

#: Release (drop [m], tilt [rad]) of each case.
CASES = {
    "dropped": (falling.DROP, falling.TILT),
    "touching": (0.0, falling.TILT),
    "placed": (-0.5 * falling.SIZE * math.sqrt(2.0), math.radians(45.0)),
}


def distance_to_square(points: np.ndarray, centre, angle: float) -> np.ndarray:
    """Signed distance of `points` (n, 2) to the square at `centre` turned by `angle` (> 0 outside)."""
    c, s = math.cos(angle), math.sin(angle)
    r = points - np.asarray(centre)
    local = np.stack([c * r[:, 0] + s * r[:, 1], -s * r[:, 0] + c * r[:, 1]], axis=1)
    q = np.abs(local) - 0.5 * falling.SIZE
    return np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)


def head_excess(sim, square: int, dx: float) -> float:
    """Mean head excess [m] of the particles next to the square over the water away from it, in
    Δx-high bands below the square's centre."""
    x = sim.positions
    head = sim.pressure / (1000.0 * 9.81) + x[:, 1]
    centre = sim.bodies["com"][square]
    angle = float(sim.bodies["rotation"][square])
    near = distance_to_square(x, centre, angle) < 1.25 * dx
    away = np.abs(x[:, 0] - centre[0]) > 0.15
    excess = []
    for top in np.arange(centre[1], centre[1] - falling.SIZE, -dx):
        band = (x[:, 1] < top) & (x[:, 1] >= top - dx)
        if (band & near).any() and (band & away).any():
            excess.append(head[band & near].mean() - head[band & away].mean())
    return float(np.mean(excess)) if excess else math.nan


def first_row(sim, square: int, dx: float) -> tuple[float, float, int]:
    """Mean shortfall γ − kernel fraction and mean renormalised weight of the particles within
    Δx of the square and below its centre, and their number."""
    x = sim.positions
    centre = sim.bodies["com"][square]
    angle = float(sim.bodies["rotation"][square])
    row = (distance_to_square(x, centre, angle) < dx) & (x[:, 1] < centre[1])
    state = sim.near_wall_state()
    shortfall = state["fluid_fraction"] - state["kernel_fraction"]
    return float(shortfall[row].mean()), float(state["renormalised_weight"][row].mean()), int(row.sum())


def run_case(case: str, args) -> tuple[dict, dict]:
    """The time series of :func:`floe.falling.run` for `case`, and the head excess and first-row
    state at its end."""
    drop, tilt = CASES[case]
    shift = {} if args.wall_shift is None else {"wall_shift": args.wall_shift}
    if args.wall_fill is not None:
        shift["wall_fill"] = args.wall_fill
    found = {}

    def measure(sim, square):
        found["excess"] = head_excess(sim, square, args.dx)
        found["row"] = first_row(sim, square, args.dx)

    result = falling.run(args.density, dx=args.dx, duration=args.duration, threads=args.threads, drop=drop,
                         tilt=tilt, walls=args.walls, at_end=measure, **shift)
    return result, found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cases", nargs="+", choices=sorted(CASES))
    parser.add_argument("--dx", type=float, default=0.01)
    parser.add_argument("--duration", type=float, default=3.0)
    parser.add_argument("--walls", default="consistent", choices=("consistent", "fraction", "conservative"))
    parser.add_argument("--wall-shift", type=float, help="near-wall shifting α (0: off; default: Scene's)")
    parser.add_argument("--wall-fill", type=float, help="hole filling F (0: off; default: Scene's)")
    parser.add_argument("--density", type=float, default=500.0, help="the square's density [kg/m³]")
    parser.add_argument("--threads", type=int, default=0)
    args = parser.parse_args()
    for case in args.cases:
        result, found = run_case(case, args)
        shortfall, weight, count = found["row"]
        state = falling.rest_state(result)
        times, submerged = result["times"], result["submerged"]
        series = "  ".join(f"{t:.1f} s: {submerged[np.argmin(abs(times - t))]:.3f}"
                           for t in np.arange(0.5, args.duration + 1e-9, 0.5))
        speed = result["particles"] * result["steps"] / result["wall"]
        shift = "default" if args.wall_shift is None else f"{args.wall_shift:g}"
        fill = "default" if args.wall_fill is None else f"{args.wall_fill:g}"
        print(f"{case} {args.density:g} kg/m³ ({args.walls}, wall shift {shift}, fill {fill}, dx {args.dx}): "
              f"submerged {series}; lowest corner {1000 * state['lowest']:.1f} mm; "
              f"last 0.5 s {state['submerged']:.3f}, angle {state['angle']:.1f}°; "
              f"head next to it {1000 * found['excess']:+.1f} mm; first row ({count}): γ − kernel "
              f"fraction {shortfall:+.3f}, renormalised weight {weight:.2f}; "
              f"{result['particles']} particles, {result['steps']} steps, {speed:.3g} particle-updates/s")


if __name__ == "__main__":
    main()
