"""mp.rollout: many worlds driven by per-tick controls or a batched policy (issue 31)."""

import math

import numpy as np
import pytest

import millipede as mp
from millipede import scenes
from millipede.rollout import Observation


def forage_worlds(n, **kw):
    return [scenes.forage(obstacles=6, food=6, half_size=0.5, seed=s, **kw) for s in range(n)]


def alone(world, controls, total, tick):
    """The reference: one world stepped by itself, tick by tick, the controls applied first."""
    m = world.millipedes[0]
    samples = [m.positions.copy()]
    done, t = 0, 0
    while done < total:
        if "turn" in controls and not math.isnan(controls["turn"][t]):
            m.set_objective_turn(float(controls["turn"][t]))
        if "gear" in controls and not math.isnan(controls["gear"][t]):
            m.set_gear(float(controls["gear"][t]))
        if "backward" in controls:
            m.walking_backward = bool(controls["backward"][t])
        k = min(tick, total - done)
        world.step(k)
        done += k
        t += 1
        samples.append(m.positions.copy())
    return np.array(samples), world.get_state()


def test_controls_are_bitwise_those_of_each_world_alone_on_any_thread_count():
    n, total = 6, 305  # not a multiple of the 10-step tick: the last tick is shorter
    ticks = 31
    rng = np.random.default_rng(1)
    controls = {
        "turn": rng.uniform(-1, 1, (n, ticks)),
        "gear": rng.uniform(0.3, 0.8, (n, ticks)),
        "backward": rng.uniform(0, 1, (n, ticks)) < 0.2,
    }
    controls["turn"][:, ::3] = np.nan  # NaN: unchanged
    runs = []
    for threads in (1, 2):
        worlds = forage_worlds(n)
        runs.append(mp.rollout(worlds, controls=controls, steps=total, threads=threads))
    a, b = runs
    assert a.positions.shape == (n, ticks, 20, 3)  # samples at 0, 10, ..., 300 (305 not sampled)
    assert np.array_equal(a.positions, b.positions) and a.states == b.states
    assert np.array_equal(a.energies, b.energies)
    for i, w in enumerate(forage_worlds(n)):
        pos, state = alone(w, {k: v[i] for k, v in controls.items()}, total, 10)
        assert np.array_equal(a.positions[i], pos[:ticks])
        assert a.states[i] == state
    assert np.array_equal(np.isnan(a.controls["turn"]), np.isnan(controls["turn"]))
    assert a.time[0, 1] == pytest.approx(10 * w.params.dt)


def test_a_batched_policy_is_called_once_per_tick_and_is_bitwise_each_world_alone():
    n = 5
    calls = []

    def policy(obs):
        calls.append(obs.tick)
        assert obs.position.shape == (n, 3) and obs.smells_food.shape == (n,)
        return {"turn": np.where(obs.smells_food, obs.food_bearing, 0.1), "gear": np.full(n, 0.5)}

    worlds = forage_worlds(n)
    r = mp.rollout(worlds, policy=policy, seconds=0.5, every=50, threads=2)
    assert calls == list(range(25))  # 0.5 s / 20 ms ticks
    assert r.positions.shape[1] == 6 and r.time[0, -1] == pytest.approx(0.5)
    # the same turns, given as controls to each world alone
    for i, w in enumerate(forage_worlds(n)):
        pos, state = alone(w, {"turn": r.controls["turn"][i], "gear": r.controls["gear"][i]}, 250, 10)
        assert np.array_equal(r.positions[i], pos[::5])
        assert r.states[i] == state


def test_gear_and_backward_take_effect():
    worlds = forage_worlds(2)
    r = mp.rollout(worlds, controls={"gear": np.array([[0.3], [0.8]])}, steps=20)
    # the slower gear at once, the faster one shifted into at gear_shift_rate (0.17 a second)
    assert r.gear[1, -1] == pytest.approx(0.8)
    assert r.gear[0, -1] == pytest.approx(0.75 - 0.17 * 20 * worlds[0].params.dt)
    assert worlds[0].millipedes[0].gear_set == pytest.approx(0.3)


def test_named_energies_and_shapes():
    worlds = forage_worlds(2)
    r = mp.rollout(worlds, seconds=0.2, every=20)
    assert set(r.energy) == {"kinetic", "spring", "gravity", "ground", "legs", "total"}
    e = worlds[1].millipedes[0].energy()
    assert r.energy["kinetic"][1, -1] == e.kinetic and r.energy["total"][1, -1] == pytest.approx(e.total)
    assert r.leg_stance.dtype == bool and r.leg_angles.shape == (2, 6, 20, 2)
    assert len(repr(r)) < 300


def test_python_brain_modes_step_on_python_threads_bitwise():
    class Left(mp.BrainMode):
        name, priority = "left", 100

        def wants_control(self, p):
            return True

        def control(self, p, brain):
            brain.set_objective_turn(0.3)

    def make():
        ws = forage_worlds(3)
        for w in ws:
            w.millipedes[0].add_brain_mode(Left())
        return ws

    a = mp.rollout(make(), steps=200, threads=2)
    b = [w for w in make()]
    for w in b:
        w.step(200)
    assert a.states == [w.get_state() for w in b]


def test_worlds_with_different_segments_are_padded():
    w1 = mp.World()
    w1.add_millipede(mp.MillipedeParams(segments=8), brain=False)
    w2 = mp.World()
    w2.add_millipede(mp.MillipedeParams(segments=12), brain=False)
    r = mp.rollout([w1, w2], steps=20)
    assert r.positions.shape == (2, 3, 12, 3)
    assert np.isnan(r.positions[0, :, 8:]).all() and not np.isnan(r.positions[1]).any()


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        (dict(steps=10, seconds=1.0), ValueError, "exactly one of seconds and steps"),
        (dict(steps=10, every=15), ValueError, "every must be a multiple"),
        (dict(steps=10, controls={"gear": [[0.9]]}), ValueError, r"controls\['gear'\]\[0, 0\] must be a duty"),
        (dict(steps=10, controls={"speed": [[1.0]]}), ValueError, "unknown key 'speed'"),
        (dict(steps=30, controls={"turn": np.zeros((2, 2))}), ValueError, r"shape \(worlds, ticks\) = \(2, 3\)"),
        (
            dict(steps=10, policy=lambda o: {"gear": 2.0}),
            ValueError,
            r"policy's 'gear'\[0\] must be a duty.* at tick 0",
        ),
        (dict(steps=10, policy=lambda o: 3), TypeError, "policy must return a dict"),
        (dict(steps=10, policy=3), TypeError, "policy must be callable"),
        (dict(steps=10, threads=0), ValueError, "threads"),
        (dict(steps=-1), ValueError, "steps"),
    ],
)
def test_bad_arguments_are_named(kwargs, error, match):
    with pytest.raises(error, match=match):
        mp.rollout(forage_worlds(2), **kwargs)


def test_bad_worlds_are_named():
    w = forage_worlds(1)[0]
    with pytest.raises(TypeError, match="worlds must be a list"):
        mp.rollout(w, steps=1)
    with pytest.raises(ValueError, match="twice"):
        mp.rollout([w, w], steps=1)
    with pytest.raises(TypeError, match=r"worlds\[1\] must be a World"):
        mp.rollout([w, 3], steps=1)
    with pytest.raises(ValueError, match="share dt"):
        mp.rollout([w, scenes.forage(dt=1e-3)], steps=1)


def test_observation_names_its_fields():
    obs = Observation(0, forage_worlds(1), [w.millipedes[0] for w in forage_worlds(1)])
    with pytest.raises(AttributeError, match="food_bearing"):
        _ = obs.food_angle


def test_ticks_without_a_control_go_in_one_call_bitwise(monkeypatch):
    """Controls that change only at ticks 0 and 50 of 100 (NaN elsewhere), sampled every 5
    ticks: the worlds go to the thread pool once per stretch between a control and a sample
    (22 calls, not 100 one-tick calls), bitwise the trajectory of each world alone stepped
    tick by tick."""
    import sys

    ro = sys.modules["millipede.rollout"]  # (millipede.rollout, the attribute, is the function)
    calls = []
    real = ro.step_worlds

    def counting(worlds, steps, **kw):
        calls.append(steps)
        return real(worlds, steps, **kw)

    monkeypatch.setattr(ro, "step_worlds", counting)
    n, ticks = 3, 100
    gear = np.full((n, ticks), np.nan)
    gear[:, 0], gear[:, 50] = 0.7, 0.3
    turn = np.full((n, ticks), np.nan)
    turn[:, 50] = 0.4
    r = mp.rollout(forage_worlds(n), controls={"gear": gear, "turn": turn}, steps=1000, every=50, threads=2)
    assert sum(calls) == 1000 and len(calls) == 22, calls
    assert calls[:2] == [10, 40]
    for i, w in enumerate(forage_worlds(n)):
        pos, state = alone(w, {"gear": gear[i], "turn": turn[i]}, 1000, 10)
        assert np.array_equal(r.positions[i], pos[::5])
        assert r.states[i] == state
    assert np.array_equal(np.isnan(r.controls["gear"]), np.isnan(gear))


def test_python_threads_take_the_next_world_not_a_fixed_share():
    """step_worlds on Python threads: a world that holds its thread up (its mode waits until
    every other world has been stepped) does not hold up the worlds a fixed share would have
    given that thread: the other thread steps them all (before, world 2 waited behind world 0
    on the same thread, and world 0's wait ran out)."""
    import threading

    from millipede.rollout import step_worlds

    n = 6
    stepped, everyone_else = [], threading.Event()
    lock = threading.Lock()

    class Waits(mp.BrainMode):
        name, priority = "waits", 100

        def __init__(self, k):
            self.k = k

        def wants_control(self, p):
            return True

        def control(self, p, brain):
            if self.k == 0:
                self.waited = everyone_else.wait(timeout=20.0)
            else:
                with lock:
                    if self.k not in stepped:
                        stepped.append(self.k)
                    if len(stepped) == n - 1:
                        everyone_else.set()

    worlds, modes = [], []
    for k, w in enumerate(forage_worlds(n)):
        modes.append(Waits(k))
        w.millipedes[0].add_brain_mode(modes[-1])
        worlds.append(w)
    step_worlds(worlds, 10, threads=2, python_modes=True)
    assert modes[0].waited, "world 0 waited out its time: the worlds behind it on its thread were not stepped"
    assert sorted(stepped) == list(range(1, n))
