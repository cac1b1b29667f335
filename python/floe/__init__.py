"""floe: SPH-ALE simulation of freely moving solids in free-surface water.

Build a :class:`Scene` (particle spacing, walls, fluid fills, options), call
:meth:`Scene.build` to get a :class:`Simulation`, run it with :meth:`Simulation.run` and read
its state as numpy arrays. Rigid bodies and contacts without fluid (DEM) are built the same
way with :class:`BodyScene` and run as a :class:`BodySimulation`. Units are SI; 2D scenes live
in the x–z plane (gravity along the second axis), 3D scenes have z vertical.

Outputs: :mod:`floe.output` (VTK series for ParaView), :mod:`floe.plot` (off-screen pictures and
time series), :mod:`floe.scenefile` (TOML scene files), :mod:`floe.checkpoint` (restart); the
command line is ``floe run`` / ``floe demo``.
"""

from floe._core import SimulationError, __version__
from floe.bodies import BodyScene, BodySimulation
from floe.scene import Scene
from floe.simulation import Simulation

__all__ = ["BodyScene", "BodySimulation", "Scene", "Simulation", "SimulationError", "__version__",
           "checkpoint", "falling", "granular", "output", "plot", "scenefile", "wedge"]

#: Submodules loaded on first use (pyvista and matplotlib take a second to import).
_LAZY = {"checkpoint", "falling", "granular", "output", "plot", "scenefile", "wedge"}


def __getattr__(name: str):
    """``floe.plot``, ``floe.output``, … without importing them up front (PEP 562)."""
    if name in _LAZY:
        import importlib

        return importlib.import_module(f"floe.{name}")
    raise AttributeError(f"module 'floe' has no attribute {name!r}")
