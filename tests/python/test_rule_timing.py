"""MillipedeParams.rule_timing: when the coordination rules' events fall within the step
(issue 16; MODEL.md 3, docs/gait.md "Time step with foot_slip = coulomb"). The rules
themselves, one by one: tests/cpp/test_rules.cpp ("rule_timing midstep")."""

import numpy as np
import pytest

import millipede as mp
from millipede import analysis, gait


@pytest.mark.parametrize(
    "field, default, other", [("rule_timing", "start", "midstep"), ("foot_slip", "motor", "coulomb")]
)
def test_named_choices_default_and_are_checked_by_name(field, default, other):
    # the law-like options of MillipedeParams taken by name (foot_slip: test_foot_slip.py)
    assert getattr(mp.MillipedeParams(), field) == default
    assert getattr(mp.MillipedeParams(**{field: other}), field) == other
    names = rf"MillipedeParams\.{field}.*'{default}', '{other}'"
    for bad in [other.capitalize(), "", "end"]:
        with pytest.raises(ValueError, match=names) as e:
            mp.MillipedeParams(**{field: bad})
        assert f"'{bad}'" in str(e.value)
    for bad in [1, None, 0.5, other.encode()]:
        with pytest.raises((TypeError, ValueError), match=field):
            mp.MillipedeParams(**{field: bad})
    p = mp.MillipedeParams(**{field: other})
    assert p.to_dict()[field] == other
    assert mp.MillipedeParams(**p.to_dict()) == p
    assert p.replace(**{field: default}) == mp.MillipedeParams()


def _stride(dt, seed, timing, seconds=20.0):
    """Body lengths a cycle of a walk under the accuracy lever (implicit_bending, coulomb)."""
    w = mp.World(mp.WorldParams(seed=seed, dt=dt, implicit_bending=True))
    p = mp.MillipedeParams(foot_slip="coulomb", rule_timing=timing)
    w.add_millipede(p, random_legs=True, brain=False)
    rec = w.add_recorder(0, every=max(1, round(0.01 / dt)), seconds=seconds)
    w.step(int(round(seconds / dt)))
    s = analysis.summary(gait.history_of(rec, p.segment_length), last_cycles=8.0)
    assert s["coherent"], (dt, seed, timing)
    return s["speed_body_lengths_per_cycle"]


def test_midstep_makes_the_stride_converge_in_dt():
    # the gait's body lengths a cycle at dt = 12 ms against 1 ms, six random starts: with the
    # rules reading the start of each step the stride moves with dt (-1.9 to +3.5% here, mean
    # |error| 1.45%), with midstep it stays nearer (-1.2 to +1.3%, mean |error| 0.68%). (Its
    # speed in body lengths a second does not: docs/gait.md, "The coulomb feet's limit cycle")
    err = {}
    for timing in ["start", "midstep"]:
        err[timing] = np.array([_stride(0.012, s, timing) / _stride(0.001, s, timing) - 1.0 for s in range(6)])
    assert np.mean(np.abs(err["start"])) > 0.01, err
    assert np.mean(np.abs(err["midstep"])) < 0.6 * np.mean(np.abs(err["start"])), err
