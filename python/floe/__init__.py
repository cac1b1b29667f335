"""floe: SPH-ALE simulation of freely moving solids in free-surface water.

Build a :class:`Scene` (particle spacing, walls, fluid fills, options), call
:meth:`Scene.build` to get a :class:`Simulation`, run it with :meth:`Simulation.run` and read
its state as numpy arrays. Rigid bodies and contacts without fluid (DEM) are built the same
way with :class:`BodyScene` and run as a :class:`BodySimulation`. Units are SI; 2D scenes live
in the x–z plane (gravity along the second axis), 3D scenes have z vertical.
"""

from floe._core import SimulationError, __version__
from floe.bodies import BodyScene, BodySimulation
from floe.scene import Scene
from floe.simulation import Simulation

__all__ = ["BodyScene", "BodySimulation", "Scene", "Simulation", "SimulationError", "__version__"]
