"""Granular collapse in 3D (thesis §6.2.3, table 6.5): 1000 soft spheres (R = 0.02 m) released
from a 0.6 m cubic column onto a floor, friction angle 40°. Prints the floor force against the
bulk weight, the largest overlap during the run, r∞ and h∞, and writes the final positions.

    python examples/granular_collapse_3d.py [--duration 3] [--out granular_3d]
"""

import argparse
import pathlib

import numpy as np

from floe import granular


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("granular_3d"), help="output folder")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    sim = granular.collapse_3d(40.0).build()
    r = granular.run_collapse(sim, 0.02, duration=args.duration)
    print(f"floor force / bulk weight {-r.floor_force[2] / r.weight:.5f} (weight {r.weight:.1f} N), "
          f"horizontal {np.linalg.norm(r.floor_force[:2]) / r.weight:.1e}")
    print(f"largest overlap {100 * r.peak_overlap:.2f}% of a diameter; "
          f"r∞ {r.run_out:.3f} m, h∞ {r.height:.3f} m; "
          f"{r.grain_steps_per_second / 1e6:.2f} M sphere-steps/s")
    np.savetxt(args.out / "spheres.csv", sim.positions[1:], delimiter=",", header="x,y,z", comments="")


if __name__ == "__main__":
    main()
