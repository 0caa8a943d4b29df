"""Pinned hashes of short fixed runs: any change to the arithmetic of the native mechanics,
the rules, the contacts, the brain or the random stream changes at least one of them.

The fast sibling of ``benchmarks/state_hashes.py`` (15 runs of 60 s, compared by hand
before and after a change): here fourteen runs of 5-28 s (about 4 s in all), pinned. What is hashed is the
physical state read through the public views (time, step count, and per millipede its
positions, velocities, headings, leg angles, leg states, leg collision counts, obstacle
hits and brain mode; the food left and the event log), not the ``get_state()`` blob, whose
framing (version, checksum) may change without a number changing.

Regenerate (print the current hashes):

    .venv/bin/python tests/python/test_state_hashes.py

and paste them into PINNED below ONLY when a change is meant to change the numbers (a
model change, a new contact term, a fix whose figures are re-measured); the commit that
does so must say that it changes the pinned hashes and why, and the studies of
docs/gait.md and docs/benchmarks.md are then due again. A refactor, an optimisation or a
hardening fix must leave every hash as it is.
"""

from __future__ import annotations

import hashlib
import sys

import numpy as np
import pytest

import millipede as mp
from millipede import scenes


def _walk(integrator, seconds=10.0, params=None, **world):
    w = mp.World(mp.WorldParams(seed=3, integrator=integrator, **world))
    w.add_millipede(mp.MillipedeParams(**(params or {})), random_legs=True, brain=False)
    return w, seconds


def _forage():
    # obstacles met in the run (27 hits), food found (one eaten) and the brain's modes
    w = scenes.forage(obstacles=16, food=8, half_size=0.3, seed=4)
    return w, 20.0


def _forage_lever():
    # the forage scene under the accuracy lever at 12 ms: speculative obstacle contacts
    # (predicted from up to dt^2 |f| / m away) dropped after the solve and the step solved
    # again (MODEL.md 5)
    w = scenes.forage(
        obstacles=16,
        food=8,
        half_size=0.3,
        seed=4,
        dt=0.012,
        params=mp.MillipedeParams(foot_slip="coulomb"),
        world=mp.WorldParams(implicit_bending=True),
    )
    return w, 20.0


def _wall():
    return scenes.wall(seed=1), 20.0


def _two():
    # two millipedes walking toward each other: body-body contacts (their nodes come within
    # a body width)
    w = mp.World(mp.WorldParams(seed=7))
    w.add_millipede(mp.MillipedeParams(), position=(0.0, 0.0), heading=0.0, random_legs=True, brain=False)
    w.add_millipede(mp.MillipedeParams(), position=(0.24, 0.005), heading=np.pi, random_legs=True, brain=False)
    return w, 10.0


def _terrain():
    # a rough height field under a walking millipede with a brain
    w = mp.World(mp.WorldParams(seed=11))
    rng = np.random.default_rng(11)
    w.set_height_field(rng.uniform(0.0, 0.004, (30, 30)), 0.02, origin=(-0.3, -0.3))
    w.add_millipede(mp.MillipedeParams(), random_legs=True)
    return w, 10.0


def _crowd():
    # 16 millipedes with brains 0.1 m apart: bodies in contact, antennas that meet other
    # bodies (the bodies' grid, body_grid.hpp; pinned from the loop over every pair)
    return scenes.crowd(16, 0.1, seed=5), 5.0


def _mixed():
    # bodies of 5 to 40 sections (one legless) near each other and obstacles, some with
    # brains: the native backend steps them one after the other through one shared scratch
    w = mp.World(mp.WorldParams(seed=4))
    for k in range(5):
        w.add_obstacle(mp.Box(center=(0.05 * k, 0.03, 0.01), half_extents=(0.01, 0.01, 0.01)))
    for k, n in enumerate([30, 10, 20, 5, 40]):
        w.add_millipede(
            mp.MillipedeParams(segments=n, legs=(k != 3)),
            position=(0.03 * k, 0.02 * (k % 2)),
            heading=0.5 * k,
            random_legs=k != 3,
            brain=k % 2 == 0,
        )
    return w, 5.0


def _lever():
    # the accuracy lever at its largest dt (docs/gait.md): the coulomb feet's returns, their
    # slides that reverse in a step, and the rules at midstep; a start (seed 39) in which the
    # front-limit rule acts (about 8 s in)
    w = mp.World(mp.WorldParams(seed=39, integrator="implicit", implicit_bending=True, dt=0.012))
    w.add_millipede(mp.MillipedeParams(foot_slip="coulomb", rule_timing="midstep"), random_legs=True, brain=False)
    return w, 28.0


def _lever_start():
    # the accuracy lever with the rules at the step's start, at 10 ms (docs/gait.md, "The
    # coulomb feet's limit cycle"): the feet's slides that reverse in a step end held
    w = mp.World(mp.WorldParams(seed=7, integrator="implicit", implicit_bending=True, dt=0.010))
    w.add_millipede(mp.MillipedeParams(foot_slip="coulomb"), random_legs=True, brain=False)
    return w, 20.0


def _bullet_walk():
    # the Bullet backend (its legs, feet and links in one Bullet world), a walk from a random
    # leg start; 2 ms
    w = mp.World(mp.WorldParams(seed=3, backend="bullet"))
    w.add_millipede(mp.MillipedeParams(), random_legs=True, brain=False)
    return w, 6.0


def _bullet_forage():
    # the forage scene under Bullet: obstacles, food, the brain
    w = scenes.forage(obstacles=16, food=8, half_size=0.3, seed=4, backend="bullet")
    return w, 8.0


BULLET_RUNS = {"bullet_walk": _bullet_walk, "bullet_forage": _bullet_forage}

RUNS = {
    "mixed": _mixed,
    "crowd": _crowd,
    "walk_implicit": lambda: _walk("implicit"),
    "walk_implicit_scalar": lambda: _walk("implicit_scalar"),
    "walk_explicit": lambda: _walk("explicit"),
    "walk_bdf2": lambda: _walk("bdf2"),
    "walk_implicit_bending": lambda: _walk("implicit", implicit_bending=True),
    "walk_lever_midstep": _lever,
    "walk_lever": _lever_start,
    "forage": _forage,
    "forage_lever": _forage_lever,
    "wall": _wall,
    "two_millipedes": _two,
    "terrain": _terrain,
    **(BULLET_RUNS if "bullet" in mp.backends() else {}),
}

# Hashes of the code as of this file's last commit (see the module docstring before
# changing any).
PINNED = {
    "bullet_forage": "b2a17814dd10d53edf198aad",
    "bullet_walk": "22613aeb746fc83f0172c9ab",
    "crowd": "cfddc5f8d6cda49da03db66f",
    "forage": "a6529f577902d29a26993296",
    "forage_lever": "9fa07453d4c8b9ec9346ea65",
    "mixed": "b58a16a3c2b8f404c38cf606",
    "terrain": "abd0df30bc7fb31c1dd90104",
    "two_millipedes": "038ad689ec65c431860e163c",
    "walk_bdf2": "aa311785cf151bddc056b232",
    "walk_explicit": "a51d6951bd2d0bfcb5b45bdf",
    "walk_implicit": "c80f53b6e9abd1329c349895",
    "walk_implicit_bending": "31f5e5498458ab9cb50e68ea",
    "walk_implicit_scalar": "6c1e0bfcb33fcc46c8b51b80",
    "walk_lever": "b91ee4fe9ee6bb92679055a9",
    "walk_lever_midstep": "44c49cacf5bae9a846b770c8",
    "wall": "b8cbc55224a59007d00b6e8d",
}


def state_hash(w) -> str:
    h = hashlib.sha256()
    h.update(np.float64(w.time).tobytes())
    h.update(np.int64(w.step_count).tobytes())
    for m in w.millipedes:
        for a in (m.positions, m.velocities, m.headings):
            h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
        if m.has_legs:
            h.update(np.ascontiguousarray(m.leg_angles, dtype=np.float64).tobytes())
            h.update(np.ascontiguousarray(m.leg_stance, dtype=np.uint8).tobytes())
            h.update(np.ascontiguousarray(m.leg_collisions, dtype=np.int64).tobytes())
        h.update(np.int64(m.obstacle_hits).tobytes())
        h.update(m.brain_mode.encode())
    for f in w.food:
        h.update(repr(f).encode())
    for e in w.events:
        h.update(repr(e).encode())
    return h.hexdigest()[:24]


def run(name: str) -> str:
    w, seconds = RUNS[name]()
    w.step(int(round(seconds / w.params.dt)))
    return state_hash(w)


@pytest.mark.parametrize("name", sorted(RUNS))
def test_state_hash_pinned(name):
    assert name in PINNED, f"no pinned hash for {name}: regenerate (see the module docstring)"
    assert run(name) == PINNED[name], (
        f"{name}: the state after the fixed run changed. If the change is not meant to change "
        "numbers, it is a regression; else regenerate PINNED and say so in the commit."
    )


if __name__ == "__main__":
    for name in sorted(RUNS):
        print(f'    "{name}": "{run(name)}",', flush=True)
    sys.exit(0)
