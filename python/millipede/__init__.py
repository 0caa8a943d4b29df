"""millipede: an artificial millipede for modelling and physics research.

A 3D spring-damper body (mass nodes joined by spring-dampers) on a ground with friction,
stepped by one of four integrators: ``"implicit"`` (default; backward Euler with the full
spring Jacobian, O(N) block solve; with ``WorldParams.implicit_bending`` the bending's too),
``"bdf2"`` (second-order BDF, spring and bending Jacobians, the same O(N) solve),
``"implicit_scalar"`` (the source paper's scheme, O(N) Thomas solve) or ``"explicit"``
(symplectic Euler). Units are SI, z is up,
node 0 is the head.

    >>> import millipede as mp
    >>> w = mp.World(mp.WorldParams(dt=1e-3))
    >>> m = w.add_millipede(mp.MillipedeParams(segments=20), position=(0.0, 0.0, 0.05))
    >>> w.run(1.0)                # one simulated second (1000 steps); releases the GIL
    >>> m.positions.shape         # a read-only zero-copy view, updated in place
    (20, 3)

Scenario files (``mp.load_scenario``, ``mp.save_scenario``, :mod:`millipede.spec`),
rollouts of many worlds with controls or a batched policy (``mp.rollout``,
:mod:`millipede.rollout`), recordings (``Recorder.save``, ``mp.Recording.load``, :mod:`millipede.recording`; a file
that cannot be read is a ``mp.FileFormatError``, a ValueError naming the file), figures
and videos (:mod:`millipede.plots`) and the command line ``millipede run | view | info``.
"""

from millipede._core import (
    BatchError,
    BrainControl,
    Box,
    Cylinder,
    Energy,
    Event,
    Food,
    Memory,
    Mesh,
    Millipede,
    MillipedeParams,
    Perception,
    Profile,
    Recorder,
    SimulationError,
    Sphere,
    World,
    WorldInUseError,
    WorldParams,
    __version__,
    backends,
    signed_distance,
    signed_distances,
    step_all,
)
from millipede import _core, _pickle
from millipede._checks import FileFormatError
from millipede.brain import BrainMode
from millipede import spec as _spec
from millipede.recording import Recording, Track, record
from millipede.spec import ScenarioError, from_spec, load_scenario, save_scenario, to_spec
from millipede.sweep import sweep
from millipede.rollout import Trajectory, rollout



def cmake_dir() -> str:
    """The folder of the installed CMake package config (millipedeConfig.cmake), for
    ``cmake -Dmillipede_DIR=...`` to build C++ against this package. Raises
    FileNotFoundError if the package was installed without it."""
    import os

    here = os.path.dirname(os.path.abspath(__file__))
    d = os.path.join(here, "lib", "cmake", "millipede")
    if not os.path.isfile(os.path.join(d, "millipedeConfig.cmake")):
        raise FileNotFoundError(f"{d}: no millipedeConfig.cmake; this millipede was not installed from a wheel "
                                "with its C++ package (pip install .)")
    return d

_pickle.install(_core)
_spec.install()  # after _pickle: World and Millipede pickle as spec + state

__all__ = [
    "BatchError",
    "BrainControl",
    "BrainMode",
    "Box",
    "Cylinder",
    "Energy",
    "Event",
    "FileFormatError",
    "Food",
    "Memory",
    "Mesh",
    "Millipede",
    "MillipedeParams",
    "Perception",
    "Profile",
    "Recorder",
    "Recording",
    "ScenarioError",
    "Track",
    "Trajectory",
    "cmake_dir",
    "from_spec",
    "load_scenario",
    "record",
    "rollout",
    "save_scenario",
    "to_spec",
    "SimulationError",
    "Sphere",
    "World",
    "WorldInUseError",
    "WorldParams",
    "__version__",
    "backends",
    "signed_distance",
    "signed_distances",
    "step_all",
    "sweep",
]
