"""Granular collapses of the thesis §6.2 (tables 6.3–6.5) with soft contacts.

Acceptance (issue: rigid bodies and contacts): once at rest the floor carries the bulk weight of
the grains within 1% and the horizontal floor force is under 1% of it; the run-out grows as the
friction angle falls; in 3D the largest overlap stays under 1% of a grain's diameter (a disc's
thickness) throughout: with the thesis's k_n that is physically out of reach, so those checks use
the k_n the impact rule gives (``granular.stiffness_for_overlap``) and the thesis runs check the
energy bound.
"At rest" is judged on the floor force averaged over the last second of a 6 s run (3 s in 3D):
without rolling resistance a pile never stops completely (METHOD-NOTES §10).
"""

import math

import pytest

from floe import granular

WEIGHT_2D = 1024 * 1000.0 * 9.81 * math.pi * 0.03**2  # thesis: 28.4 kN per metre


@pytest.fixture(scope="module")
def collapses_2d():
    results = {}
    for phi in (40.0, 30.0, 20.0):
        sim = granular.collapse_2d(phi).build()
        results[phi] = granular.run_collapse(sim, 0.03, duration=6.0)
        r = results[phi]
        ref = granular.THESIS_TABLE_6_4[phi]
        print(f"φ {phi}°: Fz/W {-r.floor_force[1] / r.weight:.5f}, Fx/W {r.floor_force[0] / r.weight:+.2e}, "
              f"r∞ {r.run_out:.2f} m (thesis {ref[0]}), h∞ {r.height:.2f} m (thesis {ref[1]}), "
              f"{r.grain_steps_per_second / 1e6:.2f} M grain-steps/s")
    return results


@pytest.mark.xdist_group("granular-2d")
def test_bulk_weight_of_the_2d_pile_is_28_4_kn(collapses_2d):
    assert WEIGHT_2D == pytest.approx(28.4e3, rel=2e-3)
    for r in collapses_2d.values():
        assert r.weight == pytest.approx(WEIGHT_2D, rel=1e-9)
        assert -r.floor_force[1] == pytest.approx(r.weight, rel=0.01)
        assert abs(r.floor_force[0]) < 0.01 * r.weight


@pytest.mark.xdist_group("granular-2d")
def test_2d_run_out_grows_as_the_friction_angle_falls(collapses_2d):
    assert collapses_2d[40.0].run_out < collapses_2d[30.0].run_out < collapses_2d[20.0].run_out


def test_3d_collapse_carries_its_weight_and_overlaps_stay_within_the_impact_bound():
    """Table 6.5 (k_n = 1e5 N/m, 0.0335 kg spheres). A grain falling the column height h0 = 0.6 m
    reaches v = √(2 g h0) = 3.4 m/s, and a spring–dashpot stops it within
    δ ≤ v √(m_eff/k_n) = 2.0 mm = 5% of its diameter: the issue's 1% bound is out of reach with the
    thesis's stiffness (it needs k_n ≈ 1e6 N/m, overlap ∝ 1/√k_n). Measured: about 3%."""
    sim = granular.collapse_3d(40.0).build()
    r = granular.run_collapse(sim, 0.02, duration=3.0)
    print(f"3D: Fz/W {-r.floor_force[2] / r.weight:.5f}, peak overlap {100 * r.peak_overlap:.3f}% of d, "
          f"r∞ {r.run_out:.3f} m, h∞ {r.height:.3f} m, {r.grain_steps_per_second / 1e6:.2f} M grain-steps/s")
    assert r.weight == pytest.approx(1000 * 0.0335 * 9.81, rel=0.01)  # table 6.5: 0.0335 kg each
    assert -r.floor_force[2] == pytest.approx(r.weight, rel=0.01)
    assert abs(r.floor_force[0]) < 0.01 * r.weight and abs(r.floor_force[1]) < 0.01 * r.weight
    bound = math.sqrt(2 * 9.81 * 0.6) * math.sqrt(0.0335 / 1e5) / 0.04
    assert r.peak_overlap < bound


def test_3d_collapse_overlap_stays_under_1_percent_with_k_n_from_the_impact_rule():
    """The issue's 1% bound, met with k_n chosen by the usual DEM rule for the worst impact of this
    column (free fall over h0): k_n = m v² / δ² = 2.5e6 N/m for δ = 1% of d (table 6.5's
    geometry, masses and ε; only k_n differs, Δt 5× smaller). At k_n = 1e5 the peak overlap is
    reached in the compaction of the loose lattice before 0.3 s and not exceeded afterwards
    (measured to 1.5 s), so 0.6 s covers it. Measured: 0.59% of d."""
    k_n = granular.stiffness_for_overlap(0.0335, math.sqrt(2 * 9.81 * 0.6), 0.01 * 0.04)
    assert k_n == pytest.approx(2.46e6, rel=0.01)
    sim = granular.collapse_3d(40.0, stiffness=k_n).build()
    sim.advance(0.6)
    print(f"3D, k_n {k_n:.3g} N/m: peak overlap {100 * sim.peak_overlap:.3f}% of d, Δt {sim.time_step:.3g} s")
    assert sim.peak_overlap < 0.01


def test_stiffness_rule_rejects_bad_values():
    assert granular.stiffness_for_overlap(2.0, 3.0, 0.1) == pytest.approx(1800.0)
    for bad in ({"mass": -1.0}, {"impact_speed": 0.0}, {"overlap": math.nan}):
        args = {"mass": 1.0, "impact_speed": 1.0, "overlap": 1e-3, **bad}
        with pytest.raises(ValueError, match=next(iter(bad))):
            granular.stiffness_for_overlap(**args)


def test_dilated_disc_pile_overlap_stays_under_1_percent_with_k_n_from_the_impact_rule():
    """As for the spheres: k_n = m v² / δ² with v = √(2 g · 1 m) (a disc falling the whole column)
    and δ = 1% of the 0.05 m thickness gives 1.6e8 N/m (Δt 40× smaller than at 1e5). At 1e5 the
    peak overlap is reached before 0.4 s (measured to 2 s). Measured: 0.37% of the thickness."""
    k_n = granular.stiffness_for_overlap(2.06, math.sqrt(2 * 9.81 * 1.0), 0.01 * 0.05)
    sim = granular.disc_pile(stiffness=k_n).build()
    sim.advance(0.6)
    print(f"disc pile, k_n {k_n:.3g} N/m: peak overlap {100 * sim.peak_overlap:.3f}% of the thickness")
    assert sim.peak_overlap < 0.01


def test_dilated_disc_pile_carries_its_weight():
    """Table 6.6: 54 dilated discs (2.06 kg, 0.05 m thick, k_n = 1e5 N/m, ε = 0.5, φ = 20°) fall
    into a 1 m box and form a pile; at rest (mean over 2.5–3.5 s) the floor carries their weight
    within 1%. Overlaps: a disc falling the column height h0 = 1 m reaches √(2 g h0) = 4.4 m/s and
    a spring–dashpot of k_n = 1e5 N/m stops it within v √(m/k_n) = 20 mm, 40% of its thickness
    (8% of its diameter): with the thesis's stiffness the issue's 1% bound is out of reach, so the
    test checks the energy bound and prints the measured peak."""
    sim = granular.disc_pile().build()
    sim.advance(2.5)
    impulse0, t0 = sim.contact_impulses[0].copy(), sim.time
    sim.advance(3.5)
    force = (sim.contact_impulses[0] - impulse0) / (sim.time - t0)
    weight = 54 * 2.06 * 9.81
    print(f"disc pile: Fz/W {-force[2] / weight:.5f}, peak overlap {100 * sim.peak_overlap:.1f}% of the "
          f"thickness, kinetic energy {sim.kinetic_energies.sum():.2e} J")
    assert sim.masses[5:].sum() == pytest.approx(54 * 2.06, rel=1e-9)
    assert -force[2] == pytest.approx(weight, rel=0.01)
    # (No horizontal check: the walls and the tilted discs make the pile asymmetric, and floor
    # friction balances what the walls take.)
    assert sim.peak_overlap < math.sqrt(2 * 9.81 * 1.0) * math.sqrt(2.06 / 1e5) / 0.05
    # Nothing left the box or sank through the floor.
    z = sim.positions[5:, 2]
    assert z.min() > 0.0 and (abs(sim.positions[5:, :2]) < 0.5).all()
