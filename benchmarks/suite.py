"""The benchmark suite: implicit vs implicit_scalar vs explicit vs Bullet (and MuJoCo as an
outside peer), each measured in the same run on this machine.

    .venv/bin/python benchmarks/suite.py [--quick] [--out results/benchmarks] [--docs docs/benchmarks.md]

Writes into --out one CSV per part, suite.md (the tables) and PNG plots, and with --docs
replaces the section between the suite's markers in that file with suite.md. Parts:

1. cost per node-step vs N (10 ... 10^5) of a free chain, every integrator and backend
   (Bullet as far as it goes within its time budget), the paper's dense inverse to 1000
   (from bench_integrators --csv, the C++ Eigen inverse);
2. the largest stable dt vs link stiffness (bisection; a run is stable when 2000 steps of
   a perturbed free chain neither raise nor stretch a link by half), with the explicit
   sqrt(m/k) line;
3. accuracy: a chain pinned at one end falls and swings under gravity; the error of its
   nodes at t = 0.5 s against a converged reference (dt = 1e-5 s, the same integrator), and
   the order of convergence fitted on the log-log plot;
4. energy drift of a free undamped chain over 10^5 steps;
5. the default walking millipede: simulated seconds per wall second for every backend and
   integrator at the largest dt whose speed stays within 5% of its dt -> 0 value;
6. MuJoCo, when installed (`pip install mujoco`), on an equivalent spring chain and a
   20-segment, 40-leg creature with a prescribed leg pattern;
7. convergence in dt of the walking creature (benchmarks/dt_convergence.py): speed, duty,
   swing time and R (the lower side's) at dt = 0.25, 0.5, 1, 2 ms for every integrator and
   both backends, the mean of 2 starts, 20 s each (figures after 4 s), one plot
   (dt_convergence.png).

--quick runs each part once at its smallest size (CI: it shows the suite runs). Nothing
here passes or fails: the figures are printed, with the ratios of one run.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import platform
import subprocess
import time
from pathlib import Path

import numpy as np

import millipede as mp

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
INTEGRATORS = ("implicit", "implicit_scalar", "explicit")
BEGIN, END = "<!-- suite.py: begin -->", "<!-- suite.py: end -->"


def backends():
    """The mechanics backends this build has."""
    if hasattr(mp, "backends"):
        return list(mp.backends())
    return ["native"]


def engines():
    """(label, backend, integrator) for every engine of this build."""
    out = [(i, "native", i) for i in INTEGRATORS]
    if "bullet" in backends():
        out.append(("bullet", "bullet", "implicit"))
    return out


# --- scenes --------------------------------------------------------------------------------


def chain_params(n, stiffness=40.0, damping=0.1):
    return mp.MillipedeParams(
        segments=n, legs=False, spring_stiffness=stiffness, spring_damping=damping, bending_stiffness=0.0
    )


def free_chain(backend, integrator, dt, n, stiffness=40.0, damping=0.1, amplitude=0.001, seed=0):
    """A straight chain in free space (no gravity, no ground), its nodes moved by up to
    `amplitude` [m] at random."""
    w = mp.World(mp.WorldParams(backend=backend, integrator=integrator, dt=dt, gravity=0.0, ground=False, seed=seed))
    m = w.add_millipede(chain_params(n, stiffness, damping), position=(0.0, 0.0, 0.0), brain=False)
    rng = np.random.default_rng(seed)
    m.set_positions(m.positions + rng.uniform(-amplitude, amplitude, m.positions.shape))
    return w, m


def hanging_chain(backend, integrator, dt, n=10):
    """A chain pinned at its head, horizontal at rest length, falling and swinging under gravity."""
    w = mp.World(mp.WorldParams(backend=backend, integrator=integrator, dt=dt, ground=False))
    m = w.add_millipede(chain_params(n, stiffness=40.0, damping=0.0), position=(0.0, 0.0, 0.0), brain=False)
    m.set_pinned(0)
    return w, m


def timed(w, min_seconds):
    """Wall seconds per step of w.step, batches doubled until one lasts min_seconds / 4;
    the best of three batches."""
    steps = 1
    while True:
        t0 = time.perf_counter()
        w.step(steps)
        took = time.perf_counter() - t0
        if took > min_seconds / 4 or steps > 1 << 24:
            break
        steps *= 2
    best = took
    for _ in range(2):
        t0 = time.perf_counter()
        w.step(steps)
        best = min(best, time.perf_counter() - t0)
    return best / steps


# --- 1. cost per node-step ----------------------------------------------------------------


def part_cost(quick, budget_s):
    sizes = [10] if quick else [10, 100, 1000, 10_000, 100_000]
    rows = []
    for label, backend, integrator in engines():
        spent, last = 0.0, None  # last: (N, s per step) of the size before
        for n in sizes:
            # Bullet as far as it goes in a minute: a size whose steps would take more than
            # 20 ms each (predicted from the size before, linearly) is left out
            predicted = last[1] * n / last[0] if last else 0.0
            if backend == "bullet" and (spent > (5.0 if quick else 60.0) or predicted > 0.02):
                rows.append(dict(engine=label, N=n, ns_per_node_step=math.nan, note="past its minute"))
                print(f"  cost  {label:16s} N = {n:6d}: left out (about {predicted * 1e3:.0f} ms a step)")
                continue
            t0 = time.perf_counter()
            w, _ = free_chain(backend, integrator, 1e-3, n)
            per_step = timed(w, budget_s)
            spent += time.perf_counter() - t0
            last = (n, per_step)
            rows.append(dict(engine=label, N=n, ns_per_node_step=per_step * 1e9 / n, note=""))
            print(f"  cost  {label:16s} N = {n:6d}: {per_step * 1e9 / n:9.1f} ns/node-step", flush=True)
    rows += dense_inverse_rows(quick)
    rows += mujoco_chain_rows(sizes, budget_s)
    return rows


def dense_inverse_rows(quick):
    found = [ROOT / "build" / b / "benchmarks" / "bench_integrators" for b in ("bench", "cpp")]
    exe = next((e for e in found if e.exists()), found[0])
    if not exe.exists():
        print(f"  cost  dense inverse: {exe} not built (bash benchmarks/run.sh builds it); skipped")
        return []
    out = exe.parent / "dense.csv"
    subprocess.run(
        [str(exe), "--dense-csv", str(out)] + (["--quick"] if quick else []), check=True, stdout=subprocess.DEVNULL
    )
    rows = []
    with open(out) as f:
        for r in csv.DictReader(f):
            rows.append(
                dict(
                    engine="dense inverse (paper)",
                    N=int(r["N"]),
                    ns_per_node_step=float(r["ns_per_node_step"]),
                    note="",
                )
            )
            print(f"  cost  dense inverse    N = {int(r['N']):6d}: {float(r['ns_per_node_step']):9.1f} ns/node-step")
    return rows


# --- 2. largest stable dt vs stiffness ----------------------------------------------------


def stable(backend, integrator, dt, k, n=20):
    try:
        w, m = free_chain(backend, integrator, dt, n, stiffness=k, amplitude=0.002)
        w.step(2000)
    except mp.SimulationError:
        return False
    x = m.positions
    lengths = np.linalg.norm(np.diff(x, axis=0), axis=1)
    return bool(np.all(np.abs(lengths / 0.01 - 1.0) <= 0.5))


def part_stability(quick):
    stiffnesses = [40.0] if quick else [10.0, 40.0, 160.0, 640.0, 2560.0, 10_240.0, 40_960.0]
    rows = []
    m = 0.002
    for label, backend, integrator in engines():
        for k in stiffnesses:
            lo, hi = 1e-6, 10.0
            if stable(backend, integrator, hi, k):
                best = hi
            else:
                for _ in range(8 if quick else 18):
                    mid = math.sqrt(lo * hi)
                    if stable(backend, integrator, mid, k):
                        lo = mid
                    else:
                        hi = mid
                best = lo
            limit = math.sqrt(m / k)
            rows.append(
                dict(engine=label, stiffness=k, largest_stable_dt=best, sqrt_m_over_k=limit, ratio=best / limit)
            )
            print(
                f"  stable {label:16s} k = {k:8.0f} N/m: dt <= {best:.3g} s ({best / limit:.3g} sqrt(m/k))", flush=True
            )
    return rows


# --- 3. accuracy ----------------------------------------------------------------------------


def part_accuracy(quick):
    t_end = 0.5
    dts = [1e-3] if quick else [5e-3, 2e-3, 1e-3, 5e-4, 2e-4, 1e-4]
    ref_dt = 1e-4 if quick else 1e-5
    rows = []
    for label, backend, integrator in engines():
        w, m = hanging_chain(backend, integrator, ref_dt)
        try:
            w.run(t_end)
        except mp.SimulationError:
            continue
        ref = m.positions.copy()
        for dt in dts:
            w, m = hanging_chain(backend, integrator, dt)
            try:
                w.run(t_end)
                err = float(np.max(np.linalg.norm(m.positions - ref, axis=1)))
            except mp.SimulationError:
                err = math.nan
            rows.append(dict(engine=label, dt=dt, error_m=err))
            print(f"  accuracy {label:16s} dt = {dt:8.1e} s: error {err:.3e} m", flush=True)
    return rows


def orders(rows):
    out = {}
    for label in sorted({r["engine"] for r in rows}):
        pts = [
            (r["dt"], r["error_m"])
            for r in rows
            if r["engine"] == label and r["error_m"] > 0 and math.isfinite(r["error_m"])
        ]
        # the slope over the finest dts (the coarse ones are past the asymptotic range)
        pts = sorted(pts)[:4]
        if len(pts) >= 2:
            out[label] = float(np.polyfit(np.log([p[0] for p in pts]), np.log([p[1] for p in pts]), 1)[0])
    return out


# --- 4. energy drift ---------------------------------------------------------------------------


def part_energy(quick):
    steps = 1000 if quick else 100_000
    rows = []
    for label, backend, integrator in engines():
        dt = 1e-3 if integrator != "explicit" else 5e-4
        w, m = free_chain(backend, integrator, dt, 20, damping=0.0, amplitude=0.001)
        e0 = m.energy().total
        try:
            w.step(steps)
            e1 = m.energy().total
        except mp.SimulationError:
            e1 = math.nan
        rows.append(dict(engine=label, dt=dt, steps=steps, initial_J=e0, final_J=e1, relative_change=(e1 - e0) / e0))
        print(
            f"  energy {label:16s} dt = {dt:.0e} s, {steps} steps: {e0:.3e} J -> {e1:.3e} J ({(e1 - e0) / e0:+.2%})",
            flush=True,
        )
    return rows


# --- 5. the walking millipede ---------------------------------------------------------------


def walk_speed(backend, integrator, dt, seconds, seed=1):
    """Head speed [m/s] over the last 2/3 of a walk from random leg starts, and wall s per
    simulated s."""
    w = mp.World(mp.WorldParams(backend=backend, integrator=integrator, dt=dt, seed=seed))
    m = w.add_millipede(mp.MillipedeParams(), random_legs=True, brain=False)
    w.run(seconds / 3)
    x0 = m.positions[0, :2].copy()
    t0 = time.perf_counter()
    w.run(2 * seconds / 3)
    wall = time.perf_counter() - t0
    return float(np.linalg.norm(m.positions[0, :2] - x0)) / (2 * seconds / 3), (2 * seconds / 3) / wall


def part_walk(quick):
    seconds = 3.0 if quick else 30.0
    candidates = [2e-3] if quick else [2.5e-4, 5e-4, 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3]
    rows = []
    for label, backend, integrator in engines():
        ref, _ = walk_speed(backend, integrator, 2.5e-4 if not quick else 1e-3, seconds)
        best = None
        for dt in candidates:
            try:
                v, rtf = walk_speed(backend, integrator, dt, seconds)
            except mp.SimulationError:
                continue
            ok = abs(v / ref - 1.0) <= 0.05
            rows.append(
                dict(engine=label, dt=dt, speed_m_s=v, speed_error=v / ref - 1.0, real_time_factor=rtf, keeps_gait=ok)
            )
            print(
                f"  walk  {label:16s} dt = {dt * 1e3:4.2f} ms: {v * 1e3:6.2f} mm/s ({v / ref - 1.0:+.1%}), "
                f"{rtf:7.0f}x real time{'' if ok else '  (gait off by > 5%)'}",
                flush=True,
            )
            if ok:
                best = rows[-1]
        if best:
            best["chosen"] = True
    return rows


# --- 7. convergence in dt of the walking creature -------------------------------------------------


def part_dt(quick):
    import dt_convergence  # benchmarks/, beside this file

    dts = [1e-3, 2e-3] if quick else [2.5e-4, 5e-4, 1e-3, 2e-3]
    seeds, seconds = (1, 6.0) if quick else (2, 20.0)
    rows = []
    for label, backend, integrator in engines():
        for dt in dts:
            runs = []
            for seed in range(seeds):
                try:
                    runs.append(
                        dt_convergence.walk_figures(
                            backend, integrator, dt, seed, seconds, settle=min(4.0, seconds / 3)
                        )
                    )
                except mp.SimulationError:
                    pass
            if not runs:
                continue
            row = dict(
                engine=label,
                dt=dt,
                runs=len(runs),
                **{k: dt_convergence.mean(runs, k) for k in ("speed_mm_s", "duty", "swing_s", "cap")},
                R_min=min(min(r["R_left"], r["R_right"]) for r in runs),
            )
            rows.append(row)
            print(
                f"  dt    {label:16s} dt = {dt * 1e3:4.2f} ms: {row['speed_mm_s']:6.2f} mm/s, duty "
                f"{row['duty']:.3f}, swing {row['swing_s']:.3f} s, R >= {row['R_min']:.3f}",
                flush=True,
            )
    return rows


# --- 6. MuJoCo ------------------------------------------------------------------------------------


def mujoco_or_none():
    try:
        import mujoco
    except ImportError:
        return None
    return mujoco


def mujoco_chain_xml(n, k=40.0, kd=0.1, mass=0.002, length=0.01):
    """N point masses (three slide joints each) joined by N-1 spatial tendons, each a spring
    of stiffness k [N/m] and damping kd [N s/m] at rest length `length` [m]: the native free
    chain, 3 degrees of freedom a node, no contacts."""
    bodies = []
    for i in range(n):
        bodies.append(
            f'<body name="n{i}" pos="{-i * length} 0 0"><joint type="slide" axis="1 0 0"/>'
            f'<joint type="slide" axis="0 1 0"/><joint type="slide" axis="0 0 1"/>'
            f'<site name="s{i}"/><inertial pos="0 0 0" mass="{mass}" diaginertia="1e-9 1e-9 1e-9"/></body>'
        )
    tendons = "".join(
        f'<spatial stiffness="{k}" damping="{kd}" springlength="{length}"><site site="s{i}"/><site site="s{i + 1}"/>'
        f"</spatial>"
        for i in range(n - 1)
    )
    return (
        f'<mujoco><option timestep="0.001" gravity="0 0 0" integrator="implicitfast"/>'
        f"<worldbody>{''.join(bodies)}</worldbody><tendon>{tendons}</tendon></mujoco>"
    )


def mujoco_chain_rows(sizes, budget_s):
    mujoco = mujoco_or_none()
    if mujoco is None:
        print("  cost  MuJoCo: not installed (pip install mujoco); skipped")
        return []
    rows = []
    for n in sizes:
        if n > 1000:  # MuJoCo's dense mass matrix: 3N x 3N doubles (N = 10^4: 7 GB)
            break
        try:
            model = mujoco.MjModel.from_xml_string(mujoco_chain_xml(n))
        except ValueError as e:
            print(f"  cost  MuJoCo           N = {n:6d}: {e}")
            break
        data = mujoco.MjData(model)
        data.qpos[:] = np.random.default_rng(0).uniform(-0.001, 0.001, model.nq)
        steps = 1
        while True:
            t0 = time.perf_counter()
            mujoco.mj_step(model, data, nstep=steps)
            took = time.perf_counter() - t0
            if took > budget_s / 4:
                break
            steps *= 2
        for _ in range(2):  # the best of three, as for the native engines
            t0 = time.perf_counter()
            mujoco.mj_step(model, data, nstep=steps)
            took = min(took, time.perf_counter() - t0)
        rows.append(
            dict(
                engine=f"MuJoCo {mujoco.__version__} (implicitfast)",
                N=n,
                ns_per_node_step=took / steps * 1e9 / n,
                note="3 slide joints a node, spatial tendons",
            )
        )
        print(f"  cost  MuJoCo           N = {n:6d}: {took / steps * 1e9 / n:9.1f} ns/node-step", flush=True)
    return rows


def mujoco_creature_xml(segments=20, length=0.01, leg=0.03, dt=0.002):
    """A 20-segment creature: capsule segments chained by two hinges each (yaw, pitch) with
    springs, each segment with a left and a right rigid capsule leg on a hinge under a
    position servo, on a ground plane with friction; the creature's geoms touch the plane
    only (the native legs also feel each other: the rules keep them apart)."""

    def seg(i):
        inner = seg(i + 1) if i + 1 < segments else ""
        joints = (
            ""
            if i == 0
            else '<joint type="hinge" axis="0 0 1" stiffness="0.002" damping="1e-4"/>'
            '<joint type="hinge" axis="0 1 0" stiffness="0.002" damping="1e-4"/>'
        )
        legs = "".join(
            f'<body pos="0 {side * 0.004} 0"><joint name="l{i}_{s}" type="hinge" axis="0 0 1" range="-0.35 0.35"/>'
            f'<geom type="capsule" fromto="0 0 0 0 {side * leg * 0.94} -0.01" size="0.0005" mass="0.0001"/></body>'
            for s, side in enumerate((1, -1))
        )
        return (
            f'<body name="b{i}" pos="{-length if i else 0} 0 {0 if i else 0.011}">'
            + ("<freejoint/>" if i == 0 else joints)
            + f'<geom type="capsule" fromto="0 0 0 {-length} 0 0" size="0.004" mass="0.002"/>{legs}{inner}</body>'
        )

    actuators = "".join(
        f'<position joint="l{i}_{s}" kp="0.01" kv="0.0005"/>' for i in range(segments) for s in range(2)
    )
    return (
        f'<mujoco><option timestep="{dt}" integrator="implicitfast"/>'
        f'<default><geom friction="1 0.005 0.0001" contype="1" conaffinity="0"/></default>'
        f'<worldbody><geom type="plane" size="5 5 0.1" contype="0" conaffinity="1"/>{seg(0)}</worldbody>'
        f"<actuator>{actuators}</actuator></mujoco>"
    )


def part_mujoco_creature(quick):
    mujoco = mujoco_or_none()
    if mujoco is None:
        print("  creature MuJoCo: not installed (pip install mujoco); skipped")
        return []
    dt = 0.002
    model = mujoco.MjModel.from_xml_string(mujoco_creature_xml(dt=dt))
    data = mujoco.MjData(model)
    steps = 200 if quick else 5000
    nu = model.nu
    phase = np.arange(nu // 2).repeat(2) * 0.6 + np.tile([0.0, math.pi], nu // 2)  # a prescribed wave
    # the leg targets change every 5 steps (100 Hz), MuJoCo steps in between on its own
    mj = math.inf
    for _ in range(3):  # the best of three
        t0 = time.perf_counter()
        for k in range(0, steps, 5):
            data.ctrl[:] = 0.3 * np.sin(2 * math.pi * 1.0 * k * dt - phase)
            mujoco.mj_step(model, data, nstep=5)
        mj = min(mj, (time.perf_counter() - t0) / steps)
    w = mp.World(mp.WorldParams(dt=dt, seed=1))
    w.add_millipede(mp.MillipedeParams(), random_legs=True, brain=False)
    native = timed(w, 0.5 if not quick else 0.05)
    print(
        f"  creature MuJoCo {mujoco.__version__}: {mj * 1e6:.1f} us/step; native implicit: {native * 1e6:.2f} "
        f"us/step ({mj / native:.0f}x) at dt = 2 ms",
        flush=True,
    )
    return [
        dict(engine=f"MuJoCo {mujoco.__version__}", us_per_step=mj * 1e6, dof=model.nv, contacts="plane, pyramidal"),
        dict(engine="native implicit", us_per_step=native * 1e6, dof=3 * 20, contacts="penalty, Coulomb"),
    ]


# --- output --------------------------------------------------------------------------------------


def write_csv(path, rows):
    if not rows:
        return
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=keys)
        wr.writeheader()
        wr.writerows(rows)


def md_table(rows, cols, fmt):
    if not rows:
        return "(no rows)\n"
    out = "| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n"
    for r in rows:
        out += "| " + " | ".join(fmt.get(c, "{}").format(r.get(c, "")) for c in cols) + " |\n"
    return out


def plots(out, cost, stab, acc, dts=()):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("  plots: matplotlib not installed (pip install millipede[plot]); skipped")
        return

    def loglog(name, rows, x, y, xlabel, ylabel, title, extra=None):
        """One log-log line per engine of the finite, positive points (x, y) of `rows`."""
        fig, ax = plt.subplots(figsize=(6, 4))
        for label in dict.fromkeys(r["engine"] for r in rows):
            pts = sorted((r[x], r[y]) for r in rows if r["engine"] == label and math.isfinite(r[y]) and r[y] > 0)
            if pts:
                ax.loglog(*zip(*pts), "o-", label=label)
        if extra:
            extra(ax)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / name, dpi=120)
        plt.close(fig)

    def explicit_line(ax):
        ks = sorted({r["stiffness"] for r in stab})
        ax.loglog(ks, [math.sqrt(0.002 / k) for k in ks], "k--", label="sqrt(m/k)")

    loglog(
        "cost.png",
        cost,
        "N",
        "ns_per_node_step",
        "nodes N",
        "cost [ns per node-step]",
        "cost per node-step, free chain, dt = 1 ms",
    )
    loglog(
        "stability.png",
        stab,
        "stiffness",
        "largest_stable_dt",
        "link stiffness k [N/m]",
        "largest stable dt [s]",
        "stability (searched up to dt = 10 s)",
        explicit_line,
    )
    if dts:
        fig, axes = plt.subplots(1, 4, figsize=(13, 3.4))
        for ax, (key, name) in zip(
            axes,
            [
                ("speed_mm_s", "speed [mm/s]"),
                ("duty", "duty factor"),
                ("swing_s", "swing time [s]"),
                ("R_min", "R (lower side)"),
            ],
        ):
            for label in dict.fromkeys(r["engine"] for r in dts):
                pts = sorted((r["dt"] * 1e3, r[key]) for r in dts if r["engine"] == label)
                ax.semilogx(*zip(*pts), "o-", label=label)
            ax.set_xlabel("dt [ms]")
            ax.set_title(name, fontsize=9)
        axes[0].legend(fontsize=7)
        fig.suptitle("the walking creature against dt (mean of the starts)", fontsize=10)
        fig.tight_layout()
        fig.savefig(out / "dt_convergence.png", dpi=120)
        plt.close(fig)
    loglog(
        "accuracy.png",
        acc,
        "dt",
        "error_m",
        "dt [s]",
        "max node error at t = 0.5 s [m]",
        "accuracy: a falling, swinging chain",
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="each part once at its smallest size (CI)")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "benchmarks", help="folder for CSV, markdown, PNG")
    ap.add_argument("--docs", type=Path, default=None, help="a markdown file whose suite section is replaced")
    a = ap.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    budget = 0.05 if a.quick else 0.4
    t_start = time.perf_counter()
    print(
        f"millipede {mp.__version__} benchmark suite; backends: {', '.join(backends())}; "
        f"{platform.processor() or platform.machine()}, load {os.getloadavg()[0]:.1f}",
        flush=True,
    )
    cost = part_cost(a.quick, budget)
    stab = part_stability(a.quick)
    acc = part_accuracy(a.quick)
    energy = part_energy(a.quick)
    walk = part_walk(a.quick)
    creature = part_mujoco_creature(a.quick)
    dts = part_dt(a.quick)
    for name, rows in (
        ("cost", cost),
        ("stability", stab),
        ("accuracy", acc),
        ("energy", energy),
        ("walk", walk),
        ("mujoco_creature", creature),
        ("dt_convergence", dts),
    ):
        write_csv(a.out / f"{name}.csv", rows)
    plots(a.out, cost, stab, acc, dts)

    order = orders(acc)
    by = {(r["engine"], r["N"]): r["ns_per_node_step"] for r in cost}
    md = [
        f"Measured by `benchmarks/suite.py{' --quick' if a.quick else ''}` on {time.strftime('%Y-%m-%d')}, "
        f"one thread, load {os.getloadavg()[0]:.1f} at the end; backends: {', '.join(backends())}.\n"
    ]
    sizes = sorted({r["N"] for r in cost})
    labels = list(dict.fromkeys(r["engine"] for r in cost))
    md.append("**1. Cost per node-step [ns], free chain, dt = 1 ms**\n")
    md.append(
        "| engine | "
        + " | ".join(f"N = {n}" for n in sizes)
        + " |\n|---|"
        + "---|" * len(sizes)
        + "\n"
        + "".join(
            f"| {lab} | "
            + " | ".join(
                f"{by[(lab, n)]:.1f}" if (lab, n) in by and math.isfinite(by[(lab, n)]) else "-" for n in sizes
            )
            + " |\n"
            for lab in labels
        )
    )
    md.append("\n**2. Largest stable dt [s] vs link stiffness** (sqrt(m/k) is the explicit scheme's scale)\n")
    md.append(
        md_table(
            stab,
            ["engine", "stiffness", "largest_stable_dt", "sqrt_m_over_k", "ratio"],
            {"largest_stable_dt": "{:.3g}", "sqrt_m_over_k": "{:.3g}", "ratio": "{:.3g}", "stiffness": "{:.0f}"},
        )
    )
    md.append(
        "\n**3. Accuracy**: the order of convergence fitted on the finest dts: "
        + ", ".join(f"{k} {v:.2f}" for k, v in order.items())
        + "\n"
    )
    md.append(md_table(acc, ["engine", "dt", "error_m"], {"dt": "{:.1e}", "error_m": "{:.3e}"}))
    md.append("\n**4. Energy of a free undamped chain**\n")
    md.append(
        md_table(
            energy,
            ["engine", "dt", "steps", "initial_J", "final_J", "relative_change"],
            {"initial_J": "{:.4e}", "final_J": "{:.4e}", "relative_change": "{:+.3%}"},
        )
    )
    md.append("\n**5. The default walking millipede** (speed against dt = 0.25 ms of the same engine)\n")
    md.append(
        md_table(
            walk,
            ["engine", "dt", "speed_m_s", "speed_error", "real_time_factor", "keeps_gait"],
            {"dt": "{:.2e}", "speed_m_s": "{:.4f}", "speed_error": "{:+.1%}", "real_time_factor": "{:.0f}"},
        )
    )
    if creature:
        md.append(
            "\n**6. MuJoCo, the outside peer** (a 20-segment, 40-leg creature, prescribed leg pattern, "
            "dt = 2 ms; what differs: MuJoCo's segments are rigid capsules on two hinges each with "
            "servoed legs and a pyramidal friction cone on the plane; the native body is point masses on "
            "springs with penalty contacts and planted-foot legs)\n"
        )
        md.append(md_table(creature, ["engine", "us_per_step", "dof", "contacts"], {"us_per_step": "{:.2f}"}))
    md.append(
        "\n**7. The walking creature against dt** (mean of the starts; R the lower side's, the worst "
        "start; cap: leg-steps with the motor at its torque limit; plot dt_convergence.png)\n"
    )
    md.append(
        md_table(
            dts,
            ["engine", "dt", "runs", "speed_mm_s", "duty", "swing_s", "R_min", "cap"],
            {
                "dt": "{:.2e}",
                "speed_mm_s": "{:.2f}",
                "duty": "{:.3f}",
                "swing_s": "{:.3f}",
                "R_min": "{:.3f}",
                "cap": "{:.2%}",
            },
        )
    )
    md.append(f"\nThe suite took {time.perf_counter() - t_start:.0f} s.\n")
    text = "\n".join(md)
    (a.out / "suite.md").write_text(text)
    print("\n" + text)
    if a.docs:
        doc = a.docs.read_text()
        if BEGIN in doc and END in doc:
            doc = doc[: doc.index(BEGIN) + len(BEGIN)] + "\n" + text + "\n" + doc[doc.index(END) :]
        else:
            doc += f"\n## The benchmark suite\n\n{BEGIN}\n{text}\n{END}\n"
        a.docs.write_text(doc)
        print(f"updated {a.docs}")


if __name__ == "__main__":
    main()
