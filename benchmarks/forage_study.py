"""The foraging study of issue 4: random cluttered fields, and antenna length against
obstacle hits.

    python benchmarks/forage_study.py [--fields 50] [--seconds 1800] [--jobs 2] [--dt 0.002]
                                      [--out DIR] [--no-progress] [--params JSON] [--world JSON]
                                      [--wall-seeds N [--wall-dt DT]]

1. `--fields` random fields (scenes.forage: 30 obstacles in a 1.2 m square, none within
   0.25 m of the start; one food source 0.3-0.45 m from the start, in the open): the time to
   food (the first "ate" event), whether the food was ever smelled (within smell_range), and
   the deepest any node's sphere or leg axis went into an obstacle (sampled every 20 ms).
2. Antenna length: a millipede with a brain random-walks among the obstacles of N fields
   (--antenna-fields, 40) for 60 s with no food, with the paper's obstacle rule alone (PAPER_BRAIN) and with the
   default brain; obstacle hits (onsets of contact of a node or a leg) and body
   bumps (onsets of contact of a node's sphere, sampled every 50 ms) per metre walked by
   the head.
`--rocks`: the fields' obstacles are random rock meshes (triangle meshes, scenes.forage);
the depths are then measured against each rock's solid (its winding number says inside).
3. `--wall-seeds N` (instead of 1-2): the wall case (scenes.wall: a 16 cm wall across the
   path, the food 20 cm behind it) over N seeds, at dt 1 and 2 ms and with 4, 6, 8 cm antennas
   (`--wall-dt`: at that dt only).
`--params`, `--world`: MillipedeParams and WorldParams fields of every run (JSON objects),
e.g. `--params '{"foot_slip": "coulomb"}' --world '{"implicit_bending": true}' --dt 0.008`.
Every table is one millipede.sweep (a progress bar per table) on --jobs worker processes;
--out DIR streams its rows to DIR/<table>.csv, and a study run again with the same --out
resumes (runs only what is missing). Prints markdown tables; nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import math
import os
import sys

import numpy as np

import millipede as mp
from millipede import meshes, scenes

# The paper's obstacle rule alone (MODEL.md 7): turn away from the touching side while an
# antenna touches; no wall following, no backing up, no stuck detector.
PAPER_BRAIN = {"follow_walls": False, "back_off_distance": 0.0, "stuck_distance": 0.0}


def _base(params):
    """The --params and --world of the study (JSON objects in the sweep's grid)."""
    return json.loads(params.get("params", "{}")), mp.WorldParams(**json.loads(params.get("world", "{}")))


def _field(seed, with_food=True, antenna=None, dt=None, brain=None, rocks=False, base=None, world=None):
    kw = {**(base or {}), **(brain or {})}
    if antenna is not None:
        kw["antenna_length"] = antenna
    w = scenes.forage(obstacles=30, food=0, seed=seed, dt=dt, params=mp.MillipedeParams(**kw), rocks=rocks, world=world)
    rng = np.random.default_rng(1000 + seed)
    if with_food:
        for _ in range(100):  # food in the open, 0.3-0.45 m away
            r, a = rng.uniform(0.3, 0.45), rng.uniform(-math.pi, math.pi)
            p = (r * math.cos(a), r * math.sin(a))
            if all(_solid_distance(s, np.array([[p[0], p[1], 0.0]]))[0] > 0.03 for s in w.obstacles):
                w.add_food(p)
                break
    return w


def _centre(shape):
    return np.asarray(shape.vertices.mean(axis=0) if isinstance(shape, mp.Mesh) else shape.center)


def _solid_distance(shape, points, margin=0.01):
    """Signed distance [m] of each point (k, 3) to the obstacle's solid (< 0 inside): a
    mesh's surface distance, negative where its winding number says inside; for a mesh,
    +inf for points farther than ``margin`` [m] outside its bounding box (they are farther
    than that from it: what is measured here is how deep anything went, near zero)."""
    points = np.atleast_2d(points)
    if not isinstance(shape, mp.Mesh):
        return mp.signed_distances(shape, points)[0]
    v = shape.vertices
    near = np.all((points >= v.min(axis=0) - margin) & (points <= v.max(axis=0) + margin), axis=1)
    d = np.full(len(points), np.inf)
    if near.any():
        p = points[near]
        dn = mp.signed_distances(shape, p)[0]
        d[near] = np.where(meshes.inside(shape, p), -dn, dn)
    return d


def _obstacles(w):
    """The world's obstacles with their centres, read once per run (World.obstacles copies)."""
    return [(shape, _centre(shape)[:2]) for shape in w.obstacles]


def _depth(obstacles, m):
    """Deepest intrusion into any obstacle [m] of a node's sphere (its contact's penalty
    depth) and of a leg's axis (<= 0: none), as a pair."""
    node = leg = -np.inf
    if not obstacles:
        return node, leg
    r = m.params.body_width / 2
    x = m.positions
    centres = np.array([c for _, c in obstacles])
    # the obstacles whose centre is within 12 cm of a node
    near = np.flatnonzero(np.min(np.linalg.norm(x[:, None, :2] - centres[None], axis=2), axis=0) <= 0.12)
    if near.size == 0:
        return node, leg
    hips, feet = m.leg_geometry()
    s = np.linspace(0.0, 1.0, 7)
    legs = (hips[..., None, :] + s[:, None] * (feet - hips)[..., None, :]).reshape(-1, 3)
    for k in near:
        shape = obstacles[k][0]
        node = max(node, float(np.max(r - _solid_distance(shape, x))))
        leg = max(leg, float(np.max(-_solid_distance(shape, legs))))
    return node, leg


def _food_run(params, seed):
    seconds, dt, rocks = params["seconds"], params["dt"], params["rocks"]
    base, world = _base(params)
    w = _field(seed, dt=dt, rocks=rocks, base=base, world=world)
    m = w.millipedes[0]
    obs = _obstacles(w)
    node = leg = -np.inf
    smelled = False
    every = max(1, round(0.02 / dt))
    for _ in range(int(round(seconds / dt)) // every):
        w.step(every)
        smelled = smelled or m.perception.smells_food
        d = _depth(obs, m)
        node, leg = max(node, d[0]), max(leg, d[1])
        if w.events:
            break
    return {
        "time": w.events[0].time if w.events else None,
        "node": node,
        "leg": leg,
        "hits": m.obstacle_hits,
        "smelled": smelled,
    }


def _wall_run(params, seed):
    dt, length = params["dt"], params["length"]
    base, world = _base(params)
    w = scenes.wall(seed, dt, mp.MillipedeParams(**{**base, "antenna_length": length}), world=world)
    m = w.millipedes[0]
    obs = _obstacles(w)
    node = leg = -np.inf
    every = max(1, round(0.02 / dt))
    for _ in range(int(round(120.0 / dt)) // every):
        w.step(every)
        d = _depth(obs, m)
        node, leg = max(node, d[0]), max(leg, d[1])
        if w.events:
            break
    return {"time": w.events[0].time if w.events else None, "node": node, "leg": leg}


def _body_touches(obstacles, m):
    """Whether any node's sphere touches an obstacle now."""
    r = m.params.body_width / 2
    for shape, c in obstacles:
        if np.min(np.linalg.norm(m.positions[:, :2] - c, axis=1)) > 0.12:
            continue
        if np.any(_solid_distance(shape, m.positions) < r):
            return True
    return False


def _antenna_run(params, seed):
    length, seconds, brain = params["length"], params["seconds"], params["brain"]
    base, world = _base(params)
    w = _field(
        seed, with_food=False, antenna=length, brain=PAPER_BRAIN if brain == "paper" else None, base=base, world=world
    )
    m = w.millipedes[0]
    obs = _obstacles(w)
    path, last = 0.0, np.array(m.positions[0, :2])
    bumps, touching = 0, False
    for _ in range(int(seconds / 0.05)):
        w.step(round(0.05 / w.params.dt))
        now = np.array(m.positions[0, :2])
        path += float(np.linalg.norm(now - last))
        last = now
        t = _body_touches(obs, m)
        bumps += t and not touching
        touching = t
    return {"hits": m.obstacle_hits, "bumps": bumps, "metres": path}


def _sweep(pool, a, name, run, grid, seeds):
    """One table's runs: a millipede.sweep (rows streamed to --out/<name>.csv), as dicts
    (None where a run gave None); a failed run stops the study."""
    out = os.path.join(a.out, f"{name}.csv") if a.out else None
    table = mp.sweep(run, grid, seeds, executor=pool, progress=not a.no_progress and name, out=out)
    rows = table if isinstance(table, list) else table.to_dict("records")
    rows = [{k: None if isinstance(v, float) and math.isnan(v) else v for k, v in r.items()} for r in rows]
    failed = [r for r in rows if r["error"] is not None]
    if failed:
        raise SystemExit(
            f"{name}: {len(failed)} runs failed, the first: seed {failed[0]['seed']}: {failed[0]['error']}"
        )
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fields", type=int, default=50)
    ap.add_argument(
        "--first", type=int, default=0, help="seed of the first field (the fields are first .. first + fields - 1)"
    )
    ap.add_argument("--seconds", type=float, default=1800.0, help="the stated time to food [s]")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--dt", type=float, default=mp.WorldParams().dt)
    ap.add_argument("--no-antenna", action="store_true", help="skip the antenna-length table")
    ap.add_argument(
        "--rocks", action="store_true", help="fields of random rock meshes instead of boxes, spheres, cylinders"
    )
    ap.add_argument("--antenna-fields", type=int, default=40, help="fields of the antenna-length table")
    ap.add_argument(
        "--wall-seeds",
        type=int,
        default=0,
        help="instead: the wall case (scenes.wall) over this many seeds, at dt 1 and 2 ms",
    )
    ap.add_argument(
        "--wall-dt", type=float, default=0.0, help="the wall case at this dt [s] only (antennas 4, 6, 8 cm)"
    )
    ap.add_argument("--out", default=None, help="stream each table's rows to DIR/<table>.csv (and resume)")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument(
        "--params",
        default="{}",
        help='MillipedeParams fields of every run, a JSON object, e.g. \'{"foot_slip": "coulomb"}\'',
    )
    ap.add_argument(
        "--world",
        default="{}",
        help="WorldParams fields of every run, a JSON object, e.g. "
        "'{\"implicit_bending\": true}' (--dt, and the wall case's dt, win over a dt there)",
    )
    a = ap.parse_args(argv)
    mp.MillipedeParams(**json.loads(a.params)), mp.WorldParams(**json.loads(a.world))  # (bad fields: an error now)
    common = {
        "params": [json.dumps(json.loads(a.params), sort_keys=True)],
        "world": [json.dumps(json.loads(a.world), sort_keys=True)],
    }
    print(
        f"millipede {mp.__version__} foraging study"
        + (f"; every run: MillipedeParams {a.params}" if a.params != "{}" else "")
        + (f"; WorldParams {a.world}" if a.world != "{}" else "")
    )
    if a.wall_seeds:
        with cf.ProcessPoolExecutor(a.jobs) as pool:
            print(f"\n### wall case: 16 cm wall, food 20 cm behind it, {a.wall_seeds} seeds, 120 s\n")
            print(
                "| dt [ms] | antenna [cm] | eaten | time to food median / max [s] | deepest node sphere [mm] "
                "| deepest leg axis [mm] |"
            )
            print("|---|---|---|---|---|---|")
            cases = [(1e-3, 0.04), (2e-3, 0.04), (1e-3, 0.06), (1e-3, 0.08)]
            if a.wall_dt:
                cases = [(a.wall_dt, 0.04), (a.wall_dt, 0.06), (a.wall_dt, 0.08)]
            for dt, length in cases:
                rows = _sweep(
                    pool,
                    a,
                    f"wall-{1000 * dt:g}ms-{100 * length:g}cm",
                    _wall_run,
                    {"dt": [dt], "length": [length], **common},
                    list(range(a.wall_seeds)),
                )
                t = [r["time"] for r in rows if r["time"] is not None]
                q = f"{np.median(t):.1f} / {max(t):.1f}" if t else "-"
                print(
                    f"| {1000 * dt:g} | {100 * length:g} | {len(t)}/{len(rows)} | {q} "
                    f"| {1000 * max(r['node'] for r in rows):.3f} | {1000 * max(r['leg'] for r in rows):.3f} |"
                )
        return
    with cf.ProcessPoolExecutor(a.jobs) as pool:
        rows = _sweep(
            pool,
            a,
            "fields",
            _food_run,
            {"seconds": [a.seconds], "dt": [a.dt], "rocks": [a.rocks], **common},
            list(range(a.first, a.first + a.fields)),
        )
        times = [r["time"] for r in rows if r["time"] is not None]
        smelled = sum(r["smelled"] for r in rows)
        node = max(r["node"] for r in rows)
        leg = max(r["leg"] for r in rows)
        which = f" (seeds {a.first}-{a.first + a.fields - 1})" if a.first else ""
        which += " of rock meshes (80 triangles each)" if a.rocks else ""
        print(
            f"\n### {a.fields} random cluttered fields{which}, food in the open 0.3-0.45 m away, {a.seconds:g} s, "
            f"dt {1000 * a.dt:g} ms\n"
        )
        print(
            "| food reached | food smelled | reached when smelled | time to food median / p95 / max [s] "
            "| deepest node sphere into an obstacle (penalty depth) [mm] "
            "| deepest leg axis into an obstacle [mm] (<= 0: never inside) |"
        )
        print("|---|---|---|---|---|---|")
        q = (lambda p: f"{np.percentile(times, p):.1f}") if times else (lambda p: "-")
        print(
            f"| {len(times)}/{a.fields} ({100 * len(times) / a.fields:.0f}%) | {smelled}/{a.fields} "
            f"| {len(times)}/{smelled} | {q(50)} / {q(95)} / {q(100)} | {1000 * node:.3f} | {1000 * leg:.3f} |"
        )
        print("\ntimes to food [s]: " + ", ".join(f"{t:.1f}" for t in sorted(times)))
        print(
            "not reached (seed: smelled): "
            + ", ".join(f"{r['seed']}: {'yes' if r['smelled'] else 'no'}" for r in rows if r["time"] is None)
        )
        print(
            "leg axis inside (seed: depth [mm]): "
            + ", ".join(f"{r['seed']}: {1000 * r['leg']:.3f}" for r in rows if r["leg"] > 0.0)
        )
        if a.no_antenna:
            return
        lengths = [0.01, 0.02, 0.04, 0.08]
        brains = [
            ("paper", "the paper's rule alone (turn away while touching)"),
            (
                "default",
                "the default brain ("
                + ("wall following" if json.loads(a.params).get("follow_walls") else "turn away")
                + ", backing up, stuck detector)",
            ),
        ]
        runs = _sweep(
            pool,
            a,
            "antenna",
            _antenna_run,
            {"brain": [b for b, _ in brains], "length": lengths, "seconds": [60.0], **common},
            list(range(a.antenna_fields)),
        )
        print(f"\n### antenna length vs obstacle hits, {a.antenna_fields} fields x 60 s each, random walk, no food\n")
        print(
            "| brain | antenna length [cm] | metres walked | obstacle hits (node or leg) | per metre "
            "| body bumps (a node's sphere, sampled every 50 ms) | per metre |"
        )
        print("|---|---|---|---|---|---|---|")
        for b, label in brains:
            for L in lengths:
                sel = [r for r in runs if r["length"] == L and r["brain"] == b]
                hits = sum(r["hits"] for r in sel)
                bumps = sum(r["bumps"] for r in sel)
                metres = sum(r["metres"] for r in sel)
                print(
                    f"| {label} | {100 * L:g} | {metres:.2f} | {hits} | {hits / metres:.2f} | {bumps} "
                    f"| {bumps / metres:.2f} |"
                )
    sys.stdout.flush()


if __name__ == "__main__":
    main()
