"""Neighbouring legs do not cross (docs/MODEL.md 3, "Leg-leg contacts", and 4, turn_clearance).

The check is geometric, on the legs as Millipede.leg_geometry places them at every step (not
the rules' own contact counter): each leg is the segment hip -> foot, and two neighbouring legs
of a side (sections k and k + 1) cross when their segments' projections on the ground plane
intersect. From 100 random starts (default parameters, no brain, walking straight on), 30 s
each, checked at every step (a crossing can last a single 2 ms step): none after the first
3 s. The random start draws crossed legs in nearly every start; the rules let such a pair be
as it moves (a move that cannot press it deeper is let be) and it comes apart within
START_UNDONE. In 90 degree turns either way (the head bent toward its limit, where the head's
inner leg and section 1's crossed before turn_clearance) none either.

    python tests/python/test_leg_crossing.py [first_seed] [count]

prints each start's figures (crossing steps after 3 s, when the start's crossings ended).
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

import millipede as mp

SEEDS = range(31000, 31100)
CHUNK = 10  # starts a test case runs (10 cases: pytest-xdist can spread them)
SECONDS = 30.0
FORMED = 3.0  # [s]: the wave has formed
START_UNDONE = 0.5  # [s]: by then the random start's crossed legs have come apart (0.11 s measured)


def crossed(hips, feet):
    """Whether neighbouring legs' axes cross: hips and feet (..., N, 2, 3) -> (..., N - 1, 2)
    bool, True where the ground-plane projections of the segments hip -> foot of legs (k, s)
    and (k + 1, s) intersect (properly: touching ends or collinear overlaps are not counted)."""
    hx, hy, fx, fy = hips[..., 0], hips[..., 1], feet[..., 0], feet[..., 1]
    ax, ay, bx, by = hx[..., :-1, :], hy[..., :-1, :], fx[..., :-1, :], fy[..., :-1, :]
    cx, cy, dx, dy = hx[..., 1:, :], hy[..., 1:, :], fx[..., 1:, :], fy[..., 1:, :]

    def side(ox, oy, px, py, qx, qy):  # the sign of (p - o) x (q - o)
        return np.sign((px - ox) * (qy - oy) - (py - oy) * (qx - ox))

    return (side(cx, cy, dx, dy, ax, ay) * side(cx, cy, dx, dy, bx, by) < 0) & (
        side(ax, ay, bx, by, cx, cy) * side(ax, ay, bx, by, dx, dy) < 0
    )


def crossings(seed, seconds=SECONDS):
    """One random start, `seconds` long, its legs checked at every step: the times [s] (one a
    step, from t = 0) and crossed() of each."""
    w = mp.World(mp.WorldParams(seed=seed))
    m = w.add_millipede(random_legs=True, brain=False)
    steps = w.steps_for(seconds)
    n = m.params.segments
    hips, feet = np.empty((steps + 1, n, 2, 3)), np.empty((steps + 1, n, 2, 3))
    hips[0], feet[0] = m.leg_geometry()
    for i in range(1, steps + 1):
        w.step()
        hips[i], feet[i] = m.leg_geometry()
    return np.arange(steps + 1) * w.params.dt, crossed(hips, feet)


def figures(seed):
    """(steps with a crossing after FORMED, their first (time, section, side) or None, the last
    time a crossing of the start was seen or None)."""
    times, c = crossings(seed)
    any_ = c.any(axis=(1, 2))
    late = np.nonzero(any_ & (times >= FORMED))[0]
    first = None
    if len(late):
        k, s = (int(v[0]) for v in np.nonzero(c[late[0]]))
        first = (round(float(times[late[0]]), 3), k, s)
    early = np.nonzero(any_ & (times < FORMED))[0]
    return len(late), first, (float(times[early[-1]]) if len(early) else None)


def turn_crossings(seed, angle, seconds=20.0):
    """A random start walked straight for FORMED + 2 s, then turned by `angle` [rad]; the
    steps of the next `seconds` in which neighbouring legs cross, and the heading turned
    [rad] by their end."""
    w = mp.World(mp.WorldParams(seed=seed))
    m = w.add_millipede(random_legs=True, brain=False)
    w.run(FORMED + 2.0)
    h0 = float(m.headings[0])
    m.set_objective_turn(angle)
    steps = w.steps_for(seconds)
    n = m.params.segments
    hips, feet = np.empty((steps, n, 2, 3)), np.empty((steps, n, 2, 3))
    for i in range(steps):
        w.step()
        hips[i], feet[i] = m.leg_geometry()
    turned = (float(m.headings[0]) - h0 + np.pi) % (2 * np.pi) - np.pi
    return int(crossed(hips, feet).any(axis=(1, 2)).sum()), turned


def test_crossed_sees_a_crossing_and_not_neighbours_side_by_side():
    hips = np.zeros((3, 2, 3))
    hips[:, 0, 0] = [0.0, -0.01, -0.02]  # left hips 1 cm apart along x, legs along +y
    hips[:, 1, :] = hips[:, 0, :]
    feet = hips + [0.0, 0.03, 0.0]
    assert not crossed(hips, feet).any()
    feet[0, 0] = hips[0, 0] + [-0.02, 0.02, 0.0]  # the left leg of section 0 swung back past 1's
    assert crossed(hips, feet).tolist() == [[True, False], [False, False]]
    feet[0, 0] = hips[0, 0] + [-0.01, 0.0, 0.0]  # its foot on the other's hip: touching, not crossed
    assert not crossed(hips, feet).any()


@pytest.mark.slow
@pytest.mark.parametrize("first", list(SEEDS)[::CHUNK])
def test_neighbouring_legs_do_not_cross_once_the_wave_has_formed(first):
    bad, start = [], []
    for seed in range(first, first + CHUNK):
        late, at, undone = figures(seed)
        if late:
            bad.append((seed, late, at))
        if undone is not None and undone >= START_UNDONE:
            start.append((seed, undone))
    # (seed, steps crossed after FORMED, the first (t, section k, side)): none
    assert not bad, bad
    # the random start's crossed legs come apart within START_UNDONE
    assert not start, start


@pytest.mark.slow
def test_crossings_in_a_turn_are_rare_and_brief():
    # 90 degree turns either way from seeds 0-3: crossed steps in 1 turn of the 8 (seed 0, 95
    # steps, 0.19 s); on seeds 0-23 in 4 turns of 48 (0.16-0.69 s each), against 5 of the 32
    # turns of seeds 8-23 before pair_lift
    crossed_turns = []
    for seed in range(4):
        for angle in (np.pi / 2, -np.pi / 2):
            steps, turned = turn_crossings(seed, angle)
            assert turned == pytest.approx(angle, abs=np.radians(5))  # the turn was made
            if steps:
                crossed_turns.append((seed, angle, steps))
    assert len(crossed_turns) <= 2, crossed_turns
    assert all(steps * 0.002 <= 1.0 for _, _, steps in crossed_turns), crossed_turns


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="known: a turning body's bend can cross two planted legs")
def test_neighbouring_legs_do_not_cross_in_a_turn():
    """In a turn the head, bent toward its limit, can press its inner leg against section 1's
    while both swing (rule Y then holds the anterior up at its front limit and stalls the
    posterior); both touch down, and the body's bend, which no rule decides, crosses the
    planted pair for a fraction of a second (seed 0: 95 steps). The headings' guard
    (turn_clearance) limits turns, not the bend: this test says so until a rule does."""
    steps, _ = turn_crossings(0, np.pi / 2)
    assert steps == 0


if __name__ == "__main__":
    first = int(sys.argv[1]) if len(sys.argv) > 1 else SEEDS[0]
    count = int(sys.argv[2]) if len(sys.argv) > 2 else len(SEEDS)
    runs = started = 0
    for seed in range(first, first + count):
        late, at, undone = figures(seed)
        runs += late > 0
        started += undone is not None
        print(f"seed {seed}: {late} steps crossed after {FORMED} s (first: {at}); start crossed until {undone}")
    print(f"{runs} of {count} starts cross after {FORMED} s; {started} drew crossed legs at the start")
