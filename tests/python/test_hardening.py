"""Issue 11's findings, each pinned by a test that failed (or crashed the process) before.

D-numbers are those of the issue. A crash would kill pytest, so the cases that used to
segfault run in a subprocess where that could hide nothing: the subprocess must exit 0.
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
import threading
import time
import zlib

import numpy as np
import pytest

import millipede as mp


def run_isolated(code: str) -> subprocess.CompletedProcess:
    """Runs `code` in a fresh interpreter; a crash shows as a negative return code."""
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=120)


def walker(seed=0, **kw):
    w = mp.World(mp.WorldParams(seed=seed, **kw))
    m = w.add_millipede(mp.MillipedeParams(segments=8), random_legs=True, brain=False)
    return w, m


# --- crashes -------------------------------------------------------------------------


def test_d1_nan_on_a_height_field_is_refused_not_a_wild_read():
    r = run_isolated("""
        import numpy as np, millipede as mp
        w = mp.World()
        w.set_height_field(np.zeros((3, 3)), 0.1)
        for x, y in [(float('nan'), 0.0), (0.0, float('nan')), (float('inf'), 0.0)]:
            try:
                w.ground_height_at(x, y)
            except ValueError as e:
                assert ('x ' in str(e) or 'y ' in str(e)) and 'finite' in str(e), e
            else:
                raise SystemExit('accepted %r' % ((x, y),))
        assert w.ground_height_at(1e300, -1e300) == 0.0   # far away: flat beyond the edges
    """)
    assert r.returncode == 0, r.stderr


def test_d3_a_brain_control_kept_past_its_call_raises_instead_of_touching_a_dead_stack():
    r = run_isolated("""
        import millipede as mp
        kept = []
        class Keeper(mp.BrainMode):
            name, priority = "keeper", 30
            def wants_control(self, p): return True
            def control(self, p, brain):
                brain.set_objective_turn(0.1)
                kept.append(brain)
        w = mp.World()
        m = w.add_millipede(mp.MillipedeParams(segments=6))
        m.add_brain_mode(Keeper())
        w.step(20)
        for call in (lambda b: b.set_objective_turn(1.0), lambda b: b.uniform(), lambda b: b.set_backward(True)):
            try:
                call(kept[0])
            except RuntimeError as e:
                assert 'outside the control() call' in str(e), e
            else:
                raise SystemExit('a stale BrainControl was used')
    """)
    assert r.returncode == 0, r.stderr


def test_d4_a_second_thread_stepping_one_world_is_refused_and_the_world_is_whole():
    w, m = walker()
    rec = w.add_recorder(0, every=1, seconds=10)
    twin, _ = walker()
    twin.add_recorder(0, every=1, seconds=10)
    errors = []

    def other():
        while not w.stepping:
            time.sleep(1e-4)
        for call in (
            lambda: w.step(1),
            lambda: w.set_state(w_blob),
            lambda: w.add_food((0.1, 0.1)),
            lambda: m.set_positions(m.positions.copy()),
            lambda: rec.positions,
            lambda: w.food,
            lambda: w.get_state(),
        ):
            try:
                call()
            except mp.WorldInUseError as e:
                errors.append(str(e))

    w_blob = w.get_state()
    t = threading.Thread(target=other)
    t.start()
    w.step(3000)
    t.join()
    twin.step(3000)
    assert len(errors) == 7 and all("another thread" in e for e in errors), errors
    # nothing was lost or torn: the same run as a world nobody disturbed
    assert w.step_count == 3000 and w.get_state() == twin.get_state()
    assert rec.samples == 3001


def test_d4_two_threads_both_calling_step_one_is_refused_no_crash():
    r = run_isolated("""
        import threading, millipede as mp
        w = mp.World()
        w.add_millipede(mp.MillipedeParams(segments=10), random_legs=True, brain=False)
        w.add_recorder(0, every=1, seconds=1)  # buffers that grow while stepping
        refused, done = [], []
        def go():
            for _ in range(20):
                try:
                    w.step(500)
                    done.append(500)
                except mp.WorldInUseError:
                    refused.append(1)
        ts = [threading.Thread(target=go) for _ in range(2)]
        [t.start() for t in ts]; [t.join() for t in ts]
        assert w.step_count == sum(done), (w.step_count, sum(done))
        print(len(refused), sum(done))
    """)
    assert r.returncode == 0, r.stderr


def test_d5_a_blob_with_a_nan_position_is_refused_naming_it():
    w, m = walker()
    w.step(10)
    blob = bytearray(w.get_state())
    good = w.get_state()
    # find the first node's x in the blob and make it NaN, then fix the checksum as an
    # attacker (or a bug) would: the value check must catch it on its own
    x0 = np.float64(m.positions[0, 0]).tobytes()
    at = bytes(blob).find(x0)
    assert at > 0
    blob[at : at + 8] = np.float64(np.nan).tobytes()
    blob[-4:] = crc32c(bytes(blob[:-4])).to_bytes(4, "little")
    with pytest.raises(ValueError, match=r"millipede 0: positions\[0\] is nan in the blob: must be finite"):
        w.set_state(bytes(blob))
    assert w.get_state() == good


def test_d6_a_mode_that_steps_its_own_world_is_refused():
    r = run_isolated("""
        import sys, millipede as mp
        sys.setrecursionlimit(100000)
        w = mp.World()
        m = w.add_millipede(mp.MillipedeParams(segments=6))
        class Stepper(mp.BrainMode):
            name, priority = "stepper", 30
            def wants_control(self, p): return True
            def control(self, p, brain): w.step(1)
        m.add_brain_mode(Stepper())
        before = w.get_state()
        try:
            w.step(5)
        except mp.WorldInUseError as e:
            assert 'inside a step of this world' in str(e), e
        else:
            raise SystemExit('re-entrant step accepted')
        assert w.get_state() == before
        # reading the world from a mode is fine
        class Reader(mp.BrainMode):
            name, priority = "reader", 40
            def wants_control(self, p): return True
            def control(self, p, brain): brain.set_objective_turn(0.0 * len(w.food) + 0.0 * len(w.get_state()))
        w2 = mp.World(); m2 = w2.add_millipede(mp.MillipedeParams(segments=6)); m2.add_brain_mode(Reader()); w2.step(50)
    """)
    assert r.returncode == 0, r.stderr


def crc32c(data: bytes) -> int:
    poly, crc = 0x82F63B78, 0xFFFFFFFF
    table = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ poly if c & 1 else c >> 1
        table.append(c)
    for b in data:
        crc = table[(crc ^ b) & 0xFF] ^ (crc >> 8)
    return crc ^ 0xFFFFFFFF


def test_a_bool_of_value_2_in_a_blob_is_refused():
    w, m = walker()
    w.step(10)
    blob = bytearray(w.get_state())
    stance = m.leg_stance.astype(np.uint8).tobytes()
    at = bytes(blob).find(stance)
    assert at > 0
    blob[at] = 2
    blob[-4:] = crc32c(bytes(blob[:-4])).to_bytes(4, "little")
    with pytest.raises(ValueError, match=r"legs.stance\[0\] is 2 in the blob: must be 0 or 1"):
        w.set_state(bytes(blob))


def test_every_single_bit_flip_of_a_blob_is_refused():
    w = mp.World(mp.WorldParams(seed=3))
    w.add_millipede(mp.MillipedeParams(segments=10), random_legs=True)
    w.add_food((0.2, 0.1))
    w.add_obstacle(mp.Box(center=(0.1, 0.05, 0.01), half_extents=(0.01, 0.01, 0.01)))
    w.step(200)
    good = w.get_state()
    rng = np.random.default_rng(0)
    bits = rng.choice(len(good) * 8, size=1000, replace=False)
    for bit in bits:
        bad = bytearray(good)
        bad[bit // 8] ^= 1 << (bit % 8)
        with pytest.raises(ValueError, match="state: "):
            w.set_state(bytes(bad))
    assert w.get_state() == good
    w.set_state(good)  # the undamaged one still loads


def test_the_blob_checksum_is_crc32c():
    w, _ = walker()
    blob = w.get_state()
    assert int.from_bytes(blob[-4:], "little") == crc32c(blob[:-4])
    assert zlib.crc32(blob[:-4]) != crc32c(blob[:-4])  # not the zlib polynomial


# --- bad data silently accepted --------------------------------------------------------


@pytest.mark.parametrize(
    "field,value",
    [
        ("segment_length", 1e308),
        ("segment_length", 11.0),
        ("segment_mass", 1e6),
        ("spring_stiffness", 1e300),
        ("leg_length", 1e300),
        ("push_speed", 1e9),
        ("antenna_length", 1e200),
        ("smell_range", 1e30),
        ("segments", 10**6 + 1),
    ],
)
def test_d7_d15_physical_ranges_have_upper_bounds(field, value):
    with pytest.raises(ValueError, match=rf"MillipedeParams\.{field} must be in"):
        mp.MillipedeParams(**{field: value})


def test_d7_a_placement_whose_tail_leaves_the_doubles_is_refused():
    w = mp.World()
    with pytest.raises(ValueError, match="position"):
        w.add_millipede(mp.MillipedeParams(segments=4), position=(1.7e308, 0.0))
    with pytest.raises(ValueError, match=r"position\[1\] must be in \[-1e\+06, 1e\+06\]"):
        w.add_millipede(mp.MillipedeParams(segments=4), position=(0.0, 2e6))
    with pytest.raises(ValueError, match="position"):
        w.add_millipede(mp.MillipedeParams(segments=1000, segment_length=10.0), position=(-0.999e6, 0.0))
    assert len(w.millipedes) == 0


def test_d8_a_nan_objective_from_a_mode_is_refused_and_rolled_back():
    class NaNMode(mp.BrainMode):
        name, priority = "nan", 30

        def wants_control(self, p):
            return True

        def control(self, p, brain):
            brain.set_objective_turn(math.nan)

    w = mp.World()
    m = w.add_millipede(mp.MillipedeParams(segments=6))
    m.add_brain_mode(NaNMode())
    before = w.get_state()
    with pytest.raises(ValueError, match="BrainControl.set_objective_turn: angle must be finite"):
        w.step(3)
    assert w.get_state() == before


@pytest.mark.parametrize(
    "call",
    [
        lambda w, m: m.set_positions(m.positions.astype(np.complex128)),
        lambda w, m: m.set_velocities(np.zeros((m.segments, 3), dtype=np.complex64)),
        lambda w, m: m.set_positions(np.ones((m.segments, 3), dtype=bool)),
        lambda w, m: m.set_positions(np.full((m.segments, 3), "1.0")),
    ],
)
def test_d10_complex_bool_and_text_arrays_are_refused(call):
    w, m = walker()
    before = w.get_state()
    with pytest.raises(TypeError, match="positions|velocities"):
        call(w, m)
    assert w.get_state() == before


def test_d10_a_complex_height_field_is_refused():
    w = mp.World()
    with pytest.raises(TypeError, match="height_field.heights"):
        w.set_height_field(np.zeros((3, 3), dtype=complex), 0.1)


def test_d11_control_period_is_bounded_and_the_brain_ticks_at_it():
    with pytest.raises(ValueError, match=r"WorldParams\.control_period must be in \(0, 1e\+06\]"):
        mp.WorldParams(control_period=1e30)
    with pytest.raises(ValueError, match=r"WorldParams\.dt must be in \[1e-09, 10\]"):
        mp.WorldParams(dt=1e-300)
    ticks = []

    class Count(mp.BrainMode):
        name, priority = "count", 30

        def wants_control(self, p):
            ticks.append(p.time)
            return False

        def control(self, p, brain):
            pass

    w = mp.World(mp.WorldParams(control_period=1e6, dt=1.0))
    w.add_millipede(mp.MillipedeParams(segments=4)).add_brain_mode(Count())
    w.step(5)
    assert ticks == [0.0]  # one tick at t = 0, the next a million seconds on


@pytest.mark.parametrize(
    "mode,missing",
    [
        (object(), "wants_control"),
        (type("M", (), {"name": "m", "priority": 1, "wants_control": lambda s, p: True})(), "control"),
        (
            type(
                "M", (), {"name": 3, "priority": 1, "wants_control": lambda s, p: True, "control": lambda s, p, b: None}
            )(),
            "name",
        ),
        (
            type(
                "M",
                (),
                {"name": "m", "priority": "high", "wants_control": lambda s, p: True, "control": lambda s, p, b: None},
            )(),
            "priority",
        ),
    ],
)
def test_d12_add_brain_mode_checks_the_mode_when_it_is_added(mode, missing):
    w = mp.World()
    m = w.add_millipede(mp.MillipedeParams(segments=4))
    with pytest.raises(TypeError, match=missing):
        m.add_brain_mode(mode)
    w.step(2)  # nothing half-added


def test_d13_a_failed_step_restores_the_random_stream():
    # a brain's random walk draws from the world's stream at every tick; a mode that
    # raises after the draws makes the step fail: the stream must be rolled back too
    class Failing(mp.BrainMode):
        name, priority = "failing", 30

        def __init__(self):
            self.armed = False

        def wants_control(self, p):
            return True

        def control(self, p, brain):
            brain.uniform()
            if self.armed:
                raise RuntimeError("boom")

    w = mp.World(mp.WorldParams(seed=5, control_period=0.002))
    m = w.add_millipede(mp.MillipedeParams(segments=6), random_legs=True)
    mode = Failing()
    m.add_brain_mode(mode)
    w.step(10)
    before = w.get_state()
    mode.armed = True
    for _ in range(3):
        with pytest.raises(RuntimeError, match="boom"):
            w.step(1)
        assert w.get_state() == before  # every retry leaves the stream where it was


# --- memory and limits -------------------------------------------------------------------


def test_d14_a_short_blob_claiming_huge_counts_is_refused_without_sizing_anything():
    r = run_isolated("""
        import resource, millipede as mp
        w = mp.World(); w.add_millipede(mp.MillipedeParams(segments=4))
        blob = bytearray(w.get_state())
        # the food count sits after the rng; claim 2^32 - 1 of everything we can find
        import struct
        for at in range(12, len(blob) - 8):
            b = bytearray(blob); b[at:at + 4] = b'\\xff\\xff\\xff\\xff'
            try:
                w.set_state(bytes(b))
            except ValueError:
                pass
        # the peak of this process's own address space (VmHWM; ru_maxrss would carry the
        # parent's peak across fork and exec: a pytest that rendered with VTK is ~650 MB)
        print([l.split()[1] for l in open("/proc/self/status") if l.startswith("VmHWM")][0])
    """)
    assert r.returncode == 0, r.stderr
    assert int(r.stdout.split()[-1]) < 400_000  # kB: no giant allocation from a count


def test_d16_a_recorder_too_large_to_reserve_names_its_size():
    w, _ = walker()
    with pytest.raises(ValueError, match=r"seconds needs room for .* MiB, more than the 4096 MiB"):
        w.add_recorder(0, every=1, seconds=1e9)
    w.add_recorder(0, every=1, seconds=10)  # a reasonable one is fine


# --- weak errors ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "call,exc,field",
    [
        (lambda w, m: w.add_millipede(position="ab"), TypeError, "position"),
        (lambda w, m: w.add_millipede(position=(0.0, "a")), TypeError, r"position\[1\]"),
        (lambda w, m: w.add_millipede(position=(0.0, 10**400)), ValueError, r"position\[1\]"),
        (lambda w, m: w.add_millipede(heading="north"), TypeError, "heading"),
        (lambda w, m: w.add_food(position=(1.0,)), ValueError, "position"),
        (lambda w, m: w.add_food(position=(0.0, 0.0), amount="lots"), TypeError, "amount"),
        (lambda w, m: w.step(2**63), ValueError, "World.step: n"),
        (lambda w, m: w.step(-1), ValueError, "World.step: n"),
        (lambda w, m: w.step(1.5), TypeError, "World.step: n"),
        (lambda w, m: w.step("10"), TypeError, "World.step: n"),
        (lambda w, m: w.run(float("nan")), ValueError, "seconds"),
        (lambda w, m: w.run(-1.0), ValueError, "seconds"),
        (lambda w, m: m.set_pinned(2**31), ValueError, "node"),
        (lambda w, m: m.set_pinned(-1), ValueError, "node"),
        (lambda w, m: m.is_pinned(True), TypeError, "node"),
        (lambda w, m: m.set_objective_turn(1j), TypeError, "angle"),
        (lambda w, m: w.set_state("not bytes"), TypeError, "state"),
        (lambda w, m: w.add_recorder(millipede=2**40), ValueError, "millipede"),
        (lambda w, m: w.set_height_field([[0.0, 0.0], [0.0]], 0.1), ValueError, "height_field.heights"),
        (lambda w, m: w.ground_height_at("0", 0.0), TypeError, "x"),
    ],
)
def test_d17_d18_errors_name_the_argument(call, exc, field):
    w, m = walker()
    with pytest.raises(exc, match=field + " .*(must|out of the range)"):
        call(w, m)


def test_d18_numpy_integers_step_and_pin():
    w, m = walker()
    w.step(np.int64(3))
    m.set_pinned(np.int32(2))
    assert m.is_pinned(np.uint8(2))
    w.run(np.float32(0.01))
    assert w.step_count == 3 + 5


def test_run_steps_by_simulated_time():
    w, _ = walker()
    w.run(0.5)
    assert w.step_count == 250 and w.time == pytest.approx(0.5)
    assert w.steps_for(1.0) == 500
    w.run(0.0)
    assert w.step_count == 250


def test_d20_ctrl_c_stops_a_long_step_at_a_step_boundary():
    r = run_isolated("""
        import os, signal, threading, time, millipede as mp
        w = mp.World(); w.add_millipede(mp.MillipedeParams(segments=20), random_legs=True, brain=False)
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        t0 = time.monotonic()
        try:
            w.step(10**8)
        except KeyboardInterrupt:
            pass
        else:
            raise SystemExit('not interrupted')
        took = time.monotonic() - t0
        n = w.step_count
        assert 0 < n < 10**8 and n % 1000 == 0, n
        # the world stopped at a boundary: the same as stepping n at once
        v = mp.World(); v.add_millipede(mp.MillipedeParams(segments=20), random_legs=True, brain=False)
        v.step(n)
        assert v.get_state() == w.get_state()
        print(n, took)
    """)
    assert r.returncode == 0, r.stderr
    assert float(r.stdout.split()[-1]) < 30.0


# --- what the fuzzer found after the fixes (N4-N6 of docs/reliability.md) --------------------


def test_n4_a_mode_whose_name_is_not_valid_text_is_refused_naming_it():
    class Bad(mp.BrainMode):
        name, priority = "\ud800", 1

        def wants_control(self, p):
            return False

        def control(self, p, brain):
            pass

    w = mp.World()
    m = w.add_millipede(mp.MillipedeParams(segments=4))
    with pytest.raises(ValueError, match="mode.name must be valid text"):
        m.add_brain_mode(Bad())


def test_n5_set_state_takes_any_bytes_like_object():
    w, _ = walker()
    w.step(5)
    blob = w.get_state()
    for like in (bytearray(blob), memoryview(blob)):
        w.step(3)
        w.set_state(like)
        assert w.get_state() == blob


def test_n6_terrain_heights_are_bounded_naming_the_point():
    w = mp.World()
    with pytest.raises(ValueError, match=r"height_field.heights\[0, 0\] must be finite and in \[-5e5, 5e5\] m"):
        w.set_height_field(np.full((2, 4), -7e16, np.float32), 979.26, (2, 2))
    with pytest.raises(ValueError, match=r"height_field.spacing must be in"):
        w.set_height_field(np.zeros((2, 2)), 1e7)
    w.set_height_field(np.full((2, 4), 0.01), 0.1)
    w.add_millipede(mp.MillipedeParams(segments=6))
