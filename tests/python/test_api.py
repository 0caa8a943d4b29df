"""The public contract of ../shared/API.md for the body: names, defaults, errors, state."""

import math
import pickle

import numpy as np
import pytest

import millipede as mp


def test_params_are_keyword_constructible_with_si_defaults():
    p = mp.MillipedeParams(segments=12)
    assert p.segments == 12 and p.segment_length == 0.01 and p.segment_mass == 0.002
    assert mp.MillipedeParams() == mp.MillipedeParams()
    assert mp.MillipedeParams().replace(segments=5).segments == 5
    wp = mp.WorldParams(dt=1e-3, integrator="implicit", backend="native", gravity=9.81, seed=0)
    assert wp.integrator == "implicit" and wp.backend == "native" and wp.seed == 0
    assert pickle.loads(pickle.dumps(wp)) == wp
    assert "segment_mass=0.002" in repr(p)


def test_every_field_has_a_docstring_with_a_default():
    for cls in (mp.MillipedeParams, mp.WorldParams):
        for name, doc in cls.fields():
            assert "Default" in doc, (cls.__name__, name)
            assert getattr(cls, name).__doc__ == doc


@pytest.mark.parametrize(
    "make, field, value",
    [
        (lambda: mp.MillipedeParams(segments=1), "MillipedeParams.segments", "1"),
        (lambda: mp.MillipedeParams(segment_mass=0.0), "MillipedeParams.segment_mass", "0"),
        (lambda: mp.MillipedeParams(segment_mass=-2.0), "MillipedeParams.segment_mass", "-2"),
        (lambda: mp.MillipedeParams(spring_stiffness=-1.0), "MillipedeParams.spring_stiffness", "-1"),
        (lambda: mp.MillipedeParams(spring_stiffness=math.inf), "MillipedeParams.spring_stiffness", "inf"),
        (lambda: mp.MillipedeParams(spring_damping=math.nan), "MillipedeParams.spring_damping", "nan"),
        (lambda: mp.MillipedeParams(segment_length=-0.01), "MillipedeParams.segment_length", "-0.01"),
        (lambda: mp.WorldParams(dt=0.0), "WorldParams.dt", "0"),
        (lambda: mp.WorldParams(dt=-1.0), "WorldParams.dt", "-1"),
        (lambda: mp.WorldParams(dt=math.nan), "WorldParams.dt", "nan"),
        (lambda: mp.WorldParams(integrator="rk4"), "WorldParams.integrator", "rk4"),
        (lambda: mp.WorldParams(backend="ode"), "WorldParams.backend", "ode"),
        (lambda: mp.World().add_millipede(position=(math.nan, 0.0)), "position[0]", "nan"),
        (lambda: mp.World().add_millipede(position=(0.0, 0.0, math.inf)), "height", "inf"),
        (lambda: mp.World().add_millipede(heading=math.nan), "heading", "nan"),
        (lambda: mp.World().step(-1), "n", "-1"),
    ],
)
def test_bad_input_raises_value_error_naming_field_and_value(make, field, value):
    with pytest.raises(ValueError) as e:
        make()
    assert field in str(e.value) and value in str(e.value)


def test_bad_assignment_is_refused_and_the_old_value_kept():
    p = mp.MillipedeParams()
    with pytest.raises(ValueError, match="segment_mass"):
        p.segment_mass = -1.0
    assert p.segment_mass == 0.002
    with pytest.raises(TypeError):
        p.segments = "many"
    with pytest.raises(TypeError, match="unexpected keyword"):
        mp.MillipedeParams(segmnets=3)


def test_nan_positions_are_refused():
    w = mp.World()
    m = w.add_millipede(mp.MillipedeParams(segments=4))
    x = np.array(m.positions)
    x[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"positions\[2, 1\].*nan"):
        m.set_positions(x)
    with pytest.raises(ValueError, match=r"\(4, 3\)"):
        m.set_positions(np.zeros((3, 3)))
    assert np.isfinite(m.positions).all()


def test_state_round_trip_is_bitwise_and_foreign_blobs_are_refused():
    def world(segments=10):
        w = mp.World(mp.WorldParams(seed=3))
        w.add_millipede(mp.MillipedeParams(segments=segments), position=(0, 0, 0.04), heading=0.5)
        return w

    a = world()
    a.step(300)
    blob = a.get_state()
    assert isinstance(blob, bytes)
    a.step(300)
    b = world()
    b.set_state(blob)
    b.step(300)
    assert b.get_state() == a.get_state()
    np.testing.assert_array_equal(a.millipedes[0].positions, b.millipedes[0].positions)
    with pytest.raises(ValueError, match="MillipedeParams.segments"):
        world(segments=11).set_state(blob)
    with pytest.raises(ValueError, match="state"):
        world().set_state(b"junk")


def test_divergence_raises_simulation_error_and_keeps_the_last_finite_state():
    p = mp.MillipedeParams(legs=False)
    limit = math.sqrt(p.segment_mass / p.spring_stiffness)
    w = mp.World(mp.WorldParams(integrator="explicit", dt=20 * limit, gravity=0.0, ground=False))
    m = w.add_millipede(p, position=(0.0, 0.0, 1.0))
    x = np.array(m.positions)
    x[:, 1] += 1e-3 * np.sin(np.arange(p.segments) * 1.7)
    m.set_positions(x)
    with pytest.raises(mp.SimulationError) as e:
        w.step(10_000)
    assert isinstance(e.value, RuntimeError)
    assert "diverged" in str(e.value) and e.value.millipede == 0
    assert e.value.time == w.time
    assert np.isfinite(m.positions).all() and np.isfinite(m.velocities).all()


class _Counting(mp.BrainMode):
    """A user mode that never takes control and counts how often it is asked."""

    name, priority = "counting", 5

    def __init__(self):
        super().__init__()
        self.asked = 0

    def wants_control(self, p):
        self.asked += 1
        return False

    def control(self, p, brain):
        pass


def _walker_and_faller(max_speed, seed):
    # a walking millipede with a brain (and a user mode that counts its calls) and, 1 m
    # away, a legless body dropped from 1 m: its speed grows step by step, g t, so
    # max_speed sets the step that fails
    w = mp.World(mp.WorldParams(seed=seed, max_speed=max_speed))
    m = w.add_millipede(random_legs=True)
    mode = _Counting()
    m.add_brain_mode(mode)
    w.add_millipede(mp.MillipedeParams(legs=False), position=(0.0, 1.0, 1.0), brain=False)
    return w, m, mode


@pytest.mark.parametrize("seed", [23, 5, 41])
def test_a_failure_deep_in_one_call_keeps_the_state_before_it_and_asks_no_mode_twice(seed):
    # the rollback replays the good steps since its last checkpoint (design.md, "Rollback"):
    # a step failing far from one leaves the state a step-by-step run had before it, and the
    # replay asks no brain mode again. The threshold: between the falling body's speeds at
    # two steps, above every speed the walker reaches, at a step far from a checkpoint.
    probe, walker, _ = _walker_and_faller(1e8, seed)
    every = round(probe.params.control_period / probe.params.dt)
    faller = probe.millipedes[1]
    fastest_walker, falling = 0.0, []
    for _ in range(200):
        probe.step()
        fastest_walker = max(fastest_walker, float(np.linalg.norm(walker.velocities, axis=1).max()))
        falling.append(float(np.linalg.norm(faller.velocities, axis=1).max()))
    assert every >= 4
    # the step before a control tick (every - 2 steps replayed from the checkpoint after the
    # last tick) that a replay from the checkpoints taken every 32 steps alone would reach
    # across a control tick (asking the user mode again)
    target = next(
        s
        for s in range(120, 200)
        if s % every == every - 1 and any(t % every == 0 for t in range(32 * (s // 32) + 1, s))
    )
    assert falling[target - 1] < falling[target] and falling[target - 1] > 1.2 * fastest_walker
    assert all(falling[s] < falling[target - 1] for s in range(target - 1))  # (still falling)
    threshold = 0.5 * (falling[target - 1] + falling[target])
    one, om, omode = _walker_and_faller(threshold, seed)
    before = None
    for _ in range(target + 1):
        before = one.get_state()
        try:
            one.step()
        except mp.SimulationError as e:
            assert e.millipede == 1
            break
    assert one.step_count == target
    bulk, bm, bmode = _walker_and_faller(threshold, seed)
    with pytest.raises(mp.SimulationError) as e:
        bulk.step(10_000)
    assert e.value.millipede == 1
    assert bulk.step_count == target and e.value.time == pytest.approx(target * bulk.params.dt)
    assert bulk.get_state() == before
    np.testing.assert_array_equal(bm.positions, om.positions)
    assert bmode.asked == omode.asked == (target - 1) // every + 1


def test_millipedes_are_listed_in_insertion_order():
    w = mp.World()
    a = w.add_millipede(mp.MillipedeParams(segments=3))
    b = w.add_millipede(mp.MillipedeParams(segments=4), position=(0.5, 0.0))
    assert [m.segments for m in w.millipedes] == [3, 4]
    assert w.millipedes[0] is a and w.millipedes[1] is b
    assert [m.index for m in w.millipedes] == [0, 1]


def test_time_counts_steps():
    w = mp.World(mp.WorldParams(dt=2e-3))
    w.add_millipede()
    w.step(250)
    assert w.step_count == 250 and w.time == pytest.approx(0.5, rel=0, abs=1e-15)
