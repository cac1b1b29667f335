"""Type stubs of the compiled module (use the wrappers in floe.scene, floe.simulation and
floe.bodies)."""

import numpy as np
import numpy.typing as npt

__version__: str

class SimulationError(RuntimeError): ...

class _Scene:
    def __init__(self, dx: float) -> None: ...
    def configure(
        self,
        *,
        h_factor: float,
        kernel: str,
        c0: float | None,
        rho0: float,
        gamma: float,
        order: int,
        limiter: str,
        gradient: str,
        riemann: str,
        cfl: float,
        gravity: list[float],
        threads: int,
        domain: tuple[list[float], list[float]] | None,
        wall_reconstruction: float = 0.5,
        wall_contact: float = 0.02,
        walls: str = "consistent",
        gamma_floor: float = 0.6,
    ) -> None: ...
    def add_box_walls(self, lower: list[float], upper: list[float], open_top: bool) -> int: ...
    def add_wall_elements(
        self,
        name: str,
        positions: npt.NDArray[np.float64],
        normals: npt.NDArray[np.float64],
        sizes: npt.NDArray[np.float64],
        two_sided: bool = False,
    ) -> int: ...
    def fill_box(self, lower: list[float], upper: list[float], transport_law: str) -> int: ...
    def add_fluid(
        self,
        points: npt.NDArray[np.float64],
        transport_law: str,
        velocities: npt.NDArray[np.float64] | None = None,
    ) -> int: ...
    def particle_count(self) -> int: ...
    def set_bodies(
        self,
        materials: list[tuple[float, float, float, str, float]],
        pairs: list[tuple[int, int, float, float, float, str, float]],
        bodies: list[dict[str, object]],
        settings: dict[str, object],
    ) -> None: ...

class _Simulation:
    dim: int
    time: float
    step_count: int
    last_dt: float
    threads: int
    n_particles: int
    c0: float
    h: float
    rhs_evaluations: int
    pair_evaluations: int
    bytes_per_particle: float
    domain: tuple[list[float], list[float]] | None
    positions: npt.NDArray[np.float64]
    velocities: npt.NDArray[np.float64]
    density: npt.NDArray[np.float64]
    pressure: npt.NDArray[np.float64]
    mass: npt.NDArray[np.float64]
    volume: npt.NDArray[np.float64]
    ids: npt.NDArray[np.uint32]
    element_positions: npt.NDArray[np.float64]
    element_normals: npt.NDArray[np.float64]
    element_sizes: npt.NDArray[np.float64]
    element_walls: npt.NDArray[np.uint32]
    wall_names: list[str]
    n_bodies: int
    bodies_move: bool
    def body_state(self) -> dict[str, npt.NDArray[np.float64]]: ...
    def body_loads(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def body_step_loads(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def body_contact_loads(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def body_element_ranges(self) -> list[tuple[int, int]]: ...
    def surface_mesh(
        self, index: int, resolution: int, half_space_extent: float
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]: ...
    def total_mass(self) -> float: ...
    def total_momentum(self) -> list[float]: ...
    def advance(self, t_end: float) -> None: ...
    def steps(self, n: int, max_dt: float = ...) -> None: ...
    def relax(self, duration: float, tau: float, free_bodies: bool = False) -> None: ...
    def element_pressures(self) -> npt.NDArray[np.float64]: ...
    def element_forces(self) -> npt.NDArray[np.float64]: ...
    def checkpoint(self) -> dict[str, object]: ...
    def restore(self, state: dict[str, object]) -> None: ...
    def wall_loads(
        self, reference: list[float]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def near_wall_state(self) -> dict[str, npt.NDArray[np.float64]]: ...
    def derivatives(
        self,
    ) -> tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
    ]: ...

class Scene2D(_Scene):
    def build(self) -> Simulation2D: ...

class Scene3D(_Scene):
    def build(self) -> Simulation3D: ...

class Simulation2D(_Simulation): ...
class Simulation3D(_Simulation): ...

def polyline_elements(
    points: npt.NDArray[np.float64], closed: bool, spacing: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def mesh_elements(
    vertices: npt.NDArray[np.float64], triangles: npt.NDArray[np.int64], spacing: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def mesh_signed_volume(
    vertices: npt.NDArray[np.float64], triangles: npt.NDArray[np.int64]
) -> float: ...

class _BodySimulation:
    """Rigid bodies and contacts without fluid (use floe.BodySimulation)."""

    def __init__(
        self,
        gravity: list[float],
        materials: list[tuple[float, float, float, str, float]],
        pairs: list[tuple[int, int, float, float, float, str, float]],
        bodies: list[dict[str, object]],
        settings: dict[str, float | int | None],
        dt: float | None,
        threads: int,
    ) -> None: ...
    dim: int
    n_bodies: int
    time: float
    steps: int
    last_dt: float
    time_step: float
    positions: npt.NDArray[np.float64]
    origins: npt.NDArray[np.float64]
    velocities: npt.NDArray[np.float64]
    rotations: npt.NDArray[np.float64]
    angular_velocities: npt.NDArray[np.float64]
    masses: npt.NDArray[np.float64]
    volumes: npt.NDArray[np.float64]
    kinetic_energies: npt.NDArray[np.float64]
    contact_forces: npt.NDArray[np.float64]
    contact_torques: npt.NDArray[np.float64]
    contact_impulses: npt.NDArray[np.float64]
    peak_overlap: float
    def surface_mesh(
        self, index: int, resolution: int, half_space_extent: float
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]: ...
    def checkpoint(self) -> dict[str, object]: ...
    def restore(self, state: dict[str, object]) -> None: ...
    def contacts(
        self,
    ) -> tuple[
        npt.NDArray[np.uint32],
        npt.NDArray[np.uint32],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
    ]: ...
    def deepest_overlap(self) -> tuple[int, int, float] | None: ...
    def advance(self, t_end: float) -> None: ...
    def step(self, n: int) -> None: ...

class BodySimulation2D(_BodySimulation): ...
class BodySimulation3D(_BodySimulation): ...
