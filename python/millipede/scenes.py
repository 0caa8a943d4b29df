"""Scenes: ready-made worlds shared by the command line, examples, tests and benchmarks.

Each scene function builds a fresh World and returns it with its millipedes; running it is
left to the caller (``world.step(n)``) or to :func:`record`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from millipede._core import MillipedeParams, World, WorldParams


@dataclass
class Recording:
    """Sampled history of one millipede: times (T,) [s], positions (T, N, 3) [m],
    velocities (T, N, 3) [m/s] and energies (T, 4) [J] (kinetic, spring, gravity, ground)."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    energies: np.ndarray
    meta: dict = field(default_factory=dict)


def drop_on_ground(
    integrator: str = "implicit",
    dt: float = 1e-3,
    height: float = 0.05,
    heading: float = 0.3,
    params: MillipedeParams | None = None,
    seed: int = 0,
) -> World:
    """A millipede body (no legs yet) held straight at ``height`` [m] above the ground
    (default 0.05), heading ``heading`` [rad], released at rest: it falls, strikes the
    ground, bounces on its penalty contacts and comes to rest. World defaults otherwise."""
    world = World(WorldParams(dt=dt, integrator=integrator, seed=seed))
    world.add_millipede(params or MillipedeParams(), position=(0.0, 0.0, height), heading=heading)
    return world


def record(world: World, seconds: float, every: int = 10, millipede: int = 0) -> Recording:
    """Steps ``world`` for ``seconds`` [s], sampling millipede ``millipede`` every ``every``
    steps (and once at the start)."""
    if every < 1:
        raise ValueError(f"every must be >= 1 (got {every})")
    if not np.isfinite(seconds) or seconds < 0:
        raise ValueError(f"seconds must be finite and >= 0 (got {seconds})")
    m = world.millipedes[millipede]
    steps = int(round(seconds / world.params.dt))
    samples = steps // every + 1
    times = np.empty(samples)
    pos = np.empty((samples, m.segments, 3))
    vel = np.empty((samples, m.segments, 3))
    energy = np.empty((samples, 4))
    for k in range(samples):
        if k:
            world.step(every)
        e = m.energy()
        times[k] = world.time
        pos[k] = m.positions
        vel[k] = m.velocities
        energy[k] = (e.kinetic, e.spring, e.gravity, e.ground)
    return Recording(times, pos, vel, energy, {"dt": world.params.dt, "every": every})
