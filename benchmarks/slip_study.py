"""Where the walking speed's error in dt comes from: the planted feet's slip (issue 16).

    python benchmarks/slip_study.py [--dts 0.25,1,2,4] [--starts 10] [--seconds 20] [--jobs 2]
                                    [--foot-slip motor|coulomb] [--timing]

Walks (the default millipede from random leg starts, brain off, seeds 0..starts-1): the
head-to-tail mean's speed over `seconds` after 6 s of settling, its error against the
smallest dt, and the fraction of planted-leg steps whose foot slipped
(`Millipede.leg_slipping`, sampled every 10 ms), for the default rules, for the legs without
coordination (each cycles alone) and for a friction no force reaches (`foot_friction=100`).
Then the mechanics alone: every leg planted at theta = 0 from rest, no event in the window,
the speed over 0.1-0.2 s, for the default legs and with one parameter changed.

--foot-slip: MillipedeParams.foot_slip of every run. --timing: instead, the real-time factor
(simulated seconds per CPU second of this thread, best of 5 runs of 10 s, no recorder, one
process, the rows measured one after the other in this run) of the default walk under each
foot_slip at the step where its speed holds within 2% (docs/gait.md), with and without the
bending in the solve.

Prints markdown tables; nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import sys
import time

import numpy as np

import millipede as mp

FOOT_SLIP = "motor"


def walk(args):
    dt, seed, kw, seconds, slip = args
    w = mp.World(mp.WorldParams(seed=seed, dt=dt))
    m = w.add_millipede(mp.MillipedeParams(**{"foot_slip": slip, **kw}), random_legs=True, brain=False)
    w.step(int(round(6.0 / dt)))
    x0 = np.asarray(m.positions).mean(axis=0).copy()
    every = max(1, int(round(0.01 / dt)))
    slipped = planted = 0
    for _ in range(int(round(seconds / dt)) // every):
        w.step(every)
        slipped += int(m.leg_slipping.sum())
        planted += int(m.leg_stance.sum())
    x1 = np.asarray(m.positions).mean(axis=0)
    return float(np.linalg.norm((x1 - x0)[:2]) / seconds), slipped / max(planted, 1)


def planted(args):
    dt, kw, slip = args
    w = mp.World(mp.WorldParams(seed=0, dt=dt))
    m = w.add_millipede(mp.MillipedeParams(**{"foot_slip": slip, **kw}), random_legs=False, brain=False)
    w.step(int(round(0.1 / dt)))
    x0 = np.asarray(m.positions).mean(axis=0).copy()
    slipped = total = 0
    for _ in range(int(round(0.1 / dt))):
        w.step(1)
        slipped += int(m.leg_slipping.sum())
        total += int(m.leg_stance.sum())
    x1 = np.asarray(m.positions).mean(axis=0)
    return float((x1 - x0)[0] / 0.1), slipped / max(total, 1)


def real_time_factor(slip: str, bending: bool, dt: float, seconds: float = 10.0, repeats: int = 5) -> float:
    best = 0.0
    for _ in range(repeats):
        w = mp.World(mp.WorldParams(seed=0, dt=dt, implicit_bending=bending))
        w.add_millipede(mp.MillipedeParams(foot_slip=slip), random_legs=True, brain=False)
        n = int(round(seconds / dt))
        w.step(n // 10)
        t0 = time.thread_time()
        w.step(n)
        best = max(best, seconds / (time.thread_time() - t0))
    return best


def timing() -> None:
    rows = [
        ("motor", False, 0.002),
        ("motor", True, 0.002),
        ("motor", True, 0.008),
        ("coulomb", False, 0.004),
        ("coulomb", True, 0.004),
        ("coulomb", True, 0.006),
        ("coulomb", True, 0.008),
    ]
    print(f"\n### Real-time factor, one process, best of 5 x 10 s (millipede {mp.__version__})\n")
    print("| foot_slip | bending in the solve | dt [ms] | real-time factor | vs motor at 2 ms |\n|---|---|---|---|---|")
    base = None
    for slip, bending, dt in rows:
        r = real_time_factor(slip, bending, dt)
        base = r if base is None else base
        print(f"| {slip} | {'yes' if bending else 'no'} | {dt * 1e3:g} | {r:.0f}x | {r / base:.2f}x |", flush=True)


def _err(v: float, ref: float) -> str:
    return f"{100 * (v / ref - 1):+.1f}%" if abs(ref) > 1e-6 else "-"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dts", default="0.25,1,2,4", help="time steps [ms]; the first is the reference")
    ap.add_argument("--starts", type=int, default=10)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--foot-slip", default="motor", choices=["motor", "coulomb"])
    ap.add_argument("--timing", action="store_true", help="the real-time factors instead")
    a = ap.parse_args(argv)
    if a.timing:
        timing()
        return
    dts = [float(x) * 1e-3 for x in a.dts.split(",")]
    p0 = mp.MillipedeParams()
    walks = [
        ("default rules", {}),
        ("no coordination", {"leg_coordination": False}),
        ("foot_friction = 100", {"foot_friction": 100.0}),
    ]
    probes = [
        ("default legs", {}),
        ("leg_rigidity x 4", {"leg_rigidity": 4 * p0.leg_rigidity}),
        ("motor_gain x 4", {"motor_gain": 4 * p0.motor_gain}),
        ("foot_friction = 100", {"foot_friction": 100.0}),
    ]
    t0 = time.time()
    with cf.ProcessPoolExecutor(a.jobs) as ex:
        wres = {
            (name, dt): list(ex.map(walk, [(dt, s, kw, a.seconds, a.foot_slip) for s in range(a.starts)]))
            for name, kw in walks
            for dt in dts
        }
        pres = {(name, dt): ex.submit(planted, (dt, kw, a.foot_slip)).result() for name, kw in probes for dt in dts}
    print(f"millipede {mp.__version__}: {time.time() - t0:.0f} s wall, {a.jobs} jobs", file=sys.stderr)
    head = " | ".join(f"{dt * 1e3:g} ms" for dt in dts)
    print(
        f"\n### foot_slip={a.foot_slip}. Walks: {a.starts} random starts, {a.seconds:g} s after 6 s; median speed [mm/s] (error), "
        "slipping fraction of planted feet\n"
    )
    print(f"| legs | {head} |\n|---|" + "---|" * len(dts))
    for name, _ in walks:
        ref = float(np.median([r[0] for r in wres[(name, dts[0])]]))
        cells = []
        for dt in dts:
            rs = wres[(name, dt)]
            v = float(np.median([r[0] for r in rs]))
            cells.append(f"{1e3 * v:.2f} ({_err(v, ref)}), {np.mean([r[1] for r in rs]):.2f}")
        print(f"| {name} | " + " | ".join(cells) + " |")
    print(
        "\n### Mechanics alone: every leg planted at theta = 0, speed over 0.1-0.2 s [mm/s] (error), "
        "slipping fraction\n"
    )
    print(f"| legs | {head} |\n|---|" + "---|" * len(dts))
    for name, _ in probes:
        ref = pres[(name, dts[0])][0]
        cells = [
            f"{1e3 * pres[(name, dt)][0]:.2f} ({_err(pres[(name, dt)][0], ref)}), {pres[(name, dt)][1]:.2f}"
            for dt in dts
        ]
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
