"""The gait study of issue 3: many random starts, ablations, gears, turning, time step.

    python benchmarks/gait_study.py [--starts 200] [--ablation-starts 50] [--seconds 28]
                                    [--jobs 2] [--only starts,ablation,gears,centipede,gearchange,
                                                       newablation,turning,timestep]
                                    [--json results/gait_study.json] [--out DIR] [--executor ADDR]
                                    [--no-progress] [--params JSON] [--world JSON]

"gears": nominal duty 0.3-0.8 set as Millipede.set_gear does (push = S (1 - duty), swing =
S duty, S = 4 rad/s), with the gear legs (leg_length 0.02, sense_fraction 0.5) and with the
default legs; --plot PATH writes a plot of lag and legs per wave against the measured
duty (docs/images/gait_gears.png). "centipede": wave="retrograde",
pairing="antiphase". "gearchange": push -> fast -> push gear while walking
(millipede.gait.gear_change_run). "newablation": the new pieces taken away one at a time.
"timestep": the ablation's number of starts at each dt from 0.25 to 6 ms (the default is
2 ms), recorded every 10 ms whatever the dt.

Every run: one millipede (default MillipedeParams unless stated), brain off, walking straight
on, from a random leg start drawn from the world's stream (seed = run number), recorded
every 5 steps in C++ and measured by millipede.analysis (millipede.gait.sweep_run). "Coherent"
= R >= 0.9 on both sides over the last 8 cycles; "success" = coherent and converged within
20 cycles. Each table is one millipede.sweep over its variants and seeds, with a progress
bar, on --jobs worker processes (or a Dask scheduler: --executor dask://HOST:PORT);
--out DIR streams every table's rows to DIR/<table>.csv, and a study run again with the
same --out resumes (runs only what is missing). Prints markdown tables; nothing here passes
or fails.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import math
import os
import platform
import sys
import time

import numpy as np

import millipede as mp
from millipede import gait


def _variant_run(params, seed):
    """gait.sweep_run with the variant's MillipedeParams overrides (a JSON object)."""
    p = dict(params)
    overrides = json.loads(p.pop("variant"))
    return gait.sweep_run({**p, **overrides}, seed)


def _gear_change(params, seed):
    p = dict(params)
    overrides = json.loads(p.pop("variant"))
    gears = tuple(tuple(g) for g in json.loads(p.pop("gears")))
    r = gait.gear_change_run(mp.MillipedeParams(**overrides), seed=seed, gears=gears)
    out = {f"recovery_{i}": (math.inf if c is None else c) for i, c in enumerate(r["recovery_cycles"])}
    for i, st in enumerate(r["stretches"]):
        out.update({f"duty_{i}": st["duty"], f"R_{i}": st["R"], f"speed_{i}": st["speed_bl_cycle"]})
    return out


GEAR_LEGS = gait.GEAR_LEGS  # the gear legs of docs/gait.md
# nominal duties whose measured duty is 0.3, 0.4, ..., 0.8 with the gear legs (the legs wait
# at their rear limits a little, so the measured duty runs 0.03-0.05 above the nominal one)
GEAR_DUTIES = (0.26, 0.37, 0.47, 0.575, 0.675, 0.77)
# the default creature: the nominal duties whose measured duty is 0.3, 0.4, ..., 0.8
DEFAULT_DUTIES = (0.28, 0.38, 0.48, 0.58, 0.68, 0.79)
# the default legs with their own rules in every gear (the fast gears' rules off)
OWN_RULES = {"gear_rules_from": 0.2, "gear_rules_full": 0.2}
# the centipede on the default creature: the nominal duties whose measured duty is 0.4, ..., 0.8
CENTIPEDE = {"wave": "retrograde", "pairing": "antiphase"}
CENTIPEDE_DUTIES = (0.275, 0.43, 0.545, 0.65, 0.75)
GEAR_SUM = 4.0  # push_speed + swing_speed of the default params, which set_gear holds


def gear_speeds(duty):
    return {"push_speed": GEAR_SUM * (1 - duty), "swing_speed": GEAR_SUM * duty}


def _turn_run(params, seed):
    legs = json.loads(params.get("legs", "{}"))
    return gait.turn_test(params["angle"], params=mp.MillipedeParams(**legs) if legs else None, seed=seed)


class Study:
    """Where the study's sweeps run and stream."""

    def __init__(self, executor, out, progress, base=None, world=None):
        self.executor, self.out, self.progress = executor, out, progress
        # --params, --world: MillipedeParams and WorldParams fields of every run of `many`
        self.base, self.world = dict(base or {}), dict(world or {})

    def sweep(self, name, run, grid, seeds):
        out = os.path.join(self.out, f"{name}.csv") if self.out else None
        table = mp.sweep(run, grid, seeds, executor=self.executor, progress=self.progress and name, out=out)
        rows = table if isinstance(table, list) else table.to_dict("records")
        failed = [r for r in rows if r["error"] is not None]
        if failed:
            raise SystemExit(
                f"{name}: {len(failed)} runs failed, the first: seed {failed[0]['seed']}: {failed[0]['error']}"
            )
        return rows

    def many(self, name, overrides, starts, seconds, dt=None):
        grid = {"variant": [json.dumps({**self.base, **overrides}, sort_keys=True)], "seconds": [seconds]}
        if self.world:
            grid["world"] = [json.dumps(self.world, sort_keys=True)]
        if dt is not None:
            grid["dt"] = [dt]
        return self.sweep(name, _variant_run, grid, list(range(starts)))


def pct(x, q):
    x = np.asarray([v for v in x if v is not None and np.isfinite(v)])
    return float(np.percentile(x, q)) if len(x) else float("nan")


def describe(rows):
    n = len(rows)
    success = [r["coherent"] and r["converged_cycles"] <= 20 for r in rows]
    conv = [r["converged_cycles"] for r in rows if np.isfinite(r["converged_cycles"])]
    strict = [ok and r["direct"] and r["coll_last"] <= 0.05 for ok, r in zip(success, rows)]
    return {
        "runs": n,
        "success_pct": 100.0 * sum(success) / n,
        # success, the wave direct, and at most 0.05 contact onsets per leg per cycle in the last 8
        "strict_pct": 100.0 * sum(strict) / n,
        "coherent_pct": 100.0 * sum(r["coherent"] for r in rows) / n,
        "direct_pct": 100.0 * sum(r["direct"] for r in rows) / n,
        "R_p5": pct([r["R"] for r in rows], 5),
        "R_median": pct([r["R"] for r in rows], 50),
        "conv_median_cycles": pct(conv, 50),
        "conv_p95_cycles": pct(conv, 95) if len(conv) == n else math.inf,
        "lag_median": pct([r["lag"] for r in rows], 50),
        "lr_median": pct([r["lr"] for r in rows], 50),
        "duty_median": pct([r["duty"] for r in rows], 50),
        "freq_median_hz": pct([r["freq"] for r in rows], 50),
        "speed_bl_cycle": pct([r["speed_bl_cycle"] for r in rows], 50),
        "speed_bl_s": pct([r["speed_bl_s"] for r in rows], 50),
        "coll_last_median": pct([r["coll_last"] for r in rows], 50),
        "coll_all_median": pct([r["coll_all"] for r in rows], 50),
    }


def table(title, header, rows):
    print(f"\n### {title}\n")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        print("| " + " | ".join(r) + " |")
    sys.stdout.flush()


def f(x, nd=2):
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "-" if x is None or np.isnan(x) else "inf"
    return f"{x:.{nd}f}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--starts", type=int, default=200)
    ap.add_argument("--ablation-starts", type=int, default=50)
    ap.add_argument("--seconds", type=float, default=28.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", default="starts,ablation,gears,centipede,gearchange,newablation,turning,timestep")
    ap.add_argument(
        "--plot", default=None, help="gears: write the lag / legs-per-wave plot here (docs/images/gait_gears.png)"
    )
    ap.add_argument("--json", default=None)
    ap.add_argument("--out", default=None, help="stream each table's rows to DIR/<table>.csv (and resume)")
    ap.add_argument("--executor", default=None, help="dask://HOST:PORT: run on that Dask scheduler")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument(
        "--params",
        default="{}",
        help="MillipedeParams fields of every run (of the tables of random "
        "starts: starts, ablation, gears, centipede, newablation, timestep), a JSON object, e.g. "
        '\'{"foot_slip": "coulomb"}\'',
    )
    ap.add_argument(
        "--world",
        default="{}",
        help="WorldParams fields of the same runs, a JSON object, e.g. "
        '\'{"dt": 0.008, "implicit_bending": true}\' (the timestep table sets its own dt)',
    )
    a = ap.parse_args(argv)
    base, world = json.loads(a.params), json.loads(a.world)
    only = set(a.only.split(","))
    out = {"version": mp.__version__, "machine": platform.processor() or platform.machine(), "seconds": a.seconds}
    t0 = time.perf_counter()
    print(
        f"millipede {mp.__version__} gait study: {a.seconds:g} s per run, "
        f"{a.executor or f'{a.jobs} processes'}"
        + (f"; every run: MillipedeParams {base}" if base else "")
        + (f"; WorldParams {world}" if world else "")
    )
    out.update(params=base, world=world)
    client = None
    if a.executor:
        from dask.distributed import Client

        client = Client("tcp://" + a.executor.removeprefix("dask://"))
        executor = client.get_executor()
    else:
        executor = cf.ProcessPoolExecutor(a.jobs)
    with executor:
        study = Study(executor, a.out, not a.no_progress, base, world)
        if "starts" in only:
            d = describe(study.many("starts", {}, a.starts, a.seconds))
            out["starts"] = d
            table(
                f"{a.starts} random starts, default parameters",
                [
                    "success (R>=0.9 last 8 cycles, within 20 cycles)",
                    "direct",
                    "R p5 / median",
                    "convergence median / p95 [cycles]",
                    "lag [cycle/leg]",
                    "legs per wave",
                    "|dphi_LR| median",
                    "duty",
                    "frequency [Hz]",
                    "speed [BL/cycle]",
                    "collisions/leg/cycle (last 8 / all)",
                ],
                [
                    [
                        f"{d['success_pct']:.1f}%",
                        f"{d['direct_pct']:.1f}%",
                        f"{f(d['R_p5'], 3)} / {f(d['R_median'], 3)}",
                        f"{f(d['conv_median_cycles'], 1)} / {f(d['conv_p95_cycles'], 1)}",
                        f(d["lag_median"], 3),
                        f(1 / abs(d["lag_median"]), 1),
                        f(d["lr_median"], 3),
                        f(d["duty_median"]),
                        f(d["freq_median_hz"]),
                        f(d["speed_bl_cycle"], 3),
                        f"{f(d['coll_last_median'], 3)} / {f(d['coll_all_median'], 3)}",
                    ]
                ],
            )
        if "ablation" in only:
            variants = [
                ("all rules (default)", {}),
                ("leg_coordination=False (no rule, legs pass through)", {"leg_coordination": False}),
                ("without Y (yield)", {"rule_yield": False}),
                ("without E (early lift-off)", {"rule_early_liftoff": False}),
                ("without W (wait at the rear limit)", {"rule_wait": False}),
                ("without P (pair gate)", {"rule_pair": False}),
                ("paper's body: bending_stiffness=0", {"bending_stiffness": 0.0}),
            ]
            rows, out["ablation"] = [], {}
            for k, (name, ov) in enumerate(variants):
                d = describe(study.many(f"ablation-{k}", ov, a.ablation_starts, a.seconds))
                out["ablation"][name] = d
                rows.append(
                    [
                        name,
                        f"{d['success_pct']:.0f}%",
                        f"{f(d['R_p5'])} / {f(d['R_median'])}",
                        f"{d['direct_pct']:.0f}%",
                        f(d["lr_median"], 3),
                        f(d["coll_last_median"], 3),
                        f(d["speed_bl_cycle"], 3),
                    ]
                )
            table(
                f"ablation, {a.ablation_starts} random starts each",
                [
                    "variant",
                    "success",
                    "R p5 / median",
                    "direct",
                    "|dphi_LR|",
                    "collisions/leg/cycle (last 8)",
                    "speed [BL/cycle]",
                ],
                rows,
            )
        if "gears" in only:
            rows, out["gears"] = [], []
            for legs_name, legs, duties in (
                ("default creature", {}, DEFAULT_DUTIES),
                ("default legs, own rules in every gear", OWN_RULES, (0.3, 0.4, 0.5, 0.6, 0.7, 0.8)),
                ("gear legs", GEAR_LEGS, GEAR_DUTIES),
            ):
                for duty in duties:
                    tag = {"gear legs": "g", "default legs, own rules in every gear": "o"}.get(legs_name, "d")
                    d = describe(
                        study.many(f"gears-{tag}-{duty:g}", {**legs, **gear_speeds(duty)}, a.ablation_starts, a.seconds)
                    )
                    d.update(legs=legs_name, duty_set=duty)
                    out["gears"].append(d)
                    rows.append(
                        [
                            legs_name,
                            f(duty),
                            f"{GEAR_SUM * (1 - duty):.2f} / {GEAR_SUM * duty:.2f}",
                            f(d["duty_median"]),
                            f"{d['success_pct']:.0f}% / {d['strict_pct']:.0f}%",
                            f"{f(d['R_p5'])} / {f(d['R_median'], 3)}",
                            f(d["lag_median"], 3),
                            f(1 / abs(d["lag_median"]), 1),
                            f(d["lr_median"], 3),
                            f(d["freq_median_hz"]),
                            f(d["speed_bl_cycle"], 3),
                            f(d["speed_bl_s"], 3),
                            f(d["coll_last_median"], 3),
                        ]
                    )
            table(
                f"gears (set_gear's mapping), {a.ablation_starts} random starts each",
                [
                    "legs",
                    "duty set",
                    "push / swing [rad/s]",
                    "measured duty",
                    "success / also direct, collisions <= 0.05",
                    "R p5 / median",
                    "lag [cycle/leg]",
                    "legs per wave",
                    "|dphi_LR|",
                    "frequency [Hz]",
                    "speed [BL/cycle]",
                    "speed [BL/s]",
                    "collisions/leg/cycle (last 8)",
                ],
                rows,
            )
            if a.plot:
                try:
                    import matplotlib

                    matplotlib.use("Agg")
                    import matplotlib.pyplot as plt

                    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
                    for legs_name, marker in (
                        ("default creature", "o-"),
                        ("default legs, own rules in every gear", "s--"),
                        ("gear legs", "^-"),
                    ):
                        g = [d for d in out["gears"] if d["legs"] == legs_name]
                        x = [d["duty_median"] for d in g]
                        ok = [d["success_pct"] >= 95 for d in g]
                        axes[0].plot(x, [d["lag_median"] for d in g], marker, label=legs_name)
                        axes[1].plot(x, [1 / abs(d["lag_median"]) for d in g], marker, label=legs_name)
                        for ax, y in (
                            (axes[0], [d["lag_median"] for d in g]),
                            (axes[1], [1 / abs(d["lag_median"]) for d in g]),
                        ):
                            ax.scatter(
                                [xi for xi, o in zip(x, ok) if not o],
                                [yi for yi, o in zip(y, ok) if not o],
                                s=90,
                                facecolors="none",
                                edgecolors="r",
                            )
                    axes[0].set(xlabel="measured duty factor", ylabel="lag [cycle per leg] (< 0: direct)")
                    axes[1].set(xlabel="measured duty factor", ylabel="legs per wave")
                    axes[0].legend(fontsize=8)
                    axes[1].set_title("red circles: success < 95%", fontsize=8)
                    fig.tight_layout()
                    os.makedirs(os.path.dirname(a.plot) or ".", exist_ok=True)
                    fig.savefig(a.plot, dpi=110)
                    print(f"\nplot: {a.plot}")
                except ImportError:
                    print("\n(no matplotlib: no plot)")
        if "centipede" in only:
            variants = [
                ("millipede (default)", {}),
                ("centipede: wave=retrograde, pairing=antiphase", {"wave": "retrograde", "pairing": "antiphase"}),
                ("wave=retrograde only", {"wave": "retrograde"}),
                ("pairing=antiphase only", {"pairing": "antiphase"}),
                *((f"centipede, set_gear({duty})", {**CENTIPEDE, **gear_speeds(duty)}) for duty in CENTIPEDE_DUTIES),
                (
                    "centipede, gear legs, duty 0.5",
                    {"wave": "retrograde", "pairing": "antiphase", **GEAR_LEGS, **gear_speeds(0.5)},
                ),
            ]
            rows, out["centipede"] = [], {}
            for k, (name, ov) in enumerate(variants):
                rs = study.many(f"centipede-{k}", ov, a.ablation_starts, a.seconds)
                d = describe(rs)
                d["retrograde_pct"] = 100.0 * sum(r["lag"] > 0 for r in rs if r["lag"] == r["lag"]) / len(rs)
                # the centipede's success: coherent within 20 cycles, retrograde, the sides in antiphase
                d["centipede_pct"] = (
                    100.0
                    * sum(r["coherent"] and r["converged_cycles"] <= 20 and r["lag"] > 0 and r["lr"] >= 0.4 for r in rs)
                    / len(rs)
                )
                out["centipede"][name] = d
                rows.append(
                    [
                        name,
                        f"{d['success_pct']:.0f}%",
                        f"{d['direct_pct']:.0f}% / {d['retrograde_pct']:.0f}%",
                        f"{d['centipede_pct']:.0f}%",
                        f"{f(d['R_p5'])} / {f(d['R_median'], 3)}",
                        f(d["lag_median"], 3),
                        f(d["lr_median"], 3),
                        f(d["duty_median"]),
                        f(d["freq_median_hz"]),
                        f(d["speed_bl_cycle"], 3),
                        f(d["coll_last_median"], 3),
                    ]
                )
            table(
                f"centipede, {a.ablation_starts} random starts each",
                [
                    "variant",
                    "success",
                    "direct / retrograde",
                    "success, retrograde, |dphi_LR| >= 0.4",
                    "R p5 / median",
                    "lag [cycle/leg]",
                    "|dphi_LR|",
                    "duty",
                    "frequency [Hz]",
                    "speed [BL/cycle]",
                    "collisions/leg/cycle (last 8)",
                ],
                rows,
            )
        if "gearchange" in only:
            cases = [
                ("gear legs: 0.77 -> 0.37 -> 0.77", GEAR_LEGS, [[0.77, 10.0], [0.37, 10.0], [0.77, 10.0]]),
                ("gear legs: 0.77 -> 0.26 -> 0.77", GEAR_LEGS, [[0.77, 10.0], [0.26, 10.0], [0.77, 10.0]]),
                ("default creature: 0.79 -> 0.28 -> 0.79", {}, [[0.79, 10.0], [0.28, 10.0], [0.79, 10.0]]),
                ("default creature: 0.79 -> 0.38 -> 0.79", {}, [[0.79, 10.0], [0.38, 10.0], [0.79, 10.0]]),
                ("default creature: 0.75 -> 0.6 -> 0.75", {}, [[0.75, 10.0], [0.6, 10.0], [0.75, 10.0]]),
            ]
            rows, out["gearchange"] = [], {}
            starts = min(a.ablation_starts, 20)
            for k, (name, ov, gears) in enumerate(cases):
                rs = study.sweep(
                    f"gearchange-{k}",
                    _gear_change,
                    {"variant": [json.dumps(ov, sort_keys=True)], "gears": [json.dumps(gears)]},
                    list(range(starts)),
                )
                within = [sum(r[f"recovery_{i}"] <= 3 for r in rs) for i in (0, 1)]
                d = {
                    "runs": len(rs),
                    "within3": within,
                    "recovery_p95": [
                        pct([r[f"recovery_{i}"] for r in rs], 95)
                        if all(np.isfinite(r[f"recovery_{i}"]) for r in rs)
                        else math.inf
                        for i in (0, 1)
                    ],
                    "duty": [pct([r[f"duty_{i}"] for r in rs], 50) for i in range(3)],
                    "R": [pct([r[f"R_{i}"] for r in rs], 50) for i in range(3)],
                    "speed": [pct([r[f"speed_{i}"] for r in rs], 50) for i in range(3)],
                }
                out["gearchange"][name] = d
                rows.append(
                    [
                        name,
                        f"{within[0]}/{len(rs)} ({f(d['recovery_p95'][0], 2)})",
                        f"{within[1]}/{len(rs)} ({f(d['recovery_p95'][1], 2)})",
                        " / ".join(f(x) for x in d["duty"]),
                        " / ".join(f(x, 3) for x in d["R"]),
                        " / ".join(f(x, 3) for x in d["speed"]),
                    ]
                )
            table(
                f"gear change while walking (10 s each gear), {starts} random starts each",
                [
                    "gears (nominal duty)",
                    "R >= 0.9 again within 3 cycles: to the fast gear (p95 cycles)",
                    "back to the push gear (p95 cycles)",
                    "measured duty per stretch",
                    "R per stretch (2nd half)",
                    "speed per stretch [BL/cycle]",
                ],
                rows,
            )
        if "newablation" in only:
            fast = gear_speeds(GEAR_DUTIES[0])
            variants = [
                (
                    f"gear legs, set_gear({GEAR_DUTIES[0]}): all (leg_length 0.02, sense_fraction 0.55, 25 degrees, "
                    "swing_heading_link 0.3)",
                    {**GEAR_LEGS, **fast},
                ),
                (
                    "  without the E fraction (sense_fraction 0: fixed 7 mm)",
                    {**GEAR_LEGS, **fast, "sense_fraction": 0.0, "fast_sense_fraction": 0.0},
                ),
                ("  without the shorter legs (leg_length 0.03)", {**GEAR_LEGS, **fast, "leg_length": 0.03}),
                (
                    "  without the heading's damping (swing_heading_link 1: the front link)",
                    {**GEAR_LEGS, **fast, "swing_heading_link": 1.0, "fast_heading_link": 1.0},
                ),
                ("  without the wider sweep (20 degrees)", {**GEAR_LEGS, **fast, "leg_swing_limit": math.radians(20)}),
                ("  with rule S (swing stall)", {**GEAR_LEGS, **fast, "rule_swing_stall": True}),
                ("  P window 0.05 (just lifted)", {**GEAR_LEGS, **fast, "pair_window": 0.05}),
                (
                    f"default creature, set_gear({DEFAULT_DUTIES[0]}): all (the fast gears' rules: E at "
                    "fast_sense_fraction 0.45, fast_heading_link 0.05, W's clearance relaxed)",
                    gear_speeds(DEFAULT_DUTIES[0]),
                ),
                (
                    "  without the E fraction (fast_sense_fraction 0: the fixed 7 mm)",
                    {**gear_speeds(DEFAULT_DUTIES[0]), "fast_sense_fraction": 0.0},
                ),
                (
                    "  without the heading's damping (fast_heading_link 1)",
                    {**gear_speeds(DEFAULT_DUTIES[0]), "fast_heading_link": 1.0},
                ),
                ("  without any (the own rules in every gear)", {**gear_speeds(DEFAULT_DUTIES[0]), **OWN_RULES}),
                (
                    f"centipede, set_gear({CENTIPEDE_DUTIES[0]}): all",
                    {**CENTIPEDE, **gear_speeds(CENTIPEDE_DUTIES[0])},
                ),
                (
                    "  without the fast gears' rules",
                    {**CENTIPEDE, **gear_speeds(CENTIPEDE_DUTIES[0]), **OWN_RULES},
                ),
                ("centipede: all", {"wave": "retrograde", "pairing": "antiphase"}),
                (
                    "  without E (no early touch-down)",
                    {"wave": "retrograde", "pairing": "antiphase", "rule_early_liftoff": False},
                ),
                (
                    "  without W (no wait for the leg ahead)",
                    {"wave": "retrograde", "pairing": "antiphase", "rule_wait": False},
                ),
                ("  without Y", {"wave": "retrograde", "pairing": "antiphase", "rule_yield": False}),
                ("  without P (pair gate)", {"wave": "retrograde", "pairing": "antiphase", "rule_pair": False}),
                (
                    "  without E and W (neither the early touch-down nor the wait)",
                    {"wave": "retrograde", "pairing": "antiphase", "rule_early_liftoff": False, "rule_wait": False},
                ),
                (
                    "  without E, W and Y",
                    {
                        "wave": "retrograde",
                        "pairing": "antiphase",
                        "rule_early_liftoff": False,
                        "rule_wait": False,
                        "rule_yield": False,
                    },
                ),
            ]
            rows, out["newablation"] = [], {}
            for k, (name, ov) in enumerate(variants):
                rs = study.many(f"newablation-{k}", ov, a.ablation_starts, a.seconds)
                d = describe(rs)
                out["newablation"][name] = d
                rows.append(
                    [
                        name,
                        f"{d['success_pct']:.0f}%",
                        f"{f(d['R_p5'])} / {f(d['R_median'])}",
                        f(d["lag_median"], 3),
                        f(d["lr_median"], 3),
                        f(d["duty_median"]),
                        f(d["coll_last_median"], 3),
                        f(d["speed_bl_cycle"], 3),
                    ]
                )
            table(
                f"ablation of the new pieces, {a.ablation_starts} random starts each",
                [
                    "variant",
                    "success",
                    "R p5 / median",
                    "lag [cycle/leg]",
                    "|dphi_LR|",
                    "duty",
                    "collisions/leg/cycle (last 8)",
                    "speed [BL/cycle]",
                ],
                rows,
            )
        if "turning" in only:
            rows, out["turning"] = [], []
            for legs_name, legs in (
                ("default", {}),
                (f"default, set_gear({DEFAULT_DUTIES[0]})", gear_speeds(DEFAULT_DUTIES[0])),
                ("gear legs", GEAR_LEGS),
            ):
                grid = {"angle": [math.pi / 2]}
                if legs:
                    grid["legs"] = [json.dumps(legs, sort_keys=True)]
                tag = {"gear legs": "-g"}.get(legs_name, "" if not legs else "-f")
                for seed, t in enumerate(study.sweep(f"turning{tag}", _turn_run, grid, list(range(10)))):
                    t = {k: v for k, v in t.items() if k not in ("angle", "seed", "wall_s", "error", "legs")}
                    t["legs"] = legs_name
                    out["turning"].append(t)
                    rows.append(
                        [
                            legs_name,
                            str(seed),
                            f(t["turned_deg"], 1),
                            f(t["error_deg"], 2),
                            f(t["time_to_within_5deg_s"], 1),
                            f(t["tail_max_lateral_deviation_body_widths"], 2),
                        ]
                    )
            table(
                "turning: objective 90 degrees after 5 s of walking, 30 s",
                [
                    "legs",
                    "seed",
                    "turned [deg]",
                    "error [deg]",
                    "time to within 5 deg [s]",
                    "tail's largest deviation from the head's path [body widths]",
                ],
                rows,
            )
        if "timestep" in only:
            rows, out["timestep"] = [], []
            reference = None
            for dt in (2.5e-4, 5e-4, 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3):
                d = describe(study.many(f"timestep-{dt * 1e3:g}ms", {}, a.ablation_starts, a.seconds, dt))
                d.update(dt=dt)
                out["timestep"].append(d)
                reference = reference or d["speed_bl_cycle"]
                rows.append(
                    [
                        f"{dt * 1e3:g}",
                        f"{d['success_pct']:.0f}%",
                        f(d["conv_median_cycles"], 2),
                        f(d["lag_median"], 3),
                        f(d["duty_median"]),
                        f(d["freq_median_hz"]),
                        f(d["speed_bl_cycle"], 4),
                        f"{100 * (d['speed_bl_cycle'] / reference - 1):+.1f}%",
                        f(d["coll_last_median"], 3),
                    ]
                )
            table(
                f"time step, {a.ablation_starts} random starts each (default dt = 2 ms)",
                [
                    "dt [ms]",
                    "success",
                    "convergence median [cycles]",
                    "lag [cycle/leg]",
                    "duty",
                    "frequency [Hz]",
                    "speed [BL/cycle]",
                    "speed vs the smallest dt",
                    "collisions/leg/cycle (last 8)",
                ],
                rows,
            )
    if client is not None:
        client.close()
    out["wall_s"] = time.perf_counter() - t0
    print(f"\nwall time {out['wall_s']:.0f} s")
    if a.json:
        os.makedirs(os.path.dirname(a.json) or ".", exist_ok=True)
        with open(a.json, "w") as fh:
            json.dump(out, fh, indent=1, default=float)


if __name__ == "__main__":
    main()
