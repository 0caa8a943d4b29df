"""Issue 30's C++ surface: placements inside obstacles refused, Bullet at size, a blob's step
count bounded, and what the API accepts restorable (set_state(get_state()), pickle)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import millipede as mp

needs_bullet = pytest.mark.skipif("bullet" not in mp.backends(), reason="this build has no Bullet")


# --- placements ---------------------------------------------------------------------------

def test_a_millipede_placed_into_a_box_is_refused_naming_the_box_and_nothing_changes():
    w = mp.World(mp.WorldParams(seed=1))
    w.add_obstacle(mp.Sphere(center=(0.3, 0.3, 0.0), radius=0.01))
    w.add_obstacle(mp.Box(center=(-0.05, 0.0, 0.01), half_extents=(0.03, 0.03, 0.03)))
    before = w.get_state()
    with pytest.raises(ValueError, match=r"position .*obstacle 1 \(a box\).*node \d+ at"):
        w.add_millipede(mp.MillipedeParams(), random_legs=True)
    assert len(w.millipedes) == 0
    assert w.get_state() == before  # (the random stream too: nothing was drawn)
    # beside it, clear: accepted
    w.add_millipede(mp.MillipedeParams(), position=(0.0, 0.1), random_legs=True)
    assert len(w.millipedes) == 1


@pytest.mark.parametrize("shape", [
    mp.Sphere(center=(-0.1, 0.0, 0.0), radius=0.03),
    mp.Cylinder(center=(-0.1, 0.0, 0.0), radius=0.02, height=0.1),
])
def test_a_millipede_placed_through_a_sphere_or_cylinder_is_refused(shape):
    w = mp.World(mp.WorldParams())
    w.add_obstacle(shape)
    with pytest.raises(ValueError, match="obstacle 0"):
        w.add_millipede(mp.MillipedeParams())


def test_a_millipede_placed_inside_a_closed_mesh_is_refused():
    w = mp.World(mp.WorldParams())
    v = np.array([[x, y, z] for x in (-0.2, 0.05) for y in (-0.05, 0.05) for z in (-0.01, 0.05)], dtype=float)
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    w.add_obstacle(mp.Mesh(vertices=v, triangles=f))
    with pytest.raises(ValueError, match=r"obstacle 0 \(a mesh\)"):
        w.add_millipede(mp.MillipedeParams(segments=5))


def test_a_node_that_only_touches_an_obstacle_is_a_contact_not_refused():
    # the head's sphere on a box's face: the penalty takes it, as in any step
    w = mp.World(mp.WorldParams())
    w.add_obstacle(mp.Box(center=(0.01 + 0.004, 0.0, 0.01), half_extents=(0.01, 0.01, 0.01)))
    m = w.add_millipede(mp.MillipedeParams(), random_legs=True)
    w.run(0.5)
    assert np.all(np.isfinite(m.positions))


def test_a_loaded_scenario_with_a_spawn_inside_an_obstacle_is_refused_naming_it():
    spec = {"world": {"seed": 0},
            "obstacles": [{"kind": "box", "center": [-0.05, 0.0, 0.01], "half_extents": [0.03, 0.03, 0.03]}],
            "millipedes": [{"random_legs": True}]}
    with pytest.raises(ValueError, match=r"millipedes\[0\].*obstacle 0 \(a box\)"):
        mp.from_spec(spec)


def test_a_fresh_world_starts_at_rest_energy():
    # a placement clear of obstacles starts at rest: settling on its legs changes the energy
    # by far less than a body thrown out of an obstacle gains (0.004 -> 0.81 J in the issue)
    w = mp.World(mp.WorldParams(seed=2))
    w.add_obstacle(mp.Box(center=(0.1, 0.0, 0.01), half_extents=(0.01, 0.05, 0.01)))
    m = w.add_millipede(mp.MillipedeParams(), random_legs=True, brain=False)
    e0 = m.energy()
    w.run(0.2)
    e1 = m.energy()
    assert e1.kinetic < 1e-3
    assert abs(e1.total - e0.total) < 0.2 * abs(e0.total) + 1e-3


# --- Bullet at size -------------------------------------------------------------------------

@needs_bullet
@pytest.mark.slow
def test_bullet_steps_a_body_of_ten_thousand_sections():
    # (it crashed; then its broadphase made every pair of its bodies, added at the origin)
    w = mp.World(mp.WorldParams(backend="bullet"))
    w.add_obstacle(mp.Box(center=(0.05, 0.0, 0.0), half_extents=(0.01, 0.01, 0.01)))
    w.add_food((0.1, 0.0))
    m = w.add_millipede(mp.MillipedeParams(segments=10000), random_legs=True)
    w.step(2)
    assert np.all(np.isfinite(m.positions))
    del w  # (taken apart in linear time)


@needs_bullet
def test_bullet_refuses_a_body_past_its_limit_before_anything_changes():
    w = mp.World(mp.WorldParams(backend="bullet"))
    before = w.get_state()
    with pytest.raises(ValueError, match=r"MillipedeParams.segments must be at most 20000 under WorldParams.backend "
                                         r"'bullet'.*\(got 20001\)"):
        w.add_millipede(mp.MillipedeParams(segments=20001))
    assert len(w.millipedes) == 0 and w.get_state() == before
    # the native backend takes it
    mp.World(mp.WorldParams()).add_millipede(mp.MillipedeParams(segments=20001, legs=False), brain=False)


# --- the blob -------------------------------------------------------------------------------

def _crc32c(data: bytes) -> int:
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 & -(crc & 1))
    return crc ^ 0xFFFFFFFF


def test_a_blob_whose_step_count_would_wrap_is_refused():
    import struct

    w = mp.World(mp.WorldParams())
    w.add_millipede(mp.MillipedeParams(segments=4), brain=False)
    w.step(3)
    blob = w.get_state()
    assert struct.unpack("<I", blob[-4:])[0] == _crc32c(blob[:-4])  # (the checksum, as the library makes it)
    packed = struct.pack("<q", 3)
    assert blob.count(packed) == 1
    # the step count forged to 2^63 - 1 and the checksum fixed up: the count is refused
    i = blob.index(packed)
    forged = blob[:i] + struct.pack("<q", 2**63 - 1) + blob[i + 8:-4]
    forged += struct.pack("<I", _crc32c(forged))
    with pytest.raises(ValueError, match="step count 9223372036854775807 is negative or too large"):
        w.set_state(forged)
    assert w.step_count == 3
    # 2^62 steps, the most a call can count, is taken
    ok = blob[:i] + struct.pack("<q", 2**62) + blob[i + 8:-4]
    w.set_state(ok + struct.pack("<I", _crc32c(ok)))
    assert w.step_count == 2**62


# --- what the API accepts stays restorable ---------------------------------------------------

def _restores(w):
    blob = w.get_state()
    w.set_state(blob)
    assert w.get_state() == blob
    again = pickle.loads(pickle.dumps(w))
    assert again.get_state() == blob


def test_a_fast_gear_of_fast_legs_restores():
    # set_gear(0.85) of 1000 + 1000 rad/s legs: swing 1700 rad/s, accepted, so restorable
    w = mp.World(mp.WorldParams())
    m = w.add_millipede(mp.MillipedeParams(push_speed=1000.0, swing_speed=1000.0), brain=False)
    m.set_gear(0.85)
    assert m.gear_speeds[1] == pytest.approx(1700.0)
    _restores(w)


CALLS = st.lists(st.one_of(
    st.tuples(st.just("gear"), st.floats(0.2, 0.85)),
    st.tuples(st.just("turn"), st.floats(-3.0, 3.0)),
    st.tuples(st.just("backward"), st.booleans()),
    st.tuples(st.just("step"), st.integers(0, 40)),
    st.tuples(st.just("food"), st.floats(-0.3, 0.3)),
    st.tuples(st.just("velocity"), st.floats(-0.05, 0.05)),
), max_size=8)


@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(push=st.floats(0.01, 1000.0), swing=st.floats(0.01, 1000.0), calls=CALLS, brain=st.booleans())
def test_any_accepted_sequence_of_calls_restores(push, swing, calls, brain):
    w = mp.World(mp.WorldParams(seed=3))
    try:
        m = w.add_millipede(mp.MillipedeParams(segments=6, push_speed=push, swing_speed=swing), random_legs=True,
                            brain=brain)
    except ValueError:
        return
    for name, v in calls:
        try:
            if name == "gear":
                m.set_gear(v)
            elif name == "turn":
                m.set_objective_turn(v)
            elif name == "backward":
                m.walking_backward = v
            elif name == "step":
                w.step(v)
            elif name == "food":
                w.add_food((v, -v))
            elif name == "velocity":
                m.set_velocities(np.full((6, 3), v))
        except (ValueError, mp.SimulationError):
            pass  # refused or diverged: the world keeps a good state, which must restore too
        _restores(w)
