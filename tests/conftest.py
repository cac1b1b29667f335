"""Shared helpers of the test suite (grouped by area: kernels and Riemann solvers are tested in
Rust; here conservation, hydrostatics, dam break, failures and the API)."""

import numpy as np
import pytest

G = 9.81


def tank_scene(dim, depth, n_depth, width=None, headroom=1.3, **options):
    """A box tank of the given width (default: depth) filled with still water of `depth`,
    resolved by `n_depth` particles over the depth. Returns (scene, tank upper corner)."""
    import floe

    width = depth if width is None else width
    dx = depth / n_depth
    scene = floe.Scene(dim, dx, **options)
    upper = [width] * (dim - 1) + [headroom * depth]
    scene.add_box_walls([0.0] * dim, upper)
    scene.fill_box([0.0] * dim, [width] * (dim - 1) + [depth])
    return scene, np.array(upper)


def outside_box(positions, upper):
    """How far the worst particle lies outside the box [0, upper] (0 when all are inside)."""
    below = np.max(-positions)
    above = np.max(positions - upper)
    return max(0.0, below, above)


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
