"""Type stubs of millipede._core, the compiled core (re-exported by the package)."""

from typing import Any, Literal, Sequence

import numpy as np
import numpy.typing as npt

__version__: str

IntegratorName = Literal["implicit", "implicit_scalar", "explicit"]
BackendName = Literal["native", "bullet"]

class SimulationError(RuntimeError):
    """A step produced a non-finite or runaway state; the world keeps its last finite state."""

    time: float
    """Simulated time [s] of the last good state."""
    millipede: int
    """Index of the millipede that diverged."""
    node: int
    """Index of the first node found diverged, -1 if none in particular."""

class MillipedeParams:
    """Parameters of one millipede's body. Units SI; index 0 is the head."""

    segments: int
    """Number of sections (mass nodes) N, >= 2. Default 20."""
    segment_length: float
    """Rest length L of every link between neighbouring nodes [m], > 0. Default 0.01."""
    segment_mass: float
    """Mass m_i of every node [kg], > 0. Default 0.002."""
    spring_stiffness: float
    """Spring stiffness k_s of every link [N/m], >= 0. Default 40."""
    spring_damping: float
    """Damping k_d of every link, along the link [N s/m], >= 0. Default 0.1."""
    body_width: float
    """Body width [m], > 0; each node touches the ground as a sphere of radius body_width/2. Default 0.008."""

    def __init__(
        self,
        *,
        segments: int = 20,
        segment_length: float = 0.01,
        segment_mass: float = 0.002,
        spring_stiffness: float = 40.0,
        spring_damping: float = 0.1,
        body_width: float = 0.008,
    ) -> None: ...
    def validate(self) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def replace(self, **changes: Any) -> MillipedeParams: ...
    @staticmethod
    def fields() -> list[tuple[str, str]]: ...

class WorldParams:
    """Parameters of a world: time step, integrator, gravity and ground. Units SI, z up."""

    dt: float
    """Physics time step [s], > 0. Default 1e-3."""
    integrator: IntegratorName
    """Body integrator. Default 'implicit'."""
    backend: BackendName
    """Rigid-leg backend. Default 'native'."""
    gravity: float
    """Gravitational acceleration along -z [m/s^2], >= 0. Default 9.81."""
    seed: int
    """Seed of the world's random stream. Default 0."""
    ground: bool
    """Whether the ground plane z = ground_height exists. Default True."""
    ground_height: float
    """Height of the ground plane [m]. Default 0."""
    ground_stiffness: float
    """Penalty stiffness of a node's ground contact [N/m], > 0. Default 2000."""
    ground_damping: float
    """Damping of a node's ground contact along the normal [N s/m], >= 0. Default 1.0."""
    ground_friction: float
    """Coulomb friction coefficient mu between nodes and ground, >= 0. Default 0.8."""
    friction_slip_speed: float
    """Slip speed below which Coulomb friction is regularised to viscous [m/s], > 0; a force below mu N makes a node creep at v_slip F / (mu N). Default 1e-5."""
    max_speed: float
    """A node faster than this is taken as a diverging run [m/s], > 0. Default 1000."""

    def __init__(
        self,
        *,
        dt: float = 1e-3,
        integrator: IntegratorName = "implicit",
        backend: BackendName = "native",
        gravity: float = 9.81,
        seed: int = 0,
        ground: bool = True,
        ground_height: float = 0.0,
        ground_stiffness: float = 2000.0,
        ground_damping: float = 1.0,
        ground_friction: float = 0.8,
        friction_slip_speed: float = 1e-5,
        max_speed: float = 1000.0,
    ) -> None: ...
    def validate(self) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def replace(self, **changes: Any) -> WorldParams: ...
    @staticmethod
    def fields() -> list[tuple[str, str]]: ...

class Energy:
    """Mechanical energy of one millipede [J]."""

    @property
    def kinetic(self) -> float: ...
    @property
    def spring(self) -> float: ...
    @property
    def gravity(self) -> float: ...
    @property
    def ground(self) -> float: ...
    @property
    def total(self) -> float: ...

class Millipede:
    """A handle to one millipede of a World."""

    @property
    def index(self) -> int: ...
    @property
    def params(self) -> MillipedeParams: ...
    @property
    def segments(self) -> int: ...
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """Node positions [m], (N, 3), index 0 = head; read-only view."""
    @property
    def velocities(self) -> npt.NDArray[np.float64]:
        """Node velocities [m/s], (N, 3); read-only view."""
    @property
    def headings(self) -> npt.NDArray[np.float64]:
        """Section headings [rad], (N,); read-only view."""
    def set_positions(self, positions: npt.ArrayLike) -> None: ...
    def set_velocities(self, velocities: npt.ArrayLike) -> None: ...
    def set_pinned(self, node: int, pinned: bool = True) -> None: ...
    def is_pinned(self, node: int) -> bool: ...
    def energy(self) -> Energy: ...

class World:
    """The simulated world."""

    def __init__(self, params: WorldParams | None = None) -> None: ...
    @property
    def params(self) -> WorldParams: ...
    def add_millipede(
        self,
        params: MillipedeParams | None = None,
        position: Sequence[float] = (0.0, 0.0),
        heading: float = 0.0,
    ) -> Millipede: ...
    @property
    def millipedes(self) -> list[Millipede]: ...
    def step(self, n: int = 1) -> None:
        """Advances n physics steps (releases the GIL)."""
    @property
    def time(self) -> float: ...
    @property
    def step_count(self) -> int: ...
    def get_state(self) -> bytes: ...
    def set_state(self, state: bytes) -> None: ...
