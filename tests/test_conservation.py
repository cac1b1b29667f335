"""Conservation laws of the SPH-ALE scheme (METHOD-NOTES §5): pair fluxes are antisymmetric, so
with no gravity and no walls total mass and momentum are conserved to round-off; with walls,
the momentum the fluid receives from the walls is exactly minus the force on the walls."""

import numpy as np
import pytest

import floe


def blob(dim, order, rng, threads=0):
    """A disc (2D) or ball (3D) of fluid with random velocities, no gravity, no walls."""
    dx = 0.05
    radius = 0.5 if dim == 2 else 0.25
    axis = np.arange(-radius + dx / 2, radius, dx)
    grid = np.stack(np.meshgrid(*[axis] * dim, indexing="ij"), axis=-1).reshape(-1, dim)
    points = grid[np.linalg.norm(grid, axis=1) < radius]
    velocities = rng.normal(0.0, 1.0, size=points.shape)
    scene = floe.Scene(dim, dx, c0=20.0, gravity=[0.0] * dim, order=order, threads=threads)
    scene.add_fluid(points, velocities=velocities)
    return scene.build()


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("dim", [2, 3])
def test_free_blob_conserves_mass_and_momentum(dim, order, rng):
    sim = blob(dim, order, rng)
    m0 = sim.total_mass()
    p0 = sim.total_momentum()
    scale = np.sum(sim.mass[:, None] * np.abs(sim.velocities))
    sim.steps(1000)
    assert sim.step_count == 1000
    mass_err = abs(sim.total_mass() - m0) / m0
    mom_err = np.max(np.abs(sim.total_momentum() - p0)) / scale
    print(f"{dim}D order {order}: mass {mass_err:.2e}, momentum {mom_err:.2e} (relative)")
    assert mass_err < 1e-12
    assert mom_err < 1e-12
    # Not a frozen state: the blob moved and exchanged mass between particles.
    assert np.ptp(sim.mass) > 0.0


@pytest.mark.parametrize("dim", [2, 3])
def test_wall_momentum_equals_minus_wall_force(dim):
    """Σ_a d(mu)_a/dt − Σ_a m_a g (pair terms cancel) equals −Σ walls F, to round-off."""
    from conftest import tank_scene

    scene, _ = tank_scene(dim, 0.4, 10 if dim == 2 else 6)
    sim = scene.build()
    sim.run(0.05)  # some motion, so that the wall Riemann problems are not at rest
    _, _, _, dmom = sim.derivatives()
    gravity = np.array([0.0] * (dim - 1) + [-9.81])
    from_walls = dmom.sum(axis=0) - sim.mass.sum() * gravity
    forces, _ = sim.wall_loads()
    total = forces.sum(axis=0)
    scale = np.abs(total).max()
    assert scale > 0
    assert np.max(np.abs(from_walls + total)) < 1e-10 * scale
