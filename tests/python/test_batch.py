"""step_all: many worlds on a pool of C++ threads, each ending bitwise where it ends alone."""

import signal
import threading

import numpy as np
import pytest

import millipede as mp
from millipede import scenes


class Steer(mp.BrainMode):
    """A Python mode: it takes the GIL from a worker thread at every control tick."""

    name, priority = "steer", 30

    def wants_control(self, p):
        return p.time > 0.3

    def control(self, p, brain):
        brain.set_objective_turn(0.5 * (brain.uniform() - 0.5))


def sixteen_worlds():
    """Sixteen different worlds: foragers among obstacles (boxes, and rock meshes), walkers
    from random leg starts, two creatures in one world, a legless body, a Python brain mode."""
    worlds = []
    for seed in range(6):
        worlds.append(scenes.forage(obstacles=12, food=4, seed=seed, rocks=seed % 3 == 2))
    for seed in range(4):
        w = mp.World(
            mp.WorldParams(
                seed=100 + seed,
                integrator=["implicit", "implicit_scalar", "explicit"][seed % 3],
                dt=1e-3 if seed % 3 == 2 else 2e-3,
            )
        )
        w.add_millipede(mp.MillipedeParams(segments=8 + 4 * seed), random_legs=True, brain=False)
        worlds.append(w)
    w = mp.World(mp.WorldParams(seed=7))
    w.add_millipede(random_legs=True, position=(0.0, 0.0))
    w.add_millipede(random_legs=True, position=(0.3, 0.0), heading=np.pi)
    worlds.append(w)
    w = scenes.drop_on_ground(seed=3)
    worlds.append(w)
    for seed in range(4):
        w = scenes.forage(obstacles=6, food=6, seed=20 + seed)
        w.millipedes[0].add_brain_mode(Steer())
        worlds.append(w)
    assert len(worlds) == 16
    return worlds


SECONDS = 1.5


@pytest.fixture(scope="module")
def alone():
    """Each world stepped alone: its state blob after SECONDS."""
    states = []
    for w in sixteen_worlds():
        w.run(SECONDS)
        states.append(w.get_state())
    return states


@pytest.mark.parametrize("threads", [1, 2])
def test_sixteen_worlds_batched_end_bitwise_where_they_end_alone(alone, threads):
    worlds = sixteen_worlds()
    mp.step_all(worlds, SECONDS, threads=threads)
    assert [w.get_state() for w in worlds] == alone
    assert [w.time for w in worlds] == pytest.approx([SECONDS] * 16)
    # and the runs differ from each other (the test compares sixteen different runs)
    assert len(set(alone)) == 16


def test_the_order_of_the_batch_does_not_matter(alone):
    worlds = sixteen_worlds()
    mp.step_all(worlds[::-1], SECONDS, threads=2)
    assert [w.get_state() for w in worlds] == alone


def test_a_batch_continued_is_a_batch_run_at_once():
    worlds = sixteen_worlds()[:4]
    twice = sixteen_worlds()[:4]
    mp.step_all(worlds, 1.0, threads=2)
    mp.step_all(twice, 0.5, threads=2)
    mp.step_all(twice, 0.5, threads=2)
    assert [w.get_state() for w in worlds] == [w.get_state() for w in twice]


def test_a_world_twice_in_a_batch_is_refused():
    w = mp.World()
    w.add_millipede()
    with pytest.raises(ValueError, match=r"worlds\[1\].*the same World as worlds\[0\]"):
        mp.step_all([w, w], 0.1)
    assert w.step_count == 0


@pytest.mark.parametrize(
    "seconds, threads, field", [(-1.0, None, "seconds"), (float("nan"), None, "seconds"), (0.1, -1, "threads")]
)
def test_bad_input_is_refused_naming_the_field(seconds, threads, field):
    w = mp.World()
    with pytest.raises(ValueError, match=f"step_all: {field}"):
        mp.step_all([w], seconds, threads=threads)
    assert w.step_count == 0


@pytest.mark.parametrize(
    "worlds, seconds, threads, match",
    [
        ("one", 0.1, None, "step_all: worlds must be a sequence of World"),
        ([mp.World(), "world"], 0.1, None, r"step_all: worlds\[1\] must be a World \(got str"),
        ([mp.World()], True, None, "step_all: seconds must be a real number"),
        ([mp.World()], 0.1, 1.5, "step_all: threads"),
    ],
)
def test_a_wrong_kind_of_argument_is_a_type_error_naming_it(worlds, seconds, threads, match):
    with pytest.raises(TypeError, match=match):
        mp.step_all(worlds, seconds, threads=threads)


def test_the_batch_holds_its_worlds_while_it_runs():
    """The caller's list may lose its worlds meanwhile (another thread): the batch keeps them."""
    worlds = [scenes.forage(obstacles=4, food=2, seed=s) for s in range(3)]

    class Drop(mp.BrainMode):
        name, priority = "drop", 30

        def wants_control(self, p):
            worlds.clear()  # the caller's only references, dropped inside the batch
            return False

        def control(self, p, brain):
            pass

    worlds[0].millipedes[0].add_brain_mode(Drop())
    mp.step_all(worlds, 0.5, threads=2)  # the worlds are not freed under the threads stepping them
    assert worlds == []


def test_empty_batch_does_nothing():
    mp.step_all([], 1.0)


class Raises(mp.BrainMode):
    name, priority = "raises", 30

    def wants_control(self, p):
        return p.time > 0.5

    def control(self, p, brain):
        raise ZeroDivisionError("a broken brain mode")


def test_a_failing_world_is_reported_and_the_others_run_their_time():
    worlds = [scenes.forage(obstacles=4, food=2, seed=s) for s in range(5)]
    reference = [scenes.forage(obstacles=4, food=2, seed=s) for s in range(5)]
    worlds[3].millipedes[0].add_brain_mode(Raises())
    with pytest.raises(mp.BatchError, match="1 of 5 worlds failed; world 3: ZeroDivisionError") as info:
        mp.step_all(worlds, 1.0, threads=2)
    ((index, error),) = info.value.errors
    assert index == 3 and isinstance(error, ZeroDivisionError)
    assert info.value.__cause__ is error
    # the others ran their whole second, bitwise as alone; the failed one stopped at its tick
    for k in (0, 1, 2, 4):
        reference[k].step(500)
        assert worlds[k].get_state() == reference[k].get_state()
    assert 0.5 < worlds[3].time < 1.0


def test_a_diverging_world_raises_its_simulation_error_inside_the_batch_error():
    good = scenes.forage(obstacles=4, food=2, seed=1)
    bad = mp.World(mp.WorldParams(integrator="explicit", dt=0.02))  # far beyond the explicit limit
    bad.add_millipede(mp.MillipedeParams(legs=False), position=(0.0, 0.0, 0.05))
    with pytest.raises(mp.BatchError) as info:
        mp.step_all([good, bad], 2.0)
    ((index, error),) = info.value.errors
    assert index == 1 and isinstance(error, mp.SimulationError)
    assert error.time == bad.time < 2.0
    assert good.time == pytest.approx(2.0)


def test_step_all_releases_the_gil():
    """A Python thread counts while the batch runs on C++ threads."""
    worlds = [scenes.forage(obstacles=4, food=2, seed=s) for s in range(2)]
    counts, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            counts[0] += 1

    t = threading.Thread(target=count)
    t.start()
    try:
        before = counts[0]
        mp.step_all(worlds, 4.0, threads=1)
        during = counts[0] - before
    finally:
        stop.set()
        t.join()
    assert during > 1000


class Gate(mp.BrainMode):
    """Holds its world's first control tick until `open` is set (the GIL released)."""

    name, priority = "gate", 30

    def __init__(self, open_):
        self.open = open_

    def wants_control(self, p):
        self.open.wait()
        return False

    def control(self, p, brain):
        pass


def test_a_world_another_thread_is_stepping_fails_in_the_batch_untouched():
    busy, free = scenes.forage(obstacles=4, food=2, seed=1), scenes.forage(obstacles=4, food=2, seed=2)
    open_ = threading.Event()
    busy.millipedes[0].add_brain_mode(Gate(open_))
    other = threading.Thread(target=busy.run, args=(0.5,))
    other.start()
    try:
        while not busy.stepping:
            pass
        with pytest.raises(mp.BatchError, match="world 1: .*another thread") as info:
            mp.step_all([free, busy], 0.5, threads=2)
        ((index, error),) = info.value.errors
        assert index == 1 and isinstance(error, mp.WorldInUseError)
        # and the other way round: a world the batch is stepping refuses a second stepper
        gate2 = threading.Event()
        free.millipedes[0].add_brain_mode(Gate(gate2))
        batch = threading.Thread(target=mp.step_all, args=([free], 0.5))
        batch.start()
        while not free.stepping:
            pass
        with pytest.raises(mp.WorldInUseError, match="another thread"):
            free.step(1)
        gate2.set()
        batch.join()
    finally:
        open_.set()
        other.join()
    assert busy.time == pytest.approx(0.5) and free.time == pytest.approx(1.0)


class CtrlC(mp.BrainMode):
    """Presses Ctrl-C (SIGINT to the process) at its world's first control tick."""

    name, priority = "ctrl_c", 30
    pressed = False

    def wants_control(self, p):
        if not self.pressed:
            self.pressed = True
            signal.raise_signal(signal.SIGINT)
        return False

    def control(self, p, brain):
        pass


def test_ctrl_c_stops_the_batch_at_a_step_boundary():
    worlds = [scenes.forage(obstacles=4, food=2, seed=s) for s in range(4)]
    worlds[0].millipedes[0].add_brain_mode(CtrlC())
    with pytest.raises(KeyboardInterrupt):
        mp.step_all(worlds, 300.0, threads=1)  # 150000 steps each
    first = worlds[0].step_count
    assert 0 < first < 150000 and first % 1000 == 0  # stopped at one of its polls
    assert [w.step_count for w in worlds[1:]] == [0, 0, 0]  # never started


def test_batches_from_two_threads_at_once_share_the_kept_workers():
    """The workers are kept between calls and shared: two Python threads each running
    batches of 2 threads at once, many times, end every world where it ends alone."""
    alone = []
    for seed in range(4):
        w = scenes.forage(obstacles=4, food=2, seed=40 + seed)
        w.run(0.2)
        alone.append(w.get_state())
    got = [None, None]

    def run(k):
        ws = [scenes.forage(obstacles=4, food=2, seed=40 + 2 * k + i) for i in range(2)]
        for _ in range(20):
            mp.step_all(ws, 0.01, threads=2)
        got[k] = [w.get_state() for w in ws]

    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert got[0] + got[1] == alone


def test_a_forked_child_makes_its_own_workers():
    """After a fork (Dask's and multiprocessing's workers) the child has none of the
    parent's kept threads: its step_all makes its own and ends where the parent's does."""
    import multiprocessing

    ws = [scenes.forage(obstacles=4, food=2, seed=s) for s in range(3)]
    mp.step_all(ws, 0.05, threads=2)  # the parent's workers exist now
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(1) as pool:
        child = pool.apply(_step_in_child, (0.1,))
    parent = [scenes.forage(obstacles=4, food=2, seed=s) for s in range(3)]
    mp.step_all(parent, 0.1, threads=2)
    assert child == [w.get_state() for w in parent]


def _step_in_child(seconds):
    ws = [scenes.forage(obstacles=4, food=2, seed=s) for s in range(3)]
    mp.step_all(ws, seconds, threads=2)
    return [w.get_state() for w in ws]
