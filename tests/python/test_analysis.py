"""Gait analysis (millipede.analysis, millipede.plots) on synthetic histories: no
simulator involved."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from millipede import analysis as an
from millipede import plots as gait_plots

N = 20
L = 0.01  # segment length [m]
T = 1.0  # stepping period [s]
DT = 0.002  # sampling interval [s]
DUTY = 0.6
DELTA = 0.1  # touch-down delay between neighbouring legs [s] -> T / DELTA = 10 legs per wave
V = 0.02  # forward speed of the synthetic body [m/s]


def stance_of(times: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """(T, N, 2) square waves of period T and duty factor DUTY; leg (k, side) touches
    down at offsets[k, side] + n T."""
    phase = ((times[:, None, None] - offsets[None]) / T) % 1.0
    return phase < DUTY


def history(offsets: np.ndarray, duration: float = 20.0, stance: np.ndarray | None = None, **kw) -> an.GaitHistory:
    """A body of N nodes moving along +x at V, the head at +x, with the given leg pattern."""
    times = np.arange(int(round(duration / DT))) * DT
    if stance is None:
        stance = stance_of(times, offsets)
    positions = np.zeros((times.size, N, 3))
    positions[:, :, 0] = V * times[:, None] - L * np.arange(N)[None, :]
    fields = dict(
        times=times,
        leg_stance=stance,
        leg_angles=np.where(stance, -0.1, 0.1),
        positions=positions,
        collisions=np.zeros((times.size, N, 2), dtype=np.int64),
        segment_length=L,
    )
    fields.update(kw)
    return an.GaitHistory(**fields)


def wave_offsets(direction: str, right_shift: float = 0.0) -> np.ndarray:
    """Touch-down offsets [s] (N, 2) of a travelling wave. Direct (tail -> head): leg k
    touches down at n T + (N - 1 - k) DELTA, so the tail steps first and each anterior
    leg DELTA later. Retrograde: k DELTA, the head first."""
    k = np.arange(N, dtype=float)
    per_section = (N - 1 - k) * DELTA if direction == "direct" else k * DELTA
    return np.column_stack([per_section, per_section + right_shift]) + 0.0123  # off the sample grid


def random_offsets(seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(0.0, T, size=(N, 2))


def test_relative_phase_definition():
    # leg 1 (posterior) touches down 0.1 s before leg 0 (anterior): leg 0 is 90 % through its cycle
    t, dphi = an.relative_phase(np.array([0.1, 1.1, 2.1]), np.array([0.0, 1.0, 2.0, 3.0]))
    np.testing.assert_allclose(t, [1.0, 2.0])
    np.testing.assert_allclose(dphi, [0.9, 0.9])
    # an event coinciding with a reference touch-down has phase 0, not 1
    _, dphi = an.relative_phase(np.array([0.0, 1.0, 2.0]), np.array([1.0]))
    np.testing.assert_allclose(dphi, [0.0])


def test_touchdowns_layout_side_then_section():
    offsets = wave_offsets("direct", right_shift=0.5)
    h = history(offsets, duration=5.0)
    down = an.touchdowns(h)
    assert len(down) == 2 and len(down[0]) == N
    for side in (0, 1):
        for k in (0, 7, N - 1):
            expected = offsets[k, side] % T + T * np.arange(6)
            expected = expected[(expected > 0) & (expected < h.times[-1])]
            np.testing.assert_allclose(down[side][k], expected, atol=DT)


def test_direct_wave():
    h = history(wave_offsets("direct"))
    for side in (0, 1):
        w = an.coherence(h, side)
        assert w.R > 0.99
        assert w.direction == "direct"
        # the sign is pinned by value: the posterior leg leads by DELTA, so lag = -DELTA / T
        assert w.mean_lag == pytest.approx(-DELTA / T, abs=0.005)
        assert w.legs_per_wave == pytest.approx(T / DELTA, rel=0.05)
        assert w.samples > 15 * (N - 1)
    duty = an.duty_factor(h)
    assert duty.per_leg.shape == (2, N)
    assert duty.mean == pytest.approx(DUTY, abs=0.02)
    np.testing.assert_allclose(duty.per_leg, DUTY, atol=0.03)
    freq = an.stepping_frequency(h)
    assert freq.frequency == pytest.approx(1.0 / T, rel=0.02)
    assert freq.period == pytest.approx(T, rel=0.02)
    v = an.speed(h)
    assert v.m_per_s == pytest.approx(V, rel=1e-6)
    assert v.body_lengths_per_s == pytest.approx(V / ((N - 1) * L), rel=1e-6)
    assert v.body_lengths_per_cycle == pytest.approx(V * T / ((N - 1) * L), rel=0.02)


def test_retrograde_wave():
    h = history(wave_offsets("retrograde"))
    for side in (0, 1):
        w = an.coherence(h, side)
        assert w.R > 0.99
        assert w.direction == "retrograde"
        assert w.mean_lag == pytest.approx(DELTA / T, abs=0.005)
        assert w.legs_per_wave == pytest.approx(T / DELTA, rel=0.05)


def test_synchronous_legs_have_no_direction():
    h = history(np.zeros((N, 2)) + 0.0123)
    w = an.coherence(h, 0)
    assert w.R == pytest.approx(1.0)
    assert (w.direction, w.legs_per_wave) == ("none", np.inf)


def test_random_phases_are_incoherent():
    h = history(random_offsets(seed=1))
    for side in (0, 1):
        w = an.coherence(h, side)
        assert w.R < 0.5
    assert an.convergence_time(h) == (None, None)


@pytest.mark.parametrize(("shift", "expected"), [(0.0, 0.0), (0.5 * T, 0.5)])
def test_left_right_phase(shift, expected):
    lr = an.left_right_phase(history(wave_offsets("direct", right_shift=shift)))
    assert len(lr.phases) == N
    assert all(np.all((p >= 0) & (p < 1)) for p in lr.phases)
    assert lr.median_abs == pytest.approx(expected, abs=0.01)
    # circular mean per section: phase of the right leg at the left touch-down = -shift mod 1
    np.testing.assert_allclose(np.cos(2 * np.pi * lr.mean), np.cos(2 * np.pi * shift / T), atol=1e-3)


def test_convergence_after_random_start():
    switch = 10.0
    times = np.arange(int(round(30.0 / DT))) * DT
    early = (times < switch)[:, None, None]
    stance = np.where(early, stance_of(times, random_offsets(seed=2)), stance_of(times, wave_offsets("direct")))
    h = history(None, duration=30.0, stance=stance)
    window = 2.0 * T
    t, r = an.coherence_over_time(h, 0, window_cycles=2.0)
    assert t.shape == r.shape and np.all(np.diff(t) > 0)
    assert np.all(r[t > switch + window] > 0.99)
    conv = an.convergence_time(h, threshold=0.9, window_cycles=2.0)
    assert switch - window / 2 <= conv.time <= switch + window
    assert conv.cycles == pytest.approx(conv.time / T, rel=0.02)


def test_collisions_per_leg_per_cycle():
    times = np.arange(int(round(20.0 / DT))) * DT
    # every leg collides once per cycle for the first 10 s, never after
    counts = np.minimum(np.floor(times / T), 10.0).astype(np.int64)
    collisions = np.broadcast_to(counts[:, None, None], (times.size, N, 2)).copy()
    h = history(wave_offsets("direct"), collisions=collisions)
    assert an.collisions_per_leg_per_cycle(h, 0.0, 10.0) == pytest.approx(1.0, rel=0.02)
    assert an.collisions_per_leg_per_cycle(h, 12.0) == 0.0
    t, rate = an.collision_rate_over_time(h)
    assert np.all(rate[t > 11.5] == 0.0)
    assert np.all(np.abs(rate[t < 8.5] - 1.0) <= 0.5 + 1e-9)  # 2-cycle windows hold 1.5-2.5 events
    s = an.summary(h)
    assert s["collisions_per_leg_per_cycle_last"] == 0.0


def test_summary_is_json_and_coherent():
    s = an.summary(history(wave_offsets("direct")))
    json.dumps(s, allow_nan=False)
    assert s["coherent"] is True
    assert s["direction_left"] == s["direction_right"] == "direct"
    assert s["lag_left"] == pytest.approx(-DELTA / T, abs=0.005)
    assert s["frequency_hz"] == pytest.approx(1.0 / T, rel=0.02)
    assert s["convergence_time_s"] is not None
    s = an.summary(history(random_offsets(seed=3)))
    assert s["coherent"] is False and s["convergence_time_s"] is None


def test_no_stance_at_all():
    h = history(None, duration=3.0, stance=np.zeros((1500, N, 2), dtype=bool))
    w = an.coherence(h, 0)
    assert np.isnan(w.R) and np.isnan(w.mean_lag) and w.direction == "none" and w.samples == 0
    assert np.isnan(an.stepping_frequency(h).frequency)
    assert an.convergence_time(h) == (None, None)
    t, r = an.coherence_over_time(h, 1)
    assert t.size == 0 and r.size == 0
    assert an.duty_factor(h).mean == 0.0
    assert np.all(np.isnan(an.left_right_phase(h).mean)) and np.isnan(an.left_right_phase(h).median_abs)
    assert np.isnan(an.collisions_per_leg_per_cycle(h))
    assert np.isnan(an.speed(h).body_lengths_per_cycle)
    s = an.summary(h)
    json.dumps(s, allow_nan=False)
    assert s["R_left"] is None and s["coherent"] is False


def test_single_sample():
    h = an.GaitHistory(
        times=np.array([0.0]),
        leg_stance=np.ones((1, N, 2), dtype=bool),
        leg_angles=np.zeros((1, N, 2)),
        positions=np.zeros((1, N, 3)),
        collisions=np.zeros((1, N, 2), dtype=np.int64),
        segment_length=L,
    )
    assert an.touchdowns(h)[0][0].size == 0
    assert np.isnan(an.coherence(h, 0).R)
    assert np.isnan(an.duty_factor(h).mean)
    assert np.isnan(an.speed(h).m_per_s)
    assert an.convergence_time(h) == (None, None)
    json.dumps(an.summary(h), allow_nan=False)


def test_from_recording_and_int_stance():
    h = history(wave_offsets("direct"), duration=3.0)
    rec = SimpleNamespace(
        times=h.times,
        leg_stance=h.leg_stance.astype(np.uint8),
        leg_angles=h.leg_angles,
        positions=h.positions,
        collisions=h.collisions.astype(np.int32),
        segment_length=h.segment_length,
        extra="ignored",
    )
    g = an.GaitHistory.from_recording(rec)
    assert g.leg_stance.dtype == np.bool_ and g.collisions.dtype == np.int64
    np.testing.assert_array_equal(g.leg_stance, h.leg_stance)
    with pytest.raises(ValueError, match="collisions"):
        an.GaitHistory.from_recording(SimpleNamespace(**{k: v for k, v in vars(rec).items() if k != "collisions"}))


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("times", np.zeros((4, 1))),
        ("times", np.array([0.0, 1.0, 1.0, 2.0])),
        ("leg_stance", np.zeros((4, 3, 3), dtype=bool)),
        ("leg_stance", np.full((4, 3, 2), 0.5)),
        ("leg_angles", np.zeros((4, 2, 2))),
        ("positions", np.zeros((4, 3, 2))),
        ("collisions", np.zeros((4, 3, 2))),  # float counts
        ("collisions", np.array([1, 0, 0, 0])[:, None, None] * np.ones((4, 3, 2), dtype=np.int64)),
        ("segment_length", 0.0),
    ],
)
def test_bad_input_names_the_field(field, value):
    fields = dict(
        times=np.arange(4.0),
        leg_stance=np.zeros((4, 3, 2), dtype=bool),
        leg_angles=np.zeros((4, 3, 2)),
        positions=np.zeros((4, 3, 3)),
        collisions=np.zeros((4, 3, 2), dtype=np.int64),
        segment_length=L,
    )
    fields[field] = value
    with pytest.raises(ValueError, match=field):
        an.GaitHistory(**fields)


def test_bad_side_and_window():
    h = history(wave_offsets("direct"), duration=3.0)
    with pytest.raises(ValueError, match="side"):
        an.coherence(h, 2)
    with pytest.raises(ValueError, match="window_cycles"):
        an.coherence_over_time(h, 0, window_cycles=0.0)
    with pytest.raises(ValueError, match="side"):
        gait_plots.gait_diagram(h, "unused.png", side="middle")


PNG = b"\x89PNG\r\n\x1a\n"


def test_plots_write_pngs(tmp_path):
    times = np.arange(int(round(12.0 / DT))) * DT
    stance = np.where(
        (times < 4.0)[:, None, None],
        stance_of(times, random_offsets(seed=4)),
        stance_of(times, wave_offsets("direct")),
    )
    counts = np.minimum(np.floor(times / T), 4.0).astype(np.int64)
    collisions = np.broadcast_to(counts[:, None, None], (times.size, N, 2)).copy()
    h = history(None, duration=12.0, stance=stance, collisions=collisions)
    outputs = [
        gait_plots.gait_diagram(h, str(tmp_path / "gait.png")),
        gait_plots.gait_diagram(h, str(tmp_path / "gait_left.png"), side="left", t_range=(2.0, 8.0)),
        gait_plots.coherence_plot(h, str(tmp_path / "coherence.png")),
        gait_plots.path_plot(h, str(tmp_path / "path.png")),
        gait_plots.collisions_plot(h, str(tmp_path / "collisions.png")),
        gait_plots.gait_figure(h, str(tmp_path / "figure.png"), title="synthetic direct wave"),
    ]
    for out in outputs:
        data = Path(out).read_bytes()
        assert data[:8] == PNG, out
        assert len(data) > 10_000, out


def test_figure_of_a_degenerate_history(tmp_path):
    h = history(None, duration=1.0, stance=np.zeros((500, N, 2), dtype=bool))
    out = gait_plots.gait_figure(h, str(tmp_path / "empty.png"))
    assert Path(out).read_bytes()[:8] == PNG


def test_gait_diagram_draws_the_stance_it_is_given(tmp_path):
    """The picture holds the data: the black of a gait diagram (its text subtracted, drawn
    from a history with no stance at all) grows with the stance it is given. Measured: a
    duty of 0.3 draws 0.49999 of the black of a duty of 0.6 (antialiased bar edges aside)."""
    import matplotlib.image

    times = np.arange(int(round(6.0 / DT))) * DT
    phase = ((times[:, None, None] - wave_offsets("direct")[None]) / T) % 1.0

    def black(stance, name):
        out = gait_plots.gait_diagram(history(None, duration=6.0, stance=stance), str(tmp_path / name))
        rgb = matplotlib.image.imread(out)[..., :3]
        return int(np.count_nonzero(rgb.max(axis=2) < 0.5))

    text = black(np.zeros_like(phase, dtype=bool), "none.png")
    low, high = black(phase < 0.3, "low.png") - text, black(phase < 0.6, "high.png") - text
    assert high > 10_000
    assert low / high == pytest.approx(0.5, abs=0.005)
