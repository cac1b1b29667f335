"""Argument checks shared by the scene and the simulation: each error names the bad value."""

from __future__ import annotations

import numbers

import numpy as np


def positive(name: str, value) -> float:
    """A positive finite float, or ValueError naming `name`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not (np.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be positive and finite, got {value!r}")
    return v


def choice(name: str, value, allowed) -> str:
    """One of `allowed`, or ValueError listing them."""
    if value not in allowed:
        raise ValueError(f"{name} must be one of {sorted(allowed)}, got {value!r}")
    return value


def point(name: str, value, dim: int) -> list[float]:
    """A point of `dim` finite coordinates."""
    arr = np.asarray(value, dtype=float)
    if arr.shape != (dim,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be {dim} finite numbers, got {value!r}")
    return [float(x) for x in arr]


def rows(name: str, value, dim: int, min_rows: int = 1) -> np.ndarray:
    """A C-contiguous float array of shape (n, dim), n >= min_rows, all finite."""
    arr = np.ascontiguousarray(value, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != dim or arr.shape[0] < min_rows:
        raise ValueError(
            f"{name} must have shape (n, {dim}) with n >= {min_rows}, got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr))[0][0])
        raise ValueError(f"{name} row {bad} is not finite: {arr[bad]}")
    return arr
