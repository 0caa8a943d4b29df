"""World.profile: per-stage timers of the step (like Box2D's b2Profile), opt-in."""

import pytest

import millipede as mp

STAGES = ["control", "near", "legs", "mechanics", "headings", "check", "legless", "other"]


def walking_world(profiling):
    w = mp.World(mp.WorldParams(seed=3))
    w.add_millipede(random_legs=True)
    w.add_obstacle(mp.Box(center=(0.05, 0.0, 0.01), half_extents=(0.01, 0.01, 0.01)))
    w.profiling = profiling
    return w


def test_profile_is_off_and_zero_by_default():
    w = walking_world(False)
    w.step(50)
    assert not w.profiling
    p = w.profile
    assert p.steps == 0
    assert all(v == 0.0 for k, v in p.as_dict().items())


def test_profile_counts_the_steps_and_its_stages_add_up_to_at_most_the_step():
    w = walking_world(True)
    w.step(200)
    p = w.profile
    assert p.steps == 200
    d = p.as_dict()
    assert all(d[k] >= 0.0 for k in d)
    # a walking creature with a brain and an obstacle goes through every stage but 6
    for name in ["control", "near", "legs", "mechanics", "loads", "solve", "update", "headings", "check"]:
        assert d[name] > 0.0, name
    # (the stages are laps of one clock: their sums differ from the whole by rounding alone)
    assert d["loads"] + d["solve"] + d["update"] <= d["mechanics"] * (1 + 1e-9)
    assert sum(d[k] for k in STAGES) <= d["step"] * (1 + 1e-9)
    w.reset_profile()
    assert w.profile.steps == 0 and w.profile.step == 0.0
    w.step(10)
    assert w.profile.steps == 10


def test_turning_profiling_on_resets_it_and_off_stops_it():
    w = walking_world(True)
    w.step(20)
    w.profiling = False
    w.step(20)
    assert w.profile.steps == 20
    w.profiling = True
    assert w.profile.steps == 0


def test_profiling_changes_no_number():
    a, b = walking_world(True), walking_world(False)
    a.step(300)
    b.step(300)
    assert a.get_state() == b.get_state()


def test_profiling_takes_a_bool():
    w = walking_world(False)
    with pytest.raises(TypeError, match="profiling"):
        w.profiling = "yes"
