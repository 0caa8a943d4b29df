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

from millipede import _core, _pickle
from millipede import spec as _spec
from millipede._checks import FileFormatError
from millipede._core import (
    BatchError,
    Box,
    BrainControl,
    CommandMode,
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
    headings_from_positions,
    leg_geometry,
    signed_distance,
    signed_distances,
    step_all,
)
from millipede.brain import BrainMode
from millipede.recording import Recording, Track, record
from millipede.rollout import Trajectory, rollout
from millipede.spec import ScenarioError, from_spec, load_scenario, save_scenario, to_spec
from millipede.sweep import sweep


def cmake_dir() -> str:
    """The folder of the installed CMake package config (millipedeConfig.cmake), for
    ``cmake -Dmillipede_DIR=...`` to build C++ against this package. Raises
    FileNotFoundError if the package was installed without it."""
    import os

    here = os.path.dirname(os.path.abspath(__file__))
    d = os.path.join(here, "lib", "cmake", "millipede")
    if not os.path.isfile(os.path.join(d, "millipedeConfig.cmake")):
        raise FileNotFoundError(
            f"{d}: no millipedeConfig.cmake; this millipede was not installed from a wheel "
            "with its C++ package (pip install .)"
        )
    return d


def _world_repr(w) -> str:
    ms = w.millipedes
    segs = ", ".join(str(m.segments) for m in ms[:4]) + (", ..." if len(ms) > 4 else "")
    return (
        f"<millipede.World t={w.time:g} s ({w.step_count} steps of {w.params.dt:g} s), {len(ms)} millipede(s)"
        f"{f' [{segs} nodes]' if ms else ''}, {len(w.obstacles)} obstacles, {len(w.food)} food, "
        f"{w.params.integrator}>"
    )


def _world_html(w) -> str:
    import html

    rows = "".join(
        f"<tr><td>{m.index}</td><td>{m.segments}</td><td>{html.escape(m.brain_mode)}</td>"
        f"<td>{m.positions[0, 0]:.3f}, {m.positions[0, 1]:.3f}</td><td>{m.energy().total:.3g}</td></tr>"
        for m in w.millipedes[:20]
    )
    return (
        f"<b>millipede.World</b>: t = {w.time:g} s, dt = {w.params.dt:g} s, {len(w.obstacles)} obstacles, "
        f"{len(w.food)} food left<table><tr><th>millipede</th><th>nodes</th><th>brain mode</th>"
        f"<th>head x, y [m]</th><th>energy [J]</th></tr>{rows}</table>"
    )


def _millipede_repr(m) -> str:
    x, y = m.positions[0, 0], m.positions[0, 1]
    return (
        f"<millipede.Millipede {m.index}: {m.segments} nodes, head at ({x:.3f}, {y:.3f}) m, "
        f"heading {m.headings[0]:.2f} rad, {'brain ' + m.brain_mode if m.has_brain else 'no brain'}, "
        f"gear {m.gear:.2f}>"
    )


def _recorder_repr(r) -> str:
    t = r.times
    span = f", t {t[0]:g}..{t[-1]:g} s" if t.size else ""
    return f"<millipede.Recorder of millipede {r.millipede}: {r.samples} samples x {r.segments} nodes{span}, every {r.every} steps>"


World.__repr__ = _world_repr
World._repr_html_ = _world_html
Millipede.__repr__ = _millipede_repr
Recorder.__repr__ = _recorder_repr
Energy.as_dict = lambda e: {k: getattr(e, k) for k in ("kinetic", "spring", "gravity", "ground", "legs", "total")}
Energy.as_dict.__doc__ = "The fields as a dict {name: J}: kinetic, spring, gravity, ground, legs, total."
Energy.__repr__ = lambda e: "<millipede.Energy " + ", ".join(f"{k} {v:.4g}" for k, v in e.as_dict().items()) + " J>"

_pickle.install(_core)
_spec.install()  # after _pickle: World and Millipede pickle as spec + state

__all__ = [
    "BatchError",
    "BrainControl",
    "BrainMode",
    "Box",
    "CommandMode",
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
    "headings_from_positions",
    "leg_geometry",
    "signed_distance",
    "signed_distances",
    "step_all",
    "sweep",
]
