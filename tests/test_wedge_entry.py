"""Wedge water entry (thesis §6.3.1, issue 5): the case of :mod:`floe.wedge` at three
resolutions, and the command line of ``examples/wedge_entry_2d.py``. References: Newton's
second law for the wedge (the impulse of the recorded hydraulic force plus that of gravity is
its momentum change) and convergence of the force history under refinement."""

import importlib.util
import pathlib

import numpy as np
import pytest

from floe import wedge

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "wedge_entry_2d.py"


@pytest.mark.slow
def test_wedge_entry_force_balances_the_momentum_and_converges():
    """Δx = 0.04, 0.02, 0.01 m (5,000 to 80,000 particles) to 0.025 s: at every resolution the
    impulse of the recorded force plus gravity's equals the wedge's momentum change within
    0.5% (the issue's bound; it holds to round-off since the record is each step's weighted
    stage load), the wedge was slowed (the force is upwards and large), and the L2 difference
    of the force histories between Δx and Δx/2 is smaller than between 2Δx and Δx (measured
    1860 and 2837 N/m; peaks 28.4, 29.6, 28.6 kN/m)."""
    runs = {dx: wedge.run(dx) for dx in (0.04, 0.02, 0.01)}
    for dx, r in runs.items():
        balance = (r["impulse"] + r["gravity"] - r["change"]) / abs(r["change"])
        print(f"dx = {dx}: peak {r['forces'].max():.0f} N/m, balance {balance:.1e}")
        assert abs(balance) < 0.005
        assert r["change"] > 0.1 * wedge.MASS * wedge.SPEED
        assert r["forces"].max() > 10 * wedge.MASS * 9.81
    t = np.linspace(0.0, wedge.DURATION, 251)
    f = {dx: np.interp(t, r["times"], r["forces"]) for dx, r in runs.items()}
    coarse = np.sqrt(np.mean((f[0.04] - f[0.02]) ** 2))
    fine = np.sqrt(np.mean((f[0.02] - f[0.01]) ** 2))
    print(f"L2 differences: 2Δx–Δx {coarse:.0f} N/m, Δx–Δx/2 {fine:.0f} N/m")
    assert fine < coarse


def test_wedge_entry_example_writes_its_csv(tmp_path, monkeypatch):
    """The example's command line at a coarse Δx writes the force history as CSV."""
    spec = importlib.util.spec_from_file_location("wedge_entry_2d", EXAMPLE)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    monkeypatch.setattr("sys.argv", ["wedge_entry_2d.py", "--dx", "0.08", "--out", str(tmp_path)])
    example.main()
    rows = np.loadtxt(tmp_path / "wedge_force_dx0.08.csv", delimiter=",", skiprows=1)
    assert rows.shape[1] == 2 and rows[-1, 0] == pytest.approx(wedge.DURATION)
    assert rows[:, 1].max() > 0.0
