"""Hydrostatic tank (issue acceptance, METHOD-NOTES §5 and §11): still water in a closed tank
must carry its weight, keep its pressure profile and stay (nearly) at rest.

References: the bottom pressure of a column of depth H is ρ0 g H (within the 0.2% the Tait
compression adds), the net vertical force on the tank equals the weight of the water
(Newton), the fluid starts at rest and should stay so."""

import numpy as np
import pytest
from conftest import G, outside_box, tank_scene


def run_tank(dim, depth, n_depth, duration, relax=0.0, **options):
    scene, upper = tank_scene(dim, depth, n_depth, **options)
    sim = scene.build()
    if relax:
        sim.relax(relax)
    dx = depth / n_depth
    x = sim.positions
    bottom = np.isin(sim.ids, sim.ids[x[:, -1] < dx])
    bottom_ids = sim.ids[bottom]
    bottom_mass0 = sim.mass[bottom].sum()
    records = []

    def record(s):
        speed = np.linalg.norm(s.velocities, axis=1).max() / np.sqrt(G * depth)
        forces, _ = s.wall_loads()
        weight = s.total_mass() * G
        pressures = s.element_pressures()
        ep, en = s.element_positions, s.element_normals
        away = np.all((ep[:, :-1] > 0.1 * depth) & (ep[:, :-1] < 0.9 * depth), axis=1)
        floor = (en[:, -1] > 0.9) & away
        bottom_mass = s.mass[np.isin(s.ids, bottom_ids)].sum() / bottom_mass0
        records.append((s.time, speed, -forces[0, -1] / weight,
                        pressures[floor].mean() / (1000.0 * G * depth), bottom_mass,
                        outside_box(s.positions, upper)))

    sim.run(duration, output_interval=0.02, callback=record)
    r = np.array(records)
    last = r[:, 0] > duration - 1.0 - 1e-9
    summary = dict(max_speed=r[:, 1].max(), force=r[last, 2].mean(), bottom_pressure=r[last, 3].mean(),
                   bottom_mass=r[-1, 4], outside=r[:, 5].max(), late_speed=r[last, 1].max())
    print(f"{dim}D tank H/{n_depth}, {options or 'defaults'}: " +
          ", ".join(f"{k} {v:.4g}" for k, v in summary.items()))
    return summary


def check_issue_criteria(s):
    """Issue 2 acceptance: averaged over the last second, bottom pressure within 2% of ρgH away
    from the corners and vertical force within 1% of the weight; bottom row mass within 1%;
    largest speed under 3% of sqrt(gH); no particle leaves the tank."""
    assert abs(s["bottom_pressure"] - 1.0) < 0.02
    assert abs(s["force"] - 1.0) < 0.01
    assert abs(s["bottom_mass"] - 1.0) < 0.01
    assert s["max_speed"] < 0.03
    assert s["outside"] == 0.0


def test_hydrostatic_tank_2d():
    """1 m × 1 m of water, 50 particles over the depth, second order, 2 s."""
    check_issue_criteria(run_tank(2, 1.0, 50, 2.0))


@pytest.mark.slow
def test_hydrostatic_tank_3d():
    """A 0.5 m cube of water, 20 particles over the depth, second order, 1 s (8,000 particles,
    about 5 min on two cores, hence `slow`)."""
    check_issue_criteria(run_tank(3, 0.5, 20, 1.0))


@pytest.mark.slow
def test_conservative_walls_are_kept_as_an_option():
    """The scheme of METHOD-NOTES §5–6 as written carries the weight too, but its water moves
    (measured: 6.5% of sqrt(gH) at H/20); only the loads are asserted here."""
    s = run_tank(2, 1.0, 20, 2.0, walls="conservative")
    assert abs(s["force"] - 1.0) < 0.01
    assert abs(s["bottom_pressure"] - 1.0) < 0.02
    assert s["outside"] == 0.0
