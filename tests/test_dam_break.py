"""Dam break in a closed tank (issue acceptance): a water column of height H and width H
collapses along a tank of length 4H and hits the far wall; run to t·sqrt(g/H) = 6.
Checks: total mass conserved to round-off (pair mass fluxes are antisymmetric and walls are
impermeable), no particle through a wall, no NaN, at both orders and for K in {0.3, 0.5}.
The surge front must have reached the far wall (Ritter's dry-bed front travels at 2 sqrt(gH);
Martin & Moyce 1952 measured about 1.5–2 sqrt(gH) in the first instants), which makes the test
fail if the fluid does not move."""

import numpy as np
import pytest
from conftest import G, outside_box

import floe


def dam_break(dim, order, cfl, n_height):
    height = 0.5
    dx = height / n_height
    tank = [4 * height] + ([height] if dim == 3 else []) + [1.5 * height]
    column = [height] + ([height] if dim == 3 else []) + [height]
    scene = floe.Scene(dim, dx, order=order, cfl=cfl)
    scene.add_box_walls([0.0] * dim, tank)
    scene.fill_box([0.0] * dim, column)
    sim = scene.build()
    m0 = sim.total_mass()
    worst = [0.0]

    def check(s):
        x = s.positions
        assert np.all(np.isfinite(x)) and np.all(np.isfinite(s.velocities))
        worst[0] = max(worst[0], outside_box(x, np.array(tank)))

    t_end = 6.0 * np.sqrt(height / G)
    sim.run(t_end, output_interval=t_end / 60, callback=check)
    return sim, m0, worst[0], height


@pytest.mark.parametrize("cfl", [0.3, 0.5])
@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("dim", [2, 3])
def test_dam_break(dim, order, cfl):
    sim, m0, outside, height = dam_break(dim, order, cfl, 20 if dim == 2 else 10)
    mass_err = abs(sim.total_mass() - m0) / m0
    print(f"{dim}D order {order} K {cfl}: mass {mass_err:.2e}, outside {outside:.2e}, "
          f"steps {sim.step_count}, density {sim.density.min():.1f}..{sim.density.max():.1f}")
    assert mass_err < 1e-12
    assert outside == 0.0
    # The flow went the whole way: water reached (and ran up) the far wall.
    assert sim.positions[:, 0].max() > 3.9 * height
