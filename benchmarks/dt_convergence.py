"""The walking creature's convergence in dt, native against Bullet (issue 27): speed, duty,
swing time, R of both sides and the share of leg-steps with the motor at its cap, at each dt,
every integrator and both backends; and set_gear on both backends.

    python benchmarks/dt_convergence.py [--seeds 4] [--seconds 20] [--dts 0.25,0.5,1,2]
                                        [--engines implicit,bullet] [--gears 0.3,0.5,0.8]
                                        [--gear-starts 3] [--gear-dt 1] [--jobs 1] [--json PATH]

Every run: one default millipede, brain off, random legs drawn from the world's stream
(seed = start), walked `--seconds`, recorded every 10 ms; the figures are over the run after
4 s (millipede.analysis: speed of the body's centre, duty factor, stepping frequency; swing =
(1 - duty) / frequency; R of each side over the last 8 cycles). "cap" is
Profile.motor_capped over steps x legs (Bullet; 0 under native). "gears": set_gear(duty) at
the start, the run (and its 4 s to settle) counted from the end of the shift into it
(MillipedeParams.gear_shift_rate), the planted push rate (median over planted legs off their
rear limit, 0.5 s, 3 s after the shift) against the commanded one; "coherent": R >= 0.9 on both sides. `--jobs`: the
gear runs on that many processes. Prints markdown; nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import statistics
import time

import numpy as np

import millipede as mp
from millipede import analysis, gait

ENGINES = {
    "implicit": ("native", "implicit"),
    "implicit_scalar": ("native", "implicit_scalar"),
    "explicit": ("native", "explicit"),
    "bdf2": ("native", "bdf2"),
    "bullet": ("bullet", "implicit"),
}


def walk_figures(backend, integrator, dt, seed, seconds=20.0, settle=4.0, duty=None):
    """One walk's figures (see the module's docstring): a dict."""
    w = mp.World(mp.WorldParams(backend=backend, integrator=integrator, dt=dt, seed=seed))
    m = w.add_millipede(mp.MillipedeParams(), random_legs=True, brain=False)
    if duty is not None:
        m.set_gear(duty)
        while m.gear > m.gear_set:  # a faster gear: the run counts from the end of the shift
            w.step(1)
    start = w.time
    rec = w.add_recorder(0, every=max(1, round(0.01 / dt)), seconds=seconds + 1.0)
    w.profiling = True
    t0 = time.perf_counter()
    w.run(seconds)
    wall = time.perf_counter() - t0
    p = w.profile
    h = gait._slice(gait.history_of(rec, m.params.segment_length), start + settle, start + seconds + 1.0)
    s = analysis.summary(h)
    freq, dfac = s["frequency_hz"] or math.nan, s["duty_factor"] or math.nan
    return {
        "backend": backend,
        "integrator": integrator,
        "dt": dt,
        "seed": seed,
        "speed_mm_s": 1e3 * analysis.speed(h).m_per_s,
        "duty": dfac,
        "swing_s": (1.0 - dfac) / freq,
        "stance_s": dfac / freq,
        "R_left": s["R_left"] if s["R_left"] is not None else math.nan,
        "R_right": s["R_right"] if s["R_right"] is not None else math.nan,
        "cap": p.motor_capped / max(1, p.steps * 2 * m.params.segments),
        "wall_per_sim_s": wall / seconds,
    }


def push_rate(backend, dt, seed, duty=None, settle=3.0, window=0.5):
    """The median rate planted legs turn back at [rad/s] (planted at both ends of a step, off
    their rear limit)."""
    w = mp.World(mp.WorldParams(backend=backend, dt=dt, seed=seed))
    m = w.add_millipede(mp.MillipedeParams(), random_legs=True, brain=False)
    if duty is not None:
        m.set_gear(duty)
        while m.gear > m.gear_set:  # 3 s after the end of the shift
            w.step(1)
    w.run(settle)
    limit = m.params.leg_swing_limit
    rates = []
    for _ in range(int(round(window / dt))):
        a0, s0 = np.array(m.leg_angles), np.array(m.leg_stance)
        w.step(1)
        a1, s1 = np.array(m.leg_angles), np.array(m.leg_stance)
        keep = s0 & s1 & (a0 > -limit + 0.05) & (a1 > -limit + 0.05)
        rates.extend(((a0 - a1) / dt)[keep])
    return float(np.median(rates))


def gear_run(job):
    """One set_gear run (duty, backend, seed, dt, seconds): walk_figures with the push rate."""
    duty, backend, seed, dt, seconds = job
    r = walk_figures(backend, "implicit", dt, seed, seconds, duty=duty)
    p = mp.MillipedeParams()
    r.update(
        gear=duty, push_rate=push_rate(backend, dt, seed, duty), commanded=(p.push_speed + p.swing_speed) * (1 - duty)
    )
    return r


def mean(rows, key):
    vals = [r[key] for r in rows if math.isfinite(r[key])]
    return statistics.fmean(vals) if vals else math.nan


def dt_table(engines, dts, seeds, seconds):
    rows = []
    for label in engines:
        backend, integrator = ENGINES[label]
        for dt in dts:
            for seed in range(seeds):
                try:
                    r = walk_figures(backend, integrator, dt, seed, seconds)
                except mp.SimulationError as e:
                    print(f"  {label} dt {dt * 1e3:g} ms seed {seed}: {e}", flush=True)
                    continue
                r["engine"] = label
                rows.append(r)
                print(
                    f"  {label:9s} dt {dt * 1e3:5.2f} ms seed {seed}: {r['speed_mm_s']:6.2f} mm/s, duty "
                    f"{r['duty']:.3f}, swing {r['swing_s']:.3f} s, R {r['R_left']:.3f}/{r['R_right']:.3f}, "
                    f"cap {r['cap']:.2%}",
                    flush=True,
                )
    return rows


def summarise(rows):
    """Per engine and dt: the seeds' means and the worst R."""
    out = []
    for key in dict.fromkeys((r["engine"], r["dt"]) for r in rows):
        sel = [r for r in rows if (r["engine"], r["dt"]) == key]
        out.append(
            {
                "engine": key[0],
                "dt": key[1],
                "runs": len(sel),
                **{k: mean(sel, k) for k in ("speed_mm_s", "duty", "swing_s", "stance_s", "cap", "wall_per_sim_s")},
                "R_min": min(min(r["R_left"], r["R_right"]) for r in sel),
            }
        )
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--dts", default="0.25,0.5,1,2", help="time steps [ms]")
    ap.add_argument("--engines", default="implicit,bullet", help=",".join(ENGINES))
    ap.add_argument("--gears", default="", help="duties for the set_gear part (empty: skipped)")
    ap.add_argument("--gear-starts", type=int, default=3)
    ap.add_argument("--gear-dt", type=float, default=1.0, help="[ms]")
    ap.add_argument("--jobs", type=int, default=1, help="processes for the gear runs")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    engines = [e for e in a.engines.split(",") if e and (ENGINES[e][0] in mp.backends())]
    dts = [float(x) * 1e-3 for x in a.dts.split(",") if x]
    rows = dt_table(engines, dts, a.seeds, a.seconds) if a.seeds > 0 else []
    summary = summarise(rows)
    if summary:
        native = {r["dt"]: r for r in summary if r["engine"] == "implicit"}
        print("\n| engine | dt (ms) | speed (mm/s) | vs native | duty | swing (s) | swing vs native | R min | cap |")
        print("|---|---|---|---|---|---|---|---|---|")
        for r in summary:
            n = native.get(r["dt"])
            vs = f"{r['speed_mm_s'] / n['speed_mm_s'] - 1:+.1%}" if n else "-"
            sw = f"{r['swing_s'] / n['swing_s'] - 1:+.1%}" if n else "-"
            print(
                f"| {r['engine']} | {r['dt'] * 1e3:g} | {r['speed_mm_s']:.2f} | {vs} | {r['duty']:.3f} | "
                f"{r['swing_s']:.3f} | {sw} | {r['R_min']:.3f} | {r['cap']:.2%} |"
            )
        for e in dict.fromkeys(r["engine"] for r in summary):
            v = [r["speed_mm_s"] for r in summary if r["engine"] == e]
            mu = statistics.fmean(v)
            print(
                f"\n{e}: speed over dt {min(v):.2f} .. {max(v):.2f} mm/s, within "
                f"{max(abs(x / mu - 1) for x in v):.1%} of its mean {mu:.2f}"
            )
    jobs = [
        (duty, backend, seed, a.gear_dt * 1e-3, a.seconds)
        for duty in [float(x) for x in a.gears.split(",") if x]
        for backend in [b for b in ("native", "bullet") if b in mp.backends()]
        for seed in range(a.gear_starts)
    ]
    if a.jobs > 1 and jobs:
        with multiprocessing.Pool(a.jobs) as pool:
            gear_rows = pool.map(gear_run, jobs, chunksize=1)
    else:
        gear_rows = [gear_run(j) for j in jobs]
    for r in gear_rows:
        print(
            f"  gear {r['gear']} {r['backend']:6s} seed {r['seed']}: push {r['push_rate']:.3f} rad/s (commanded "
            f"{r['commanded']:.3f}), {r['speed_mm_s']:.2f} mm/s, R {r['R_left']:.3f}/{r['R_right']:.3f}, "
            f"cap {r['cap']:.2%}",
            flush=True,
        )
    if gear_rows:
        print(
            "\n| gear (duty) | backend | push rate / commanded | speed (mm/s) | speed / default gear's | "
            "R min | coherent | cap |\n|---|---|---|---|---|---|---|---|"
        )
        base = {
            b: mean([r for r in rows if r["backend"] == b and abs(r["dt"] - a.gear_dt * 1e-3) < 1e-12], "speed_mm_s")
            for b in ("native", "bullet")
        }
        for key in dict.fromkeys((r["gear"], r["backend"]) for r in gear_rows):
            sel = [r for r in gear_rows if (r["gear"], r["backend"]) == key]
            rmin = [min(r["R_left"], r["R_right"]) for r in sel]
            v = mean(sel, "speed_mm_s")
            print(
                f"| {key[0]} | {key[1]} | {statistics.fmean(r['push_rate'] / r['commanded'] for r in sel):.3f} | "
                f"{v:.2f} | {v / base[key[1]] if math.isfinite(base[key[1]]) else math.nan:.3f} | "
                f"{min(rmin):.3f} | {sum(x >= 0.9 for x in rmin)}/{len(sel)} | {mean(sel, 'cap'):.2%} |"
            )
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"runs": rows, "summary": summary, "gears": gear_rows}, f, indent=1)


if __name__ == "__main__":
    main()
