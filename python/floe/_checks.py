"""Argument checks shared by the scene and the simulation: each error names the bad value."""

from __future__ import annotations

import numbers
import os

import numpy as np


def positive(name: str, value) -> float:
    """A positive finite float, or ValueError naming `name`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not (np.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be positive and finite, got {value!r}")
    return v


def real(name: str, value, low: float = -np.inf, high: float = np.inf) -> float:
    """A finite float in [low, high], or ValueError naming `name`."""
    is_real = isinstance(value, numbers.Real) and not isinstance(value, bool)
    v = float(value) if is_real else np.nan
    if not np.isfinite(v):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if not low <= v <= high:
        if high == np.inf:
            need = f"be >= {low:g}"
        elif low == -np.inf:
            need = f"be <= {high:g}"
        else:
            need = f"lie in [{low:g}, {high:g}]"
        raise ValueError(f"{name} must {need}, got {value!r}")
    return v


def count(name: str, value) -> int:
    """A non-negative integer (Python or numpy, not bool), or ValueError naming `name`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise ValueError(f"{name} must be a non-negative integer, got {value!r}")
    return int(value)


def _floats(name: str, value, requirement: str) -> np.ndarray:
    """`value` as a C-contiguous float array; ValueError "`name` `requirement`" when it is not
    numeric or ragged."""
    try:
        return np.ascontiguousarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} {requirement}, got {value!r}") from None


def choice(name: str, value, allowed) -> str:
    """One of `allowed`, or ValueError listing them."""
    if value not in allowed:
        raise ValueError(f"{name} must be one of {sorted(allowed)}, got {value!r}")
    return value


def point(name: str, value, dim: int) -> list[float]:
    """A point of `dim` finite coordinates."""
    arr = _floats(name, value, f"must be {dim} finite numbers")
    if arr.shape != (dim,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be {dim} finite numbers, got {value!r}")
    return [float(x) for x in arr]


def rows(name: str, value, dim: int, min_rows: int = 1) -> np.ndarray:
    """A C-contiguous float array of shape (n, dim), n >= min_rows, all finite."""
    arr = _floats(name, value, f"must have shape (n, {dim})")
    if arr.ndim != 2 or arr.shape[1] != dim or arr.shape[0] < min_rows:
        raise ValueError(
            f"{name} must have shape (n, {dim}) with n >= {min_rows}, got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr))[0][0])
        raise ValueError(f"{name} row {bad} is not finite: {arr[bad]}")
    return arr


#: File name endings of the pictures floe writes.
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")


def image_size(name: str, value) -> tuple[int, int]:
    """(width, height) in pixels, each an integer in 16..8192, or ValueError naming `name`."""
    try:
        w, h = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (width, height) in pixels, got {value!r}") from None
    for v in (w, h):
        if isinstance(v, bool) or not isinstance(v, numbers.Integral) or not 16 <= v <= 8192:
            raise ValueError(f"{name} must be two integers in 16..8192, got {value!r}")
    return int(w), int(h)


def image_path(path, suffixes=IMAGE_SUFFIXES) -> str | None:
    """``path`` checked: a file name with one of ``suffixes`` in an existing folder."""
    if path is None:
        return None
    try:
        path = os.fspath(path)
    except TypeError:
        raise ValueError(f"path must be a file path, got {path!r}") from None
    if os.path.isdir(path):
        raise ValueError(f"path {path!r} is a directory, not an image file")
    if not path.lower().endswith(suffixes):
        raise ValueError(f"path {path!r} must end with one of {list(suffixes)}")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"path {path!r}: folder {folder!r} does not exist")
    return path


def axis_names(dim: int) -> tuple[str, ...]:
    """The axis names of a scene: x, z in 2D (the x–z plane), x, y, z in 3D."""
    return ("x", "z") if dim == 2 else ("x", "y", "z")


def periodic_axes(value, dim: int) -> list:
    """Per axis, None or a (lo, hi) range with hi > lo, from a mapping of axis (name such as
    ``"x"``, or index) to range, or ValueError naming the bad entry."""
    if not isinstance(value, dict):
        raise ValueError(f"periodic must map axes to (lo, hi) ranges, such as {{'x': (0.0, 1.0)}}, "
                         f"got {value!r}")
    names = axis_names(dim)
    out = [None] * dim
    for key, span in value.items():
        if isinstance(key, str) and key in names:
            axis = names.index(key)
        elif isinstance(key, numbers.Integral) and not isinstance(key, bool) and 0 <= key < dim:
            axis = int(key)
        else:
            raise ValueError(f"periodic: unknown axis {key!r} (axes are {', '.join(names)} or 0..{dim - 1})")
        lo, hi = point(f"periodic range of axis {names[axis]}", span, 2)
        if not hi > lo:
            raise ValueError(f"periodic range of axis {names[axis]} must have hi > lo, got {span!r}")
        out[axis] = (lo, hi)
    return out


def mesh_arguments(resolution, half_space_extent) -> tuple[int, float]:
    """The checked ``(resolution, half_space_extent)`` of a ``surface_mesh`` call."""
    if count("resolution", resolution) < 3:
        raise ValueError(f"resolution must be at least 3, got {resolution!r}")
    return int(resolution), positive("half_space_extent", half_space_extent)
