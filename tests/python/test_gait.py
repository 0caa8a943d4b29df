"""The emergent gait: from random leg starts local rules give a direct, in-phase wave.

These are 16 fixed seeds; benchmarks/gait_study.py runs the 200-start study."""

import json
import math

import numpy as np
import pytest

import millipede as mp
from millipede import analysis, gait


@pytest.mark.parametrize("seed", range(16))
def test_random_starts_converge_to_a_direct_in_phase_wave(seed):
    # measured over seeds 0-23 (20 s each): converged in 1.0-1.5 cycles (the measure's
    # floor is 1.0, its step 0.25), R >= 0.999 on both sides, lag -0.042 to -0.041
    # cycle/leg, |dphi_LR| median 0 (the pair lifts together: pair_lift), speed
    # 0.103-0.109 BL/cycle (docs/gait.md, 200 starts: 1.5 / 1.5 cycles, lag -0.042,
    # |dphi_LR| 0.000, 0.108 BL/cycle)
    run = gait.run_gait(seed=seed, seconds=20.0)
    s = run.summary
    assert s["coherent"], s
    assert run.converged_within <= 2.0
    assert min(s["R_left"], s["R_right"]) >= 0.97
    assert s["direction_left"] == "direct" and s["direction_right"] == "direct"
    for lag in (s["lag_left"], s["lag_right"]):  # direct: the posterior leg steps first
        assert -0.055 <= lag <= -0.040
    assert s["left_right_median_abs_phase"] <= 0.02
    assert 0.098 <= s["speed_body_lengths_per_cycle"] <= 0.115


def test_without_coordination_no_wave_forms():
    run = gait.run_gait(mp.MillipedeParams(leg_coordination=False), seed=0, seconds=20.0)
    assert run.summary["R_left"] < 0.5 and run.summary["R_right"] < 0.5
    assert not run.coherent


def test_collisions_fall_once_the_wave_has_formed():
    run = gait.run_gait(seed=4, seconds=20.0)
    h = run.history
    early = analysis.collisions_per_leg_per_cycle(h, 0.0, 2.0)
    late = analysis.collisions_per_leg_per_cycle(h, 10.0, 20.0)
    # measured: 0.21 contact onsets per leg per cycle in the first 2 s, none in 10-20 s
    # (docs/gait.md, 200 starts: 0.006 over the last 8 cycles)
    assert early > 0.1
    assert late < 0.02


def test_a_90_degree_objective_is_reached_within_5_degrees():
    # measured (docs/gait.md, seeds 0-4): error 0.00 degrees, within 5 degrees after 4.8-7.3
    # s, the tail at most 0.64-0.88 body widths off the head's path (0.88 for this seed)
    t = gait.turn_test(math.pi / 2, seed=1)
    assert t["error_deg"] < 0.5
    assert t["time_to_within_5deg_s"] < 9.0
    assert t["tail_max_lateral_deviation_body_widths"] < 1.2


def test_same_seed_same_gait_bitwise():
    a = gait.run_gait(seed=7, seconds=3.0)
    b = gait.run_gait(seed=7, seconds=3.0)
    np.testing.assert_array_equal(a.history.positions, b.history.positions)
    np.testing.assert_array_equal(a.history.leg_stance, b.history.leg_stance)
    c = gait.run_gait(seed=8, seconds=3.0)
    assert not np.array_equal(a.history.leg_angles, c.history.leg_angles)


def test_leg_arrays_are_views_that_follow_step():
    w = mp.World()
    m = w.add_millipede(random_legs=True)
    angles, stance, hits = m.leg_angles, m.leg_stance, m.leg_collisions
    assert angles.shape == (20, 2) and stance.dtype == np.bool_ and hits.dtype == np.int64
    assert angles.base is m and stance.base is m and not angles.flags.writeable
    before = np.array(angles)
    w.step(100)
    assert not np.array_equal(before, angles)
    assert np.all(np.abs(angles) <= mp.MillipedeParams().leg_swing_limit + 1e-12)


def test_leg_slipping_is_a_view_of_planted_feet_that_slid():
    # MODEL.md 3: a planted foot whose horizontal force reaches foot_friction times its normal
    # load slips; a swinging leg never does. The default walk slips some feet (the two legs of
    # a section, planted at fixed heading, cannot both keep their reach: the feet give); with
    # a friction no force reaches, none slips
    w = mp.World(mp.WorldParams(seed=3))
    m = w.add_millipede(random_legs=True, brain=False)
    slip = m.leg_slipping
    assert slip.shape == (20, 2) and slip.dtype == np.bool_ and slip.base is m and not slip.flags.writeable
    slipped = planted = 0
    for _ in range(400):
        w.step(5)
        assert not np.any(slip & ~m.leg_stance)
        slipped += int(slip.sum())
        planted += int(m.leg_stance.sum())
    assert 0 < slipped < planted
    w2 = mp.World(mp.WorldParams(seed=3))
    m2 = w2.add_millipede(mp.MillipedeParams(foot_friction=100.0), random_legs=True, brain=False)
    for _ in range(100):
        w2.step(5)
        assert not m2.leg_slipping.any()


def test_recorder_samples_every_k_steps():
    w = mp.World()
    w.add_millipede()
    rec = w.add_recorder(0, every=10, seconds=1.0)
    w.step(1000)
    assert rec.samples == 101
    assert rec.times[1] - rec.times[0] == pytest.approx(10 * w.params.dt)
    assert rec.leg_stance.shape == (101, 20, 2) and rec.positions.shape == (101, 20, 3)
    with pytest.raises(ValueError, match="every"):
        w.add_recorder(0, every=0)
    with pytest.raises(ValueError, match="millipede"):
        w.add_recorder(3)


@pytest.mark.parametrize(
    "field, value",
    [
        ("leg_swing_limit", 0.0),
        ("leg_swing_limit", math.pi / 2),
        ("leg_swing_limit", -0.2),
        ("push_speed", -1.0),
        ("swing_speed", 0.0),
        ("leg_length", -0.01),
        ("standing_height", 0.5),
    ],
)
def test_bad_leg_parameters_raise_value_error(field, value):
    with pytest.raises(ValueError, match=f"MillipedeParams.{field}"):
        mp.MillipedeParams(**{field: value})


def test_walking_backward_mirrors_the_gait_and_is_in_the_state():
    w = mp.World(mp.WorldParams(seed=1))
    m = w.add_millipede(random_legs=True, brain=False)
    w.step(5000)
    x0 = m.positions[0, 0]
    m.walking_backward = True
    state = w.get_state()
    w.step(5000)
    assert m.walking_backward
    # measured: 0.220 m forward in the first 10 s (y -10.4 mm), 0.231 m back in the next 10
    # (y -7.9 mm); seeds 2 and 3 end 1.4 and 0.1 mm off the line they started on
    back = x0 - m.positions[0, 0]
    assert back == pytest.approx(x0, rel=0.15)  # backward as fast as it came
    assert abs(m.positions[0, 1]) < 0.02 * (x0 + back)  # along the line it came by
    after = m.positions.copy()
    twin = mp.World(mp.WorldParams(seed=1))
    tm = twin.add_millipede(random_legs=True, brain=False)
    twin.set_state(state)
    assert tm.walking_backward
    twin.step(5000)
    np.testing.assert_array_equal(tm.positions, after)


def test_sweep_run_takes_world_params_as_a_dict_or_json():
    # gait.sweep_run's "world": WorldParams fields of the run; a dt there counts as "dt"
    world = {"dt": 0.004, "implicit_bending": True}
    a = gait.sweep_run({"foot_slip": "coulomb", "seconds": 3.0, "world": world}, 1)
    b = gait.sweep_run({"foot_slip": "coulomb", "seconds": 3.0, "world": json.dumps(world)}, 1)
    direct = gait.run_gait(
        mp.MillipedeParams(foot_slip="coulomb"),
        seed=1,
        seconds=3.0,
        world=mp.WorldParams(dt=0.004, implicit_bending=True),
        every=round(0.01 / 0.004),
    )
    assert a == b
    assert a["speed_bl_s"] == direct.summary["speed_body_lengths_per_s"]
    assert a != gait.sweep_run({"foot_slip": "coulomb", "seconds": 3.0, "dt": 0.004}, 1)  # the bending counted
    with pytest.raises((TypeError, ValueError), match="bendingg"):
        gait.sweep_run({"seconds": 1.0, "world": {"implicit_bendingg": True}}, 0)


def _crab_degrees(seed, **params):
    """The angle [deg] between the middle section's direction of travel and its mean heading
    over 25-50 s of straight walking from a random start (brain off)."""
    w = mp.World(mp.WorldParams(seed=seed))
    m = w.add_millipede(mp.MillipedeParams(**params), random_legs=True, brain=False)
    rec = w.add_recorder(0, every=5, seconds=50.0)
    w.run(50.0)
    half = rec.samples // 2
    k = m.params.segments // 2
    d = rec.positions[-1, k, :2] - rec.positions[half, k, :2]
    heading = np.angle(np.exp(1j * rec.headings[half:, k]).mean())
    return float(np.degrees(np.angle(np.exp(1j * (np.arctan2(d[1], d[0]) - heading)))))


def test_the_pair_lifting_together_keeps_the_body_from_crabbing():
    # measured, seeds 0-3: |angle| <= 0.002 degrees with pair_lift; without it -0.67 to -1.27
    # (the left legs' lift-offs ~10 ms ahead of the right's: a one-sided push every cycle);
    # seeds 4-7 without it 0.05-0.42
    on = [_crab_degrees(seed) for seed in range(4)]
    off = [_crab_degrees(seed, pair_lift=False) for seed in range(4)]
    assert max(abs(a) for a in on) < 0.05, on
    assert min(abs(a) for a in off) > 0.5, off
