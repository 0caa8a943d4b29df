"""Gait experiments: run a millipede from a start and measure its wave (MODEL.md 8).

These are the building blocks of ``benchmarks/gait_study.py`` and of the gait tests:
one run is one world, one millipede, brain off, recorded in C++ and measured by
:mod:`millipede.analysis`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from millipede import analysis
from millipede._core import MillipedeParams, World, WorldParams

#: The "gear legs" of docs/gait.md: another creature that holds every gear, as MillipedeParams
#: fields: shorter legs (20 mm: neighbours have more room to swing), a wider sweep (25
#: degrees), rule E read from the pair's side-by-side gap (0.55) and swinging sections that
#: turn 0.3 of the way to their front link, the same in every gear (their fast gears'
#: settings are their own). The default creature holds every gear without them.
GEAR_LEGS = {
    "leg_length": 0.02,
    "sense_fraction": 0.55,
    "leg_swing_limit": math.radians(25),
    "swing_heading_link": 0.3,
    "fast_sense_fraction": 0.55,
    "fast_heading_link": 0.3,
}


@dataclass
class GaitRun:
    """One recorded run: its parameters, seed, the history and the summary figures."""

    params: MillipedeParams
    seed: int
    history: analysis.GaitHistory
    summary: dict = field(default_factory=dict)

    @property
    def coherent(self) -> bool:
        """R >= 0.9 on both sides over the last 8 cycles."""
        return bool(self.summary.get("coherent"))

    @property
    def converged_within(self) -> float:
        """Convergence time in cycles (inf if never)."""
        c = self.summary.get("convergence_cycles")
        return math.inf if c is None else float(c)


def history_of(recorder, segment_length: float | None = None) -> analysis.GaitHistory:
    """A GaitHistory from a millipede.Recorder (or a Recording's track). ``segment_length``
    [m], the rest length of one link, scales the speeds into body lengths; by default it is
    the recorded millipede's own (MillipedeParams.segment_length, 0.01 m by default)."""
    if segment_length is None:
        length = getattr(recorder, "segment_length", None)
        if length is None:
            world = getattr(recorder, "world", None)
            if world is None:
                raise ValueError("history_of: give segment_length (this recorder does not know its world)")
            length = world.millipedes[recorder.millipede].params.segment_length
        segment_length = float(length)
    return analysis.GaitHistory(
        times=recorder.times,
        leg_stance=recorder.leg_stance,
        leg_angles=recorder.leg_angles,
        positions=recorder.positions,
        collisions=recorder.collisions,
        segment_length=segment_length,
    )


def run_gait(
    params: MillipedeParams | None = None,
    seed: int = 0,
    seconds: float = 28.0,
    random_legs: bool = True,
    every: int = 5,
    world: WorldParams | None = None,
    last_cycles: float = 8.0,
) -> GaitRun:
    """Runs one millipede (brain off, walking straight on) for ``seconds`` [s] from a random
    leg start drawn from the world's stream seeded with ``seed``, recording every ``every``
    steps, and returns the run with :func:`millipede.analysis.summary` over the last
    ``last_cycles`` cycles."""
    p = params or MillipedeParams()
    wp = (world or WorldParams()).replace(seed=seed)
    w = World(wp)
    w.add_millipede(p, random_legs=random_legs, brain=False)
    rec = w.add_recorder(0, every=every, seconds=seconds)
    w.step(int(round(seconds / wp.dt)))
    h = history_of(rec, p.segment_length)
    return GaitRun(p, seed, h, analysis.summary(h, last_cycles=last_cycles))


def turn_test(
    angle: float = math.pi / 2,
    params: MillipedeParams | None = None,
    seed: int = 0,
    settle: float = 5.0,
    seconds: float = 30.0,
) -> dict:
    """Walks straight for ``settle`` [s], then sets an objective turn of ``angle`` [rad] and
    walks on for ``seconds``. Returns the head's final heading error [rad], the time the
    turn took [s] and the largest lateral deviation of the tail's path from the head's
    path [m] and in body widths."""
    p = params or MillipedeParams()
    w = World(WorldParams(seed=seed))
    m = w.add_millipede(p, random_legs=True, brain=False)
    # the path the head "came along": the initial body line, then the head's trajectory
    initial = np.array(m.positions[::-1, :2])
    rec = w.add_recorder(0, every=10, seconds=settle + seconds)
    w.step(int(round(settle / w.params.dt)))
    start_heading = float(m.headings[0])
    turn_from = rec.samples - 1
    m.set_objective_turn(angle)
    w.step(int(round(seconds / w.params.dt)))
    headings = rec.headings[turn_from:, 0]
    times = rec.times[turn_from:]
    turned = np.unwrap(headings) - start_heading
    error = float(abs(turned[-1] - angle))
    done = np.nonzero(np.abs(turned - angle) < math.radians(5))[0]
    positions = rec.positions
    head = np.concatenate([initial, positions[:, 0, :2]])
    tail = positions[turn_from:, -1, :2]
    # the tail's distance to the polyline of the head's path, after the turn began
    a, b = head[:-1], head[1:]
    ab = b - a
    denom = np.maximum((ab * ab).sum(axis=1), 1e-300)
    worst = 0.0
    for q in tail:
        t = np.clip(((q - a) * ab).sum(axis=1) / denom, 0.0, 1.0)
        d = np.linalg.norm(a + t[:, None] * ab - q, axis=1).min()
        worst = max(worst, float(d))
    return {
        "objective_deg": math.degrees(angle),
        "turned_deg": math.degrees(float(turned[-1])),
        "error_deg": math.degrees(error),
        "time_to_within_5deg_s": float(times[done[0]] - times[0]) if len(done) else None,
        "tail_max_lateral_deviation_m": worst,
        "tail_max_lateral_deviation_body_widths": worst / p.body_width,
    }


def sweep_run(params: dict, seed: int) -> dict:
    """One run of the gait study for :func:`millipede.sweep`: ``params`` are
    MillipedeParams fields (their defaults otherwise) and optionally ``seconds`` (default
    28), ``dt`` [s] (default WorldParams' dt, recorded every 5 steps; with a dt, every
    10 ms) and ``world``, WorldParams fields for the run (a dict or its JSON text; a dt
    there counts as ``dt``, which wins over it). Returns the run's figures under
    :func:`millipede.analysis.summary`'s names: coherent, converged_cycles (inf if never),
    R_left, R_right, lag [cycle/leg, mean of the sides], direct (both sides),
    left_right_median_abs_phase [cycle], duty_factor, frequency_hz,
    speed_body_lengths_per_cycle, speed_body_lengths_per_s,
    collisions_per_leg_per_cycle_last and collisions_per_leg_per_cycle (the last 8 cycles,
    and the whole run); and, deprecated, the old short names with the same values (R = the
    lower side's R, lr, duty, freq, speed_bl_cycle, speed_bl_s, coll_last, coll_all:
    :data:`ANALYSIS_NAMES`)."""
    params = dict(params)
    seconds = float(params.pop("seconds", 28.0))
    dt = params.pop("dt", None)
    world = params.pop("world", None)
    if isinstance(world, str):
        world = json.loads(world)
    world = dict(world or {})
    if dt is None:
        dt = world.pop("dt", None)
    else:
        world.pop("dt", None)
    p = MillipedeParams(**params)
    if dt is None:
        r = run_gait(p, seed=seed, seconds=seconds, world=WorldParams(**world))
    else:
        r = run_gait(p, seed=seed, seconds=seconds, world=WorldParams(dt=dt, **world), every=max(1, round(0.01 / dt)))
    s = r.summary
    sides = [s["lag_left"] or math.nan, s["lag_right"] or math.nan]
    row = {
        "coherent": r.coherent,
        "converged_cycles": r.converged_within,
        "R_left": s["R_left"],
        "R_right": s["R_right"],
        "lag": math.nan if all(math.isnan(x) for x in sides) else float(np.nanmean(sides)),
        "direct": s["direction_left"] == "direct" and s["direction_right"] == "direct",
    }
    for name in ANALYSIS_NAMES.values():
        row[name] = s[name]
    row["R"] = min(s["R_left"] or 0.0, s["R_right"] or 0.0)
    for old, name in ANALYSIS_NAMES.items():  # the deprecated short names, the same values
        row[old] = s[name]
    return row


#: sweep_run's old short column names -> analysis.summary's (the ones to use). The short
#: ones stay in the rows as deprecated aliases (studies and docs/gait.md's tables use them).
ANALYSIS_NAMES = {
    "lr": "left_right_median_abs_phase",
    "duty": "duty_factor",
    "freq": "frequency_hz",
    "speed_bl_cycle": "speed_body_lengths_per_cycle",
    "speed_bl_s": "speed_body_lengths_per_s",
    "coll_last": "collisions_per_leg_per_cycle_last",
    "coll_all": "collisions_per_leg_per_cycle",
}


def _slice(h: analysis.GaitHistory, t0: float, t1: float) -> analysis.GaitHistory:
    """The part of a history with t0 <= time <= t1."""
    sel = (h.times >= t0) & (h.times <= t1)
    return analysis.GaitHistory(
        times=h.times[sel],
        leg_stance=h.leg_stance[sel],
        leg_angles=h.leg_angles[sel],
        positions=h.positions[sel],
        collisions=h.collisions[sel],
        segment_length=h.segment_length,
    )


def gear_change_run(
    params: MillipedeParams | None = None,
    seed: int = 0,
    gears: tuple = ((0.75, 10.0), (0.4, 10.0), (0.75, 10.0)),
    world: WorldParams | None = None,
    threshold: float = 0.9,
) -> dict:
    """Walks from a random start through ``gears``, a sequence of (duty, seconds): each
    duty is set with :meth:`millipede.Millipede.set_gear` while walking (the first one at
    the start) and held for its seconds [s]. Returns ``recovery_cycles``: for each change
    after the first, the time from the change to the first window centre from which the
    windowed R of both sides (:func:`millipede.analysis.coherence_over_time`: 2 cycles
    wide, a quarter cycle apart) stays >= ``threshold`` to the end of that stretch, in the
    new gear's stepping periods (0 if it never dropped; ``None`` if it does not recover);
    and ``stretches``: per gear its duty set, measured duty, R (the lower side's) and lag
    over its second half, speed [body lengths per cycle] and stepping period [s]."""
    p = params or MillipedeParams()
    wp = (world or WorldParams()).replace(seed=seed)
    w = World(wp)
    m = w.add_millipede(p, random_legs=True, brain=False)
    total = sum(s for _, s in gears)
    rec = w.add_recorder(0, every=5, seconds=total + 1.0)
    bounds = []
    for duty, seconds in gears:
        m.set_gear(duty)
        t0 = w.time
        w.step(int(round(seconds / wp.dt)))
        bounds.append((t0, w.time))
    h = history_of(rec, p.segment_length)
    t, r_l = analysis.coherence_over_time(h, 0)
    _, r_r = analysis.coherence_over_time(h, 1)
    good = (np.nan_to_num(r_l, nan=-1.0) >= threshold) & (np.nan_to_num(r_r, nan=-1.0) >= threshold)
    stretches, recovery = [], []
    for i, (t0, t1) in enumerate(bounds):
        part = _slice(h, t0, t1)
        period = analysis.stepping_period(part)
        half = _slice(h, 0.5 * (t0 + t1), t1)
        sides = [analysis.coherence(half, s) for s in (0, 1)]
        stretches.append(
            {
                "duty_set": gears[i][0],
                "duty": analysis.duty_factor(part).mean,
                "R": min(x.R for x in sides),
                "lag": float(np.mean([x.mean_lag for x in sides])),
                "speed_bl_cycle": analysis.speed(part).body_lengths_per_cycle,
                "period_s": period,
            }
        )
        if i == 0:
            continue
        inside = (t >= t0) & (t <= t1 - period)
        ok, tt = good[inside], t[inside]
        if ok.size == 0 or not ok[-1]:
            recovery.append(None)
            continue
        bad = np.flatnonzero(~ok)
        recovery.append(0.0 if not bad.size else max(0.0, float(tt[int(bad[-1]) + 1] - t0) / period))
    return {"recovery_cycles": recovery, "stretches": stretches}
