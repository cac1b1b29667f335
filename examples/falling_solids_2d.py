"""Falling solids of three densities (thesis §6.3.2): the case of :mod:`floe.falling` (a 0.1 m
square dropped into a 0.5 m deep, 0.5 m wide water column, periodic along x, free in x, z and
rotation), run for each density. Writes each time series (centre, angle, submerged fraction,
lowest corner) to CSV and prints the rest state, judged on the last 0.5 s: the 500 kg/m³
square should float half submerged at 45°, the 1000 kg/m³ one stay suspended, the 2000 kg/m³
one rest on the floor.

    python examples/falling_solids_2d.py --dx 0.01 --duration 3 --out out/
"""

import argparse
import csv
import math
import pathlib

from floe.falling import DENSITIES, SIZE, rest_state, run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.01, help="particle spacing [m]")
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    parser.add_argument("--densities", type=float, nargs="+", default=list(DENSITIES))
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for density in args.densities:
        r = run(density, args.dx, args.duration)
        path = args.out / f"falling_{density:g}_dx{args.dx:g}.csv"
        with path.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["time_s", "x_m", "z_m", "angle_deg", "submerged_fraction", "level_m",
                             "lowest_corner_m"])
            for row in zip(r["times"], *r["centres"].T, r["angles"], r["submerged"], r["levels"], r["lowest"],
                           strict=True):
                writer.writerow([row[0], row[1], row[2], math.degrees(row[3]), *row[4:]])
        rest = rest_state(r)
        archimedes = min(density / 1000.0, 1.0)
        rate = r["particles"] * r["steps"] / r["wall"] / 1e6
        print(f"{density:g} kg/m³: submerged {rest['submerged']:.3f} (Archimedes {archimedes:.3f}), "
              f"angle {rest['angle']:.1f}°, lowest corner {rest['lowest'] / SIZE:+.4f} of the size, "
              f"drift {rest['drift'] / SIZE:.4f} sizes/s; {r['particles']} particles, {r['steps']} steps "
              f"in {r['wall']:.0f} s ({rate:.2f} M particle-updates/s) -> {path}")


if __name__ == "__main__":
    main()
