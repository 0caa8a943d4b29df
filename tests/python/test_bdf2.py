"""The bdf2 integrator and the bending in the implicit solve, through the bindings: order of
convergence, stability past the explicit bending limit, its history in the state blob."""

import math
import struct

import numpy as np
import pytest

import millipede as mp


def _bent_chain(integrator, dt, implicit_bending=True):
    """A free 12-node chain (no ground, no gravity), bent and moving: bending and springs
    work. Returns the world and the millipede."""
    w = mp.World(
        mp.WorldParams(dt=dt, integrator=integrator, implicit_bending=implicit_bending, gravity=0.0, ground=False)
    )
    m = w.add_millipede(mp.MillipedeParams(legs=False, segments=12), position=(0.0, 0.0, 1.0))
    i = np.arange(12)
    x = np.array(m.positions)
    x[:, 1] += 1.5e-3 * np.sin(0.8 * i)
    x[:, 2] += 1e-3 * np.cos(1.1 * i)
    m.set_positions(x)
    v = np.zeros((12, 3))
    v[:, 1] = 0.02 * np.cos(0.5 * i)
    m.set_velocities(v)
    return w, m


def _position_after(integrator, dt, seconds=0.2):
    w, m = _bent_chain(integrator, dt)
    w.step(int(round(seconds / dt)))
    return np.array(m.positions)


def test_bdf2_converges_at_second_order_and_implicit_at_first():
    ref = _position_after("bdf2", 1.25e-5)
    errors = {}
    for integ in ("implicit", "bdf2"):
        errors[integ] = [np.abs(_position_after(integ, dt) - ref).max() for dt in (4e-4, 2e-4, 1e-4)]
    e = errors["implicit"]
    assert 1.7 < e[0] / e[1] < 2.3 and 1.7 < e[1] / e[2] < 2.3, e
    e = errors["bdf2"]
    assert 3.4 < e[0] / e[1] < 4.6 and 3.4 < e[1] / e[2] < 4.6, e
    assert errors["bdf2"][-1] < 0.1 * errors["implicit"][-1]


@pytest.mark.parametrize("integrator", ["bdf2", "implicit"])
def test_the_gait_holds_past_the_explicit_bending_limit_with_bending_in_the_solve(integrator):
    # at 8 ms the explicit bending force is past its limit (dt < ~5 ms): the wave broke
    # down from 6 ms (docs/gait.md "Time step"); with its Jacobian in the solve it holds
    from millipede import gait

    wp = mp.WorldParams(dt=8e-3, integrator=integrator, implicit_bending=True)
    r = gait.run_gait(seed=2, seconds=20.0, world=wp, every=1)
    assert r.coherent, r.summary


def test_bdf2_state_blob_holds_its_history():
    w, m = _bent_chain("bdf2", 1e-3)
    w.step(10)
    blob = w.get_state()
    w.step(20)
    end = np.array(m.positions)
    w2, m2 = _bent_chain("bdf2", 1e-3)
    w2.set_state(blob)
    w2.step(20)
    assert np.array_equal(np.array(m2.positions), end)
    # without the history the next steps would differ (the blob is not a copy of x, v alone)
    w3, m3 = _bent_chain("bdf2", 1e-3)
    w3.set_state(blob)
    m3.set_velocities(np.array(m3.velocities))  # same velocities, history dropped
    w3.step(20)
    assert not np.array_equal(np.array(m3.positions), end)


def test_a_bdf2_step_after_the_state_was_set_is_backward_euler():
    w, m = _bent_chain("bdf2", 2e-3)
    w.step(5)
    w_be, m_be = _bent_chain("implicit", 2e-3)
    m_be.set_positions(np.array(m.positions))
    m_be.set_velocities(np.array(m.velocities))
    m.set_positions(np.array(m.positions))  # drops bdf2's history
    w.step()
    w_be.step()
    assert np.array_equal(np.array(m.positions), np.array(m_be.positions))
    assert np.array_equal(np.array(m.velocities), np.array(m_be.velocities))


def test_a_damaged_bdf2_history_in_a_blob_is_refused_by_name():
    w, m = _bent_chain("bdf2", 1e-3)
    w.step(3)
    before = np.array(m.positions)
    w.step()
    dx = np.array(m.positions) - before  # the history's dx, to rounding
    blob = bytearray(w.get_state())
    # the history in the blob: its flag (1), then dx (12 x 3 doubles)
    where = [
        i
        for i in range(len(blob) - 8 * 36)
        if blob[i] == 1
        and np.allclose(
            np.frombuffer(bytes(blob[i + 1 : i + 1 + 8 * 36]), "<f8").reshape(12, 3), dx, rtol=0, atol=1e-15
        )
    ]
    assert len(where) == 1
    blob[where[0]] = 2
    blob[-4:] = struct.pack("<I", _crc32c(bytes(blob[:-4])))
    w2, _ = _bent_chain("bdf2", 1e-3)
    with pytest.raises(ValueError, match=r"history\.valid is 2 in the blob: must be 0 or 1"):
        w2.set_state(bytes(blob))


def _crc32c(data: bytes) -> int:
    crc = 0xFFFFFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 & -(crc & 1))
    return crc ^ 0xFFFFFFFF


def test_bdf2_is_deterministic_and_reported_by_name():
    w1, m1 = _bent_chain("bdf2", 1e-3)
    w2, m2 = _bent_chain("bdf2", 1e-3)
    w1.step(100)
    w2.step(100)
    assert np.array_equal(np.array(m1.positions), np.array(m2.positions))
    assert w1.params.integrator == "bdf2"
    with pytest.raises(ValueError, match="bdf2"):
        mp.WorldParams(integrator="bdf3")
    assert math.isfinite(float(np.array(m1.positions).sum()))
