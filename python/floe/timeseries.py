"""Time-series plots with matplotlib (Agg, no display): curves against time with reference
curves dashed (:func:`time_series`), and the quantities a :class:`floe.output.Recorder` keeps
(:func:`history`: body positions, angles and forces, wall forces, probe pressures). Both are
also reachable as ``floe.plot.time_series`` and ``floe.plot.history``."""

from __future__ import annotations

import numpy as np

from floe import output
from floe._checks import image_path, image_size, positive


def _curve(name: str, t: np.ndarray, y) -> np.ndarray:
    values = np.asarray(y, dtype=float)
    if values.shape != t.shape:
        raise ValueError(f"series {name!r} has shape {values.shape}, times {t.shape}")
    return values


def _figure(size: tuple[int, int], dpi: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def time_series(times, series: dict, path=None, *, reference: dict | None = None, ylabel: str = "",
                xlabel: str = "t [s]", title: str | None = None, size=(800, 500), dpi: float = 100.0,
                logy: bool = False) -> np.ndarray:
    """Plots ``series`` ({label: values}, one value per time) against ``times`` with matplotlib
    (Agg, no display) and ``reference`` curves ({label: (t, y)}) dashed, in the colour of the
    series of the same label when there is one. Returns the picture as an (h, w, 3) uint8
    array of ``size`` = (width, height) pixels and writes it to ``path`` (PNG etc.) when
    given."""
    t = np.asarray(times, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"times must be a non-empty 1-D array, got shape {t.shape}")
    if not isinstance(series, dict) or not series:
        raise ValueError(f"series must be a non-empty dict of label: values, got {series!r}")
    if reference is not None and not isinstance(reference, dict):
        raise ValueError(f"reference must be a dict of label: (t, y), got {reference!r}")
    size, path = image_size("size", size), image_path(path)
    dpi = positive("dpi", dpi)
    fig = _figure(size, dpi)
    ax = fig.add_subplot()
    colours = {}
    for name, y in series.items():
        (line,) = ax.plot(t, _curve(name, t, y), label=str(name))
        colours[name] = line.get_color()
    for name, pair in (reference or {}).items():
        try:
            rt, ry = (np.asarray(v, dtype=float) for v in pair)
        except (TypeError, ValueError):
            raise ValueError(f"reference {name!r} must be a (t, y) pair, got {pair!r}") from None
        ax.plot(rt, _curve(name, rt, ry), "--", color=colours.get(name), label=f"{name} (reference)")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if logy:
        ax.set_yscale("log")
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.canvas.draw()
    image = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()
    if path:
        fig.savefig(path, dpi=dpi)
    return image


#: Axis labels of the quantities of :func:`history`.
QUANTITY_LABELS = {
    "wall_force": "wall force [N] (N/m in 2D)", "wall_moment": "wall moment [N·m] (N·m/m in 2D)",
    "probe_pressure": "pressure [Pa]", "position": "position [m]", "angle": "angle [rad]",
    "velocity": "velocity [m/s]", "angular_velocity": "angular velocity [rad/s]",
    "contact_force": "contact force [N] (N/m in 2D)",
    "hydraulic_force": "hydraulic force [N] (N/m in 2D)",
    "hydraulic_torque": "hydraulic torque [N·m] (N·m/m in 2D)",
}


def history(states, quantity: str, path=None, *, index=None, reference: dict | None = None,
            ylabel: str | None = None, **options) -> np.ndarray:
    """Plots ``quantity`` of recorded ``states`` (:class:`floe.output.Recorder`) over time:
    body ``"position"``, ``"angle"``, ``"velocity"``, ``"angular_velocity"``,
    ``"contact_force"`` (and in a fluid scene ``"hydraulic_force"``, ``"hydraulic_torque"``);
    fluid ``"wall_force"``, ``"wall_moment"``, ``"probe_pressure"``.
    ``index`` picks bodies, walls or probes (default all); ``reference`` curves are keyed by the
    labels of :func:`floe.output.series` (e.g. ``"body 1 z"``). ``options`` go to
    :func:`time_series`."""
    times, curves = output.series(states, quantity, index)
    label = QUANTITY_LABELS[quantity] if ylabel is None else ylabel
    return time_series(times, curves, path, reference=reference, ylabel=label, **options)
