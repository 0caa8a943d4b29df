"""Several millipedes in one world: each senses the others as obstacles, and bodies push
each other apart instead of passing through."""

import numpy as np
import pytest

import millipede as mp


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_two_millipedes_walking_head_on_avoid_each_other(seed):
    w = mp.World(mp.WorldParams(seed=seed))
    a = w.add_millipede(random_legs=True, position=(0.0, 0.0))
    b = w.add_millipede(random_legs=True, position=(0.35, 0.005), heading=np.pi)
    radius = mp.MillipedeParams().body_width / 2
    closest, modes = np.inf, set()
    for _ in range(200):
        w.step(100)
        d = np.linalg.norm(a.positions[:, None, :] - b.positions[None, :, :], axis=2).min()
        closest = min(closest, d)
        modes |= {a.brain_mode, b.brain_mode}
    assert "avoid_obstacle" in modes  # their antennas felt each other
    assert closest > 2 * radius - 1e-3  # and their bodies never passed through each other


def test_bodies_pushed_together_are_held_apart_by_contact_forces():
    w = mp.World(mp.WorldParams(gravity=0.0, ground=False))
    p = mp.MillipedeParams(legs=False, segments=3)
    a = w.add_millipede(p, position=(0.0, 0.0, 0.1), heading=np.pi / 2)
    b = w.add_millipede(p, position=(0.012, 0.0, 0.1), heading=np.pi / 2)
    a.set_velocities(np.tile([0.5, 0.0, 0.0], (3, 1)))  # a runs into b sideways
    gaps = []
    for _ in range(100):
        w.step(1)
        gaps.append(np.linalg.norm(a.positions[:, None, :] - b.positions[None, :, :], axis=2).min())
    assert min(gaps) > p.body_width - 2e-3  # node spheres (diameter body_width) barely overlap
    assert b.velocities[:, 0].mean() > 0.05  # the push was passed on to b
