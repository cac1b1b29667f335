"""A running simulation: stepping with outputs and callbacks, and the state as numpy arrays."""

from __future__ import annotations

import math
import time

import numpy as np

from floe._checks import count, mesh_arguments, point, positive, real
from floe.checkpoint import CheckpointMixin


def run_with_outputs(sim, until: float, output_interval: float | None, callback,
                     progress: bool | None = False) -> None:
    """Advances ``sim`` (a :class:`Simulation` or :class:`floe.BodySimulation`) to ``until``,
    stopping at every multiple of ``output_interval`` to call ``callback(sim)`` (without an
    interval, once at the end). An output time within 1e-9 intervals of ``until`` is ``until``.
    ``progress=True`` shows a :class:`Progress` bar on stderr, moved at the output times."""
    until = real("until", until)
    if until < sim.time:
        raise ValueError(f"until = {until} lies before the current time {sim.time}")
    if progress not in (True, False, None):
        raise ValueError(f"progress must be True or False, got {progress!r}")
    interval = None if output_interval is None else positive("output_interval", output_interval)
    bar = Progress(sim, until) if progress else None
    try:
        for target in _output_times(sim.time, until, interval):
            sim._core.advance(target)
            if callback is not None:
                callback(sim)
            if bar is not None:
                bar.update()
    finally:
        if bar is not None:
            bar.close()


def _output_times(start: float, until: float, interval: float | None):
    """The times a run from ``start`` stops at: the multiples of ``interval`` after ``start``
    and then ``until`` (only ``until`` without an interval)."""
    if interval is None:
        yield until
        return
    k = math.floor(start / interval + 1e-9) + 1
    while k * interval < until - 1e-9 * interval:
        yield k * interval
        k += 1
    yield until


class Progress:
    """A tqdm bar on stderr for a run to ``until``: simulated time as the position (total
    ``until``), wall time, ETA and the work rate as a postfix (particle-updates/s for fluid,
    body-steps/s for bodies; from the simulation's ``_work()``). :meth:`update` redraws at most
    every ``every`` seconds of wall time, so it costs nothing next to the stepping."""

    def __init__(self, sim, until: float, every: float = 0.2):
        from tqdm import tqdm

        self.sim, self.every = sim, every
        self.start_work, self.label = sim._work()
        self.start = self.last = time.perf_counter()
        self.bar = tqdm(total=until, initial=sim.time, unit="s", desc="floe", leave=True,
                        bar_format="{desc} {percentage:3.0f}%|{bar}| t = {n:.4g}/{total:.4g} s "
                                   "[{elapsed}<{remaining}{postfix}]")

    def update(self, force: bool = False) -> None:
        """Moves the bar to the simulation's time and refreshes the rate (throttled unless
        ``force``)."""
        now = time.perf_counter()
        if not force and now - self.last < self.every:
            return
        self.last = now
        work, _ = self.sim._work()
        wall = now - self.start
        if wall > 0:
            rate = format_sizeof((work - self.start_work) / wall)
            self.bar.set_postfix_str(f"{rate} {self.label}", refresh=False)
        self.bar.update(self.sim.time - self.bar.n)

    def close(self) -> None:
        """Final update and close."""
        self.update(force=True)
        self.bar.close()


def format_sizeof(value: float) -> str:
    """A rate with an SI prefix, three significant digits (``1.23M``)."""
    from tqdm import tqdm

    return tqdm.format_sizeof(value)


class Simulation(CheckpointMixin):
    """Wraps the compiled simulation. Arrays are copies of the current (last good) state, in the
    solver's internal order; ``ids`` gives each particle's creation number."""

    def __init__(self, core):
        self._core = core
        self.dim = core.dim

    def run(self, until: float, output_interval: float | None = None, callback=None,
            progress: bool = False) -> None:
        """Advances to time ``until`` [s]. With ``output_interval``, stops at every multiple of
        it and calls ``callback(simulation)``. ``progress=True`` shows a progress bar on stderr
        (simulated time, wall time, ETA, particle-updates/s), moved at the output times. The GIL
        is released while stepping; Ctrl-C raises KeyboardInterrupt and a failed step raises
        :class:`floe.SimulationError`, both leaving the last good state readable."""
        run_with_outputs(self, until, output_interval, callback, progress)

    def _work(self) -> tuple[int, str]:
        """Particle updates so far (particles × steps) and their unit, for :class:`Progress`."""
        return self.n_particles * self.step_count, "particle-updates/s"

    def relax(self, duration: float = 0.5, tau: float = 0.02, free_bodies: bool = False) -> None:
        """Relaxed start (METHOD-NOTES §11): runs ``duration`` seconds with velocities damped as
        ``u ← u·exp(−Δt/tau)``, then sets the fluid at rest and the clock back. Use it once after
        building a scene whose water should start still: the analytic hydrostatic fill is not
        the scheme's discrete equilibrium next to walls and free surfaces. Bodies are held where
        they are, unless ``free_bodies``: then the free bodies move and are damped like the
        fluid (and left at rest), so that a floating body settles at the draft where the
        scheme's hydraulic force balances its weight before the run starts (a heave mode of a
        body of mass m on a water plane of width b has stiffness ρ g b: its overdamped approach
        takes about m / (ρ g b tau) seconds, so pick tau near √(m / (ρ g b)))."""
        tau = positive("tau", tau)
        duration = real("duration", duration, 0.0)
        if not isinstance(free_bodies, bool):
            raise ValueError(f"free_bodies must be True or False, got {free_bodies!r}")
        self._core.relax(duration, tau, free_bodies)

    def steps(self, n: int, max_dt: float | None = None) -> None:
        """Takes exactly ``n`` time steps, each at most ``max_dt`` [s] when given (to land on
        a time while reading every step's loads)."""
        if max_dt is None:
            self._core.steps(count("n", n))
        else:
            self._core.steps(count("n", n), positive("max_dt", max_dt))

    # --------------------------------------------------------------- state
    time = property(lambda self: self._core.time, doc="Simulated time [s].")
    step_count = property(lambda self: self._core.step_count, doc="Completed steps.")
    last_dt = property(lambda self: self._core.last_dt, doc="Last time step [s].")
    n_particles = property(lambda self: self._core.n_particles, doc="Number of fluid particles.")
    threads = property(lambda self: self._core.threads, doc="Worker threads.")
    c0 = property(lambda self: self._core.c0, doc="Speed of sound in use [m/s].")
    h = property(lambda self: self._core.h, doc="Smoothing length [m].")
    domain = property(lambda self: self._core.domain, doc="Domain bounds or None.")
    periodic = property(lambda self: self._core.periodic,
                        doc="Per axis, the periodic range (lo, hi), or None for an open axis.")
    positions = property(lambda self: self._core.positions, doc="(n, dim) positions [m].")
    velocities = property(lambda self: self._core.velocities, doc="(n, dim) velocities [m/s].")
    pressure = property(lambda self: self._core.pressure, doc="(n,) pressures [Pa].")
    density = property(lambda self: self._core.density, doc="(n,) densities [kg/m³].")
    mass = property(lambda self: self._core.mass, doc="(n,) masses [kg] (per m of span in 2D).")
    weights = property(lambda self: self._core.volume, doc="(n,) particle weights ω (volumes).")
    ids = property(lambda self: self._core.ids, doc="(n,) creation ids of the particles.")
    element_positions = property(lambda self: self._core.element_positions)
    element_normals = property(lambda self: self._core.element_normals)
    element_sizes = property(lambda self: self._core.element_sizes)
    element_walls = property(lambda self: self._core.element_walls)
    wall_names = property(lambda self: self._core.wall_names)
    rhs_evaluations = property(lambda self: self._core.rhs_evaluations)
    pair_evaluations = property(lambda self: self._core.pair_evaluations)
    bytes_per_particle = property(lambda self: self._core.bytes_per_particle)

    # --------------------------------------------------------------- bodies
    n_bodies = property(lambda self: self._core.n_bodies, doc="Number of bodies (contact walls included).")
    bodies_move = property(lambda self: self._core.bodies_move,
                           doc="Whether some body moves (free or on a prescribed motion).")

    @property
    def bodies(self) -> dict:
        """The bodies' state as a dict of arrays, one row per body in the order they were added:
        ``com``, ``origin``, ``velocity`` (n, dim) [m, m/s], ``rotation`` ((n,) angles [rad] in 2D,
        (n, 4) quaternions [w, x, y, z] in 3D), ``angular_velocity`` ((n,) or (n, 3) [rad/s]),
        ``mass`` [kg; kg/m in 2D], ``volume`` [m³; m² in 2D]."""
        return self._core.body_state()

    def body_loads(self) -> tuple[np.ndarray, np.ndarray]:
        """Hydraulic force (n, dim) [N; N/m in 2D] and torque about the centre of mass ((n,) in
        2D, (n, 3) in 3D) on every body in the current state (3.74, 4.9)."""
        return self._core.body_loads()

    def body_step_loads(self) -> tuple[np.ndarray, np.ndarray]:
        """Hydraulic force and torque on every moving-scene body averaged over the last step (the
        Runge–Kutta weighted mean of its stage loads: Δt times it is the momentum the fluid gave
        the body in that step); zeros before the first step or when no body moves (then
        :meth:`body_loads` gives the load of the current state)."""
        return self._core.body_step_loads()

    def body_contact_loads(self) -> tuple[np.ndarray, np.ndarray]:
        """Contact force and torque on every body over the last step."""
        return self._core.body_contact_loads()

    def body_elements(self, body: int) -> slice:
        """The slice of the element arrays (``element_positions``, ``element_pressures()``, …)
        that holds body ``body``'s elements (empty for a contact wall)."""
        ranges = self._core.body_element_ranges()
        if isinstance(body, bool) or not isinstance(body, int | np.integer) or not 0 <= body < len(ranges):
            raise ValueError(f"body = {body!r} is not a body index (the scene has {len(ranges)} bodies)")
        start, end = ranges[int(body)]
        return slice(start, end)

    def wet_bodies(self) -> list[int]:
        """The bodies in the water: those with boundary elements (contact walls, such as a floor
        half-space, have none)."""
        return [i for i, (start, end) in enumerate(self._core.body_element_ranges()) if end > start]

    def surface_mesh(self, body: int, resolution: int = 24, half_space_extent: float = 1.0):
        """Surface of body ``body`` in its current pose (for pictures and the VTK output), as
        :meth:`floe.BodySimulation.surface_mesh`: world-frame ``vertices`` (n, dim) [m] and
        ``faces`` (m, dim) vertex indices."""
        self.body_elements(body)  # checks the index
        return self._core.surface_mesh(int(body), *mesh_arguments(resolution, half_space_extent))

    def total_mass(self) -> float:
        """Σ m."""
        return self._core.total_mass()

    def total_momentum(self) -> np.ndarray:
        """Σ m u."""
        return np.asarray(self._core.total_momentum())

    def element_pressures(self) -> np.ndarray:
        """Pressure on every wall element (thesis eq. 3.73) [Pa]: the normal component of the
        load the fluid puts on it over its size. With the consistent walls an element's load
        also has a part along its face (the renormalisation's excess, charged to the elements in
        proportion to their kernel gradients), so Σ p s n over a body is not its hydraulic force
        (the 500 kg/m³ square of :mod:`floe.falling` placed half submerged, after 1 s: 48.8 N/m
        up and 6.8 N/m sideways from the pressures, 50.4 N/m up and 0.03 N/m sideways in
        full); take forces from
        :meth:`element_forces`, :meth:`wall_loads` and the body time series, which include
        that part, and local pressures from :meth:`element_readings`."""
        return self._core.element_pressures()

    def element_readings(self) -> tuple[np.ndarray, np.ndarray]:
        """(pressure, wetness), each (elements,), that the water reads at every wall element in
        the current state: the Shepard mean of the nearby particles' pressures brought
        hydrostatically to the element [Pa] (NaN where no particle is within reach), and how
        wet the element is (the particles' kernel sum over 0.35, capped at 1: about 1 under
        water, falling to 0 above the water line). Unlike :meth:`element_pressures`, a local
        reading, and the pressures whose torque a body feels with ``Scene(body_torque=
        "pressure")`` (the default): ``-λ · wetness · pressure · size · normal`` per element,
        with λ the scheme's bulk lattice moment (0.974 in 2D, 0.979 in 3D at h = 1.3 Δx)."""
        return self._core.element_readings()

    def element_forces(self) -> np.ndarray:
        """(elements, dim) force of the fluid on every wall element in the current state [N, or
        N/m in 2D]: summed over a wall's elements it is that wall's force in :meth:`wall_loads`,
        its normal component over the element's size is :meth:`element_pressures`."""
        return self._core.element_forces()

    def wall_loads(self, reference=None):
        """(forces, moments) of the fluid on every wall (3.74): forces (walls, dim); moments
        about ``reference`` (default the origin), (walls, 1) in 2D, (walls, 3) in 3D."""
        ref = [0.0] * self.dim if reference is None else point("reference", reference, self.dim)
        return self._core.wall_loads(ref)

    def near_wall_state(self) -> dict:
        """How the walls see every particle in the current state (a diagnostic): a dict of (n,)
        arrays ``fluid_fraction`` (γ, the part of the kernel support its walls leave),
        ``kernel_fraction`` (Σ_b ω_b W_ab over its value on the regular lattice, the particles'
        own estimate of γ) and ``renormalised_weight`` (1 where the pressure force is taken in
        renormalised form, 0 where in conservative form: a particle whose kernel fraction falls
        short of γ by more than 0.06 counts as next to a free surface). Away from walls γ = 1.
        The kernel fraction is NaN where the scheme does not compute it (first order with the
        conservative walls)."""
        return self._core.near_wall_state()

    def derivatives(self):
        """Right-hand side of the current state: (dx/dt, dω/dt, dm/dt, d(mu)/dt)."""
        return self._core.derivatives()
