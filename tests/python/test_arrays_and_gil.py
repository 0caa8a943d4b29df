"""Arrays are zero-copy read-only views owned by their Millipede; step(n) releases the GIL."""

import gc
import threading
import time

import numpy as np
import pytest

import millipede as mp


def make_world(**kw):
    w = mp.World(mp.WorldParams(**kw))
    m = w.add_millipede(mp.MillipedeParams(segments=8), position=(0.0, 0.0, 0.05))
    return w, m


def test_positions_is_a_view_that_follows_step():
    w, m = make_world()
    x = m.positions
    assert x.shape == (8, 3) and x.dtype == np.float64
    assert x.base is m  # the handle owns the memory
    assert not x.flags.writeable and not x.flags.owndata
    z0 = x[0, 2]
    w.step(50)
    assert x[0, 2] != z0  # the same array object changed in place
    np.testing.assert_array_equal(x, m.positions)
    # two views share memory: no copies
    assert np.shares_memory(x, m.positions)
    assert m.velocities.base is m and m.headings.shape == (8,)


def test_views_are_read_only():
    _, m = make_world()
    with pytest.raises(ValueError):
        m.positions[0, 0] = 1.0


def test_array_keeps_its_world_alive():
    w, m = make_world()
    x = m.positions
    w.step(10)
    expected = np.array(x)
    del w, m
    gc.collect()
    np.testing.assert_array_equal(x, expected)  # still valid memory
    assert x.base.segments == 8


def test_views_survive_set_state():
    w, m = make_world()
    x = m.positions
    saved = np.array(x)  # a copy: the positions the blob holds
    blob = w.get_state()
    w.step(100)
    assert not np.array_equal(x, saved)  # the view followed the steps
    w.set_state(blob)
    assert x.base is m
    np.testing.assert_array_equal(x, saved)  # and the restore, through the same memory


def test_step_releases_the_gil():
    # a world big enough that one step(n) call lasts a while
    w = mp.World()
    w.add_millipede(mp.MillipedeParams(segments=2000, legs=False), position=(0.0, 0.0, 0.05))
    inside = {}

    def worker():
        inside["enter"] = time.perf_counter()
        w.step(400)
        inside["exit"] = time.perf_counter()

    ticks = []
    t = threading.Thread(target=worker)
    t.start()
    while t.is_alive():
        ticks.append(time.perf_counter())
    t.join()
    # the main thread ran Python code while the worker was inside step(): impossible if
    # step() held the GIL for its whole duration
    during = [s for s in ticks if inside["enter"] < s < inside["exit"]]
    assert len(during) > 100, f"main thread ran {len(during)} times during step()"
    assert w.step_count == 400
