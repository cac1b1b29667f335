"""``floe run scene.toml --until T``: builds a scene file and runs it with outputs.

Outputs in ``--out`` (default ``results/``), named after the scene file's stem:

* ``<stem>_series.csv``: one row at the start and one every ``--interval`` seconds (default
  until/100) and at the end. Fluid scenes: ``time, steps, total_mass, kinetic_energy,
  max_speed``, the force of the water on every wall (``wall<i>_<name>_f<axis>``) and the
  centre of mass and velocity of every body in the water (``body<i>_<axis>``,
  ``body<i>_v<axis>``; contact walls are left out); body scenes: ``time, steps`` and the centre
  of mass and velocity of every body that is not a wall (``body<i>_<axis>``,
  ``body<i>_v<axis>``; half-spaces, meshes and polylines are left out).
* ``<stem>_final.npz``: the final state (also written when the run stops early); for a fluid
  scene with bodies also their state (``body_com``, ``body_velocity``, … as
  :attr:`floe.Simulation.bodies`).
* ``<stem>_checkpoint.npz``: a checkpoint of that state; ``--resume`` continues from one (the
  resumed run is the same, bit for bit, as one that never stopped).
* with ``--vtk``: a VTK time series (``<stem>.pvd`` and its frames) at the same times, written
  by ``floe.output`` (see :func:`vtk_output`).

A progress bar on stderr shows the simulated time unless ``--quiet``. Exit status 0 when the run
reached ``--until``, 1 when the simulation failed or was interrupted, 2 for bad input.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys

import numpy as np

import floe
from floe import scenefile
from floe._checks import count, positive

#: Kinds of bodies that are walls (left out of the body series).
WALL_KINDS = frozenset({"half_space", "mesh", "polyline"})


def argument_parser() -> argparse.ArgumentParser:
    """The options of ``floe run``."""
    p = argparse.ArgumentParser(prog="floe run", description="Builds a scene file and runs it with outputs.")
    p.add_argument("scene", help="scene file (TOML; see floe.scenefile)")
    p.add_argument("--until", type=float, required=True, help="end time [s]")
    p.add_argument("--out", default="results", help="output folder (default results/)")
    p.add_argument("--interval", type=float, default=None,
                   help="output interval [s] (default until/100)")
    p.add_argument("--threads", type=int, default=None,
                   help="worker threads, 0 for one per core (default: the scene file's)")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.add_argument("--resume", default=None, metavar="CHECKPOINT",
                   help="continue from a checkpoint of this scene (e.g. results/<stem>_checkpoint.npz)")
    p.add_argument("--vtk", action="store_true",
                   help="also write a VTK time series at the output times (needs floe.output)")
    return p


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point of ``floe run``; returns the exit status."""
    args = argument_parser().parse_args(argv)
    try:
        until = positive("--until", args.until)
        interval = until / 100 if args.interval is None else positive("--interval", args.interval)
        options = {} if args.threads is None else {"threads": count("--threads", args.threads)}
        scene = scenefile.load(args.scene, **options)
        sim = scene.build()
        if args.resume is not None:
            sim.load_checkpoint(args.resume)
            if sim.time >= until:
                raise ValueError(f"--until {until} is not after the checkpoint's time {sim.time}")
        stem = os.path.splitext(os.path.basename(args.scene))[0]
        resume_at = sim.time if args.resume is not None else None
        extra = vtk_output(args.out, stem, resume_at) if args.vtk else None
    except (ValueError, OSError) as e:
        print(f"floe run: error: {e}", file=sys.stderr)
        return 2
    if not args.quiet:
        print(describe(sim, args.scene), flush=True)
    try:
        paths, error = run(sim, until, interval, args.out, stem, progress=not args.quiet, extra=extra,
                           resume=args.resume is not None)
    except (ValueError, OSError) as e:
        print(f"floe run: error: {e}", file=sys.stderr)
        return 2
    if error is not None:
        print(f"floe run: stopped at t = {sim.time:.6g} s: {error}", file=sys.stderr)
    if not args.quiet:
        print(f"wrote {', '.join(paths)}", flush=True)
    return 0 if error is None else 1


def describe(sim, path: str) -> str:
    """One line on what runs: the scene file, its size and the threads."""
    if isinstance(sim, floe.Simulation):
        walls = len(sim.wall_names)
        size = f"{sim.n_particles} particles, {walls} wall{'' if walls == 1 else 's'}, c0 = {sim.c0:.4g} m/s"
    else:
        size = f"{sim.n_bodies} bodies"
    threads = getattr(sim, "threads", None)
    return f"{path}: {sim.dim}D, {size}" + ("" if threads is None else f", {threads} threads")


def run(sim, until: float, interval: float, out: str, stem: str, *, progress: bool = False,
        extra=None, resume: bool = False) -> tuple[list[str], str | None]:
    """Runs ``sim`` to ``until``, writing the series CSV (a row now and at every output time)
    and the final state into the folder ``out``; ``extra(sim)`` (if given) is called at every
    output time too. With ``resume`` (a run restarted from a checkpoint) the rows of an existing
    series CSV earlier than the current time are kept. Returns the paths written and the error
    that stopped the run early (None when it reached ``until``)."""
    os.makedirs(out, exist_ok=True)
    csv_path = os.path.join(out, f"{stem}_series.csv")
    npz_path = os.path.join(out, f"{stem}_final.npz")
    columns, row = series_columns(sim)
    earlier = earlier_rows(csv_path, columns, sim.time) if resume else []
    error = None
    with open(csv_path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(columns)
        writer.writerows(earlier)

        def output(s) -> None:
            writer.writerow(row(s))
            f.flush()
            if extra is not None:
                extra(s)

        output(sim)
        try:
            sim.run(until, output_interval=interval, callback=output, progress=progress)
        except floe.SimulationError as e:
            error = str(e)
        except KeyboardInterrupt:
            error = "interrupted"
    np.savez(npz_path, **final_state(sim))
    checkpoint_path = os.path.join(out, f"{stem}_checkpoint.npz")
    sim.save_checkpoint(checkpoint_path)
    return [csv_path, npz_path, checkpoint_path], error


# ---------------------------------------------------------------------------- outputs


def _axes(dim: int) -> str:
    """Axis letters: x, z in 2D; x, y, z in 3D."""
    return "xz" if dim == 2 else "xyz"


def series_columns(sim):
    """(column names, function of the simulation giving one row) of the series CSV."""
    if isinstance(sim, floe.Simulation):
        return _fluid_columns(sim)
    return _body_columns(sim)


def _fluid_columns(sim):
    """Fluid series: time, steps, total mass, kinetic energy, max speed, wall forces, and the
    centre of mass and velocity of every body in the water (contact walls left out)."""
    axes = _axes(sim.dim)
    columns = ["time", "steps", "total_mass", "kinetic_energy", "max_speed"]
    for i, name in enumerate(sim.wall_names):
        columns += [f"wall{i}_{name}_f{a}" for a in axes]
    wet = sim.wet_bodies()
    for i in wet:
        columns += [f"body{i}_{a}" for a in axes] + [f"body{i}_v{a}" for a in axes]

    def row(s) -> list:
        u, m = s.velocities, s.mass
        speed2 = np.sum(u * u, axis=1)
        forces, _ = s.wall_loads()
        max_speed = float(np.sqrt(speed2.max())) if speed2.size else 0.0
        bodies = s.bodies
        motion = np.concatenate([bodies["com"][wet], bodies["velocity"][wet]], axis=1).ravel()
        return [repr(s.time), s.step_count, repr(s.total_mass()),
                repr(float(0.5 * np.dot(m, speed2))), repr(max_speed),
                *(repr(float(x)) for x in np.ravel(forces)), *(repr(float(x)) for x in motion)]

    return columns, row


def _body_columns(sim):
    """Body series: time, steps, and the position and velocity of every body but the walls."""
    moving = [i for i, kind in enumerate(sim.kinds) if kind not in WALL_KINDS]
    axes = _axes(sim.dim)
    columns = ["time", "steps"]
    for i in moving:
        columns += [f"body{i}_{a}" for a in axes] + [f"body{i}_v{a}" for a in axes]

    def row(s) -> list:
        x, v = s.positions, s.velocities
        values = np.concatenate([x[moving], v[moving]], axis=1).ravel()
        return [repr(s.time), s.steps, *(repr(float(val)) for val in values)]

    return columns, row


def final_state(sim) -> dict[str, np.ndarray]:
    """The arrays of the final ``.npz``."""
    if isinstance(sim, floe.Simulation):
        forces, moments = sim.wall_loads()
        return dict(
            time=sim.time, steps=sim.step_count, positions=sim.positions,
            velocities=sim.velocities, pressure=sim.pressure, density=sim.density, mass=sim.mass,
            weights=sim.weights, ids=sim.ids, wall_names=np.array(sim.wall_names, dtype=str),
            wall_forces=forces, wall_moments=moments, element_pressures=sim.element_pressures(),
            **({f"body_{k}": np.asarray(v) for k, v in sim.bodies.items()} if sim.n_bodies else {}),
        )
    return dict(
        time=sim.time, steps=sim.steps, kinds=np.array(sim.kinds, dtype=str),
        positions=sim.positions, origins=sim.origins, velocities=sim.velocities,
        rotations=sim.rotations, angular_velocities=sim.angular_velocities, masses=sim.masses,
        contact_forces=sim.contact_forces, contact_torques=sim.contact_torques,
    )


def earlier_rows(path: str, columns: list[str], before: float) -> list[list[str]]:
    """The rows of the series CSV at ``path`` with a time before ``before`` (none when there is
    no such file); ValueError when its columns are not ``columns`` (another scene's series)."""
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        table = list(csv.reader(f))
    if not table or table[0] != columns:
        raise ValueError(f"{path!r} has other columns than this scene's series; move it away to resume")
    return [r for r in table[1:] if float(r[0]) < before - 1e-12 * max(1.0, abs(before))]


def vtk_output(folder: str, name: str, resume_at: float | None = None):
    """THE one place VTK output hooks in (``floe run --vtk``): a ``floe.output.VtkSeries`` of
    frames named ``name`` in ``folder``, imported only here and only when asked for; the run
    calls it with the simulation at the start and at every output time; ``resume_at`` continues
    the series already there (``--resume``). ValueError when floe.output (or its VtkSeries) is
    not available."""
    try:
        from floe.output import VtkSeries
    except ImportError as e:
        raise ValueError(f"--vtk needs floe.output.VtkSeries, which is not available ({e})") from None
    return VtkSeries(folder, name) if resume_at is None else VtkSeries(folder, name, resume_at=resume_at)
