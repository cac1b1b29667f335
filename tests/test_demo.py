"""The default demo (`floe demo`, a 2D dam break) writes its CSV and picture and reports a
moving front; run short here."""

import csv
import subprocess
import sys

import numpy as np


def test_demo_writes_front_csv_and_picture(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "floe", "demo", "--out", str(tmp_path), "--resolution", "10",
         "--until", "1.5", "--quiet"],
        capture_output=True, text=True, timeout=600, check=False,
    )
    assert out.returncode == 0, out.stderr + out.stdout
    assert "summary" in out.stdout
    with open(tmp_path / "dam_break_2d_front.csv") as f:
        rows = list(csv.DictReader(f))
    front = np.array([float(r["front_over_H"]) for r in rows])
    assert len(front) > 5 and front[0] < front[-1]
    png = (tmp_path / "dam_break_2d_final.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
