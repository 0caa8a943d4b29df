"""Run the leg-coordination study and print the tables of REPORT.md.

    python3 run_study.py                 # every table, 200 starts x 30 cycles each
    python3 run_study.py main ablation   # some tables
    python3 run_study.py --starts 40 ... # fewer starts (quick look)

Tables: final (v2 = recommended_rules()), ablation, lr, lr2 (not run for the report),
lrgear, gears, leglen, margin, jitter, jitter2, coll.  Uses 2 processes.
Each configuration is simulated with the same seed (0), i.e. the same 200 random starts.
"""
from __future__ import annotations

import math
import multiprocessing as mp
import sys
import time

import numpy as np

import gait_proto as gp

REC = dict()  # v1 set = Rules() defaults: Y direct + E + W + LR gate (all sections)
FINAL = dict(E_any=True, S=True, lr_mode="gate_tail", lr_window=0.05)  # = recommended_rules()

OFF = dict(yield_policy="none", E=False, W=False, lr_mode="none")

TABLES = {
    "main": [
        ("recommended (Y+E+W+LR gate)", {}, REC),
    ],
    "ablation": [
        ("recommended (Y+E+W+LR gate)", {}, REC),
        ("all coordination off (legs pass through)", {}, OFF),
        ("Y only (plain collision yield, direct)", {}, dict(E=False, W=False, lr_mode="none")),
        ("Y only, retrograde policy", {}, dict(yield_policy="retrograde", E=False, W=False, lr_mode="none")),
        ("without Y (legs may pass through)", {}, dict(yield_policy="none")),
        ("without E (Y+W+LR)", {}, dict(E=False)),
        ("without W (Y+E+LR)", {}, dict(W=False)),
        ("without LR (Y+E+W)", {}, dict(lr_mode="none")),
        ("Cruse C1+C2 instead of E+W (+Y, LR gate)", {}, dict(E=False, W=False, C1=True, C2=True)),
        ("Cruse C1+C2 + E (+Y, LR gate)", {}, dict(W=False, C1=True, C2=True)),
    ],
    "lr": [
        ("LR none", {}, dict(lr_mode="none")),
        ("LR gate (contra: leader waits at PEP for partner)", {}, dict(lr_mode="gate")),
        ("LR contra_excite (partner swing lifts me, theta<=0)", {}, dict(lr_mode="contra_excite")),
        ("LR contra_pep (partner swing releases my wait)", {}, dict(lr_mode="contra_pep")),
        ("LR load_pep, own load>=1.5 releases wait", {}, dict(lr_mode="load_pep", lr_load=1.5)),
        ("LR load_pep, own load>=2.0 releases wait", {}, dict(lr_mode="load_pep", lr_load=2.0)),
        ("LR load_pep, own load>=2.5 releases wait", {}, dict(lr_mode="load_pep", lr_load=2.5)),
        ("LR gate_tail (gate on the tail pair only)", {}, dict(lr_mode="gate_tail")),
        ("LR load_tail, tail leg lifts if own load>=1.5, theta<=0", {}, dict(lr_mode="load_tail", lr_load=1.5)),
        ("U plain unloading (load>1.5 blocks lift-off), no LR", {}, dict(lr_mode="none", U=True)),
        ("U plain unloading, duty 0.5 (push=swing=1), no LR", dict(push_speed=1.0, swing_speed=1.0), dict(lr_mode="none", U=True)),
        ("U plain unloading, Y only (free legs)", {}, dict(lr_mode="none", U=True, E=False, W=False)),
        ("PS push speed ~ own load, no LR", {}, dict(lr_mode="none", PS=True)),
    ],
    "lr2": [
        ("LR gate_tail (gate on the tail pair only)", {}, dict(lr_mode="gate_tail")),
        ("LR load_tail, tail leg lifts if own load>=1.5, theta<=0", {}, dict(lr_mode="load_tail", lr_load=1.5)),
        ("U plain unloading, duty 0.5 (push=swing=1), no LR", dict(push_speed=1.0, swing_speed=1.0), dict(lr_mode="none", U=True)),
        ("U plain unloading, duty 0.5, Y only", dict(push_speed=1.0, swing_speed=1.0), dict(lr_mode="none", U=True, E=False, W=False)),
    ],
    "final": [
        ("v2 recommended, duty 0.75 (push 1, swing 3)", {}, FINAL),
        ("v2, duty 0.30 (push 2.33, swing 1)", dict(push_speed=7 / 3, swing_speed=1.0), FINAL),
        ("v2, duty 0.50 (push 1, swing 1)", dict(push_speed=1.0, swing_speed=1.0), FINAL),
        ("v2, duty 0.70 (push 1, swing 2.33)", dict(push_speed=1.0, swing_speed=7 / 3), FINAL),
        ("v2, l/L = 2", dict(leg_length_ratio=2.0), FINAL),
        ("v2, l/L = 5", dict(leg_length_ratio=5.0), FINAL),
        ("v2, jitter 10%", dict(speed_jitter=0.10), FINAL),
        ("v2, jitter 10%, duty 0.30", dict(push_speed=7 / 3, swing_speed=1.0, speed_jitter=0.10), FINAL),
        ("v2 without LR", {}, dict(FINAL, lr_mode="none")),
        ("v2 without W", {}, dict(FINAL, W=False)),
        ("v2 without E (E_any off too)", {}, dict(FINAL, E=False, E_any=False)),
    ],
    "lrgear": [
        ("duty 0.30: LR gate, window inf", dict(push_speed=7 / 3, swing_speed=1.0), dict(lr_window=math.inf)),
        ("duty 0.30: LR gate, window 0.05 rad", dict(push_speed=7 / 3, swing_speed=1.0), dict(lr_window=0.05)),
        ("duty 0.30: LR gate_tail, window 0.05 rad", dict(push_speed=7 / 3, swing_speed=1.0), dict(lr_mode="gate_tail", lr_window=0.05)),
        ("duty 0.30: LR load_tail", dict(push_speed=7 / 3, swing_speed=1.0), dict(lr_mode="load_tail")),
        ("duty 0.30: LR contra_excite", dict(push_speed=7 / 3, swing_speed=1.0), dict(lr_mode="contra_excite")),
        ("duty 0.75: LR gate, window 0.05 rad", {}, dict(lr_window=0.05)),
        ("duty 0.75: LR gate_tail, window 0.05 rad", {}, dict(lr_mode="gate_tail", lr_window=0.05)),
        ("duty 0.50: LR gate, window 0.05 rad", dict(push_speed=1.0, swing_speed=1.0), dict(lr_window=0.05)),
    ],
    "jitter2": [
        ("jitter 10%: recommended + E_any", dict(speed_jitter=0.10), dict(E_any=True)),
        ("jitter 10%: recommended + S", dict(speed_jitter=0.10), dict(S=True)),
        ("jitter 10%: recommended + E_any + S", dict(speed_jitter=0.10), dict(E_any=True, S=True)),
        ("jitter 20%: recommended + E_any + S", dict(speed_jitter=0.20), dict(E_any=True, S=True)),
        ("no jitter: recommended + E_any + S", {}, dict(E_any=True, S=True)),
        ("duty 0.30, jitter 10%: + E_any + S, gate window 0.05", dict(push_speed=7 / 3, swing_speed=1.0, speed_jitter=0.10), dict(E_any=True, S=True, lr_window=0.05)),
    ],
    "gears": [
        ("duty 0.30 (push 2.33, swing 1.0)", dict(push_speed=7 / 3, swing_speed=1.0), REC),
        ("duty 0.40 (push 1.5, swing 1.0)", dict(push_speed=1.5, swing_speed=1.0), REC),
        ("duty 0.50 (push 1.0, swing 1.0)", dict(push_speed=1.0, swing_speed=1.0), REC),
        ("duty 0.60 (push 1.0, swing 1.5)", dict(push_speed=1.0, swing_speed=1.5), REC),
        ("duty 0.70 (push 1.0, swing 2.33)", dict(push_speed=1.0, swing_speed=7 / 3), REC),
        ("duty 0.75 (push 1.0, swing 3.0) default", dict(push_speed=1.0, swing_speed=3.0), REC),
    ],
    "leglen": [
        ("l/L=2 recommended", dict(leg_length_ratio=2.0), REC),
        ("l/L=3 recommended", dict(leg_length_ratio=3.0), REC),
        ("l/L=5 recommended", dict(leg_length_ratio=5.0), REC),
        ("l/L=2 Y only", dict(leg_length_ratio=2.0), dict(E=False, W=False, lr_mode="none")),
        ("l/L=3 Y only", dict(leg_length_ratio=3.0), dict(E=False, W=False, lr_mode="none")),
        ("l/L=5 Y only", dict(leg_length_ratio=5.0), dict(E=False, W=False, lr_mode="none")),
    ],
    "margin": [
        ("sense margin 0.5 mm", {}, dict(sense_margin=0.0005)),
        ("sense margin 1 mm", {}, dict(sense_margin=0.001)),
        ("sense margin 2 mm (default)", {}, dict(sense_margin=0.002)),
        ("sense margin 3 mm", {}, dict(sense_margin=0.003)),
        ("sense margin 4 mm", {}, dict(sense_margin=0.004)),
    ],
    "jitter": [
        ("recommended, per-leg speed jitter 5%", dict(speed_jitter=0.05), REC),
        ("recommended, per-leg speed jitter 10%", dict(speed_jitter=0.10), REC),
        ("recommended, jitter 10%, wait timeout 0.3 s", dict(speed_jitter=0.10), dict(wait_max=0.3)),
        ("LR load_tail (strictly local), jitter 10%", dict(speed_jitter=0.10), dict(lr_mode="load_tail")),
        ("LR gate_tail, jitter 10%", dict(speed_jitter=0.10), dict(lr_mode="gate_tail")),
        ("recommended, per-leg speed jitter 20%", dict(speed_jitter=0.20), REC),
        ("Y only, per-leg speed jitter 10%", dict(speed_jitter=0.10), dict(E=False, W=False, lr_mode="none")),
    ],
}

COLS = [("success", "ok%", lambda v: f"{100 * v:.1f}"),
        ("R_med", "R med", lambda v: f"{v:.3f}"),
        ("R_min", "R min", lambda v: f"{v:.3f}"),
        ("conv_med", "conv med", lambda v: f"{v:.1f}" if math.isfinite(v) else "inf"),
        ("conv_p95", "conv p95", lambda v: f"{v:.1f}" if math.isfinite(v) else "inf"),
        ("direct", "direct%", lambda v: f"{100 * v:.1f}"),
        ("lag_med", "lag", lambda v: f"{v:+.3f}"),
        ("legs_per_wave", "legs/wave", lambda v: f"{v:.1f}"),
        ("lr_med", "abs LR med", lambda v: f"{v:.3f}"),
        ("lr_p95", "abs LR p95", lambda v: f"{v:.3f}"),
        ("duty", "duty", lambda v: f"{v:.2f}"),
        ("freq", "f (Hz)", lambda v: f"{v:.2f}"),
        ("coll_first", "coll cyc1", lambda v: f"{v:.2f}"),
        ("coll_last", "coll last8", lambda v: f"{v:.3f}"),
        ("max_load", "max load", lambda v: f"{v:.1f}"),
        ("max_run", "max unsup", lambda v: f"{v:.0f}"),
        ("falling", "fall%", lambda v: f"{100 * v:.0f}"),
        ]


def run_one(args):
    name, pkw, rkw, B, cycles = args
    t0 = time.time()
    p = gp.Params(**pkw)
    r = gp.Rules(**rkw)
    res = gp.simulate(p, r, B=B, n_cycles=cycles, seed=0)
    m = gp.measure(res)
    s = gp.summary(m)
    s["coll_curve"] = m["coll_by_cycle"].mean(axis=0)
    s["R_dist"] = np.percentile(m["R_last"], [5, 25, 50, 75, 95])
    s["secs"] = time.time() - t0
    return name, s


def print_table(title, rows):
    print(f"\n### {title}\n")
    print("| configuration | " + " | ".join(c[1] for c in COLS) + " |")
    print("|---|" + "---|" * len(COLS))
    for name, s in rows:
        print(f"| {name} | " + " | ".join(f(s[k]) for k, _, f in COLS) + " |")
    sys.stdout.flush()


def main(argv):
    B, cycles = 200, 30.0
    names = []
    i = 0
    while i < len(argv):
        if argv[i] == "--starts":
            B = int(argv[i + 1]); i += 2
        elif argv[i] == "--cycles":
            cycles = float(argv[i + 1]); i += 2
        else:
            names.append(argv[i]); i += 1
    names = names or [n for n in TABLES if n != "main"] + ["coll"]
    print(f"# gait_proto study: {B} random starts x {cycles:g} nominal cycles per configuration "
          f"(seed 0), dt = 1 ms")
    print("Columns: ok% = share of starts with R >= 0.9 on both sides over the last 8 cycles"
          " AND converged (sliding 2-cycle R >= 0.9 to the end) within 20 cycles; conv = "
          "convergence time in measured cycles (end of the first good 2-cycle window); lag = "
          "median mean lag (NEGATIVE = DIRECT); abs LR = median over starts of the median "
          "|left-right phase| (cycles); coll = contact onsets per leg per cycle (first cycle, "
          "mean of last 8); max load = median over starts of the max normalised leg load "
          "(1 = half a section's weight); max unsup = longest run of unsupported sections.")
    jobs = []
    for n in names:
        if n == "coll":
            continue
        for (name, pkw, rkw) in TABLES[n]:
            jobs.append((name, pkw, rkw, B, cycles))
    uniq = {}
    for j in jobs:
        uniq.setdefault((j[0], repr(j[1]), repr(j[2])), j)
    with mp.Pool(2) as pool:
        done = dict()
        for name, s in pool.imap(run_one, list(uniq.values())):
            done[name] = s
    for n in names:
        if n == "coll":
            continue
        print_table(n, [(name, done[name]) for (name, _, _) in TABLES[n]])
    if "coll" in names or "ablation" in names:
        print("\n### collisions per leg per cycle, by cycle (mean over starts)\n")
        keys = [k for k in done if k.startswith(("recommended (", "Y only (", "without E", "Cruse C1+C2 instead"))]
        print("| configuration | " + " | ".join(f"c{c}" for c in range(8)) + " | c20-29 |")
        print("|---|" + "---|" * 9)
        for k in keys:
            cc = done[k]["coll_curve"]
            print(f"| {k} | " + " | ".join(f"{cc[c]:.3f}" for c in range(8)) + f" | {cc[20:30].mean():.3f} |")
    print("\nR over last 8 cycles, percentiles 5/25/50/75/95:")
    for k, s in done.items():
        print(f"  {k}: " + " ".join(f"{v:.2f}" for v in s["R_dist"]) + f"   ({s['secs']:.0f} s)")


if __name__ == "__main__":
    main(sys.argv[1:])
