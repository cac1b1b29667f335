"""2D wedge water entry (thesis §6.3.1; Zhao, Faltinsen & Aarsnes 1997): the case of
:mod:`floe.wedge` (a 0.5 m, 30° wedge at 6.15 m/s with 241 kg per metre of span into a tank
4 m wide and 2 m deep, c0 = 80 m/s, vertical motion only). Writes the vertical hydraulic force
per metre of span, step by step, to CSV and prints the impulse balance: the impulse of the
recorded force plus that of gravity equals the wedge's momentum change.

    python examples/wedge_entry_2d.py --dx 0.02 --out out/
"""

import argparse
import csv
import pathlib

from floe.wedge import run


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
