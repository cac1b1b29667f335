"""Checkpoint and restart: a run's full evolving state saved to an ``.npz`` file, so that a
simulation of the same scene continues from it bit for bit as if it had never stopped.

A fluid checkpoint holds the particles (in their current order), the clock, the moving parts
of the walls and the positions the neighbour lists were last built at (the lists are rebuilt
from those, so the resumed run takes exactly the same arithmetic); with moving bodies also their
states, their contacts' state (as in a body checkpoint) and the positions of the particles and
of the body elements the particle–element lists were last built at, and the last step's hydraulic
loads. A body (DEM) checkpoint holds every body's state, the soft pairs with their tangential
springs, the poses the soft pair list was built at, the last step's hard impulses (the warm
start of the next solve) and its contact loads. Neither holds the scene: build the scene
again (in code or from its scene file), then restore.
"""

from __future__ import annotations

import os

import numpy as np


def save_checkpoint(sim, path: str | os.PathLike) -> None:
    """Writes the state of ``sim`` (a :class:`floe.Simulation` or :class:`floe.BodySimulation`)
    to ``path`` (``.npz``)."""
    state = sim._core.checkpoint()
    np.savez(path, **{k: np.asarray(v) for k, v in state.items()})


def read_checkpoint(path: str | os.PathLike) -> dict:
    """The entries of a checkpoint file as arrays and plain numbers."""
    with np.load(path, allow_pickle=False) as f:
        return {k: (f[k].item() if f[k].ndim == 0 else f[k]) for k in f.files}


def load_checkpoint(sim, path: str | os.PathLike) -> None:
    """Continues ``sim`` (built from the same scene as the saved run) from the checkpoint at
    ``path``. A checkpoint of another kind, dimension or layout, or one that does not fit the
    scene's walls, raises ValueError naming the entry; ``sim`` is then unchanged."""
    sim._core.restore(read_checkpoint(path))


class CheckpointMixin:
    """``save_checkpoint`` / ``load_checkpoint`` methods for both simulation kinds."""

    def save_checkpoint(self, path: str | os.PathLike) -> None:
        """Writes the full evolving state to ``path`` (``.npz``); a simulation built from the
        same scene continues from it bit for bit with :meth:`load_checkpoint`."""
        save_checkpoint(self, path)

    def load_checkpoint(self, path: str | os.PathLike) -> None:
        """Continues from a checkpoint written by :meth:`save_checkpoint` of a simulation of the
        same scene; a checkpoint that does not fit raises ValueError and changes nothing."""
        load_checkpoint(self, path)
