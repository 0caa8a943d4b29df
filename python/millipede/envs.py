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

- *Action* (Box [-1, 1]^2, float32): ``action[0]`` x ``max_turn`` (default pi/2) is the
  head's objective turn [rad, + = left], relative to its heading at the start of the env
  step: the head turns toward it at turn_speed while its legs swing (MODEL.md 4), and a
  later action replaces it. ``action[1]`` >= 0 walks forward, < 0 backward (the mirrored
  gait). There is no speed gear command in the library yet (push and swing speeds are
  MillipedeParams, fixed per creature): pass ``params=MillipedeParams(push_speed=...,
  swing_speed=...)`` to choose a gear for the episode. Nor is the brain's mode an action:
  the brain picks its mode by priority among those that want control, and the library has
  no command to force one.
- *Observation* (Box, float64, 14 values, each scaled to about [-1, 1]): 0-1 antenna
  touch (left, right: 0/1); 2-3 distance along each antenna to its contact / antenna_length;
  4 food smelled (0/1); 5 bearing of the nearest food smelled / pi (0 if none); 6 its
  distance / smell_range (1 if none); 7 tanh(smell concentration left - right); 8 what is
  left of the objective turn / pi; 9 the head's speed along its heading [body lengths/s,
  clipped to +-5]; 10 the fraction of feet on the ground; 11 walking backward (0/1); 12
  home's bearing / pi; 13 home's distance [m, clipped to 10] (home: the start, then where
  it last ate). All from the last control tick (WorldParams.control_period, 20 ms).
- *Reward*: the amount of food eaten during the step (1 per food source by default).
- *End*: terminated when every food source is eaten; truncated at ``episode_seconds``
  (default 60) of simulated time. Each env step is ``step_seconds`` (default 0.25 s).
- *Render*: ``render_mode="rgb_array"``: a top view (numpy raster, ``render_size`` pixels
  square): obstacles grey, food green, the body brown, the head red.

How the agent steers: the creature has a brain (so it senses: touch and smell are
computed at the brain's control ticks) whose top-priority mode is the agent's (a Python
BrainMode that always wants control and passes the action on); the built-in modes never
steer.

**ForageVector** (``gym.make_vec(..., vectorization_mode="vector_entry_point")`` or
``ForageVector(num_envs)``): ``num_envs`` Forage worlds stepped together by the C++ batch
(mp.step_all, ``threads`` worker threads, the GIL released); each world's trajectory is
bitwise the one its own Forage gives. Auto-reset: "next step" (gymnasium's default): the
step after an episode ends resets that world and returns its first observation.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

import millipede as mp
from millipede import scenes
from millipede._checks import bool_argument, cut, described, int_argument, is_real, real_argument

__all__ = ["Forage", "ForageVector", "OBSERVATION_SIZE"]

OBSERVATION_SIZE = 14
_LOW = np.array([0, 0, 0, 0, 0, -1, 0, -1, -1, -5, 0, 0, -1, 0], dtype=np.float64)
_HIGH = np.array([1, 1, 1, 1, 1, 1, 1, 1, 1, 5, 1, 1, 1, 10], dtype=np.float64)


class _Agent(mp.BrainMode):
    """The agent's brain mode: always in control; applies the last action once."""

    name, priority = "agent", 1000

    def __init__(self):
        self.turn: float | None = None
        self.backward = False

    def wants_control(self, perception) -> bool:
        return True

    def control(self, perception, brain) -> None:
        if self.turn is not None:
            brain.set_objective_turn(self.turn)
            brain.set_backward(self.backward)
            self.turn = None


def _observe(m) -> np.ndarray:
    p, q = m.perception, m.params
    smelled = p.smells_food
    heading = float(m.headings[0])
    v = m.velocities[0]
    along = (v[0] * math.cos(heading) + v[1] * math.sin(heading)) / (q.segments * q.segment_length)
    obs = np.array([
        p.touch[0], p.touch[1],
        p.touch_distance[0] / q.antenna_length, p.touch_distance[1] / q.antenna_length,
        smelled,
        p.food_bearing / math.pi if smelled else 0.0,
        p.food_distance / q.smell_range if smelled else 1.0,
        math.tanh(p.left_minus_right),
        p.objective_turn / math.pi,
        along,
        float(m.leg_stance.mean()) if m.has_legs else 1.0,
        m.walking_backward,
        p.home_bearing / math.pi,
        p.home_distance,
    ], dtype=np.float64)
    return np.clip(obs, _LOW, _HIGH)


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
    """``action`` as 2 floats clipped to [-1, 1]: a list, tuple or 1-D array of shape (2,)
    of real numbers (not bool, str or complex), finite; else TypeError or ValueError naming
    ``name``."""
    if isinstance(action, np.ndarray):
        if action.dtype.kind not in "iuf":
            raise TypeError(f"{name} must be 2 real numbers (turn, forward), got an array of dtype {action.dtype}")
        a = action
    elif isinstance(action, (list, tuple)):
        for i, x in enumerate(action):
            if not is_real(x):
                raise TypeError(f"{name}[{i}] must be a real number (turn, forward), got {described(x)}")
        try:
            a = np.asarray(action, dtype=np.float64)
        except OverflowError:
            raise ValueError(f"{name} must be 2 finite numbers (turn, forward), got {cut(action)}") from None
    else:
        raise TypeError(f"{name} must be 2 real numbers (turn, forward) as a list, tuple or array, got {described(action)}")
    if a.shape != (2,):
        raise ValueError(f"{name} must have shape (2,) (turn, forward), got shape {a.shape}")
    a = a.astype(np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be 2 finite numbers (turn, forward), got {cut(action)}")
    return np.clip(a, -1.0, 1.0)


class Forage(gym.Env):
    """A millipede foraging among obstacles, steered by the agent (module docstring).

    obstacles, food: how many of each (default 10, 10); half_size: half the field's side [m]
    (0.5); episode_seconds: simulated time of an episode [s] (60); step_seconds: simulated
    time of one env step [s] (0.25); max_turn: the objective turn of action[0] = 1 [rad]
    (pi/2); params: MillipedeParams (the defaults); dt: the physics step [s] (WorldParams'
    default); rocks: rock meshes instead of boxes, spheres and cylinders; render_mode: None
    or "rgb_array"; render_size: pixels of the rendered square (256).

    Each argument is checked when the env is made (TypeError or ValueError naming it):
    half_size in (0, 1000] m (>= 0.3 m with obstacles: room beyond the 0.25 m kept free
    around the start), episode_seconds in (0, 1e6] s, step_seconds in [dt, episode_seconds]
    (a step shorter than the physics step would never advance time), max_turn in (0, 2 pi],
    obstacles and food ints in [0, 10^4], render_size an int in [16, 4096]."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, obstacles: int = 10, food: int = 10, half_size: float = 0.5, episode_seconds: float = 60.0,
                 step_seconds: float = 0.25, max_turn: float = math.pi / 2, params: mp.MillipedeParams | None = None,
                 dt: float | None = None, rocks: bool = False, render_mode: str | None = None,
                 render_size: int = 256):
        half_size = real_argument(half_size, "Forage.half_size [m]", positive=True, maximum=1000.0)
        episode_seconds = real_argument(episode_seconds, "Forage.episode_seconds [s]", positive=True, maximum=1e6)
        step_seconds = real_argument(step_seconds, "Forage.step_seconds [s]", positive=True)
        if step_seconds > episode_seconds:
            raise ValueError(f"Forage.step_seconds must be <= episode_seconds = {episode_seconds:g} s, "
                             f"got {step_seconds:g}")
        max_turn = real_argument(max_turn, "Forage.max_turn [rad]", positive=True, maximum=2 * math.pi)
        obstacles = int_argument(obstacles, "Forage.obstacles", minimum=0, maximum=10_000)
        food = int_argument(food, "Forage.food", minimum=0, maximum=10_000)
        if obstacles and half_size < 0.3:
            raise ValueError(f"Forage.half_size must be >= 0.3 m with obstacles (they are placed beyond 0.25 m "
                             f"of the start), got {half_size:g}")
        if params is not None and not isinstance(params, mp.MillipedeParams):
            raise TypeError(f"Forage.params must be a MillipedeParams or None, got {described(params)}")
        if dt is not None:
            dt = real_argument(dt, "Forage.dt [s]", positive=True)
        physics_dt = dt if dt is not None else mp.WorldParams().dt
        if step_seconds < physics_dt:
            raise ValueError(f"Forage.step_seconds must be >= dt = {physics_dt:g} s (an env step advances time by "
                             f"whole physics steps), got {step_seconds:g}")
        rocks = bool_argument(rocks, "Forage.rocks")
        if render_mode is not None and (not isinstance(render_mode, str) or render_mode != "rgb_array"):
            raise ValueError(f"Forage.render_mode must be None or 'rgb_array' (got {cut(render_mode)})")
        render_size = int_argument(render_size, "Forage.render_size [pixels]", minimum=16, maximum=4096)
        self.obstacles, self.food, self.half_size = obstacles, food, float(half_size)
        self.episode_seconds, self.step_seconds, self.max_turn = float(episode_seconds), float(step_seconds), max_turn
        self.params, self.dt, self.rocks = params or mp.MillipedeParams(), dt, rocks
        self.render_mode, self.render_size = render_mode, render_size
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_space = spaces.Box(_LOW, _HIGH, dtype=np.float64)
        self.world: mp.World | None = None
        self._agent: _Agent | None = None

    # the pieces ForageVector shares ------------------------------------------------------
    def _build(self, seed: int) -> np.ndarray:
        self.world = scenes.forage(obstacles=self.obstacles, food=self.food, half_size=self.half_size, seed=seed,
                                   params=self.params, dt=self.dt, rocks=self.rocks)
        self._agent = _Agent()
        self.world.millipedes[0].add_brain_mode(self._agent)
        self._eaten = 0
        self._steps = max(1, int(round(self.step_seconds / self.world.params.dt)))
        self._end = int(round(self.episode_seconds / self.world.params.dt))
        self.world.step(1)  # the first control tick: the first perception
        return _observe(self.world.millipedes[0])

    def _act(self, action, name: str = "Forage action") -> None:
        a = _action(action, name)
        self._agent.turn = float(a[0]) * self.max_turn
        self._agent.backward = bool(a[1] < 0.0)

    def _outcome(self):
        w = self.world
        events = w.events
        reward = float(sum(1.0 for e in events[self._eaten:] if e.kind == "ate"))
        self._eaten = len(events)
        terminated = len(w.food) == 0
        truncated = not terminated and w.step_count >= self._end
        info = {"time": w.time, "eaten": sum(e.kind == "ate" for e in events), "mode": w.millipedes[0].brain_mode}
        return _observe(w.millipedes[0]), reward, terminated, truncated, info

    def _seed_of(self, seed: int | None) -> int:
        return int(seed) if seed is not None else int(self.np_random.integers(0, 2**31 - 1))

    # gymnasium ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Starts an episode: a new field drawn from ``seed`` (None: from the env's random
        stream; else an int in [0, 2^63)). Returns (observation, info)."""
        if seed is not None:
            seed = int_argument(seed, "Forage.reset: seed", minimum=0, maximum=2**63 - 1)
        super().reset(seed=seed)
        obs = self._build(self._seed_of(seed))
        return obs, {"time": self.world.time, "eaten": 0, "seed": self.world.params.seed}

    def step(self, action):
        """Applies ``action`` (2 finite real numbers in [-1, 1]: turn, forward; a list, tuple or
        1-D array of shape (2,); TypeError or ValueError naming it otherwise) and steps
        ``step_seconds``. Returns (observation, reward, terminated, truncated, info)."""
        if self.world is None:
            raise RuntimeError("Forage.step before reset")
        self._act(action)
        self.world.step(min(self._steps, max(self._end - self.world.step_count, 1)))
        return self._outcome()

    def render(self):
        if self.render_mode == "rgb_array" and self.world is not None:
            return _raster(self.world, self.half_size, self.render_size)
        return None


class ForageVector(VectorEnv):
    """``num_envs`` Forage worlds stepped together by mp.step_all on ``threads`` C++ threads
    (None: one per core); keyword arguments are Forage's. Auto-reset "next step"."""

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 4, threads: int | None = None, render_mode: str | None = None, **kwargs):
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
        obs, infos = [], {}
        for i, (env, s) in enumerate(zip(self.envs, seeds)):
            o, info = env.reset(seed=s if s is not None else int(self.np_random.integers(0, 2**31 - 1)))
            obs.append(o)
            infos = self._add_info(infos, info, i)
        self._done[:] = False
        return np.stack(obs), infos

    def step(self, actions):
        if isinstance(actions, (str, bytes, dict)) or actions is None:
            raise TypeError(f"ForageVector.step: actions must be an array of shape ({self.num_envs}, 2), "
                            f"got {described(actions)}")
        try:
            shape = np.shape(actions)
        except (ValueError, TypeError):
            shape = None
        if shape != (self.num_envs, 2):
            raise ValueError(f"ForageVector.step: actions must have shape ({self.num_envs}, 2) (got {shape})")
        for i in range(self.num_envs):  # each checked before any world steps
            _action(actions[i], f"ForageVector.step: actions[{i}]")
        running, first = [], {}
        for i, env in enumerate(self.envs):
            if self._done[i]:  # next-step auto-reset
                first[i] = env.reset(seed=int(self.np_random.integers(0, 2**31 - 1)))
            else:
                env._act(actions[i], f"ForageVector.step: actions[{i}]")
                running.append(i)
        # the worlds due the same number of steps go together (all but an episode's last step)
        by_steps: dict[int, list[int]] = {}
        for i in running:
            env = self.envs[i]
            by_steps.setdefault(min(env._steps, max(env._end - env.world.step_count, 1)), []).append(i)
        for steps, ids in by_steps.items():  # the worlds share their dt (the same kwargs)
            mp.step_all([self.envs[i].world for i in ids], steps * self.envs[ids[0]].world.params.dt,
                        threads=self.threads)
        obs = np.zeros((self.num_envs, OBSERVATION_SIZE))
        rewards = np.zeros(self.num_envs)
        terminated = np.zeros(self.num_envs, dtype=bool)
        truncated = np.zeros(self.num_envs, dtype=bool)
        infos: dict = {}
        for i, env in enumerate(self.envs):
            if i in first:
                obs[i], info = first[i]
            else:
                obs[i], rewards[i], terminated[i], truncated[i], info = env._outcome()
            infos = self._add_info(infos, info, i)
        self._done = terminated | truncated
        return obs, rewards, terminated, truncated, infos

    def render(self):
        if self.render_mode == "rgb_array":
            return tuple(env.render() for env in self.envs)
        return None

    def close_extras(self, **kwargs):
        for env in self.envs:
            env.world = None


if "millipede/Forage-v0" not in gym.registry:
    gym.register("millipede/Forage-v0", entry_point="millipede.envs:Forage",
                 vector_entry_point="millipede.envs:ForageVector")
