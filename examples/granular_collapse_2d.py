"""Granular collapse in 2D (thesis §6.2.2, tables 6.3–6.4): 1024 soft discs released from a
2.5 m × 2.5 m column onto a floor, for friction angles 40°, 30° and 20°. Prints the floor force
against the bulk weight (28.4 kN per metre) and r∞, h∞ next to table 6.4, and writes the final
grain positions to CSV.

    python examples/granular_collapse_2d.py [--duration 6] [--out granular_2d]
"""

import argparse
import pathlib

import numpy as np

from floe import granular


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=6.0, help="simulated time [s]")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("granular_2d"), help="output folder")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"{'φ [°]':>6} {'Fz/W':>8} {'Fx/W':>9} {'r∞ [m]':>7} {'(thesis)':>8} {'h∞ [m]':>7} {'(thesis)':>8}"
          f" {'M grain-steps/s':>16}")
    for phi, (r_ref, h_ref) in granular.THESIS_TABLE_6_4.items():
        sim = granular.collapse_2d(phi).build()
        r = granular.run_collapse(sim, 0.03, duration=args.duration)
        print(f"{phi:6.0f} {-r.floor_force[1] / r.weight:8.5f} {r.floor_force[0] / r.weight:+9.1e} "
              f"{r.run_out:7.2f} {r_ref:8.2f} {r.height:7.2f} {h_ref:8.2f} "
              f"{r.grain_steps_per_second / 1e6:16.2f}")
        np.savetxt(args.out / f"grains_phi{phi:.0f}.csv", sim.positions[1:], delimiter=",", header="x,z",
                   comments="")
    print("Other results of table 6.4: Lube et al. (2004) 4.1 / 1.2, Lajeunesse et al. (2004) 4.8 / 0.93, "
          "Lube et al. (2005) 4.3 / 1.6, Staron & Hinch (2005) 7.5 / 1.0 (r∞ / h∞ in m).")
    print("floe's grains have no rolling resistance, so its piles spread further than the thesis's.")


if __name__ == "__main__":
    main()
