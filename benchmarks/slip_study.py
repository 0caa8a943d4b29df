"""Where the walking speed's error in dt comes from: the planted feet's slip (issue 16).

    python benchmarks/slip_study.py [--dts 0.25,1,2,4] [--starts 10] [--seconds 20] [--jobs 2]

Walks (the default millipede from random leg starts, brain off, seeds 0..starts-1): the
head-to-tail mean's speed over `seconds` after 6 s of settling, its error against the
smallest dt, and the fraction of planted-leg steps whose foot slipped
(`Millipede.leg_slipping`, sampled every 10 ms), for the default rules, for the legs without
coordination (each cycles alone) and for a friction no force reaches (`foot_friction=100`).
Then the mechanics alone: every leg planted at theta = 0 from rest, no event in the window,
the speed over 0.1-0.2 s, for the default legs and with one parameter changed.

Prints markdown tables; nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import sys
import time

import numpy as np

import millipede as mp


def walk(args):
    dt, seed, kw, seconds = args
    w = mp.World(mp.WorldParams(seed=seed, dt=dt))
    m = w.add_millipede(mp.MillipedeParams(**kw), random_legs=True, brain=False)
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
    dt, kw = args
    w = mp.World(mp.WorldParams(seed=0, dt=dt))
    m = w.add_millipede(mp.MillipedeParams(**kw), random_legs=False, brain=False)
    w.step(int(round(0.1 / dt)))
    x0 = np.asarray(m.positions).mean(axis=0).copy()
    slipped = total = 0
    for _ in range(int(round(0.1 / dt))):
        w.step(1)
        slipped += int(m.leg_slipping.sum())
        total += int(m.leg_stance.sum())
    x1 = np.asarray(m.positions).mean(axis=0)
    return float((x1 - x0)[0] / 0.1), slipped / max(total, 1)


def _err(v: float, ref: float) -> str:
    return f"{100 * (v / ref - 1):+.1f}%" if abs(ref) > 1e-6 else "-"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dts", default="0.25,1,2,4", help="time steps [ms]; the first is the reference")
    ap.add_argument("--starts", type=int, default=10)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args(argv)
    dts = [float(x) * 1e-3 for x in a.dts.split(",")]
    p0 = mp.MillipedeParams()
    walks = [("default rules", {}), ("no coordination", {"leg_coordination": False}),
             ("foot_friction = 100", {"foot_friction": 100.0})]
    probes = [("default legs", {}), ("leg_rigidity x 4", {"leg_rigidity": 4 * p0.leg_rigidity}),
              ("motor_gain x 4", {"motor_gain": 4 * p0.motor_gain}),
              ("foot_friction = 100", {"foot_friction": 100.0})]
    t0 = time.time()
    with cf.ProcessPoolExecutor(a.jobs) as ex:
        wres = {(name, dt): list(ex.map(walk, [(dt, s, kw, a.seconds) for s in range(a.starts)]))
                for name, kw in walks for dt in dts}
        pres = {(name, dt): ex.submit(planted, (dt, kw)).result() for name, kw in probes for dt in dts}
    print(f"millipede {mp.__version__}: {time.time() - t0:.0f} s wall, {a.jobs} jobs", file=sys.stderr)
    head = " | ".join(f"{dt * 1e3:g} ms" for dt in dts)
    print(f"\n### Walks: {a.starts} random starts, {a.seconds:g} s after 6 s; median speed [mm/s] (error), "
          "slipping fraction of planted feet\n")
    print(f"| legs | {head} |\n|---|" + "---|" * len(dts))
    for name, _ in walks:
        ref = float(np.median([r[0] for r in wres[(name, dts[0])]]))
        cells = []
        for dt in dts:
            rs = wres[(name, dt)]
            v = float(np.median([r[0] for r in rs]))
            cells.append(f"{1e3 * v:.2f} ({_err(v, ref)}), {np.mean([r[1] for r in rs]):.2f}")
        print(f"| {name} | " + " | ".join(cells) + " |")
    print("\n### Mechanics alone: every leg planted at theta = 0, speed over 0.1-0.2 s [mm/s] (error), "
          "slipping fraction\n")
    print(f"| legs | {head} |\n|---|" + "---|" * len(dts))
    for name, _ in probes:
        ref = pres[(name, dts[0])][0]
        cells = [f"{1e3 * pres[(name, dt)][0]:.2f} ({_err(pres[(name, dt)][0], ref)}), "
                 f"{pres[(name, dt)][1]:.2f}" for dt in dts]
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
