"""World.profile: per-stage timers of the step (like Box2D's b2Profile), opt-in."""

import pytest

import millipede as mp

# the stages in the order a step runs them (millipede/world.hpp, Stage)
STAGES = ["checkpoint", "index", "control", "near", "legs", "mechanics", "headings", "check", "other", "legless"]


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
    for name in ["checkpoint", "control", "near", "legs", "mechanics", "loads", "solve", "update", "headings", "check"]:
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


def test_profile_counts_the_steps_solved_again_for_speculative_contacts():
    # in the open nothing is solved twice; among obstacles at 12 ms some speculative contacts
    # (predicted from dt^2 |f| / m away) are not reached and their steps solved again
    from millipede import scenes

    w = walking_world(True)
    open_field = mp.World(mp.WorldParams(dt=0.012, implicit_bending=True))
    open_field.add_millipede(random_legs=True, brain=False)
    open_field.profiling = True
    open_field.step(500)
    assert open_field.profile.resolves == 0
    w = scenes.forage(
        obstacles=16, food=8, half_size=0.3, seed=4, dt=0.012, world=mp.WorldParams(implicit_bending=True)
    )
    w.profiling = True
    w.step(1500)
    p = w.profile
    assert 0 < p.resolves < p.steps * len(w.millipedes)
    assert p.as_dict()["resolves"] == p.resolves and f"resolves={p.resolves}" in repr(p)


def test_the_stages_are_the_profile_fields_in_run_order():
    # the dict lists the stages in the order a step runs them, then the mechanics' parts
    d = walking_world(True).profile.as_dict()
    names = [k for k in d if k in STAGES]
    assert names == STAGES


def test_two_bodies_time_their_index():
    w = mp.World(mp.WorldParams(seed=3))
    w.add_millipede(random_legs=True, brain=False)
    w.add_millipede(position=(0.0, 0.2), random_legs=True, brain=False)
    w.profiling = True
    w.step(100)
    assert w.profile.index > 0.0
