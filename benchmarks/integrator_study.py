"""The walking millipede's speed against the time step, for each integrator (issue 16).

    python benchmarks/integrator_study.py [--integrators implicit,implicit+bending,bdf2,implicit_scalar,explicit]
                                          [--dts 0.25,0.5,1,2,3,4,5,6,8] [--starts 20]
                                          [--seconds 28] [--reference-dt 0.25] [--jobs 2]
                                          [--timing-repeats 3] [--json FILE]
                                          [--foot-slip motor|coulomb] [--rule-timing start|midstep]

Every run: the default millipede (brain off, walking straight on) from a random leg start
(seed = run number), recorded every 10 ms, measured by millipede.analysis as the gait study's
"Time step" table is (docs/gait.md). For each integrator and dt: success (coherent and
converged within 20 cycles), the median speed in body lengths per cycle and per second, its
error against the reference (`implicit` at --reference-dt, the same starts), the nodes' median
acceleration over one more second stepped step by step (|v(t + dt) - v(t)| / dt over the nodes
and steps: a velocity flipped every step, a limit cycle of the step, shows here and not in the
speed; "largest dt" asks it within 2x the reference's), and the real-time
factor (--foot-slip, --rule-timing: MillipedeParams.foot_slip and rule_timing of every run, the reference's too): simulated seconds per second of CPU time of the stepping thread
(time.thread_time(), so that the other processes of a shared machine do not count), from a
run of its own without a recorder. "diverged": SimulationError in some start.

Prints markdown tables; nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import math
import sys
import time

import numpy as np

import millipede as mp
from millipede import analysis, gait


def world_params(integrator: str, dt: float, seed: int) -> mp.WorldParams:
    """ "implicit+bending": implicit with WorldParams.implicit_bending."""
    if integrator == "implicit+bending":
        return mp.WorldParams(seed=seed, integrator="implicit", implicit_bending=True, dt=dt)
    return mp.WorldParams(seed=seed, integrator=integrator, dt=dt)


FOOT_SLIP = "motor"
RULE_TIMING = "start"


def walk_run(integrator: str, dt: float, seed: int, seconds: float) -> dict:
    wp = world_params(integrator, dt, seed)
    w = mp.World(wp)
    p = mp.MillipedeParams(foot_slip=FOOT_SLIP, rule_timing=RULE_TIMING)
    w.add_millipede(p, random_legs=True, brain=False)
    rec = w.add_recorder(0, every=max(1, round(0.01 / dt)), seconds=seconds)
    try:
        w.step(int(round(seconds / dt)))
    except mp.SimulationError as e:
        return {"diverged": True, "error": str(e)}
    s = analysis.summary(gait.history_of(rec, p.segment_length), last_cycles=8.0)
    conv = s["convergence_cycles"]
    # then 1 s more, step by step: the nodes' median acceleration |v(t + dt) - v(t)| / dt
    # (a velocity flipped every step, a limit cycle of the step, shows here and not in the speed)
    m = w.millipedes[0]
    v = [m.velocities.copy()]
    try:
        for _ in range(int(round(1.0 / dt))):
            w.step(1)
            v.append(m.velocities.copy())
    except mp.SimulationError as e:
        return {"diverged": True, "error": str(e)}
    accel = float(np.median(np.linalg.norm(np.diff(np.array(v), axis=0), axis=2))) / dt
    return {
        "diverged": False,
        "accel": accel,
        "success": bool(s["coherent"]) and conv is not None and conv <= 20,
        "speed_bl_cycle": s["speed_body_lengths_per_cycle"],
        "speed_bl_s": s["speed_body_lengths_per_s"],
        "freq": s["frequency_hz"],
    }


def timing_run(integrator: str, dt: float, seconds: float = 10.0, repeats: int = 3) -> float:
    """Real-time factor on the CPU time of this thread, no recorder, seed 0: the best of
    `repeats` runs of `seconds`."""
    best = math.nan
    for _ in range(repeats):
        w = mp.World(world_params(integrator, dt, 0))
        w.add_millipede(mp.MillipedeParams(foot_slip=FOOT_SLIP, rule_timing=RULE_TIMING), random_legs=True, brain=False)
        steps = int(round(seconds / dt))
        try:
            w.step(max(1, steps // 10))
            t0 = time.thread_time()
            w.step(steps)
            cpu = time.thread_time() - t0
        except mp.SimulationError:
            return math.nan
        best = seconds / cpu if math.isnan(best) else max(best, seconds / cpu)
    return best


def _job(args):
    global FOOT_SLIP, RULE_TIMING
    kind, integrator, dt, seed, seconds, FOOT_SLIP, RULE_TIMING = args
    if kind == "walk":
        return walk_run(integrator, dt, seed, seconds)
    return timing_run(integrator, dt, repeats=seconds)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--integrators",
        default="implicit,implicit+bending,bdf2,implicit_scalar,explicit",
        help="comma-separated; implicit+bending: implicit with WorldParams.implicit_bending",
    )
    ap.add_argument("--dts", default="0.25,0.5,1,2,3,4,5,6,8", help="time steps [ms]")
    ap.add_argument("--starts", type=int, default=20)
    ap.add_argument("--seconds", type=float, default=28.0)
    ap.add_argument("--reference-dt", type=float, default=0.25, help="[ms], implicit")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timing-repeats", type=int, default=3, help="real-time factor: the best of this many runs")
    ap.add_argument("--json", default=None)
    ap.add_argument(
        "--foot-slip",
        default="motor",
        choices=["motor", "coulomb"],
        help="MillipedeParams.foot_slip of every run (the reference's too)",
    )
    ap.add_argument(
        "--rule-timing",
        default="start",
        choices=["start", "midstep"],
        help="MillipedeParams.rule_timing of every run (the reference's too)",
    )
    a = ap.parse_args(argv)
    integrators = a.integrators.split(",")
    dts = [float(x) * 1e-3 for x in a.dts.split(",")]
    ref_dt = a.reference_dt * 1e-3
    kind = "walk"
    jobs = []
    for integ in integrators:
        for dt in dts:
            if integ == "explicit" and dt > 1e-3 + 1e-12:
                continue  # beyond its limit on the ground (MODEL.md 2)
            jobs += [(kind, integ, dt, s, a.seconds, a.foot_slip, a.rule_timing) for s in range(a.starts)]
            jobs.append(("time", integ, dt, 0, a.timing_repeats, a.foot_slip, a.rule_timing))
    if ("implicit", ref_dt) not in {(j[1], j[2]) for j in jobs if j[0] == kind}:
        jobs += [(kind, "implicit", ref_dt, s, a.seconds, a.foot_slip, a.rule_timing) for s in range(a.starts)]
    t0 = time.time()
    with cf.ProcessPoolExecutor(a.jobs) as ex:
        results = list(ex.map(_job, jobs, chunksize=1))
    print(
        f"{len(jobs)} runs in {time.time() - t0:.0f} s wall, {a.jobs} jobs, millipede {mp.__version__}", file=sys.stderr
    )
    by = {}
    for j, r in zip(jobs, results):
        by.setdefault((j[0], j[1], j[2]), []).append(r)
    out = []
    ref_rows = by[(kind, "implicit", ref_dt)]
    ref = float(np.median([r["speed_bl_cycle"] for r in ref_rows]))
    ref_s = float(np.median([r["speed_bl_s"] for r in ref_rows]))
    ref_a = float(np.median([r["accel"] for r in ref_rows]))
    print(
        f"\n### Speed vs time step, foot_slip={a.foot_slip}, rule_timing={a.rule_timing}, {a.starts} random starts each, {a.seconds:g} s; reference: implicit at "
        f"dt = {a.reference_dt:g} ms ({ref:.4f} BL/cycle, {ref_s:.4f} BL/s, nodes' median acceleration {ref_a:.2f} m/s^2)\n"
    )
    print(
        "| integrator | dt [ms] | success | speed [BL/cycle] | error | speed [BL/s] | error | "
        "node acceleration, median [m/s^2] | real-time factor (CPU) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for integ in integrators:
        largest = None
        for dt in dts:
            rs = by.get((kind, integ, dt))
            if not rs:
                continue
            rtf = by[("time", integ, dt)][0]
            if any(r["diverged"] for r in rs):
                n = sum(r["diverged"] for r in rs)
                print(f"| {integ} | {dt * 1e3:g} | diverged ({n}/{len(rs)}) | - | - | - | - | - | - |")
                out.append({"integrator": integ, "dt": dt, "diverged": n})
                continue
            sc = float(np.median([r["speed_bl_cycle"] for r in rs]))
            ss = float(np.median([r["speed_bl_s"] for r in rs]))
            succ = 100.0 * np.mean([r["success"] for r in rs])
            acc = float(np.median([r["accel"] for r in rs]))
            e1, e2 = sc / ref - 1.0, ss / ref_s - 1.0
            if abs(e1) <= 0.02 and abs(e2) <= 0.02 and succ == 100.0 and acc <= 2.0 * ref_a:
                largest = (dt, rtf)
            out.append(
                {
                    "integrator": integ,
                    "dt": dt,
                    "success_pct": succ,
                    "speed_bl_cycle": sc,
                    "speed_bl_s": ss,
                    "error_cycle": e1,
                    "error_s": e2,
                    "accel": acc,
                    "rtf": rtf,
                }
            )
            print(
                f"| {integ} | {dt * 1e3:g} | {succ:.0f}% | {sc:.4f} | {100 * e1:+.1f}% | {ss:.4f} | "
                f"{100 * e2:+.1f}% | {acc:.2f} | {rtf:.0f}x |"
            )
        if largest:
            print(
                f"| {integ}: largest dt within 2% (both speeds, every start a success, the nodes' "
                f"median acceleration within 2x the reference's) | {largest[0] * 1e3:g} | | | | | | | {largest[1]:.0f}x |"
            )
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
