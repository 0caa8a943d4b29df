"""Obstacles from Python: shapes validated on construction, bodies kept out by contact forces."""

import math

import numpy as np
import pytest

import millipede as mp


@pytest.mark.parametrize(
    "make, field, value",
    [
        (lambda: mp.Box(center=(0, 0, 0), half_extents=(0.1, -0.1, 0.1)), "Box.half_extents[1]", "-0.1"),
        (lambda: mp.Box(center=(0, math.nan, 0), half_extents=(1, 1, 1)), "Box.center[1]", "nan"),
        (lambda: mp.Sphere(center=(0, 0, 0), radius=-0.5), "Sphere.radius", "-0.5"),
        (lambda: mp.Cylinder(center=(0, 0, 0), radius=0.1, height=0.0), "Cylinder.height", "0"),
        (lambda: mp.Sphere(center=(0, 0), radius=1.0), "Sphere.center", "3 values"),
    ],
)
def test_bad_shapes_raise_value_error(make, field, value):
    with pytest.raises(ValueError) as e:
        make()
    assert field in str(e.value) and value in str(e.value)


def test_signed_distance():
    d, n = mp.signed_distance(mp.Sphere(center=(0, 0, 0), radius=0.1), (0.3, 0.0, 0.0))
    assert d == pytest.approx(0.2) and n == pytest.approx([1, 0, 0])
    d, n = mp.signed_distance(mp.Box(center=(0, 0, 0), half_extents=(0.1, 0.2, 0.3), yaw=math.pi / 2), (0.0, 0.15, 0.0))
    assert d == pytest.approx(0.05) and n == pytest.approx([0, 1, 0], abs=1e-12)


def test_signed_distances_are_signed_distance_row_by_row():
    rng = np.random.default_rng(5)
    points = rng.uniform(-0.2, 0.2, (400, 3))
    shapes = [
        mp.Box(center=(0.0, 0.01, 0.02), half_extents=(0.05, 0.03, 0.02), yaw=0.3),
        mp.Sphere(center=(0.01, 0.0, 0.0), radius=0.05),
        mp.Cylinder(center=(0.0, 0.0, 0.02), radius=0.04, height=0.05),
        mp.Mesh(
            vertices=[[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]],
            triangles=[[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        ),
    ]
    for shape in shapes:
        d, n = mp.signed_distances(shape, points)
        assert d.shape == (400,) and n.shape == (400, 3)
        for k in (0, 17, 399):
            dk, nk = mp.signed_distance(shape, points[k])
            assert d[k] == dk and np.array_equal(n[k], nk)
        assert (d > 0).any() and ((d < 0).any() or isinstance(shape, mp.Mesh))  # a mesh's is unsigned
    d, n = mp.signed_distances(shapes[1], np.zeros((0, 3)))
    assert d.shape == (0,) and n.shape == (0, 3)
    with pytest.raises(ValueError, match=r"points\[1\]\[2\] must be finite"):
        mp.signed_distances(shapes[0], [[0, 0, 0], [0, 0, math.inf]])
    with pytest.raises(ValueError, match=r"points must have shape \(n, 3\)"):
        mp.signed_distances(shapes[0], [0.0, 0.0, 0.0])
    with pytest.raises(TypeError, match="shape must be"):
        mp.signed_distances("box", points)


def test_a_walking_millipede_does_not_enter_a_wall():
    w = mp.World()
    # no brain: it walks straight on into the wall and goes on pushing against it (with
    # one, whether its antennas turn it away before its legs touch depends on the start)
    m = w.add_millipede(random_legs=True, brain=False)
    wall = mp.Box(center=(0.12, 0.0, 0.05), half_extents=(0.01, 0.3, 0.05))
    assert w.add_obstacle(wall) == 0
    radius = mp.MillipedeParams().body_width / 2
    deepest, leg_worst = 0.0, np.inf
    s = np.linspace(0.0, 1.0, 12)
    for _ in range(60):
        w.step(100)
        d = [mp.signed_distance(wall, p)[0] for p in m.positions]
        deepest = max(deepest, radius - min(d))
        hips, feet = m.leg_geometry()
        points = hips[..., None, :] + s[:, None] * (feet - hips)[..., None, :]  # along every leg
        leg_worst = min(leg_worst, min(mp.signed_distance(wall, p)[0] for p in points.reshape(-1, 3)))
    assert leg_worst < 2e-3  # it reached the wall: its legs came within 2 mm of it
    assert leg_worst > 0.0  # and no leg ever went into it: rigid legs push the body back
    assert deepest < 1.5e-3  # nor did a node's sphere sink into it by more than this
    assert np.all(m.positions[:, 0] < 0.11)


def _round_the_wall(seed, dt):
    """One run of scenes.wall for at most 120 s, sampled every 0.1 s."""
    from millipede import scenes

    w = scenes.wall(seed, dt)  # a 16 cm wall across its path, the food 20 cm behind it
    m, wall = w.millipedes[0], w.obstacles[0]
    s = np.linspace(0.0, 1.0, 9)
    r = dict(touched=False, backed=False, modes=set(), round_it=False, node_worst=np.inf, leg_worst=np.inf)
    for _ in range(1200):
        w.step(round(0.1 / dt))
        r["touched"] |= bool(m.antenna_touch.any())
        r["backed"] |= m.walking_backward
        r["modes"].add(m.brain_mode)
        d = np.array([mp.signed_distance(wall, p)[0] for p in m.positions])
        r["node_worst"] = min(r["node_worst"], d.min())  # smallest distance of a node centre to the wall
        hips, feet = m.leg_geometry()
        points = hips[..., None, :] + s[:, None] * (feet - hips)[..., None, :]
        r["leg_worst"] = min(r["leg_worst"], min(mp.signed_distance(wall, p)[0] for p in points.reshape(-1, 3)))
        r["round_it"] |= abs(m.positions[0, 1]) > 0.08  # the head past an end of the wall
        if w.events:
            break
    r["ate"] = bool(w.events) and w.events[0].kind == "ate" and m.positions[0, 0] > 0.11  # behind the wall
    return r


@pytest.mark.parametrize("dt, at_least", [(1e-3, 7), (2e-3, 7)])
def test_it_gets_round_a_wall_to_its_food_and_never_enters_it(dt, at_least):
    # ten seeds: the study (benchmarks/forage_study.py --wall-seeds 16) finds 13 of 16 at
    # 1 ms (docs/benchmarks.md). Which seeds fail moves with every change of the last bits
    # (seeds 0-9 at 2 ms: 7 of 10 before 2026-12-14, 9 of 10 after, 7 of 10 with the
    # speculative contacts checked), so the bar is set by the rate over many seeds: at 2 ms
    # with the default 4 cm antennas 43 of 48 (seeds 0-47) before the speculative contacts
    # were checked and 42 of 48 after (`--wall-seeds 48 --wall-dt 0.002`), p ~ 0.89, at
    # which 10 seeds fall below 7 with probability 0.02 after a change that moves the last
    # bits (1 ms: 13 of 16, below 7 with probability 0.10).
    runs = [_round_the_wall(seed, dt) for seed in range(10)]
    radius = mp.MillipedeParams().body_width / 2
    for r in runs:
        assert r["touched"] and "avoid_obstacle" in r["modes"] and r["backed"]
        # measured: no leg axis nearer the wall than 0.40 mm, no node centre nearer than
        # 8.7 mm (twice its sphere's radius, 4 mm: the antennas keep the body off it)
        assert r["leg_worst"] > 0.0  # no leg axis ever inside the wall
        assert r["node_worst"] > radius  # no node's sphere ever touches it
    eaten = [r["ate"] and r["round_it"] for r in runs]
    assert sum(eaten) >= at_least, f"it got round the wall to its food in {sum(eaten)} of 10 seeds"


@pytest.mark.parametrize("offset", [0.002, 0.005, 0.01])
def test_legs_never_enter_spheres_sunk_in_the_ground_beside_the_path(offset):
    # spheres whose centres are above the ground overhang their footprint: a foot planted at
    # the footprint's edge would rise into the overhang as it lifts, and a slipping foot
    # could slide in. The row of spheres reaches offset [m] into the right feet's reach.
    # (Before the lift and the slide kept out of obstacles, 4 of these 9 runs went 0.01-0.53
    # mm in.)
    r, zc = 0.0287, 0.0144
    footprint = (r * r - zc * zc) ** 0.5
    s = np.linspace(0.0, 1.0, 9)
    for seed in range(3):
        w = mp.World(mp.WorldParams(seed=seed))
        m = w.add_millipede(mp.MillipedeParams(), random_legs=True, brain=False)
        # (from 6 cm ahead of the head: none overlaps a leg of the random start, which
        # would put that leg inside from the first step and fling the body aside)
        spheres = [
            mp.Sphere(center=(x, -(0.031 + footprint - offset), zc), radius=r) for x in np.arange(0.06, 0.6, 0.06)
        ]
        for sphere in spheres:
            w.add_obstacle(sphere)
        closest = np.inf
        for _ in range(2000):
            w.step(5)
            hips, feet = m.leg_geometry()
            points = (hips[..., None, :] + s[:, None] * (feet - hips)[..., None, :]).reshape(-1, 3)
            for sphere in spheres:
                c = np.asarray(sphere.center)
                near = points[np.linalg.norm(points[:, :2] - c[:2], axis=1) < r + 1e-3]
                if len(near):
                    closest = min(closest, min(mp.signed_distance(sphere, p)[0] for p in near))
        assert closest < 1e-3  # the legs came within 1 mm of the spheres
        assert closest > 0.0, f"seed {seed}: a leg axis {-1000 * closest:.3f} mm inside a sphere"
        assert m.positions[0, 0] > 0.1  # and it walked on past them


def _head_step(dt, gap=None, speed=1.0):
    """A legless body settled on the ground, its head node given `speed` [m/s] along the
    body toward a wall `gap` [m] in front of its sphere (None: no wall; gap < 0: the sphere
    that far into it; speed < 0: away from it), stepped once: (head's travel along the body
    [m], its speed along the body [m/s], the positions after the step)."""
    w = mp.World(mp.WorldParams(dt=dt, implicit_bending=True))
    m = w.add_millipede(mp.MillipedeParams(legs=False), brain=False)
    w.step(int(round(0.4 / dt)))
    x = m.positions.copy()
    ahead = (x[0] - x[1]) / np.linalg.norm(x[0] - x[1])
    ahead[2] = 0.0
    ahead /= np.linalg.norm(ahead)
    if gap is not None:
        r = m.params.body_width / 2
        centre = x[0] + (r + gap + 0.01) * ahead
        w.add_obstacle(
            mp.Box(
                center=(centre[0], centre[1], 0.05), half_extents=(0.01, 0.1, 0.05), yaw=math.atan2(ahead[1], ahead[0])
            )
        )
    v = np.zeros_like(x)
    v[0] = speed * ahead
    m.set_velocities(v)
    w.step(1)
    return float((m.positions[0] - x[0]) @ ahead), float(m.velocities[0] @ ahead), m.positions.copy()


def _held_step(dt, depth=None, speed=1.0):
    """_head_step with the head's sphere `depth` [m] into the wall (None: no wall), moving
    away from it at `speed` [m/s]: (travel away [m], speed away [m/s], the positions)."""
    travel, v, x = _head_step(dt, None if depth is None else -depth, -speed)
    return -travel, -v, x


def test_a_contact_whose_node_does_not_leave_acts_though_the_prediction_withheld_it():
    # The mirror of the test below: a head in a wall, moving out of it at 1 m/s, is
    # predicted (free flight: dt x 1 m/s) to leave it in the step, so the prediction
    # withholds its contact; held back by its links it travels less and ends the step still
    # in. The contact must then act: before withheld contacts were checked after the solve,
    # the head left exactly as without the wall, its sphere in it (at 12 ms in a cluttered
    # field, legs 12 mm into obstacles, step after step).
    dt = 0.012
    p = mp.WorldParams()
    free, _, alone = _held_step(dt)
    assert 0.0 < free < 0.9 * dt
    for depth in np.linspace(free, 0.0039, 4)[1:]:  # in at the end without the contact
        travel, speed, x = _held_step(dt, depth)
        assert travel > free + 1e-5, depth  # pushed out further than without the wall
        end = depth - travel
        assert 0.0 < end < depth - free  # less deep than without the contact
        assert p.ground_stiffness * end - p.ground_damping * speed >= 0.0  # and it pushes there
    # one whose node ends in but leaving so fast that its force would pull stays out (2 ms)
    free, _, alone = _held_step(0.002)
    depth = free + 0.2 * (0.002 - free)
    travel, speed, x = _held_step(0.002, depth)
    assert depth - travel > 0.0 and p.ground_stiffness * (depth - travel) - p.ground_damping * speed < 0.0
    assert np.abs(x - alone).max() == 0.0


@pytest.mark.parametrize("dt", [0.002, 0.012])
def test_a_contact_its_node_does_not_reach_leaves_the_step_as_without_the_obstacle(dt):
    # The contact is predictive: it acts in a step at whose end its node would be in it, the
    # prediction the node's velocity and loads as in free flight (1 m/s: dt x 1 m/s). Held
    # by its links and the ground, the node travels less than that; a wall in between (the
    # prediction reaching it, the node not) must change nothing. Before the speculative
    # contacts were checked after the solve, the penalty, linearised, drew the node on to
    # the wall: 3 and 6.8 mm further at 12 ms (gaps 6 and 10 mm), the head's speed 0.47 and
    # 0.78 m/s against 0.22.
    free, _, alone = _head_step(dt)
    assert 0.0 < free < 0.9 * dt  # the links and the ground hold it back
    for gap in (free + 0.25 * (dt - free), free + 0.75 * (dt - free)):
        travel, _, x = _head_step(dt, gap)
        assert np.abs(x - alone).max() < 1e-12, gap
    # a wall the node does reach stops it at its face
    travel, _, x = _head_step(dt, 0.5 * free)
    assert travel < 0.5 * free + 1e-3 and np.abs(x - alone).max() > 0.2 * free


@pytest.mark.parametrize("fraction", [0.8, 0.85, 0.9, 0.95])
def test_an_obstacle_near_the_antennas_tip_is_touched_at_its_distance(fraction):
    # a sphere on the left antenna's axis whose surface the antenna (a capsule of antenna_radius)
    # meets at `fraction` of its length: touched, at that distance along it; the right one not
    p = mp.MillipedeParams()
    w = mp.World(mp.WorldParams(seed=0))
    L, r, a = p.antenna_length, p.antenna_radius, p.antenna_angle
    head_z = p.standing_height
    rs = 0.004
    d = fraction * L + r + rs  # the centre's distance from the head, along the axis
    w.add_obstacle(mp.Sphere(center=(d * np.cos(a), d * np.sin(a), head_z), radius=rs))
    m = w.add_millipede(p, position=(0.0, 0.0), heading=0.0)
    assert np.allclose(np.array(m.positions)[0], (0.0, 0.0, head_z))  # the axis through the centre
    w.step(1)  # (a control tick: perception on the state at the start of the step, as placed)
    touch, dist = m.perception.touch, m.perception.touch_distance
    assert touch == (True, False)
    # (the march along the axis stops within 1e-7 m of the contact)
    assert dist[0] == pytest.approx(fraction * L, abs=1e-6)
    assert dist[1] == L
