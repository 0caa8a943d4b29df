"""World.memory: the bytes the world's arrays reserve, part by part."""

import json
import subprocess
import sys

import pytest

import millipede as mp

# A section's state: its node (position and velocity, 3 doubles each, and a heading) and, with
# legs, two legs (angle, anchor of 3 doubles, wait, lift, collision count: 8-byte fields;
# stance, slipping, contact: one byte each)
NODE_BYTES = 3 * 8 + 3 * 8 + 8
LEG_BYTES = 8 + 3 * 8 + 8 + 8 + 8 + 3


def world(n, count=1, legs=True, **wp):
    w = mp.World(mp.WorldParams(seed=2, **wp))
    for k in range(count):
        w.add_millipede(mp.MillipedeParams(segments=n, legs=legs), (0.0, 0.4 * k), random_legs=legs, brain=False)
    return w


def test_the_state_is_its_sections_and_the_backup_a_copy_of_it():
    a, b = world(30).memory, world(70).memory
    per_section = NODE_BYTES + 2 * LEG_BYTES
    assert b.state - a.state == 40 * per_section
    assert a.backups == a.state and b.backups == b.state
    # the parts add up, and none is negative
    d = b.as_dict()
    assert d["total"] == sum(v for k, v in d.items() if k != "total") == b.total
    assert all(v >= 0 for v in d.values())


def test_bdf2_keeps_its_history_in_the_state():
    euler, bdf2 = world(25).memory, world(25, integrator="bdf2").memory
    assert bdf2.state - euler.state == 25 * 2 * 3 * 8  # the last step's dx and dv of each node
    assert bdf2.backups == bdf2.state


def test_the_scratch_is_shared_and_sized_to_the_longest_body():
    one, two = world(40).memory, world(40, count=2).memory
    assert two.scratch == one.scratch
    assert two.state == 2 * one.state
    # a shorter body added later leaves the scratch as it was; a longer one grows it
    w = world(40)
    before = w.memory.scratch
    w.add_millipede(mp.MillipedeParams(segments=10), (0.0, 0.5), brain=False)
    assert w.memory.scratch == before
    w.add_millipede(mp.MillipedeParams(segments=80), (0.0, 1.0), brain=False)
    assert w.memory.scratch > before


def test_stepping_adds_nothing_and_a_recorder_its_samples():
    w = world(20)
    before = w.memory
    w.step(300)
    assert w.memory.as_dict() == before.as_dict()  # the step allocates nothing
    w.add_recorder(0, every=5, seconds=1.0)
    rec = w.memory.recorders
    n = 20
    # per sample: time, positions, velocities, headings, leg angles, stances, collisions,
    # brain mode, antenna touches, energies
    sample = 8 + 24 * n + 24 * n + 8 * n + 16 * n + 2 * n + 16 * n + 4 + 2 + 5 * 8
    assert rec >= sample * (round(1.0 / (5 * w.params.dt)))
    assert rec < sample * (round(1.0 / (5 * w.params.dt)) + 3)


def test_obstacles_are_counted_in_the_world_part():
    w = world(20)
    before = w.memory.world
    for k in range(10):
        w.add_obstacle(mp.Sphere(center=(0.5, 0.1 * k, 0.0), radius=0.02))
    assert w.memory.world > before


def test_a_brain_mode_reads_it_inside_the_step_unchanged():
    w = mp.World(mp.WorldParams(seed=1))
    seen = []

    class Peek(mp.BrainMode):
        name = "peek"
        priority = 100

        def wants_control(self, p):
            return True

        def control(self, p, brain):
            seen.append(w.memory.as_dict())

    w.add_millipede(mp.MillipedeParams(), brain=True).add_brain_mode(Peek())
    w.step(1)
    before = w.memory.as_dict()
    w.step(20)
    assert len(seen) > 1 and all(d == before for d in seen)


_RESIDENT = """
import json, millipede as mp
def rss():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096
before = rss()
w = mp.World(mp.WorldParams(seed=2))
w.add_millipede(mp.MillipedeParams(segments=50_000), random_legs=True, brain=False)
w.step(20)
print(json.dumps({"grown": rss() - before, **w.memory.as_dict()}))
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/statm")
def test_what_is_resident_lies_between_the_state_and_the_total():
    # in a fresh process: a heap that earlier tests freed would hand back resident pages
    r = subprocess.run([sys.executable, "-c", _RESIDENT], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    m = json.loads(r.stdout)
    # the state, its checkpoint and the scratch a walking step touches are resident; what is
    # reserved for the worst case (the contacts' records) need not be
    assert m["grown"] >= m["state"] + m["backups"]
    assert m["grown"] <= m["total"] + (4 << 20)
