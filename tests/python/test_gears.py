"""Gears, the centipede's wave and pairing, and their parameters (issue 15; docs/gait.md).

benchmarks/gait_study.py runs the 50- and 200-start tables; these are a few fixed seeds."""

import math

import numpy as np
import pytest

import millipede as mp
from millipede import gait

needs_bullet = pytest.mark.skipif("bullet" not in mp.backends(), reason="this build has no Bullet")

GEAR_LEGS = gait.GEAR_LEGS  # the gear legs of docs/gait.md
# the default legs with their own rules in every gear (the fast gears' rules off)
OWN_RULES = {"gear_rules_from": 0.2, "gear_rules_full": 0.2}


# --- the centipede: the same rules with two parameters flipped ------------------------------


@pytest.mark.parametrize("seed", range(3))
def test_centipede_flips_only_wave_and_pairing(seed):
    # measured (6 starts, 28 s): R 0.99-1.00, lag +0.07, |dphi_LR| 0.49-0.50, 0 collisions;
    # the millipede of the same start: direct, lag -0.047, in phase
    centipede = mp.MillipedeParams(wave="retrograde", pairing="antiphase")
    differs = {k for k, v in centipede.to_dict().items() if mp.MillipedeParams().to_dict()[k] != v}
    assert differs == {"wave", "pairing"}
    c = gait.run_gait(centipede, seed=seed, seconds=20.0).summary
    assert c["coherent"], c
    assert c["direction_left"] == "retrograde" and c["direction_right"] == "retrograde"
    assert c["lag_left"] > 0.03 and c["lag_right"] > 0.03
    assert c["left_right_median_abs_phase"] >= 0.4
    assert c["collisions_per_leg_per_cycle_last"] <= 0.05
    m = gait.run_gait(mp.MillipedeParams(), seed=seed, seconds=20.0).summary
    assert m["direction_left"] == "direct" and m["left_right_median_abs_phase"] <= 0.1


def test_each_flip_alone_gives_its_own_part():
    retro = gait.run_gait(mp.MillipedeParams(wave="retrograde"), seed=5, seconds=20.0).summary
    assert retro["coherent"] and retro["direction_left"] == retro["direction_right"] == "retrograde"
    assert retro["left_right_median_abs_phase"] <= 0.1  # in phase still
    anti = gait.run_gait(mp.MillipedeParams(pairing="antiphase"), seed=5, seconds=20.0).summary
    assert anti["coherent"] and anti["direction_left"] == anti["direction_right"] == "direct"
    assert anti["left_right_median_abs_phase"] >= 0.4


# --- gears -------------------------------------------------------------------------------


def test_set_gear_sets_the_speeds_holding_their_sum():
    w = mp.World(mp.WorldParams(seed=0))
    m = w.add_millipede(mp.MillipedeParams(push_speed=1.5, swing_speed=2.5), random_legs=True, brain=False)
    assert m.gear == pytest.approx(2.5 / 4.0) and m.gear_speeds == (1.5, 2.5) and m.gear_set == m.gear
    m.set_gear(0.3)  # faster: shifted into at gear_shift_rate
    assert m.gear_set == 0.3 and m.gear_speeds == (1.5, 2.5)
    w.run((2.5 / 4.0 - 0.3) / m.params.gear_shift_rate + 0.01)
    assert m.gear_speeds == pytest.approx((4.0 * 0.7, 4.0 * 0.3))
    assert m.gear == pytest.approx(0.3)
    m.set_gear(np.float64(0.8))  # slower: at once
    assert m.gear_speeds == pytest.approx((0.8, 3.2))
    w.step(50)  # walks in the new gear
    assert m.gear == pytest.approx(0.8)


def test_a_shift_to_a_faster_gear_goes_at_gear_shift_rate_and_a_slower_one_at_once():
    w = mp.World(mp.WorldParams(seed=4))
    m = w.add_millipede(random_legs=True, brain=False)
    rate, dt, s = m.params.gear_shift_rate, w.params.dt, m.params.push_speed + m.params.swing_speed
    assert rate == 0.17 and m.gear == m.gear_set == 0.75
    w.step(100)
    m.set_gear(0.3)
    seen = []
    for _ in range(40):
        w.step(1)
        seen.append(m.gear)
    # the duty walked falls by rate dt a step (the speeds follow, their sum held)
    expect = 0.75 - rate * dt * np.arange(1, 41)
    assert np.allclose(seen, expect, rtol=0, atol=1e-12)
    assert sum(m.gear_speeds) == pytest.approx(s)
    # the shift is state: a world restored mid-shift walks on as the original, bit for bit
    state = w.get_state()
    twin = mp.World(mp.WorldParams(seed=4))
    tm = twin.add_millipede(random_legs=True, brain=False)
    twin.set_state(state)
    assert tm.gear_set == 0.3 and tm.gear == m.gear
    w.run(3.0)
    twin.run(3.0)
    assert m.gear == tm.gear == 0.3 and m.gear_speeds == (s * (1 - 0.3), s * 0.3)
    np.testing.assert_array_equal(tm.positions, m.positions)
    m.set_gear(0.8)  # slower: at once
    assert m.gear == pytest.approx(0.8) and m.gear_set == 0.8
    m.set_gear(0.5)
    m.set_gear(0.6)  # a faster gear asked for again before the shift ends: toward the last
    w.run(2.0)
    assert m.gear == pytest.approx(0.6)
    # gear_shift_rate 0: every shift at once, as set_gear was before it
    qw = mp.World(mp.WorldParams(seed=4))
    q = qw.add_millipede(mp.MillipedeParams(gear_shift_rate=0.0), brain=False)
    q.set_gear(0.3)
    assert q.gear == pytest.approx(0.3) and q.gear_speeds == (s * (1 - 0.3), s * 0.3)


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf, 1e4])
def test_gear_shift_rate_is_range_checked(bad):
    with pytest.raises(ValueError, match="MillipedeParams.gear_shift_rate"):
        mp.World().add_millipede(mp.MillipedeParams(gear_shift_rate=bad))


@pytest.mark.parametrize("bad", [0.19, 0.86, -1.0, math.nan, math.inf])
def test_set_gear_refuses_a_duty_outside_its_range_naming_it(bad):
    w = mp.World()
    m = w.add_millipede(mp.MillipedeParams())
    before = m.gear_speeds
    with pytest.raises(ValueError, match=r"Millipede.set_gear: duty .*\[0.2, 0.85\]"):
        m.set_gear(bad)
    assert m.gear_speeds == before


def test_set_gear_refuses_non_numbers_and_legless_bodies():
    w = mp.World()
    m = w.add_millipede(mp.MillipedeParams())
    for bad in ("0.5", None, True):
        with pytest.raises(TypeError, match="Millipede.set_gear: duty"):
            m.set_gear(bad)
    legless = w.add_millipede(mp.MillipedeParams(legs=False), position=(0.0, 0.5))
    with pytest.raises(RuntimeError, match="no legs"):
        legless.set_gear(0.5)


def test_a_brain_mode_shifts_gear():
    class Sprint(mp.BrainMode):
        name = "sprint"
        priority = 30

        def __init__(self):
            self.error = None

        def wants_control(self, p):
            return True

        def control(self, p, brain):
            brain.set_gear(0.5)
            try:
                brain.set_gear(0.9)
            except ValueError as e:
                self.error = str(e)

    w = mp.World(mp.WorldParams(seed=2))
    m = w.add_millipede(mp.MillipedeParams(), brain=True)
    mode = Sprint()
    m.add_brain_mode(mode)
    w.step(20)
    assert m.brain_mode == "sprint"
    assert m.gear_set == 0.5 and 0.5 < m.gear < 0.75  # shifting into it at gear_shift_rate
    w.run(2.0)
    assert m.gear == pytest.approx(0.5)
    assert "BrainControl.set_gear: duty" in mode.error and "0.9" in mode.error


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(2))
def test_gear_change_push_fast_push_recovers_within_three_cycles(seed):
    # measured (3 seeds): R never below 0.9 into the fast gear (0 cycles), 1.3-1.5 cycles
    # back to the push gear; measured duty 0.79 -> 0.49 -> 0.79
    r = gait.gear_change_run(mp.MillipedeParams(**GEAR_LEGS), seed=seed, gears=((0.75, 8.0), (0.4, 8.0), (0.75, 8.0)))
    assert all(c is not None and c <= 3.0 for c in r["recovery_cycles"]), r
    push, fast, back = r["stretches"]
    assert fast["duty"] < push["duty"] - 0.2 and back["duty"] > fast["duty"] + 0.2
    assert fast["speed_bl_cycle"] > push["speed_bl_cycle"]
    assert min(s["R"] for s in r["stretches"]) >= 0.9


def test_gear_change_with_the_default_legs():
    # the default legs hold the wave down to nominal duty 0.6 (measured 0.63)
    r = gait.gear_change_run(seed=1, gears=((0.75, 8.0), (0.6, 8.0), (0.75, 8.0)))
    assert all(c is not None and c <= 3.0 for c in r["recovery_cycles"]), r


# --- parameters, state and specs ----------------------------------------------------------


@pytest.mark.parametrize(
    "field,value", [("wave", "sideways"), ("wave", "Direct"), ("pairing", "alternate"), ("pairing", "")]
)
def test_wave_and_pairing_strings_are_checked_naming_field_and_value(field, value):
    with pytest.raises(ValueError, match=rf"MillipedeParams.{field} must be one of .*'{value}'"):
        mp.MillipedeParams(**{field: value})
    p = mp.MillipedeParams()
    with pytest.raises(ValueError, match=rf"MillipedeParams.{field}"):
        setattr(p, field, value)
    assert getattr(p, field) in ("direct", "in_phase")  # the old value kept


@pytest.mark.parametrize("field", ["wave", "pairing"])
def test_wave_and_pairing_must_be_strings(field):
    with pytest.raises(TypeError, match=rf"MillipedeParams.{field}"):
        mp.MillipedeParams(**{field: 1})


@pytest.mark.parametrize(
    "field,value",
    [
        ("sense_fraction", -0.1),
        ("sense_fraction", 1.0),
        ("pair_window", 0.0),
        ("pair_window", 1.5),
        ("antiphase_window", 0.0),
        ("antiphase_window", 0.5),
        ("sense_fraction", math.nan),
    ],
)
def test_new_numbers_are_range_checked(field, value):
    with pytest.raises(ValueError, match=rf"MillipedeParams.{field}"):
        mp.MillipedeParams(**{field: value})


def test_defaults_and_round_trips_of_the_new_fields():
    p = mp.MillipedeParams()
    assert (p.wave, p.pairing, p.rule_swing_stall, p.sense_fraction, p.pair_window, p.antiphase_window) == (
        "direct",
        "in_phase",
        False,
        0.0,
        0.6,
        0.05,
    )
    q = mp.MillipedeParams(wave="retrograde", pairing="antiphase", sense_fraction=0.5, rule_swing_stall=True)
    assert mp.MillipedeParams(**q.to_dict()) == q
    import pickle

    assert pickle.loads(pickle.dumps(q)) == q


def test_spec_and_state_blob_carry_wave_pairing_and_gear():
    w = mp.World(mp.WorldParams(seed=3))
    m = w.add_millipede(mp.MillipedeParams(wave="retrograde", pairing="antiphase"), random_legs=True)
    w.step(100)
    m.set_gear(0.55)
    w.step(100)
    spec = w.to_spec()
    assert spec["millipedes"][0]["params"]["wave"] == "retrograde"
    assert spec["millipedes"][0]["params"]["pairing"] == "antiphase"
    w2 = mp.World.from_spec(spec)
    assert w2.millipedes[0].params == m.params
    assert w2.millipedes[0].gear_set == 0.55 and w2.millipedes[0].gear == m.gear > 0.55  # mid-shift
    assert w2.get_state() == w.get_state()
    w.step(300)
    w2.step(300)
    assert w2.get_state() == w.get_state()  # the same trajectory, bitwise
    # a blob of another wave is refused, naming the field
    other = mp.World(mp.WorldParams(seed=3))
    other.add_millipede(mp.MillipedeParams(pairing="antiphase"), random_legs=True)
    with pytest.raises(ValueError, match="MillipedeParams.wave"):
        other.set_state(w.get_state())


def test_the_defaults_keep_the_old_rules():
    # the new pieces off or at values that reproduce the old rules: the same trajectory
    def run(**kw):
        w = mp.World(mp.WorldParams(seed=7))
        w.add_millipede(mp.MillipedeParams(**kw), random_legs=True, brain=False)
        w.step(2000)
        return np.array(w.millipedes[0].positions)

    base = run()
    assert np.array_equal(run(pair_window=1.0), base)  # any swing, as P always read it
    assert not np.array_equal(run(sense_fraction=0.5), base)
    assert not np.array_equal(run(rule_swing_stall=True, pair_window=0.05), base)


# --- the new rules on Bullet ------------------------------------------------------------


@needs_bullet
@pytest.mark.slow
def test_bullet_walks_the_centipede_and_a_fast_gear():
    # measured (28 s, seeds 0-1): centipede R 0.994-0.996, retrograde, lag +0.07,
    # |dphi_LR| 0.49; gear legs at nominal duty 0.4 (measured 0.42): R 0.98-0.99, direct
    world = mp.WorldParams(backend="bullet")
    c = gait.run_gait(
        mp.MillipedeParams(wave="retrograde", pairing="antiphase"), seed=0, seconds=20.0, world=world, last_cycles=6
    ).summary
    assert c["direction_left"] == "retrograde" and c["direction_right"] == "retrograde"
    assert min(c["R_left"], c["R_right"]) >= 0.9
    assert c["left_right_median_abs_phase"] >= 0.4
    f = gait.run_gait(
        mp.MillipedeParams(push_speed=2.4, swing_speed=1.6, **GEAR_LEGS),
        seed=0,
        seconds=20.0,
        world=world,
        last_cycles=6,
    ).summary
    assert f["direction_left"] == "direct" and min(f["R_left"], f["R_right"]) >= 0.9
    assert f["duty_factor"] < 0.5


def test_scenario_file_carries_wave_pairing_and_gear(tmp_path):
    w = mp.World(mp.WorldParams(seed=4))
    m = w.add_millipede(mp.MillipedeParams(wave="retrograde", pairing="antiphase"), random_legs=True)
    m.set_gear(0.45)
    w.step(50)
    path = tmp_path / "centipede.toml"
    mp.save_scenario(w, str(path))
    text = path.read_text()
    assert 'wave = "retrograde"' in text and 'pairing = "antiphase"' in text
    back = mp.load_scenario(str(path))
    assert back.millipedes[0].params.wave == "retrograde"
    assert back.millipedes[0].gear_set == 0.45 and back.millipedes[0].gear == m.gear  # mid-shift
    assert back.get_state() == w.get_state()


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(2))
def test_the_fastest_gear_walks_a_quarter_body_length_a_cycle(seed):
    # measured (seeds 0-7, 28 s): set_gear(0.26) measures duty 0.29-0.31, R >= 0.91,
    # no collisions, 0.247-0.252 BL/cycle; with the front link's heading (1.0) the same
    # legs fail (R 0.6-0.8)
    def run(**over):
        p = {**GEAR_LEGS, **over}
        return gait.sweep_run({**p, "push_speed": 4.0 * 0.75, "swing_speed": 4.0 * 0.25, "seconds": 24.0}, seed)

    r = run()
    assert r["coherent"] and r["duty"] < 0.32 and r["coll_last"] <= 0.05, r
    assert r["speed_bl_cycle"] >= 0.24, r
    assert not run(swing_heading_link=1.0, fast_heading_link=1.0)["coherent"]


def test_swing_heading_link_is_checked_and_one_is_the_front_link_bitwise():
    with pytest.raises(ValueError, match=r"MillipedeParams.swing_heading_link.*1.5"):
        mp.World().add_millipede(mp.MillipedeParams(swing_heading_link=1.5))

    def blob(**over):
        w = mp.World(mp.WorldParams(seed=2))
        w.add_millipede(mp.MillipedeParams(**over), random_legs=True, brain=False)
        w.step(2000)
        return np.array(w.millipedes[0].headings)

    assert np.array_equal(blob(), blob(swing_heading_link=1.0))
    assert not np.array_equal(blob(), blob(swing_heading_link=0.3))


# --- the fast gears' rules on the default creature (MODEL.md 3) -------------------------


def _gear(duty, seed, seconds=24.0, **over):
    return gait.sweep_run({**over, "push_speed": 4.0 * (1 - duty), "swing_speed": 4.0 * duty, "seconds": seconds}, seed)


@pytest.mark.slow
@pytest.mark.parametrize("duty", [0.28, 0.38, 0.48, 0.58, 0.68, 0.79])
def test_the_default_creature_holds_its_wave_in_every_gear(duty):
    # measured (benchmarks/gait_study.py --only gears, 50 starts): 96-100% coherent within 20
    # cycles, direct, at measured duty 0.30-0.80; the fastest 0.33 BL/cycle
    runs = [_gear(duty, seed) for seed in range(3)]
    for r in runs:
        assert r["coherent"] and r["direct"] and r["converged_cycles"] <= 20, r
        assert abs(r["duty"] - (duty + 0.015)) < 0.03, r
        assert r["coll_last"] <= 0.1, r
    if duty < 0.3:
        assert min(r["speed_bl_cycle"] for r in runs) >= 0.3


@pytest.mark.slow
def test_without_the_fast_gears_rules_the_fast_gears_break_up():
    # measured (50 starts at nominal 0.3 with the own rules in every gear, the pair lifting
    # on its own sides as the rules did before pair_lift): 0% coherent. (With pair_lift, which
    # the own rules keep in every gear, 44% of 50 at measured duty 0.32: docs/gait.md.)
    runs = [_gear(0.28, seed, **OWN_RULES, pair_lift=False) for seed in range(3)]
    assert not any(r["coherent"] for r in runs), runs


def test_the_fast_gears_rules_are_the_own_rules_at_and_above_gear_rules_from():
    # bitwise: at the default gear, in a slower one and after a shift back to 0.75
    def run(duty, **over):
        w = mp.World(mp.WorldParams(seed=8))
        m = w.add_millipede(mp.MillipedeParams(**over), random_legs=True, brain=False)
        m.set_gear(duty)
        w.step(1500)
        return np.array(m.positions)

    for duty in (0.75, 0.8):
        assert np.array_equal(run(duty), run(duty, **OWN_RULES))
    assert not np.array_equal(run(0.6), run(0.6, **OWN_RULES))


@pytest.mark.parametrize(
    "field,value",
    [
        ("gear_rules_from", 0.1),
        ("gear_rules_from", 0.9),
        ("gear_rules_full", 0.8),  # above gear_rules_from 0.75
        ("gear_rules_full", math.nan),
        ("fast_sense_fraction", 1.0),
        ("fast_sense_fraction", -0.1),
        ("fast_heading_link", 1.5),
    ],
)
def test_the_fast_gears_fields_are_range_checked(field, value):
    with pytest.raises(ValueError, match=rf"MillipedeParams.{field}"):
        mp.World().add_millipede(mp.MillipedeParams(**{field: value}))


@pytest.mark.slow
def test_the_default_creature_shifts_to_a_fast_gear_and_back():
    # measured (benchmarks/gait_study.py --only gearchange, 20 starts): 0.79 -> 0.28 -> 0.79
    # keeps R >= 0.9 into the fast gear in 20/20 (the shift at gear_shift_rate) and re-forms
    # within 3 cycles back in 19/20; 0.79 -> 0.38 -> 0.79 20/20 both ways (docs/gait.md)
    r = gait.gear_change_run(seed=1, gears=((0.79, 10.0), (0.28, 10.0), (0.79, 10.0)))
    assert r["recovery_cycles"][0] == 0.0, r  # R never below 0.9 through the shift
    assert all(c is not None and c <= 3.0 for c in r["recovery_cycles"]), r
    push, fast, back = r["stretches"]
    assert fast["duty"] < 0.5 and push["duty"] > 0.75 and back["duty"] > 0.75
    assert fast["speed_bl_cycle"] > 1.5 * push["speed_bl_cycle"]
    assert min(s["R"] for s in r["stretches"]) >= 0.9


@pytest.mark.slow
@pytest.mark.parametrize("duty", [0.27, 0.46, 0.75])
def test_the_centipede_holds_its_wave_in_every_gear(duty):
    # measured (benchmarks/gait_study.py --only centipede, 50 starts): measured duty 0.40-0.80,
    # retrograde, the sides in antiphase
    p = {"wave": "retrograde", "pairing": "antiphase", "push_speed": 4.0 * (1 - duty), "swing_speed": 4.0 * duty}
    for seed in range(2):
        s = gait.run_gait(mp.MillipedeParams(**p), seed=seed, seconds=30.0).summary
        assert s["direction_left"] == "retrograde" and s["direction_right"] == "retrograde", s
        assert min(s["R_left"], s["R_right"]) >= 0.9 and s["left_right_median_abs_phase"] >= 0.4, s
