"""Shared helpers of the test suite (grouped by area: kernels and Riemann solvers are tested in
Rust; here conservation, hydrostatics, dam break, failures and the API)."""

import numpy as np
import pytest

G = 9.81


def tank_scene(dim, depth, n_depth, width=None, headroom=1.3, **options):
    """A box tank of the given width (default: depth; one number, or one per horizontal axis)
    filled with still water of `depth`, resolved by `n_depth` particles over the depth.
    Returns (scene, tank upper corner)."""
    import floe

    width = depth if width is None else width
    widths = list(np.broadcast_to(np.asarray(width, dtype=float), (dim - 1,)))
    dx = depth / n_depth
    scene = floe.Scene(dim, dx, **options)
    upper = widths + [headroom * depth]
    scene.add_box_walls([0.0] * dim, upper)
    scene.fill_box([0.0] * dim, widths + [depth])
    return scene, np.array(upper)


def outside_box(positions, upper):
    """How far the worst particle lies outside the box [0, upper] (0 when all are inside)."""
    below = np.max(-positions)
    above = np.max(positions - upper)
    return max(0.0, below, above)


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
