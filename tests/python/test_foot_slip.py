"""MillipedeParams.foot_slip: how a planted foot past its friction cone slides (issue 16;
MODEL.md 3, docs/gait.md "Time step and integrators")."""

import numpy as np
import pytest

import millipede as mp
from millipede import analysis, gait

# its name checked, its default: test_rule_timing.py (the named choices of MillipedeParams)


@pytest.mark.skipif("bullet" not in mp.backends(), reason="a build without Bullet")
def test_bullet_refuses_coulomb_naming_the_field():
    w = mp.World(mp.WorldParams(backend="bullet"))
    with pytest.raises(ValueError, match=r"MillipedeParams\.foot_slip.*native mechanics.*'coulomb'"):
        w.add_millipede(mp.MillipedeParams(foot_slip="coulomb"))
    w.add_millipede(mp.MillipedeParams())  # the world is still usable


def _walk(dt, seed, seconds=20.0, **world):
    w = mp.World(mp.WorldParams(seed=seed, dt=dt, **world))
    p = mp.MillipedeParams(foot_slip="coulomb")
    w.add_millipede(p, random_legs=True, brain=False)
    rec = w.add_recorder(0, every=max(1, round(0.01 / dt)), seconds=seconds)
    w.step(int(round(seconds / dt)))
    return analysis.summary(gait.history_of(rec, p.segment_length), last_cycles=8.0)


def test_coulomb_walk_keeps_its_speed_at_an_eight_times_larger_step():
    # the median walking speed of 6 random starts (body lengths per second and per cycle) at
    # dt = 8 ms with the bending in the solve within 3% of dt = 1 ms, every wave coherent and
    # direct; under "motor" the same comparison loses ~10% (docs/gait.md, 50 starts: -1.7% /
    # -0.1% here)
    runs = {dt: [_walk(dt, seed, implicit_bending=True) for seed in range(6)] for dt in (0.001, 0.008)}
    for rs in runs.values():
        for s in rs:
            assert s["coherent"] and s["direction_left"] == s["direction_right"] == "direct"
    for key in ("speed_body_lengths_per_s", "speed_body_lengths_per_cycle"):
        fine = np.median([s[key] for s in runs[0.001]])
        coarse = np.median([s[key] for s in runs[0.008]])
        assert coarse == pytest.approx(fine, rel=0.03)


def test_coulomb_feet_slide_only_when_planted_and_runs_are_deterministic():
    def run():
        w = mp.World(mp.WorldParams(seed=5, dt=0.004))
        m = w.add_millipede(mp.MillipedeParams(foot_slip="coulomb"), random_legs=True, brain=False)
        sliding = 0
        for _ in range(100):
            w.step(5)
            assert not np.any(m.leg_slipping & ~m.leg_stance)
            sliding += int(m.leg_slipping.sum())
        return w.get_state(), sliding

    (a, slid_a), (b, slid_b) = run(), run()
    assert a == b and slid_a == slid_b and slid_a > 0


def _median_acceleration(dt, seed, warm=4.0, window=1.0):
    """The median over the nodes and the steps of a window of |v(t + dt) - v(t)| / dt [m/s^2],
    walking under the accuracy lever (implicit_bending, coulomb, midstep)."""
    w = mp.World(mp.WorldParams(seed=seed, dt=dt, implicit_bending=True))
    m = w.add_millipede(mp.MillipedeParams(foot_slip="coulomb", rule_timing="midstep"), random_legs=True, brain=False)
    w.run(warm)
    v = [m.velocities.copy()]
    for _ in range(int(round(window / dt))):
        w.step(1)
        v.append(m.velocities.copy())
    return float(np.median(np.linalg.norm(np.diff(np.array(v), axis=0), axis=2))) / dt


def test_coulomb_feet_do_not_flip_their_nodes_every_step():
    # A foot's return is linearised at the start of the step and cannot stop its slide: where
    # the friction impulse of a step, mu N dt / m, outgrows the node's speed (~0.06 m/s at 12
    # ms) it flipped the node's velocity every step, the walk's mean speed intact. A slide that
    # reverses within the step ends it held (MODEL.md 3): the nodes' median acceleration at
    # 12 ms stays that of 2 ms (0.15 and 0.17 m/s^2, seed 1; without the rule 8.2 at 12 ms)
    for seed in (1, 2):
        fine, coarse = _median_acceleration(0.002, seed), _median_acceleration(0.012, seed)
        assert 0.0 < coarse < 2.0 * fine, (seed, fine, coarse)
