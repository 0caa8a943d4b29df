"""Hashes of the full world state after fixed runs: a check that a change is bitwise neutral.

    .venv/bin/python benchmarks/state_hashes.py [--seconds 60] [--jobs 2] > before.txt
    ... change the code, reinstall ...
    .venv/bin/python benchmarks/state_hashes.py [--seconds 60] [--jobs 2] | diff before.txt -

Each line is a run (walking from random starts in the open, cluttered foraging fields of
forage_study.py, the wall scene, the paper's brain, 24 creatures in contact) and the SHA-256 of `World.get_state()`
after it. A refactor or an optimisation that keeps every number the same keeps every line;
one that changes the arithmetic (even in the last bit) changes them, and then the studies
of docs/gait.md and docs/benchmarks.md must be run again. The blob holds the configuration
too: a new parameter field changes every line (and the blob's format) with every number the
same; then compare the runs' trajectories instead (tests/python/test_state_hashes.py's
state_hash over the same runs).
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from multiprocessing import Pool

import millipede as mp
from millipede import scenes

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from forage_study import PAPER_BRAIN, _field  # noqa: E402


def _world(kind, seed):
    if kind == "walk":
        w = mp.World(mp.WorldParams(seed=seed))
        w.add_millipede(mp.MillipedeParams(), random_legs=True, brain=False)
        return w
    if kind == "forage":
        return _field(seed)
    if kind == "wall":
        return scenes.wall(seed, 0.002, mp.MillipedeParams())
    if kind == "crowd":
        return scenes.crowd(24, 0.1, seed=seed)
    if kind == "paper":
        return _field(seed, brain=PAPER_BRAIN)
    raise ValueError(kind)


def state_digest(w):
    """SHA-256 of what a state blob holds, without its framing: the 12-byte header (magic,
    format, byte order) and, from format 7 on, the closing CRC-32C, so that a change of the
    framing alone keeps every line."""
    blob = bytes(w.get_state())
    fmt = int.from_bytes(blob[4:8], "little")
    return hashlib.sha256(blob[12:-4] if fmt >= 7 else blob[12:]).hexdigest()[:24]


def _run(job):
    kind, seed, seconds = job
    w = _world(kind, seed)
    w.step(int(round(seconds / w.params.dt)))
    return f"{kind:7s} {seed:3d} {state_digest(w)}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=60.0, help="simulated time of each run [s]")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args(argv)
    jobs = [("walk", s, a.seconds) for s in range(4)]
    jobs += [("forage", s, a.seconds) for s in range(6)]
    jobs += [("wall", s, a.seconds) for s in range(4)]
    jobs += [("paper", 0, a.seconds)]
    jobs += [("crowd", s, a.seconds) for s in range(2)]
    with Pool(a.jobs) as pool:
        for line in pool.imap(_run, jobs):
            print(line, flush=True)


if __name__ == "__main__":
    main()
