"""Shared helpers of the test suite (grouped by area: kernels and Riemann solvers are tested in
Rust; here conservation, hydrostatics, dam break, failures and the API)."""

import os

# Under pytest-xdist (`python -m pytest -n auto`, the README's command) every worker runs its
# own simulations: share the cores out instead of letting each worker's thread pools (rayon,
# OpenBLAS) take them all.
# Small test scenes gain little from a second thread, so two workers of one thread each run the
# suite faster than one worker of two. Set before numpy and floe start their pools; a value
# the caller set is kept.
if "PYTEST_XDIST_WORKER_COUNT" in os.environ:
    _share = max(1, (os.cpu_count() or 1) // int(os.environ["PYTEST_XDIST_WORKER_COUNT"]))
    for _var in ("RAYON_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(_var, str(_share))

import numpy as np  # noqa: E402
import pytest  # noqa: E402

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


def pytest_addoption(parser):
    parser.addoption("--heavy", action="store_true",
                     help="also run the `heavy` tests (3D runs of 10-20 min each on 2 cores)")


def pytest_collection_modifyitems(config, items):
    """Leaves out the `heavy` tests unless ``--heavy`` is given, and runs the `slow` tests first
    (otherwise in their usual order), so that with pytest-xdist handing out one test at a time
    (`--dist loadgroup`, the README's command) no worker is left with one long test at the end
    while the others idle."""
    if not config.getoption("--heavy"):
        heavy = [item for item in items if item.get_closest_marker("heavy") is not None]
        if heavy:
            config.hook.pytest_deselected(items=heavy)
            items[:] = [item for item in items if item.get_closest_marker("heavy") is None]
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
