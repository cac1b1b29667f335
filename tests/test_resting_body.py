"""A body resting on the floor of a tank under water (issue 5): it stays at rest, and the
floor carries its weight minus its buoyancy.

Reference: Archimedes. Under water the body feels the hydrostatic pressure on all of its
surface, the part pressed against the floor included (a film of water at the pressure around
it: the floor is not sealed), so its hydraulic force is ρ0 g V upwards and the contact force
at rest is (ρ_b − ρ0) g V. The particles cannot enter the gap near the contact (a dry wedge
√(2RΔx) wide on each side for a disc of radius R); the film closure of ``floe-step``'s
``film`` module then reads the body by the particles' pressures, the gap's elements taking
that of the water the gap opens into. Without it the disc below felt 0.1% of its buoyancy."""

import numpy as np
import pytest
from conftest import G

import floe

pytestmark = pytest.mark.slow

RHO, RHO_BODY = 1000.0, 2000.0
WIDTH, DEPTH = 1.0, 0.5
#: Spacing: the disc's radius is 8 Δx, the box 16 × 8 Δx.
DX = DEPTH / 40
#: Relaxation of the fluid around the body (held) before the 2 s judged.
RELAX, DURATION = 0.5, 2.0


def resting(shape):
    """Relaxes and runs the tank with `shape` on its floor; returns the time series (t, com,
    hydraulic force, contact force) and the body's volume and size."""
    scene = floe.Scene(2, DX)
    scene.add_box_walls([0.0, 0.0], [WIDTH, 1.3 * DEPTH])
    scene.fill_box([0.0, 0.0], [WIDTH, DEPTH])
    if shape == "disc":
        # Soft contacts are for balls; rolling friction keeps a disc from rolling away under
        # the fluid's small sideways pushes (a free disc on a flat floor is neutral to roll).
        material = scene.add_material(restitution=0.3, friction=0.5, stiffness=1e6, model="soft",
                                      rolling_friction=0.5)
        radius = 0.1
        volume, size = np.pi * radius**2, 2 * radius
        scene.add_half_space([0.0, 0.0], [0.0, 1.0], material=material)
        body = scene.add_ball(radius, [0.5 * WIDTH, radius], density=RHO_BODY, material=material)
    else:
        material = scene.add_material(restitution=0.3, friction=0.5)
        half = np.array([0.1, 0.05])
        volume, size = 4 * half[0] * half[1], 2 * half[0]
        scene.add_half_space([0.0, 0.0], [0.0, 1.0], material=material)
        body = scene.add_box(half, [0.5 * WIDTH, half[1]], density=RHO_BODY, material=material)
    sim = scene.build()
    sim.relax(RELAX)
    start = sim.time
    rows = []

    def record(s):
        force, _ = s.body_loads()
        contact, _ = s.body_contact_loads()
        rows.append(np.r_[s.time, s.bodies["com"][body], force[body], contact[body]])

    sim.run(start + DURATION, output_interval=0.01, callback=record)
    return np.array(rows), volume, size


@pytest.mark.parametrize("shape", ["disc", "box"])
def test_body_on_the_floor_stays_and_the_floor_carries_weight_minus_buoyancy(shape):
    """2D at Δx = H/40 (disc with soft contact, box with hard contact), 2 s after a 0.5 s
    relaxation: the centre moves less than 1% of the size, and the contact force averaged over
    the 2 s equals (ρ_b − ρ0) g V within 2% (the issue's bound). Measured 2026-12-22: disc
    0.9987 (hydraulic 1.0024 ρ0 g V, drift 0.3 mm), box 0.9905 (hydraulic 1.0102, drift
    0.09 mm); at H/80 (0.5 s) the hydraulic force reads 0.982 (disc) and 1.008 (box). Before
    the closure read the whole body by the particles' pressures (film.rs) the contact force
    read 1.054 (H/40) and 0.85 (H/80) for the disc, 0.996 and 0.94 for the box."""
    rows, volume, size = resting(shape)
    drift = np.linalg.norm(rows[:, 1:3] - rows[0, 1:3], axis=1).max()
    expected = (RHO_BODY - RHO) * G * volume
    contact = rows[:, 6].mean()
    print(f"\n{shape}: contact/(W−B) = {contact / expected:.4f}, hydraulic/B = "
          f"{rows[:, 4].mean() / (RHO * G * volume):.4f}, drift {drift:.2e} m "
          f"(x {rows[-1, 1] - rows[0, 1]:+.2e}, y {rows[-1, 2] - rows[0, 2]:+.2e})")
    assert drift < 0.01 * size, drift
    assert abs(contact / expected - 1.0) < 0.02
