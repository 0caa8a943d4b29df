"""Gymnasium environments (the optional extra ``[rl]``: ``pip install 'millipede[rl]'``).

    >>> import gymnasium as gym
    >>> import millipede.envs                       # registers millipede/Forage-v0
    >>> env = gym.make("millipede/Forage-v0", render_mode="rgb_array")
    >>> obs, info = env.reset(seed=0)
    >>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    >>> envs = gym.make_vec("millipede/Forage-v0", num_envs=8, vectorization_mode="vector_entry_point")

**Forage**: one millipede, from a random leg start at the origin, in a square field of
side 2 ``half_size`` [m] with random obstacles and food (scenes.forage, drawn from the
episode's seed). The agent steers its head; the legs walk by their own rules.

- *Action* (Box [-1, 1]^3, float32: ``[turn, forward, gear]``): ``turn`` x ``max_turn`` (default pi/2) is the head's objective turn
  [rad, + = left], relative to its heading at the start of the env step: the head turns
  toward it at turn_speed while its legs swing (MODEL.md 4), and a later action replaces
  it. ``forward`` >= 0 walks forward, < 0 backward (the mirrored gait). ``gear`` sets the
  legs' nominal duty factor (:meth:`millipede.Millipede.set_gear`) linearly over its range
  [0.2, 0.85]: duty = 0.525 + 0.325 ``gear`` (-1: 0.2, the fastest gait; 0: 0.525; 1: 0.85,
  the slowest), a slower gear from the next physics step on, a faster one shifted into at
  ``MillipedeParams.gear_shift_rate``. **Bounds are enforced**: an action outside
  the box is a ValueError naming the value and its bounds (values within float32 rounding
  of a bound are taken as the bound); wrap the env in ``gymnasium.wrappers.ClipAction``
  for a policy that overshoots. The brain's mode is not an action: the agent's mode always
  holds control (below).
- *Observation* (``Dict`` of float64 Boxes, named; ``gymnasium.wrappers.FlattenObservation``
  makes a flat vector of the keys in alphabetical order): ``touch`` (2,) antenna touch (left,
  right: 0/1); ``touch_distance`` (2,) distance along each antenna to its contact /
  antenna_length; ``smells_food`` (1,) 0/1; ``food_bearing`` (1,) bearing of the nearest
  food smelled / pi (0 if none); ``food_distance`` (1,) its distance / smell_range (1 if
  none); ``smell_difference`` (1,) tanh(smell concentration left - right);
  ``objective_turn`` (1,) what is left of the objective turn / pi; ``speed`` (1,) the head's
  speed along its heading [body lengths/s, clipped to +-5]; ``stance`` (1,) the fraction of
  feet on the ground; ``backward`` (1,) walking backward (0/1); ``gear`` (1,) the duty factor
  walked now (Millipede.gear: a faster gear asked for is shifted into at gear_shift_rate); ``home_bearing`` (1,) home's bearing / pi; ``home_distance`` (1,) home's distance [m,
  clipped to 10] (home: the start, then where it last ate). All from the last control tick
  (WorldParams.control_period, 20 ms).
- *Reward*: the amount of food eaten during the step (1 per food source by default); with
  ``shaped=True`` (default False) plus the progress toward the food smelled: Phi(after) -
  Phi(before), Phi = -(distance to the nearest food smelled) / smell_range, -1 when none is
  smelled (potential-based shaping: it does not change which policies are optimal). ``info``
  carries both, ``reward_sparse`` and ``reward_shaping``, whatever ``shaped``.
- *Info*: the same keys at reset and at every step: ``time`` [s], ``eaten`` (food sources
  eaten so far), ``mode`` (the brain mode in control), ``seed`` (the field's), ``reward_sparse``,
  ``reward_shaping`` (0 at reset).
- *End*: terminated when every food source is eaten; truncated at ``episode_seconds``
  (default 60) of simulated time. Each env step is ``step_seconds`` (default 0.25 s): 240
  steps with the defaults, the ``max_episode_steps`` the id is registered with (give
  ``gym.make(..., max_episode_steps=...)`` with other lengths).
- *Seeding*: ``reset(seed=s)`` seeds the env's ``np_random`` (Gymnasium's rule) and draws the
  field from ``s``; ``reset()`` draws the next field's seed from ``np_random``, so one seed
  fixes a whole sequence of episodes.
- *Render*: ``render_mode="rgb_array"``: a 3D view (:mod:`millipede.render`, ``render_size``
  pixels square, following the creature), or the old top view with ``render_view="top"``.

How the agent steers: the creature has a brain (so it senses: touch and smell are
computed at the brain's control ticks) whose top-priority mode is the agent's (a
:class:`millipede.CommandMode`, written in C++, that always wants control and applies the
action's turn at the next control tick); the built-in modes never steer.

**ForageVector** (``gym.make_vec(..., vectorization_mode="vector_entry_point")`` or
``ForageVector(num_envs)``): ``num_envs`` Forage worlds stepped together on ``threads``
C++ worker threads by rollout's stepping (:func:`millipede.rollout.step_worlds`, the GIL
released: the agent's mode calls no Python), their actions checked at once and their
observations, rewards' parts and food counts read in one C++ call; each world's trajectory
and observations are bitwise the ones its own Forage gives. Auto-reset: "next step" (gymnasium's default): the step after an episode
ends resets that world and returns its first observation.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

import millipede as mp
from millipede import _core, scenes
from millipede._checks import bool_argument, cut, described, int_argument, is_real, real_argument
from millipede.rollout import step_worlds

__all__ = [
    "Forage",
    "ForageVector",
    "OBSERVATION_SIZE",
    "OBSERVATION_PARTS",
    "ACTION_LOW",
    "ACTION_HIGH",
    "INFO_KEYS",
    "MAX_EPISODE_STEPS",
    "GEAR_RANGE",
    "gear_of",
    "observation_space",
]

OBSERVATION_SIZE = 15  # the flattened Dict
#: The observation's parts: name -> (size, low, high).
OBSERVATION_PARTS = {
    "touch": (2, 0.0, 1.0),
    "touch_distance": (2, 0.0, 1.0),
    "smells_food": (1, 0.0, 1.0),
    "food_bearing": (1, -1.0, 1.0),
    "food_distance": (1, 0.0, 1.0),
    "smell_difference": (1, -1.0, 1.0),
    "objective_turn": (1, -1.0, 1.0),
    "speed": (1, -5.0, 5.0),
    "stance": (1, 0.0, 1.0),
    "backward": (1, 0.0, 1.0),
    "gear": (1, 0.2, 0.85),
    "home_bearing": (1, -1.0, 1.0),
    "home_distance": (1, 0.0, 10.0),
}
ACTION_LOW = np.array([-1.0, -1.0, -1.0], dtype=np.float32)
ACTION_HIGH = np.array([1.0, 1.0, 1.0], dtype=np.float32)
#: The duty factor range action[2] = -1..1 maps onto (Millipede.set_gear's).
GEAR_RANGE = (0.2, 0.85)


def gear_of(action_gear: float) -> float:
    """The duty factor of an action's gear value in [-1, 1]: 0.525 + 0.325 x."""
    lo, hi = GEAR_RANGE
    return min(max(lo + (float(action_gear) + 1.0) * 0.5 * (hi - lo), lo), hi)


INFO_KEYS = ("time", "eaten", "mode", "seed", "reward_sparse", "reward_shaping")


def observation_space() -> spaces.Dict:
    """The Forage observation space: a Dict of float64 Boxes (OBSERVATION_PARTS)."""
    return spaces.Dict(
        {k: spaces.Box(lo, hi, shape=(n,), dtype=np.float64) for k, (n, lo, hi) in OBSERVATION_PARTS.items()}
    )


_OBS_SLICES = {}
_k = 0
for _name, (_n, _lo, _hi) in OBSERVATION_PARTS.items():
    _OBS_SLICES[_name] = slice(_k, _k + _n)
    _k += _n
_OBS_LOW = np.concatenate([np.full(n, lo) for n, lo, _ in OBSERVATION_PARTS.values()])
_OBS_HIGH = np.concatenate([np.full(n, hi) for n, _, hi in OBSERVATION_PARTS.values()])
del _k, _name, _n, _lo, _hi


def _observe_all(worlds, millipedes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The observations of the worlds' millipedes (module docstring) in one C++ call:
    a (W, OBSERVATION_SIZE) array in OBSERVATION_PARTS' order, clipped to the parts' bounds;
    their shaping potentials (W,): -(distance to the nearest food smelled) / smell_range, -1
    if none; and the count of each world's "ate" events so far (W,). Forage (W = 1) and
    ForageVector read them the same way, so their observations are the same bits."""
    n = len(worlds)
    flat = np.empty((n, OBSERVATION_SIZE))
    potential = np.empty(n)
    ate = np.empty(n, dtype=np.int64)
    _core._forage_observe(worlds, millipedes, _OBS_LOW, _OBS_HIGH, flat, potential, ate)
    return flat, potential, ate


def _parts(flat: np.ndarray) -> dict[str, np.ndarray]:
    """The observation's parts as views of its flat array (the last axis)."""
    return {k: flat[..., sl] for k, sl in _OBS_SLICES.items()}


def _raster(world, half_size: float, size: int) -> np.ndarray:
    """A top view of the world: a (size, size, 3) uint8 image, +y up."""
    img = np.full((size, size, 3), (236, 226, 200), dtype=np.uint8)  # soil
    scale = size / (2 * half_size)
    c = (np.arange(size) + 0.5) / scale - half_size
    X, Y = np.meshgrid(c, c[::-1])

    def disc(x, y, r, colour):
        r = max(r, 0.6 / scale)
        i0, i1 = np.clip([int((half_size - y - r) * scale), int((half_size - y + r) * scale) + 2], 0, size)
        j0, j1 = np.clip([int((x - r + half_size) * scale), int((x + r + half_size) * scale) + 2], 0, size)
        if i0 >= i1 or j0 >= j1:
            return
        sub = (X[i0:i1, j0:j1] - x) ** 2 + (Y[i0:i1, j0:j1] - y) ** 2 <= r * r
        img[i0:i1, j0:j1][sub] = colour

    grey = (120, 120, 120)
    for s in world.obstacles:
        if isinstance(s, mp.Box):
            (x, y, _), (hx, hy, _), yaw = s.center, s.half_extents, s.yaw
            u = (X - x) * math.cos(yaw) + (Y - y) * math.sin(yaw)
            w = -(X - x) * math.sin(yaw) + (Y - y) * math.cos(yaw)
            img[(np.abs(u) <= hx) & (np.abs(w) <= hy)] = grey
        elif isinstance(s, mp.Mesh):
            v = s.vertices
            x, y = v[:, :2].mean(axis=0)
            disc(x, y, float(np.max(np.linalg.norm(v[:, :2] - (x, y), axis=1))), grey)
        else:  # Sphere, Cylinder
            disc(s.center[0], s.center[1], s.radius, grey)
    for f in world.food:
        disc(f.position[0], f.position[1], 0.012, (40, 160, 40))
    for m in world.millipedes:
        r = m.params.body_width / 2
        for k, (x, y, _) in enumerate(m.positions):
            disc(x, y, r, (200, 40, 30) if k == 0 else (110, 70, 40))
    return img


def _action(action, name: str) -> np.ndarray:
    """``action`` as 3 floats (turn, forward, gear) within the action box: a list, tuple or
    1-D array of shape (3,) of real numbers (not bool, str or complex), finite, each within
    [ACTION_LOW, ACTION_HIGH] (their float32 values); else TypeError or ValueError naming
    ``name``, the value and its bounds."""
    what = "3 real numbers (turn, forward, gear)"
    if isinstance(action, np.ndarray):
        if action.dtype.kind not in "iuf":
            raise TypeError(f"{name} must be {what}, got an array of dtype {action.dtype}")
        a = action
    elif isinstance(action, (list, tuple)):
        for i, x in enumerate(action):
            if not is_real(x):
                raise TypeError(f"{name}[{i}] must be a real number (turn, forward, gear), got {described(x)}")
        try:
            a = np.asarray(action, dtype=np.float64)
        except OverflowError:
            raise ValueError(f"{name} must be 3 finite numbers (turn, forward, gear), got {cut(action)}") from None
    else:
        raise TypeError(f"{name} must be {what} as a list, tuple or array, got {described(action)}")
    if a.shape != (3,):
        raise ValueError(f"{name} must have shape (3,) (turn, forward, gear), got shape {a.shape}")
    a = a.astype(np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be 3 finite numbers (turn, forward, gear), got {cut(action)}")
    lo, hi = ACTION_LOW.astype(np.float64), ACTION_HIGH.astype(np.float64)
    for i, part in enumerate(("turn", "forward", "gear")):
        if not lo[i] <= a[i] <= hi[i]:
            raise ValueError(
                f"{name}[{i}] ({part}) must be in [{float(ACTION_LOW[i]):.3g}, "
                f"{float(ACTION_HIGH[i]):.3g}] (the action space's bounds; wrap the env in "
                f"gymnasium.wrappers.ClipAction to clip), got {a[i]:g}"
            )
    return a


class Forage(gym.Env):
    """A millipede foraging among obstacles, steered by the agent (module docstring).

    obstacles, food: how many of each (default 10, 10); half_size: half the field's side [m]
    (0.5); episode_seconds: simulated time of an episode [s] (60); step_seconds: simulated
    time of one env step [s] (0.25); max_turn: the objective turn of action[0] = 1 [rad]
    (pi/2); params: MillipedeParams (the defaults); dt: the physics step [s] (WorldParams'
    default); rocks: rock meshes instead of boxes, spheres and cylinders; shaped: add the
    progress toward the food smelled to the reward (default False: the sparse reward, food
    eaten); render_mode: None or "rgb_array"; render_size: pixels of the rendered square
    (256); render_view: "3d" (default, :mod:`millipede.render`, a camera following the
    creature) or "top" (the old flat top view of the whole field).

    Each argument is checked when the env is made (TypeError or ValueError naming it):
    half_size in (0, 1000] m (>= 0.3 m with obstacles: room beyond the 0.25 m kept free
    around the start), episode_seconds in (0, 1e6] s, step_seconds in [dt, episode_seconds]
    (a step shorter than the physics step would never advance time), max_turn in (0, 2 pi],
    obstacles and food ints in [0, 10^4], render_size an int in [16, 4096]."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        obstacles: int = 10,
        food: int = 10,
        half_size: float = 0.5,
        episode_seconds: float = 60.0,
        step_seconds: float = 0.25,
        max_turn: float = math.pi / 2,
        params: mp.MillipedeParams | None = None,
        dt: float | None = None,
        rocks: bool = False,
        render_mode: str | None = None,
        render_size: int = 256,
        shaped: bool = False,
        render_view: str = "3d",
    ):
        half_size = real_argument(half_size, "Forage.half_size [m]", positive=True, maximum=1000.0)
        episode_seconds = real_argument(episode_seconds, "Forage.episode_seconds [s]", positive=True, maximum=1e6)
        step_seconds = real_argument(step_seconds, "Forage.step_seconds [s]", positive=True)
        if step_seconds > episode_seconds:
            raise ValueError(
                f"Forage.step_seconds must be <= episode_seconds = {episode_seconds:g} s, got {step_seconds:g}"
            )
        max_turn = real_argument(max_turn, "Forage.max_turn [rad]", positive=True, maximum=2 * math.pi)
        obstacles = int_argument(obstacles, "Forage.obstacles", minimum=0, maximum=10_000)
        food = int_argument(food, "Forage.food", minimum=0, maximum=10_000)
        if obstacles and half_size < 0.3:
            raise ValueError(
                f"Forage.half_size must be >= 0.3 m with obstacles (they are placed beyond 0.25 m "
                f"of the start), got {half_size:g}"
            )
        if params is not None and not isinstance(params, mp.MillipedeParams):
            raise TypeError(f"Forage.params must be a MillipedeParams or None, got {described(params)}")
        if dt is not None:
            dt = real_argument(dt, "Forage.dt [s]", positive=True)
        physics_dt = dt if dt is not None else mp.WorldParams().dt
        if step_seconds < physics_dt:
            raise ValueError(
                f"Forage.step_seconds must be >= dt = {physics_dt:g} s (an env step advances time by "
                f"whole physics steps), got {step_seconds:g}"
            )
        rocks = bool_argument(rocks, "Forage.rocks")
        shaped = bool_argument(shaped, "Forage.shaped")
        if render_mode is not None and (not isinstance(render_mode, str) or render_mode != "rgb_array"):
            raise ValueError(f"Forage.render_mode must be None or 'rgb_array' (got {cut(render_mode)})")
        if not isinstance(render_view, str) or render_view not in ("3d", "top"):
            raise ValueError(f"Forage.render_view must be '3d' or 'top' (got {cut(render_view)})")
        render_size = int_argument(render_size, "Forage.render_size [pixels]", minimum=16, maximum=4096)
        self.obstacles, self.food, self.half_size = obstacles, food, float(half_size)
        self.episode_seconds, self.step_seconds, self.max_turn = float(episode_seconds), float(step_seconds), max_turn
        self.params, self.dt, self.rocks, self.shaped = params or mp.MillipedeParams(), dt, rocks, shaped
        self.render_mode, self.render_size, self.render_view = render_mode, render_size, render_view
        self.action_space = spaces.Box(ACTION_LOW, ACTION_HIGH, dtype=np.float32)
        self.observation_space = observation_space()
        self.world: mp.World | None = None
        self._m: mp.Millipede | None = None  # the world's millipede (the agent's body)
        self._agent: mp.CommandMode | None = None
        self._renderer = None

    # the pieces ForageVector shares ------------------------------------------------------
    def _build(self, seed: int) -> dict[str, np.ndarray]:
        self.world = scenes.forage(
            obstacles=self.obstacles,
            food=self.food,
            half_size=self.half_size,
            seed=seed,
            params=self.params,
            dt=self.dt,
            rocks=self.rocks,
        )
        self._agent = mp.CommandMode("agent", 1000)  # C++: the worlds step without the GIL
        self._m = self.world.millipedes[0]
        self._m.add_brain_mode(self._agent)
        self._ate = 0  # food sources eaten so far
        self._steps = max(1, int(round(self.step_seconds / self.world.params.dt)))
        self._end = int(round(self.episode_seconds / self.world.params.dt))
        self.world.step(1)  # the first control tick: the first perception
        flat, phi, _ = _observe_all([self.world], [self._m])
        self._phi = float(phi[0])
        return _parts(flat[0])

    def _act(self, action, name: str = "Forage action", checked: bool = False) -> None:
        a = action if checked else _action(action, name)
        self._agent.command(float(a[0]) * self.max_turn, bool(a[1] < 0.0))
        self._m.set_gear(gear_of(a[2]))

    def _info(self, sparse: float, shaping: float) -> dict[str, Any]:
        w = self.world
        return {
            "time": w.time,
            "eaten": self._ate,
            "mode": self._m.brain_mode,
            "seed": w.params.seed,
            "reward_sparse": sparse,
            "reward_shaping": shaping,
        }

    def _outcome(self):
        """(observation, reward, terminated, truncated, info) after a step."""
        rows, phis, ates = _observe_all([self.world], [self._m])
        return (_parts(rows[0]), *self._result(float(phis[0]), int(ates[0])))

    def _result(self, phi: float, ate_so_far: int):
        """(reward, terminated, truncated, info) after a step, from this world's shaping
        potential and count of "ate" events (its row of _observe_all)."""
        w = self.world
        sparse = float(ate_so_far - self._ate)
        self._ate = ate_so_far
        shaping, self._phi = phi - self._phi, phi
        terminated = len(w.food) == 0
        truncated = not terminated and w.step_count >= self._end
        reward = sparse + shaping if self.shaped else sparse
        return reward, terminated, truncated, self._info(sparse, shaping)

    def _seed_of(self, seed: int | None) -> int:
        return int(seed) if seed is not None else int(self.np_random.integers(0, 2**31 - 1))

    # gymnasium ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Starts an episode: a new field drawn from ``seed`` (None: from the env's random
        stream; else an int in [0, 2^63)). Returns (observation, info); info has the keys of
        step's (INFO_KEYS)."""
        if seed is not None:
            seed = int_argument(seed, "Forage.reset: seed", minimum=0, maximum=2**63 - 1)
        super().reset(seed=seed)
        obs = self._build(self._seed_of(seed))
        return obs, self._info(0.0, 0.0)

    def step(self, action):
        """Applies ``action`` (3 finite real numbers within the action space's bounds [-1, 1]:
        turn, forward, gear (duty 0.525 + 0.325 gear); a list, tuple or 1-D array of
        shape (3,); TypeError or ValueError naming it otherwise) and steps
        ``step_seconds``. Returns (observation, reward, terminated, truncated, info)."""
        if self.world is None:
            raise RuntimeError("Forage.step before reset")
        self._act(action)
        self.world.step(min(self._steps, max(self._end - self.world.step_count, 1)))
        return self._outcome()

    def render(self):
        """The scene now as an (render_size, render_size, 3) uint8 array with
        render_mode="rgb_array" (render_view: "3d" or "top"), else None."""
        if self.render_mode != "rgb_array" or self.world is None:
            return None
        if self.render_view == "top":
            return _raster(self.world, self.half_size, self.render_size)
        from millipede import render as _render

        if self._renderer is None:
            self._renderer = _render.Renderer(self.render_size, self.render_size)
        return self._renderer.render(self.world)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _stack(obs: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """The envs' observations as one Dict of (num_envs, size) arrays: one (num_envs,
    OBSERVATION_SIZE) array, its parts as column slices (one stacking, not one per part)."""
    return _parts(np.stack([np.concatenate([o[k] for k in OBSERVATION_PARTS]) for o in obs]))


def _batched(infos: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    """The envs' infos (each with the keys INFO_KEYS) as gymnasium's vector envs give them:
    one array per key over the envs (ints, floats and bools as such, others as objects)
    with its ``_key`` mask (every env has every key); what VectorEnv._add_info builds env
    by env, at once."""
    out: dict[str, np.ndarray] = {}
    n = len(infos)
    for key, first in infos[0].items():
        values = [info[key] for info in infos]
        kind = type(first)
        out[key] = np.array(values, dtype=kind) if kind in (int, float, bool) else np.array(values, dtype=object)
        out[f"_{key}"] = np.ones(n, dtype=bool)
    return out


class ForageVector(VectorEnv):
    """``num_envs`` Forage worlds stepped together on ``threads`` worker threads (None: one
    per core) by :func:`millipede.rollout.step_worlds`; keyword arguments are Forage's.
    Auto-reset "next step". Observations are the Dict's parts stacked: (num_envs, size)."""

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 4,
        threads: int | None = None,
        render_mode: str | None = None,
        max_episode_steps: int | None = None,
        **kwargs,
    ):
        # max_episode_steps: what gym.make_vec passes from the registry; the worlds end their
        # episodes themselves at episode_seconds (240 env steps with the defaults)
        num_envs = int_argument(num_envs, "ForageVector.num_envs", minimum=1, maximum=4096)
        if threads is not None:
            threads = int_argument(threads, "ForageVector.threads", minimum=1, maximum=1024)
        self.envs = [Forage(render_mode=render_mode, **kwargs) for _ in range(num_envs)]
        self.num_envs, self.threads, self.render_mode = num_envs, threads, render_mode
        self.single_observation_space = self.envs[0].observation_space
        self.single_action_space = self.envs[0].action_space
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self._done = np.zeros(num_envs, dtype=bool)

    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed if isinstance(seed, int) or seed is None else None)
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"ForageVector.reset: seed must be an int or {self.num_envs} seeds (got {len(seeds)})")
        obs, infos = [], []
        for env, s in zip(self.envs, seeds):
            o, info = env.reset(seed=s if s is not None else int(self.np_random.integers(0, 2**31 - 1)))
            obs.append(o)
            infos.append(info)
        self._done[:] = False
        return _stack(obs), _batched(infos)

    def step(self, actions):
        if isinstance(actions, (str, bytes, dict)) or actions is None:
            raise TypeError(
                f"ForageVector.step: actions must be an array of shape ({self.num_envs}, 3), got {described(actions)}"
            )
        try:
            shape = np.shape(actions)
        except (ValueError, TypeError):
            shape = None
        if shape != (self.num_envs, 3):
            raise ValueError(f"ForageVector.step: actions must have shape ({self.num_envs}, 3) (got {shape})")
        a = actions if isinstance(actions, np.ndarray) and actions.dtype.kind in "iuf" else None
        if a is not None:
            a = a.astype(np.float64)
        lo, hi = ACTION_LOW.astype(np.float64), ACTION_HIGH.astype(np.float64)
        if a is not None and np.all(np.isfinite(a)) and np.all((a >= lo) & (a <= hi)):
            checked = list(a)  # an array within the box: every row is what _action would give
        else:
            checked = [
                _action(actions[i], f"ForageVector.step: actions[{i}]")  # each before any world steps
                for i in range(self.num_envs)
            ]
        running, first = [], {}
        for i, env in enumerate(self.envs):
            if self._done[i]:  # next-step auto-reset
                first[i] = env.reset(seed=int(self.np_random.integers(0, 2**31 - 1)))
            else:
                env._act(checked[i], checked=True)
                running.append(i)
        # the worlds due the same number of steps go together (all but an episode's last step)
        by_steps: dict[int, list[int]] = {}
        for i in running:
            env = self.envs[i]
            by_steps.setdefault(min(env._steps, max(env._end - env.world.step_count, 1)), []).append(i)
        for steps, ids in by_steps.items():
            step_worlds([self.envs[i].world for i in ids], steps, threads=self.threads)
        flat = np.empty((self.num_envs, OBSERVATION_SIZE))
        rewards = np.zeros(self.num_envs)
        terminated = np.zeros(self.num_envs, dtype=bool)
        truncated = np.zeros(self.num_envs, dtype=bool)
        infos: list[dict[str, Any]] = [{}] * self.num_envs
        # the running worlds' observations in one C++ call (what each env's own _outcome reads)
        rows, phis, ates = _observe_all([self.envs[i].world for i in running], [self.envs[i]._m for i in running])
        for r, i in enumerate(running):
            rewards[i], terminated[i], truncated[i], infos[i] = self.envs[i]._result(float(phis[r]), int(ates[r]))
            flat[i] = rows[r]
        for i, (o, info) in first.items():
            flat[i] = np.concatenate([o[k] for k in OBSERVATION_PARTS])
            infos[i] = info
        self._done = terminated | truncated
        return _parts(flat), rewards, terminated, truncated, _batched(infos)

    def render(self):
        if self.render_mode == "rgb_array":
            return tuple(env.render() for env in self.envs)
        return None

    def close_extras(self, **kwargs):
        for env in self.envs:
            env.close()
            env.world = None
            env._m = None


#: Env steps of an episode with the defaults (episode_seconds / step_seconds = 60 / 0.25).
MAX_EPISODE_STEPS = 240

if "millipede/Forage-v0" not in gym.registry:
    gym.register(
        "millipede/Forage-v0",
        entry_point="millipede.envs:Forage",
        vector_entry_point="millipede.envs:ForageVector",
        max_episode_steps=MAX_EPISODE_STEPS,
    )
