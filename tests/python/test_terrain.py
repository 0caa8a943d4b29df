"""A height-field terrain: it walks across gentle hills with no node or foot below the surface."""

import math

import numpy as np
import pytest

import millipede as mp


def hills(w):
    x = np.arange(41) * 0.02 - 0.3
    y = np.arange(21) * 0.02 - 0.2
    X, Y = np.meshgrid(x, y)
    w.set_height_field(0.01 * np.sin(2 * np.pi * X / 0.3) * np.cos(2 * np.pi * Y / 0.4), 0.02, origin=(x[0], y[0]))


def test_it_walks_across_hills_without_sinking_into_them():
    w = mp.World(mp.WorldParams(seed=1))
    hills(w)
    # at a grid point the terrain is the given height
    assert w.ground_height_at(-0.22, 0.0) == pytest.approx(0.01 * math.sin(2 * math.pi * -0.22 / 0.3), abs=1e-12)
    m = w.add_millipede(random_legs=True, brain=False)
    r = mp.MillipedeParams().body_width / 2
    worst_node = worst_foot = np.inf
    for _ in range(200):
        w.step(100)
        p = m.positions
        worst_node = min(worst_node, min(z - r - w.ground_height_at(x, y) for x, y, z in p))
        _, feet = m.leg_geometry()
        worst_foot = min(worst_foot, min(f[2] - w.ground_height_at(f[0], f[1]) for f in feet.reshape(-1, 3)))
    assert m.positions[0, 0] > 0.3  # it crossed the hills
    assert worst_node > -2e-4  # a node's sphere sinks at most its contact's penalty depth
    assert worst_foot > -1e-9  # a foot is never below the surface


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda w: w.set_height_field(np.zeros((1, 5)), 0.1), "height_field.ny"),
        (lambda w: w.set_height_field(np.zeros((3, 3)), -0.1), "height_field.spacing"),
        (lambda w: w.set_height_field(np.array([[0.0, math.nan], [0.0, 0.0]]), 0.1), "height_field.heights[0, 1]"),
        (lambda w: w.set_height_field(np.zeros(4), 0.1), "height_field.heights"),
    ],
)
def test_bad_height_fields_raise_value_error(call, field):
    with pytest.raises(ValueError, match=field.replace("[", r"\[").replace("]", r"\]")):
        call(mp.World())


def test_food_outside_the_height_field_and_late_terrain_are_refused():
    w = mp.World()
    w.set_height_field(np.zeros((3, 3)), 0.1)  # covers [0, 0.2] x [0, 0.2]
    w.add_food((0.1, 0.1))
    with pytest.raises(ValueError, match="height field"):
        w.add_food((0.5, 0.1))
    w.add_millipede()
    with pytest.raises(ValueError, match="before any millipede"):
        w.set_height_field(np.zeros((3, 3)), 0.1)
