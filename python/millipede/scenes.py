"""Scenes: ready-made worlds shared by the command line, examples, tests and benchmarks.

Each scene function builds a fresh World and returns it with its millipedes; running it is
left to the caller (``world.run(seconds)``) or to :func:`millipede.record`. The shipped
scenario files (examples/scenarios/, ``millipede run NAME``) are made from these.
"""

from __future__ import annotations

import numpy as np

from millipede._core import MillipedeParams, World, WorldParams


def drop_on_ground(
    integrator: str = "implicit",
    dt: float = 2e-3,
    height: float = 0.05,
    pitch: float = 0.2,
    bend: float = 0.5,
    heading: float = 0.3,
    params: MillipedeParams | None = None,
    seed: int = 0,
) -> World:
    """A millipede body (no legs yet) released at rest with its head ``height`` [m] above
    the ground (default 0.05), its links pitched down toward the tail by ``pitch`` [rad]
    (default 0.2) and bent sideways in one S-wave whose link yaw reaches ``bend`` [rad]
    (default 0.5), heading ``heading`` [rad]. The tail strikes first, the body slaps down,
    and friction holds the S-shape while it comes to rest. Every link starts at its rest
    length. World defaults otherwise."""
    p = params or MillipedeParams(legs=False)
    world = World(WorldParams(dt=dt, integrator=integrator, seed=seed))
    m = world.add_millipede(p, position=(0.0, 0.0, height), heading=heading)
    n, length = p.segments, p.segment_length
    x = np.empty((n, 3))
    x[0] = (0.0, 0.0, height)
    for i in range(1, n):
        yaw = heading + bend * np.sin(2 * np.pi * (i - 0.5) / (n - 1))
        back = -np.array([np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw), np.sin(pitch)])
        x[i] = x[i - 1] + length * back
    m.set_positions(x)
    return world


def forage(
    obstacles: int = 30,
    food: int = 8,
    half_size: float = 0.6,
    seed: int = 0,
    params: MillipedeParams | None = None,
    dt: float | None = None,
    rocks: bool = False,
    integrator: str | None = None,
    backend: str | None = None,
    world: WorldParams | None = None,
) -> World:
    """A millipede with a brain, from a random leg start at the origin, in a square field of
    side 2 ``half_size`` [m] with ``obstacles`` random boxes, spheres and cylinders (none
    within 0.25 m of the start) and ``food`` food sources, all drawn from ``seed``; time step
    ``dt`` [s], ``integrator`` and ``backend`` (default: those of ``world``, the base WorldParams,
    itself WorldParams() by default; its seed is replaced by ``seed``). ``rocks``: the obstacles
    are random rock meshes instead (meshes.rock, 80 triangles each, 1.3-5.2 cm in their
    widest radius, a third sunk in the ground). ValueError or TypeError naming an argument
    out of range: obstacles and food ints in [0, 10^4], half_size in (0, 1000] m and, with
    obstacles, >= 0.3 m (they go beyond 0.25 m of the start; a smaller field never fits
    them)."""
    from millipede import meshes
    from millipede._checks import int_argument, real_argument

    obstacles = int_argument(obstacles, "forage: obstacles", minimum=0, maximum=10_000)
    food = int_argument(food, "forage: food", minimum=0, maximum=10_000)
    half_size = real_argument(half_size, "forage: half_size [m]", positive=True, maximum=1000.0)
    if obstacles and half_size < 0.3:
        raise ValueError(
            f"forage: half_size must be >= 0.3 m with obstacles (they are placed beyond 0.25 m of "
            f"the start), got {half_size:g}"
        )
    from millipede._core import Box, Cylinder, Sphere

    rng = np.random.default_rng(seed)
    wp = (world or WorldParams()).replace(seed=seed)
    if dt is not None:
        wp.dt = dt
    if integrator is not None:
        wp.integrator = integrator
    if backend is not None:
        wp.backend = backend
    world = World(wp)
    added = 0
    while added < obstacles:
        x, y = rng.uniform(-half_size, half_size, 2)
        if np.hypot(x, y) < 0.25:
            continue
        s = rng.uniform(0.015, 0.04)
        kind = added % 3
        if rocks:
            world.add_obstacle(meshes.rock((x, y, 0.3 * s), 1.2 * s, rng))
        elif kind == 0:
            world.add_obstacle(Box(center=(x, y, s), half_extents=(s, 0.6 * s, s), yaw=rng.uniform(0, np.pi)))
        elif kind == 1:
            world.add_obstacle(Sphere(center=(x, y, 0.5 * s), radius=s))
        else:
            world.add_obstacle(Cylinder(center=(x, y, s), radius=0.7 * s, height=2 * s))
        added += 1
    for _ in range(food):
        world.add_food(tuple(rng.uniform(-half_size, half_size, 2)))
    world.add_millipede(params or MillipedeParams(), random_legs=True)
    return world


def crowd(
    count: int = 16,
    spacing: float = 0.4,
    seed: int = 0,
    brain: bool = True,
    params: MillipedeParams | None = None,
    dt: float | None = None,
) -> World:
    """``count`` millipedes in one world, their heads on a square lattice ``spacing`` [m]
    apart (row by row, ceil(sqrt(count)) a row), each heading drawn uniformly from
    ``seed``, from random leg starts, with or without a ``brain``; time step ``dt`` [s]
    (default: WorldParams'). At the default 0.4 m apart (the 20 cm bodies do not reach each
    other) it measures what many creatures in one world cost; closer (0.1 m) they touch:
    contacts between bodies and antennas that meet other bodies."""
    rng = np.random.default_rng(seed)
    wp = WorldParams(seed=seed)
    if dt is not None:
        wp.dt = dt
    world = World(wp)
    side = int(np.ceil(np.sqrt(count)))
    for k in range(count):
        x, y = spacing * (k % side), spacing * (k // side)
        world.add_millipede(
            params or MillipedeParams(),
            position=(x, y),
            heading=rng.uniform(-np.pi, np.pi),
            random_legs=True,
            brain=brain,
        )
    return world


def wall(
    seed: int = 0, dt: float | None = None, params: MillipedeParams | None = None, world: WorldParams | None = None
) -> World:
    """A millipede with a brain, from a random leg start at the origin heading +x, a 16 cm
    wall (2 cm thick, 4 cm high) across its path 9 cm ahead, and one food source 20 cm
    behind the wall, at (0.31, 0). Obstacle 0 is the wall. ``dt`` [s] (default: that of
    ``world``, the base WorldParams, WorldParams() by default; its seed is replaced by
    ``seed``)."""
    from millipede._core import Box

    wp = (world or WorldParams()).replace(seed=seed)
    if dt is not None:
        wp.dt = dt
    world = World(wp)
    world.add_obstacle(Box(center=(0.10, 0.0, 0.02), half_extents=(0.01, 0.08, 0.02)))
    world.add_food((0.31, 0.0))
    world.add_millipede(params or MillipedeParams(), random_legs=True)
    return world
