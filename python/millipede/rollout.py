"""Rollouts: many worlds driven by per-tick controls or a batched policy, their trajectories
returned as arrays (as ``mujoco.rollout`` does).

    >>> import millipede as mp, numpy as np
    >>> from millipede import scenes
    >>> worlds = [scenes.forage(seed=s) for s in range(8)]
    >>> r = mp.rollout(worlds, controls={"gear": np.full((8, 50), 0.6)}, seconds=1.0)
    >>> r.positions.shape             # (worlds, samples, nodes, xyz)
    (8, 51, 20, 3)
    >>> def policy(obs):              # one call per control tick for all worlds at once
    ...     return {"turn": np.where(obs.smells_food, obs.food_bearing, 0.0)}
    >>> r = mp.rollout(worlds, policy=policy, seconds=1.0)

**Ticks.** The worlds advance in *control ticks* of ``WorldParams.control_period /
WorldParams.dt`` physics steps (10 at the defaults: 20 ms). At the start of each tick the
tick's controls are applied to the driven millipede (``millipede``, default 0) of every
world, then every world is stepped one tick on the C++ thread pool (:func:`millipede.step_all`,
the GIL released). A rollout of ``steps`` physics steps has ``ceil(steps / tick)`` ticks
(the last one shorter if ``steps`` is not a multiple). Ticks at which no control changes
anything (every given value NaN, no ``backward``) are stepped together with the tick before,
up to the next sample, in one call of the pool: bitwise the same, fewer calls.

**Controls** (a dict of arrays, each of shape (worlds, ticks), or broadcastable to it):

- ``"turn"``: objective turn [rad, + = left], relative to the head's heading at the tick's
  start (:meth:`Millipede.set_objective_turn`). A creature with a brain has its modes
  replace it at their control ticks (track_food and avoid_obstacle every tick they are in
  control, random_walk at its random times): the brain is chosen when the millipede is
  added (``World.add_millipede(brain=...)``) and the library has no command to switch it,
  so it is not a control here; steer a brained creature through a :class:`BrainMode` of
  your own, or add it with ``brain=False``.
- ``"gear"``: the legs' nominal duty factor in [0.2, 0.85] (:meth:`Millipede.set_gear`: a
  faster gear is shifted into at ``gear_shift_rate``).
- ``"backward"``: bool, walk backward (:attr:`Millipede.walking_backward`).

NaN (or, for ``backward``, a missing key) leaves that value as it is for the tick.

**Policy**: ``policy(obs)`` is called once per tick for all worlds at once with an
:class:`Observation` (arrays over worlds, computed when first read) and returns such a
dict of (worlds,) arrays (or None: nothing changes). ``controls`` and ``policy`` are
exclusive.

**Samples**: the driven millipede's state every ``every`` physics steps (a multiple of the
tick; default one tick), from the start (sample 0, before any step) on:
``samples = steps // every + 1``. The result is a :class:`Trajectory`; worlds whose
creatures have fewer nodes than the longest are padded with NaN (False for ``leg_stance``).

Stepping each world alone, tick by tick, with the same controls gives bitwise the same
trajectories and final states, whatever ``threads`` (tests/python/test_rollout.py). Worlds
with Python brain modes (:class:`BrainMode`) are stepped by Python worker threads each
calling ``World.step`` (which releases the GIL): the C++ pool's threads would have to
create a Python thread state for every call of the mode, which was measured to cost ~30%
of a forage world's step.
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

import millipede as mp
from millipede import _core
from millipede._checks import described, int_argument, real_argument

__all__ = ["Observation", "Trajectory", "rollout", "step_worlds", "ENERGY_FIELDS", "CONTROL_KEYS"]

#: The columns of an energies array [J], in order (those of :class:`millipede.Energy`
#: without its ``total``, which is their sum).
ENERGY_FIELDS = ("kinetic", "spring", "gravity", "ground", "legs")
#: The controls a rollout takes.
CONTROL_KEYS = ("turn", "gear", "backward")
GEAR_RANGE = (0.2, 0.85)

_pools: dict[int, ThreadPoolExecutor] = {}
_pools_lock = threading.Lock()


def _pool(threads: int) -> ThreadPoolExecutor:
    with _pools_lock:
        pool = _pools.get(threads)
        if pool is None:
            pool = _pools[threads] = ThreadPoolExecutor(threads, thread_name_prefix="millipede-rollout")
        return pool


def _threads_argument(threads, n: int, name: str) -> int:
    if threads is None:
        threads = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    else:
        threads = int_argument(threads, name, minimum=1, maximum=1024)
    return max(1, min(threads, n))


def _has_python_modes(world) -> bool:
    return any(m.python_mode_count for m in world.millipedes)


def step_worlds(worlds, steps: int, threads: int | None = None, python_modes: bool | None = None) -> None:
    """Advances every world of ``worlds`` (a list of World sharing one dt) by ``steps``
    physics steps (an int >= 0) on ``threads`` threads (None: one per core, never more than
    there are worlds). Worlds without Python brain modes go to the C++ pool
    (:func:`millipede.step_all`, the GIL released); with ``python_modes`` (None: looked up)
    they are stepped by Python worker threads calling ``World.step`` (see the module
    docstring), each thread taking the next world not yet taken. Either way each world is stepped by one thread and ends bitwise where it
    ends alone; a failure raises :class:`millipede.BatchError` after every world ran."""
    if not worlds or steps == 0:
        return
    threads = _threads_argument(threads, len(worlds), "step_worlds: threads")
    if python_modes is None:
        python_modes = any(_has_python_modes(w) for w in worlds)
    if not python_modes:
        mp.step_all(worlds, steps * worlds[0].params.dt, threads=threads)
        return
    errors: list[tuple[int, BaseException]] = []
    # each thread takes the next world not yet taken (next() on a shared iterator is atomic
    # under the GIL): a thread slowed by the machine's load, or a slow world, holds up only
    # the world it steps, not a fixed share of them
    queue = iter(range(len(worlds)))

    def run(_):
        for i in queue:
            try:
                worlds[i].step(steps)
            except Exception as e:  # noqa: BLE001 - reported as a batch, as step_all does
                errors.append((i, e))

    if threads == 1:
        run(0)
    else:
        list(_pool(threads).map(run, range(threads)))
    if errors:
        errors.sort(key=lambda e: e[0])
        err = mp.BatchError(
            f"{len(errors)} of {len(worlds)} worlds failed: "
            + "; ".join(f"world {i}: {type(e).__name__}: {e}" for i, e in errors[:3])
        )
        err.errors = errors
        raise err from errors[0][1]


class Observation:
    """What a rollout's policy sees at a tick, as arrays over the worlds (each computed when
    first read, from the driven millipede): ``tick`` (int), ``time`` [s] (W,), ``position``
    head (x, y, z) [m] (W, 3), ``heading`` head heading [rad] (W,), ``gear`` duty walked (W,),
    ``objective_turn`` what is left of it [rad] (W,), ``walking_backward`` (W,) bool,
    ``brain_mode`` (W,) str; and, from the last control tick's perception (zeros for a
    creature without a brain): ``smells_food`` (W,) bool, ``food_bearing`` [rad] (W,),
    ``food_distance`` [m] (W,), ``left_minus_right`` (W,), ``touch`` (W, 2) bool,
    ``touch_distance`` [m] (W, 2), ``home_bearing`` [rad] (W,), ``home_distance`` [m] (W,)."""

    _PERCEPTION = (
        "smells_food",
        "food_bearing",
        "food_distance",
        "left_minus_right",
        "touch",
        "touch_distance",
        "home_bearing",
        "home_distance",
    )

    def __init__(self, tick: int, worlds, handles):
        self.tick = tick
        self._worlds, self._handles, self._cache = worlds, handles, {}

    def __getattr__(self, name: str):
        if name.startswith("_"):
            raise AttributeError(name)
        cache = self.__dict__["_cache"]
        if name in cache:
            return cache[name]
        if name == "brain_mode":
            v = cache[name] = np.array([m.brain_mode for m in self._handles])
            return v
        if "time" not in cache:  # every other field at once, in one call over the worlds
            cache.update(_core._rollout_observe(self._worlds, self._handles))
            if name in cache:
                return cache[name]
        raise AttributeError(
            f"Observation has no {name!r}; it has tick, time, position, heading, gear, "
            f"objective_turn, walking_backward, brain_mode, {', '.join(self._PERCEPTION)}"
        )

    def __repr__(self) -> str:
        return f"<Observation tick {self.tick} of {len(self._worlds)} worlds>"


@dataclass(repr=False)
class Trajectory:
    """A rollout's samples (W worlds, S samples, N nodes) and its final states.

    time [s] (W, S); positions [m] (W, S, N, 3); velocities [m/s] (W, S, N, 3); headings
    [rad] (W, S, N); leg_angles [rad] (W, S, N, 2, column 0 = left); leg_stance (W, S, N, 2)
    bool; energies [J] (W, S, 5), columns :data:`ENERGY_FIELDS` (named access:
    ``energy["kinetic"]``, (W, S)); brain_mode (W, S) str; gear (W, S) duty walked (Millipede.gear); controls: the
    controls applied, each (W, ticks) (NaN: none); states: each world's ``get_state()``
    at the end; every: the sampling interval [steps]; tick: steps per control tick."""

    time: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    headings: np.ndarray
    leg_angles: np.ndarray
    leg_stance: np.ndarray
    energies: np.ndarray
    brain_mode: np.ndarray
    gear: np.ndarray
    controls: dict[str, np.ndarray]
    states: list[bytes]
    every: int
    tick: int
    segments: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    @property
    def energy(self) -> dict[str, np.ndarray]:
        """The energies by name [J], each (W, S): kinetic, spring, gravity, ground, legs and
        their total."""
        d = {k: self.energies[..., i] for i, k in enumerate(ENERGY_FIELDS)}
        d["total"] = self.energies.sum(axis=-1)
        return d

    def __repr__(self) -> str:
        w, s = self.time.shape
        end = f", t {self.time[0, 0]:g}..{self.time[0, -1]:g} s" if s else ""
        return f"<Trajectory {w} worlds x {s} samples, {self.positions.shape[2]} nodes{end}, every {self.every} steps>"


def _control_arrays(controls, n: int, ticks: int) -> dict[str, np.ndarray]:
    if not isinstance(controls, dict):
        raise TypeError(
            f"rollout: controls must be a dict of arrays (keys {', '.join(CONTROL_KEYS)}), got {described(controls)}"
        )
    out = {}
    for key, value in controls.items():
        if key not in CONTROL_KEYS:
            raise ValueError(f"rollout: controls has an unknown key {key!r} (expected {', '.join(CONTROL_KEYS)})")
        a = np.asarray(value)
        if a.dtype.kind not in ("b" if key == "backward" else "iuf"):
            raise TypeError(
                f"rollout: controls[{key!r}] must be an array of "
                f"{'bools' if key == 'backward' else 'real numbers'}, got dtype {a.dtype}"
            )
        try:
            a = np.broadcast_to(a, (n, ticks))
        except ValueError:
            raise ValueError(
                f"rollout: controls[{key!r}] must have shape (worlds, ticks) = ({n}, {ticks}) "
                f"(or broadcast to it), got {a.shape}"
            ) from None
        out[key] = _checked(key, a, f"controls[{key!r}]")
    return out


def _checked(key: str, a: np.ndarray, name: str, where: str = "") -> np.ndarray:
    if key == "backward":
        return a.astype(bool)
    a = a.astype(np.float64)
    if np.isinf(a).any():
        raise ValueError(f"rollout: {name} must be finite (or NaN: unchanged){where}, got {a[np.isinf(a)][0]}")
    if key == "gear":
        lo, hi = GEAR_RANGE
        bad = ~np.isnan(a) & ((a < lo) | (a > hi))
        if bad.any():
            idx = tuple(int(i) for i in np.argwhere(bad)[0])
            raise ValueError(
                f"rollout: {name}[{', '.join(map(str, idx))}] must be a duty in [{lo}, {hi}] (or NaN)"
                f"{where}, got {a[idx]:g}"
            )
    return a


def _apply(handles, values: dict[str, np.ndarray], col) -> None:
    """Applies one tick's controls (column ``col`` of (W, ticks) arrays, or (W,) arrays for
    ``col`` None) to the driven millipedes, in one call over them: NaN turn or gear leaves it
    as it is."""

    def column(key, dtype):
        a = values.get(key)
        if a is None:
            return None
        return np.ascontiguousarray(a[:, col] if col is not None else a, dtype=dtype)

    _core._rollout_apply(handles, column("turn", np.float64), column("gear", np.float64), column("backward", bool))


def rollout(
    worlds,
    controls: dict[str, Any] | None = None,
    seconds: float | None = None,
    steps: int | None = None,
    every: int | None = None,
    policy: Callable[[Observation], dict | None] | None = None,
    threads: int | None = None,
    millipede: int = 0,
) -> Trajectory:
    """Steps ``worlds`` (a list of World sharing dt and control_period) for ``seconds`` [s]
    (rounded to whole steps, as World.run) or ``steps`` physics steps (exactly one of the
    two), in control ticks, driven by ``controls`` (a dict of (worlds, ticks) arrays: turn
    [rad], gear [duty], backward [bool]) or ``policy`` (called once per tick with an
    :class:`Observation`, returning a dict of (worlds,) arrays), on ``threads`` threads (None:
    one per core, at most one per world); samples the millipede ``millipede`` (default 0) of
    each world every ``every`` physics steps (a multiple of the tick; default one tick) and
    returns a :class:`Trajectory` (module docstring). Bad input is a TypeError or ValueError
    naming the argument before any world steps."""
    if isinstance(worlds, mp.World) or not isinstance(worlds, (list, tuple)):
        raise TypeError(f"rollout: worlds must be a list of World, got {described(worlds)}")
    worlds = list(worlds)
    if not worlds:
        raise ValueError("rollout: worlds must hold at least one World (got an empty list)")
    for i, w in enumerate(worlds):
        if not isinstance(w, mp.World):
            raise TypeError(f"rollout: worlds[{i}] must be a World, got {described(w)}")
    if len({id(w) for w in worlds}) != len(worlds):
        raise ValueError("rollout: worlds must not hold a World twice (each is stepped by one thread)")
    dt, period = worlds[0].params.dt, worlds[0].params.control_period
    for i, w in enumerate(worlds):
        if w.params.dt != dt or w.params.control_period != period:
            raise ValueError(
                f"rollout: every world must share dt and control_period (worlds[0]: {dt:g} s, "
                f"{period:g} s; worlds[{i}]: {w.params.dt:g} s, {w.params.control_period:g} s)"
            )
    millipede = int_argument(millipede, "rollout: millipede", minimum=0)
    handles = []
    for i, w in enumerate(worlds):
        ms = w.millipedes
        if millipede >= len(ms):
            raise ValueError(f"rollout: millipede = {millipede} but worlds[{i}] has {len(ms)} millipedes")
        handles.append(ms[millipede])
    if (seconds is None) == (steps is None):
        raise ValueError("rollout: give exactly one of seconds and steps")
    if seconds is not None:
        seconds = real_argument(seconds, "rollout: seconds [s]", minimum=0.0, maximum=1e9)
        total = worlds[0].steps_for(seconds)
    else:
        total = int_argument(steps, "rollout: steps", minimum=0, maximum=2**40)
    tick = max(1, int(round(period / dt)))
    if every is None:
        every = tick
    every = int_argument(every, "rollout: every [steps]", minimum=1)
    if every % tick:
        raise ValueError(f"rollout: every must be a multiple of the control tick ({tick} steps), got {every}")
    if controls is not None and policy is not None:
        raise ValueError("rollout: give controls or policy, not both")
    if policy is not None and not callable(policy):
        raise TypeError(f"rollout: policy must be callable (policy(obs) -> dict), got {described(policy)}")
    threads = _threads_argument(threads, len(worlds), "rollout: threads")
    n = len(worlds)
    ticks = -(-total // tick)
    given = _control_arrays(controls, n, ticks) if controls is not None else {}
    applied = {k: np.full((n, ticks), np.nan) for k in ("turn", "gear")}
    applied["backward"] = np.zeros((n, ticks), dtype=bool)

    samples = total // every + 1
    segs = np.array([m.segments for m in handles])
    N = int(segs.max())
    out = Trajectory(
        time=np.zeros((n, samples)),
        positions=np.full((n, samples, N, 3), np.nan),
        velocities=np.full((n, samples, N, 3), np.nan),
        headings=np.full((n, samples, N), np.nan),
        leg_angles=np.full((n, samples, N, 2), np.nan),
        leg_stance=np.zeros((n, samples, N, 2), dtype=bool),
        energies=np.zeros((n, samples, 5)),
        brain_mode=np.empty((n, samples), dtype=object),
        gear=np.zeros((n, samples)),
        controls=applied,
        states=[],
        every=every,
        tick=tick,
        segments=segs,
    )

    slots = {
        "time": out.time,
        "positions": out.positions,
        "velocities": out.velocities,
        "headings": out.headings,
        "leg_angles": out.leg_angles,
        "leg_stance": out.leg_stance,
        "energies": out.energies,
        "gear": out.gear,
    }

    def sample(s):  # one call over the worlds (bindings/python/expose_rollout.cpp)
        out.brain_mode[:, s] = _core._rollout_sample(worlds, handles, s, slots)

    python_modes = any(_has_python_modes(w) for w in worlds)
    driven = controls is not None or policy is not None
    # ticks at which a given control changes something (a policy needs every tick); between
    # them and the samples the worlds go in one call of many ticks
    if policy is not None or ticks == 0:
        active = np.ones(ticks, dtype=bool)
    else:
        active = np.zeros(ticks, dtype=bool)
        for key, a in given.items():
            active |= np.ones(ticks, dtype=bool) if key == "backward" else ~np.isnan(a).all(axis=0)
    next_active = np.full(ticks + 1, ticks)  # the first active tick at or after each tick
    for k in range(ticks - 1, -1, -1):
        next_active[k] = k if active[k] else next_active[k + 1]
    sample(0)
    done, t, s = 0, 0, 1
    while done < total:
        if driven and active[t]:
            n_steps = min(tick, total - done)
        else:  # up to the next sample or the next tick with a control, whichever is first
            upto = min(total, (done // every + 1) * every, next_active[t] * tick if driven else total)
            n_steps = max(min(tick, total - done), upto - done)
        if driven and active[t]:
            if policy is not None:
                got = policy(Observation(t, worlds, handles))
                if got is not None:
                    if not isinstance(got, dict):
                        raise TypeError(f"rollout: policy must return a dict of controls or None, got {described(got)}")
                    values = {}
                    for key, value in got.items():
                        if key not in CONTROL_KEYS:
                            raise ValueError(
                                f"rollout: policy returned an unknown key {key!r} (expected {', '.join(CONTROL_KEYS)})"
                            )
                        a = np.asarray(value)
                        if a.shape == (n,) and a.dtype == (bool if key == "backward" else np.float64):
                            values[key] = _checked(key, a, f"policy's {key!r}", f" at tick {t}")
                            continue  # the usual case, without broadcasting
                        if a.dtype.kind not in ("b" if key == "backward" else "biuf"):
                            raise TypeError(
                                f"rollout: policy's {key!r} at tick {t} must be numbers, got dtype {a.dtype}"
                            )
                        try:
                            a = np.broadcast_to(a, (n,))
                        except ValueError:
                            raise ValueError(
                                f"rollout: policy's {key!r} at tick {t} must have shape ({n},), got {a.shape}"
                            ) from None
                        values[key] = _checked(key, a, f"policy's {key!r}", f" at tick {t}")
                    _apply(handles, values, None)
                    for key, a in values.items():
                        applied[key][:, t] = a
            else:
                _apply(handles, given, t)
                for key, a in given.items():
                    applied[key][:, t] = a[:, t]
        step_worlds(worlds, n_steps, threads=threads, python_modes=python_modes)
        done += n_steps
        t = -(-done // tick)
        if done % every == 0 and s < samples:
            sample(s)
            s += 1
    out.states = [w.get_state() for w in worlds]
    return out
