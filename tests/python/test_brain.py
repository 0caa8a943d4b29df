"""Perception and the brain: smell, touch, modes and their priorities, food and events."""

import math

import numpy as np
import pytest

import millipede as mp


def walker(seed=2, **params):
    w = mp.World(mp.WorldParams(seed=seed))
    m = w.add_millipede(mp.MillipedeParams(**params), random_legs=True)
    return w, m


def test_it_smells_food_tracks_it_and_eats_it():
    w, m = walker()
    food = w.add_food((0.25, 0.15), amount=2.0)
    assert [f.id for f in w.food] == [food] and w.food[0].position == (0.25, 0.15)
    modes = set()
    for _ in range(400):
        w.step(100)
        modes.add(m.brain_mode)
        if w.events:
            break
    assert w.events, "never ate"
    e = w.events[0]
    assert (e.kind, e.millipede, e.food) == ("ate", 0, food) and 0 < e.time <= w.time
    assert w.food == []
    assert "track_food" in modes
    head = m.positions[0, :2]
    assert np.hypot(*(head - (0.25, 0.15))) < 0.03


def test_avoid_interrupts_track_food_and_track_food_interrupts_random_walk():
    w, m = walker(seed=3)
    w.step(100)
    assert m.brain_mode == "random_walk"  # nothing to smell, nothing to touch
    w.add_food((0.25, 0.0))
    w.step(40)
    assert m.brain_mode == "track_food"
    w.add_obstacle(mp.Box(center=(0.035, 0.0, 0.05), half_extents=(0.005, 0.2, 0.05)))
    w.step(40)
    assert m.perception.touch[0] and m.perception.touch[1]
    assert m.antenna_touch.tolist() == [True, True] and m.antenna_touch.base is m
    assert m.brain_mode == "avoid_obstacle"
    d = m.perception.touch_distance[0]
    assert 0.0 < d < mp.MillipedeParams().antenna_length


class Flee(mp.BrainMode):
    """A user mode above track_food: fires when its trigger is set, and turns round."""

    name = "flee_predator"
    priority = 15

    def __init__(self):
        self.trigger = False
        self.calls = 0

    def wants_control(self, p):
        return self.trigger

    def control(self, p, brain):
        self.calls += 1
        brain.set_objective_turn(math.pi)


def test_a_user_mode_above_track_food_takes_over_when_its_trigger_fires():
    w, m = walker(seed=4)
    flee = Flee()
    m.add_brain_mode(flee)
    w.add_food((0.25, 0.0))
    w.step(60)
    assert m.brain_mode == "track_food" and flee.calls == 0
    flee.trigger = True
    w.step(60)
    assert m.brain_mode == "flee_predator" and flee.calls > 0
    assert m.objective_turn > 2.5  # turning round
    # avoid_obstacle (20) still beats it
    w.add_obstacle(mp.Box(center=(0.035, 0.0, 0.05), half_extents=(0.005, 0.2, 0.05)))
    w.step(60)
    assert m.brain_mode == "avoid_obstacle"


def test_a_mode_that_raises_leaves_the_world_as_it_was():
    class Broken(mp.BrainMode):
        name, priority = "broken", 50

        def wants_control(self, p):
            raise RuntimeError("boom")

    w, m = walker()
    every = round(w.params.control_period / w.params.dt)  # steps between control ticks
    w.step(every // 2)
    m.add_brain_mode(Broken())
    with pytest.raises(RuntimeError, match="boom"):
        w.step(10 * every)
    # the next control tick is at step `every`: the world stopped there, as a twin without
    # the broken mode after `every` steps
    twin, tm = walker()
    twin.step(every)
    assert every > 1 and w.step_count == every
    np.testing.assert_array_equal(m.positions, tm.positions)
    np.testing.assert_array_equal(m.leg_angles, tm.leg_angles)


def test_without_a_brain_it_walks_straight_on():
    w = mp.World()
    m = w.add_millipede(random_legs=True, brain=False)
    w.add_food((0.0, 0.1))
    w.step(3000)
    assert m.brain_mode == "none" and not m.has_brain
    assert abs(m.positions[0, 1]) < 0.01
    with pytest.raises(ValueError, match="no brain"):
        m.add_brain_mode(Flee())


def test_same_seed_same_random_walk_bitwise():
    def run():
        w, m = walker(seed=9)
        w.add_food((0.2, -0.1))
        w.step(4000)
        return w.get_state()

    assert run() == run()


@pytest.mark.parametrize(
    "call, field, value",
    [
        (lambda w: w.add_food((math.nan, 0.0)), "position[0]", "nan"),
        (lambda w: w.add_food((0.0, 0.0), amount=0.0), "amount", "0"),
        (lambda w: w.add_food((0.0, 0.0), amount=-1.0), "amount", "-1"),
        (lambda w: mp.MillipedeParams(smell_range=-0.1), "MillipedeParams.smell_range", "-0.1"),
        (lambda w: mp.MillipedeParams(antenna_length=0.0), "MillipedeParams.antenna_length", "0"),
        (lambda w: mp.WorldParams(control_period=0.0), "WorldParams.control_period", "0"),
    ],
)
def test_bad_perception_input_raises_value_error(call, field, value):
    with pytest.raises(ValueError) as e:
        call(mp.World())
    assert field in str(e.value) and value in str(e.value)


def _distances_from_start(params, seed, seconds):
    w = mp.World(mp.WorldParams(seed=seed))
    m = w.add_millipede(params, random_legs=True)
    every = round(1.0 / w.params.dt)
    d = []
    for _ in range(int(seconds)):
        w.step(every)
        d.append(float(np.hypot(*m.positions[0, :2])))
        assert m.brain_mode == "random_walk"  # nothing to smell or touch out here
    return np.array(d), m


def test_the_random_walk_keeps_to_its_home_range():
    # with nothing to smell, a home range keeps the search round the start; without one
    # the random walk drifts off (its turns of +-60 degrees every ~3 s leave it nearly straight)
    near, m = _distances_from_start(mp.MillipedeParams(home_range=0.3), seed=1, seconds=300)
    far, _ = _distances_from_start(mp.MillipedeParams(home_range=0.0), seed=1, seconds=300)
    assert near.max() < 0.8 and near[150:].mean() < 0.45
    assert far.max() > 1.5
    # the home vector the brain sees is the way back to the start: after 300 s and ~60 m
    # of path, the path integrator is measured 0.52 mm off the head's true position (the
    # distance home 0.02 mm off)
    p = m.perception
    head = m.positions[0, :2]
    assert p.home_distance == pytest.approx(np.hypot(*head), abs=2e-3)
    assert p.position == pytest.approx(tuple(head), abs=2e-3)


def test_a_millipede_that_makes_no_progress_backs_up():
    # a legless body cannot walk: after stuck_time without moving stuck_distance, the brain
    # backs up (avoid_obstacle, walking backward) for back_off_time, then tries again
    def world(**params):
        w = mp.World()
        return w, w.add_millipede(mp.MillipedeParams(legs=False, **params))

    w, m = world()
    p = m.params
    w.step(round((p.stuck_time - 0.2) / w.params.dt))
    assert m.brain_mode == "random_walk" and not m.walking_backward
    w.step(round(0.4 / w.params.dt))
    assert m.brain_mode == "avoid_obstacle" and m.walking_backward
    w.step(round((p.back_off_time + 0.2) / w.params.dt))
    assert m.brain_mode == "random_walk" and not m.walking_backward
    # switched off
    w, m = world(stuck_distance=0.0)
    w.step(round(3 * p.stuck_time / w.params.dt))
    assert m.brain_mode == "random_walk" and not m.walking_backward
    with pytest.raises(ValueError, match="stuck_time"):
        mp.MillipedeParams(stuck_time=0.0)
    with pytest.raises(ValueError, match="home_range"):
        mp.MillipedeParams(home_range=-1.0)


def test_the_papers_rule_turns_away_where_wall_following_turns_toward():
    # one contact near the tip of the left antenna of a body that cannot move (legless): the
    # paper's rule (the default, follow_walls=False) turns away from it by avoid_turn; wall
    # following turns toward it, to bring the contact in to follow_fraction of the antenna
    def objective(**params):
        w = mp.World()
        m = w.add_millipede(mp.MillipedeParams(legs=False, stuck_distance=0.0, **params))
        p = m.params
        head, psi = m.positions[0], m.headings[0]
        a = psi + p.antenna_angle
        tip = head[:2] + 0.85 * p.antenna_length * np.array([math.cos(a), math.sin(a)])
        w.add_obstacle(mp.Box(center=(tip[0], tip[1], 0.01), half_extents=(0.0015, 0.0015, 0.02), yaw=psi))
        w.step(round(0.1 / w.params.dt))
        assert m.brain_mode == "avoid_obstacle"
        assert m.perception.touch == (True, False)
        return m.objective_turn, p.avoid_turn

    turn, avoid = objective(back_off_distance=0.0)  # the default: the paper's rule
    assert turn == pytest.approx(-avoid, abs=1e-9)  # away: to the right
    turn, avoid = objective(follow_walls=True)
    assert 0.0 < turn < 0.5 * avoid  # toward: the contact is beyond follow_fraction


# issue 28: the paper's behaviours, on placements drawn from seeds of this file ------------


def _study():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "behaviour_study.py"
    spec = importlib.util.spec_from_file_location("behaviour_study", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("seed", [71001, 71002, 71003, 71004])
def test_avoid_obstacle_is_in_control_whenever_an_antenna_touches(seed):
    """An obstacle between head and food: at every control tick at which an antenna touches,
    avoid_obstacle steers, whatever food is smelled (the paper's priority); the food behind
    it is reached within 180 s. (Before: track_food took over with the food on the free side
    while the other antenna still touched: 9% of the touching ticks.)"""
    r = _study().priority_trial(seed, {})
    assert r["touching"] > 0
    assert r["avoid"] == r["touching"], r["other"]
    assert r["ate"] is not None


def test_food_in_the_open_off_to_one_side_is_reached():
    """Food 15-30 cm away at 45-90 degrees off the heading, 10 placements: reached within
    90 s in at least 9 (the issue's bar, 90%; measured: 10 of these 10, 31 of seeds
    72001-72032, 45 of 48 in behaviour_study.py; with turn_radius 0 (plain pursuit) 30 of 32
    and 41 of 48, the rest circling the food)."""
    study = _study()
    rows = [study.open_trial(seed, {}) for seed in range(72001, 72011)]
    assert sum(r["ate"] is not None for r in rows) >= 9, [r for r in rows if r["ate"] is None]


def test_food_inside_the_turning_circle_is_approached_wide():
    """The track_food rule itself: food inside the circle of turn_radius on its side is not
    turned toward (the objective is straight on); outside it, it is."""
    w = mp.World(mp.WorldParams(seed=2))
    w.add_food((0.04, 0.08))  # 8.9 cm at 63 degrees: inside 2 R sin b = 17.8 cm
    m = w.add_millipede(mp.MillipedeParams(legs=False, stuck_distance=0.0))
    w.step(1)
    assert m.brain_mode == "track_food" and m.objective_turn == 0.0
    w = mp.World(mp.WorldParams(seed=2))
    w.add_food((0.04, 0.08))
    m = w.add_millipede(mp.MillipedeParams(legs=False, stuck_distance=0.0, turn_radius=0.0))
    w.step(1)
    assert m.objective_turn == pytest.approx(m.perception.food_bearing)


def test_the_default_brain_turns_away_from_the_first_touch():
    """The first single-antenna touch of 10 approaches (a cylinder across one side of the
    head's path): the objective turns to the other side every time (before, with wall
    following the default, toward the obstacle: 15 of 15)."""
    study = _study()
    rows = [study.touch_trial(seed, {}) for seed in range(73001, 73011)]
    single = [r for r in rows if r["away"] is not None]
    assert len(single) >= 7, rows
    assert all(r["away"] for r in single), single
