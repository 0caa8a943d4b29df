"""millipede: an artificial millipede for modelling and physics research.

A 3D spring-damper body (mass nodes joined by spring-dampers) on a ground with friction,
stepped by one of three integrators: ``"implicit"`` (default; backward Euler with the full
spring Jacobian, O(N) block-tridiagonal solve), ``"implicit_scalar"`` (the source paper's
scheme, O(N) Thomas solve) or ``"explicit"`` (symplectic Euler). Units are SI, z is up,
node 0 is the head.

    >>> import millipede as mp
    >>> w = mp.World(mp.WorldParams(dt=1e-3))
    >>> m = w.add_millipede(mp.MillipedeParams(segments=20), position=(0.0, 0.0, 0.05))
    >>> w.step(1000)              # one simulated second; releases the GIL
    >>> m.positions.shape         # a read-only zero-copy view, updated in place
    (20, 3)
"""

from millipede._core import (
    BrainControl,
    Box,
    Cylinder,
    Energy,
    Event,
    Food,
    Mesh,
    Millipede,
    MillipedeParams,
    Perception,
    Recorder,
    SimulationError,
    Sphere,
    World,
    WorldInUseError,
    WorldParams,
    __version__,
    signed_distance,
)
from millipede import _core, _pickle
from millipede.brain import BrainMode

_pickle.install(_core)

__all__ = [
    "BrainControl",
    "BrainMode",
    "Box",
    "Cylinder",
    "Energy",
    "Event",
    "Food",
    "Mesh",
    "Millipede",
    "MillipedeParams",
    "Perception",
    "Recorder",
    "SimulationError",
    "Sphere",
    "World",
    "WorldInUseError",
    "WorldParams",
    "__version__",
    "signed_distance",
]
