"""millipede.leg_geometry and millipede.headings_from_positions: a pose's geometry from its
arrays (a recorded frame), by the library's own leg and heading model, compared with the live
millipede's at the same step; batches; the viewer uses them; bad input refused by name."""

from __future__ import annotations

import inspect
import math
from pathlib import Path

import numpy as np
import pytest

import millipede as mp
from millipede import _core, viewer


def _walk(world: mp.World, params: mp.MillipedeParams, chunks: int = 40, every: int = 10):
    """Walks a millipede with a recorder every `every` steps; returns the recorder and the live
    leg_geometry() after each chunk of `every` steps (sample k is the state after k chunks)."""
    m = world.add_millipede(params, random_legs=True)
    rec = world.add_recorder(0, every=every, seconds=chunks * every * world.params.dt + 1.0)
    live = [m.leg_geometry()]
    for _ in range(chunks):
        world.step(every)
        live.append(m.leg_geometry())
    assert rec.samples == chunks + 1 and rec.times[-1] == world.time
    hips = np.stack([h for h, _ in live])
    feet = np.stack([f for _, f in live])
    return m, rec, hips, feet


def _reach(p: mp.MillipedeParams) -> float:
    return p.leg_length * math.cos(math.asin(p.standing_height / p.leg_length))


def test_leg_geometry_of_a_recorded_walk_is_the_live_one():
    """From a recorder's arrays, the hips and the swinging feet are the live ones bit for bit
    (the same leg_segment on the same doubles: the recorder copies them). A planted foot's
    anchor is not recorded: the rebuilt one lies on the ray from the hip to the live anchor (the
    angle of a planted leg is measured to it), at the leg's reach, on the same ground height,
    so it is off the live one by exactly the rigidity stretch | |anchor - hip| - reach |, which
    is checked to 1e-12 m (round-off of the angle's atan2 and sincos), and is small."""
    world = mp.World()
    params = mp.MillipedeParams()
    m, rec, live_hips, live_feet = _walk(world, params)
    stance = np.asarray(rec.leg_stance)
    hips, feet = mp.leg_geometry(params, rec.positions, rec.headings, rec.leg_angles, stance)
    assert hips.shape == feet.shape == (rec.samples, params.segments, 2, 3)
    assert stance.any() and (~stance).any()  # both kinds of leg are compared

    assert np.array_equal(hips, live_hips)
    assert np.array_equal(feet[~stance], live_feet[~stance])

    # a planted leg's angle is measured to its anchor and clamped to the joint's limits: the
    # rebuilt foot is on the ray to the live anchor where the angle is inside them (a body
    # that walked past a planted leg's rear limit, here while it hurried in turn_gear, holds
    # that leg at the limit, its anchor off the limit's ray)
    limit = params.leg_swing_limit
    inside = stance & (np.abs(np.asarray(rec.leg_angles)) < limit)
    assert inside.sum() > 0.9 * stance.sum()
    planted = feet[inside]
    anchor, hip = live_feet[inside], hips[inside]
    assert np.array_equal(feet[stance][:, 2], live_feet[stance][:, 2])
    rebuilt, held = (planted - hip)[:, :2], (anchor - hip)[:, :2]
    assert np.allclose(np.linalg.norm(rebuilt, axis=1), _reach(params), rtol=0, atol=1e-12)
    cross = rebuilt[:, 0] * held[:, 1] - rebuilt[:, 1] * held[:, 0]
    assert np.abs(cross / np.linalg.norm(held, axis=1)).max() < 1e-12  # on the same ray
    stretch = np.abs(np.linalg.norm(held, axis=1) - _reach(params))
    assert np.allclose(np.linalg.norm(planted - anchor, axis=1), stretch, rtol=0, atol=1e-12)
    assert 0 < stretch.max() < 1e-2 * _reach(params)  # measured: 5.8e-5 m, 0.2 % of the reach

    # one frame at a time: the same numbers as the batch
    k = rec.samples - 1
    h1, f1 = mp.leg_geometry(params, rec.positions[k], rec.headings[k], rec.leg_angles[k], stance[k])
    assert h1.shape == (params.segments, 2, 3)
    assert np.array_equal(h1, hips[k]) and np.array_equal(f1, feet[k])
    assert np.array_equal(h1, m.leg_geometry()[0])
    # the states as 0/1 integers, the same
    h2, f2 = mp.leg_geometry(params, rec.positions[k], rec.headings[k], rec.leg_angles[k], stance[k].astype(np.int8))
    assert np.array_equal(h2, h1) and np.array_equal(f2, f1)


def test_the_world_argument_puts_the_feet_on_its_terrain():
    """On a height field, with world= the swinging feet are the live ones bit for bit and the
    planted ones stand on the terrain; without it (the plane z = 0) they are not."""
    world = mp.World()
    x = np.arange(60) * 0.02 - 0.6
    world.set_height_field(0.01 * np.sin(x[None, :] * 12) * np.cos(x[:, None] * 9), 0.02, (-0.6, -0.6))
    params = mp.MillipedeParams(segments=12)
    _, rec, live_hips, live_feet = _walk(world, params, chunks=20)
    stance = np.asarray(rec.leg_stance)
    args = (params, rec.positions, rec.headings, rec.leg_angles, stance)
    hips, feet = mp.leg_geometry(*args, world=world)
    assert np.array_equal(hips, live_hips)
    assert np.array_equal(feet[~stance], live_feet[~stance])
    ground = np.array([world.ground_height_at(fx, fy) for fx, fy in feet[stance][:, :2]])
    assert np.array_equal(feet[stance][:, 2], ground)
    _, flat = mp.leg_geometry(*args)
    assert not np.array_equal(flat[~stance], live_feet[~stance])
    assert np.array_equal(flat[stance][:, 2], np.zeros(int(stance.sum())))


def test_headings_from_positions_are_the_librarys():
    """A legless body's sections follow their front links: the library's headings after a
    step, and after set_positions, are headings_from_positions' bit for bit (with previous=,
    the head and a vertical link keep theirs; without, they come from behind or in front)."""
    world = mp.World()
    m = world.add_millipede(
        mp.MillipedeParams(segments=10, legs=False), position=(0.0, 0.0, 0.02), heading=0.3, brain=False
    )
    rec = world.add_recorder(0, every=20)
    world.step(200)
    pos, live = np.array(m.positions), np.array(m.headings)
    assert np.array_equal(mp.headings_from_positions(pos, previous=live), live)
    alone = mp.headings_from_positions(pos)
    assert np.array_equal(alone[1:], live[1:]) and alone[0] == live[1]

    bent = np.array(m.positions)
    bent[:, 1] += 0.02 * np.sin(np.arange(10))
    bent[4, :2] = bent[3, :2]  # section 4's front link is vertical
    bent[4, 2] -= 0.005
    before = np.array(m.headings)
    m.set_positions(bent)
    expected = mp.headings_from_positions(bent, previous=before)
    assert np.array_equal(np.asarray(m.headings), expected)
    assert expected[4] == before[4] and expected[0] == before[0]
    alone = mp.headings_from_positions(bent)
    assert alone[4] == alone[3] and alone[0] == alone[1]
    assert math.isclose(alone[2], math.atan2(bent[1, 1] - bent[2, 1], bent[1, 0] - bent[2, 0]), abs_tol=1e-15)

    batch = mp.headings_from_positions(rec.positions, previous=rec.headings)
    assert batch.shape == (rec.samples, 10)
    for k in range(rec.samples):
        assert np.array_equal(batch[k], mp.headings_from_positions(rec.positions[k], previous=rec.headings[k]))
    assert mp.headings_from_positions(np.zeros((1, 3))).tolist() == [0.0]


def test_playback_rebuilds_the_legs_with_the_library():
    """The viewer's Playback takes its legs and (when none are recorded) headings from the
    library, not from a copy of the model of its own."""
    assert not hasattr(viewer, "_legs_from_angles") and not hasattr(viewer, "_headings_from_positions")
    world = mp.World()
    params = mp.MillipedeParams(segments=8)
    _, rec, _, _ = _walk(world, params, chunks=5)
    pb = viewer.Playback(rec, world=world)
    stance = np.asarray(rec.leg_stance)
    hips, feet = mp.leg_geometry(params, rec.positions, rec.headings, rec.leg_angles, stance, world=world)
    for k in range(len(pb)):
        c = pb.frame(k).creatures[0]
        assert np.array_equal(c.hips, hips[k]) and np.array_equal(c.feet, feet[k])
    no_headings = {"times": rec.times, "positions": rec.positions, "leg_angles": rec.leg_angles, "leg_stance": stance}
    c = viewer.Playback(no_headings, params=params).frame(2).creatures[0]
    heads = mp.headings_from_positions(rec.positions[2])
    expected = mp.leg_geometry(params, rec.positions[2], heads, rec.leg_angles[2], stance[2])
    assert np.array_equal(c.hips, expected[0]) and np.array_equal(c.feet, expected[1])


def test_bad_input_is_refused_naming_the_argument():
    p = mp.MillipedeParams(segments=6)
    pos = np.zeros((6, 3))
    pos[:, 0] = -0.01 * np.arange(6)
    psi, ang, st = np.zeros(6), np.zeros((6, 2)), np.ones((6, 2), dtype=bool)
    ok = mp.leg_geometry(p, pos, psi, ang, st)
    assert ok[0].shape == (6, 2, 3) and np.isfinite(ok[1]).all()
    cases = [
        (
            ValueError,
            r"positions must have shape \(N, 3\) or \(T, N, 3\) \[m\] \(got shape \(6, 2\)\)",
            (p, pos[:, :2], psi, ang, st),
            {},
        ),
        (
            ValueError,
            r"positions must hold params.segments = 6 nodes \(got shape \(5, 3\)\)",
            (p, pos[:5], psi[:5], ang[:5], st[:5]),
            {},
        ),
        (
            ValueError,
            r"headings must have shape \(6,\) to match positions \(6, 3\) \(got shape \(5,\)\)",
            (p, pos, psi[:5], ang, st),
            {},
        ),
        (
            ValueError,
            r"angles must have shape \(2, 6, 2\) to match positions \(2, 6, 3\) \(got shape \(6, 2\)\)",
            (p, np.stack([pos, pos]), np.stack([psi, psi]), ang, np.stack([st, st])),
            {},
        ),
        (ValueError, r"stance must have shape \(6, 2\)", (p, pos, psi, ang, st[:, :1]), {}),
        (
            ValueError,
            r"headings\[3\] must be finite \(got nan\)",
            (p, pos, np.where(np.arange(6) == 3, np.nan, psi), ang, st),
            {},
        ),
        (
            ValueError,
            r"positions\[2, 1\] must be finite \(got inf\)",
            (p, np.where((np.arange(6) == 2)[:, None] & (np.arange(3) == 1), np.inf, pos), psi, ang, st),
            {},
        ),
        (ValueError, r"stance must hold bools \(or only the integers 0 and 1\)", (p, pos, psi, ang, st * 2), {}),
        (TypeError, r"stance must be an array of bools, not of dtype float64", (p, pos, psi, ang, st * 1.0), {}),
        (TypeError, r"angles must be an array of real numbers", (p, pos, psi, ang.astype(bool), st), {}),
        (TypeError, r"params must be a MillipedeParams \(got NoneType None\)", (None, pos, psi, ang, st), {}),
        (TypeError, r"world must be a World or None \(got str 'flat'\)", (p, pos, psi, ang, st), {"world": "flat"}),
        (ValueError, r"params.legs must be True", (mp.MillipedeParams(segments=6, legs=False), pos, psi, ang, st), {}),
    ]
    for error, message, args, kwargs in cases:
        with pytest.raises(error, match=message):
            mp.leg_geometry(*args, **kwargs)
    with pytest.raises(ValueError, match=r"positions must hold at least one node \(got shape \(0, 3\)\)"):
        mp.headings_from_positions(np.zeros((0, 3)))
    with pytest.raises(ValueError, match=r"previous must have shape \(6,\) to match positions \(6, 3\)"):
        mp.headings_from_positions(pos, previous=psi[:4])
    with pytest.raises(ValueError, match=r"previous\[1\] must be finite \(got nan\)"):
        mp.headings_from_positions(pos, previous=np.where(np.arange(6) == 1, np.nan, psi))
    with pytest.raises(TypeError, match=r"positions must be an array of real numbers"):
        mp.headings_from_positions("head")
    # an empty batch is fine
    h, f = mp.leg_geometry(
        p, np.zeros((0, 6, 3)), np.zeros((0, 6)), np.zeros((0, 6, 2)), np.zeros((0, 6, 2), dtype=bool)
    )
    assert h.shape == f.shape == (0, 6, 2, 3)


def test_the_stub_documents_them_as_the_module_does():
    import ast

    stub = Path(_core.__file__).with_name("_core.pyi")
    functions = {n.name: n for n in ast.parse(stub.read_text()).body if isinstance(n, ast.FunctionDef)}
    for f in (mp.leg_geometry, mp.headings_from_positions):
        node = functions[f.__name__]
        doc = inspect.cleandoc(f.__doc__).partition("\n")[2].strip()
        assert ast.get_docstring(node) == doc
        signature = f.__doc__.partition("\n")[0]  # pybind11's: name(arg: type[ = default], ...) -> type
        inside = signature[len(f.__name__) + 1 : signature.rindex(") ->")]
        runtime = [(a.split(":")[0], a.partition(" = ")[2] or None) for a in inside.split(", ")]
        defaults = [None] * (len(node.args.args) - len(node.args.defaults)) + [
            ast.unparse(d) for d in node.args.defaults
        ]
        assert runtime == [(a.arg, d) for a, d in zip(node.args.args, defaults)]
    assert "leg_geometry" in mp.__all__ and "headings_from_positions" in mp.__all__


def test_playback_refuses_params_of_another_length():
    world = mp.World()
    _, rec, _, _ = _walk(world, mp.MillipedeParams(segments=8), chunks=2)
    with pytest.raises(ValueError, match=r"params: millipede 0's MillipedeParams has segments = 9, its recording 8"):
        viewer.Playback(rec, params=mp.MillipedeParams(segments=9))
