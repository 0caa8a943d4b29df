"""Triangle-mesh obstacles from Python: validated arrays, exact distances, bodies and legs kept
out, antennas that feel them, the picture and the state blob."""

import math

import numpy as np
import pytest

import millipede as mp
from millipede import meshes

TRI = np.array([[0, 1, 2]])
V3 = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]])


@pytest.mark.parametrize(
    "vertices, triangles, field, value",
    [
        (V3[:, :2], TRI, "Mesh.vertices", "(3, 2)"),
        (V3, np.array([0, 1, 2]), "Mesh.triangles", "(3)"),
        (V3, TRI.astype(float), "Mesh.triangles", "integers"),
        (np.where(np.eye(3, dtype=bool), math.nan, V3), TRI, "Mesh.vertices[0][0]", "nan"),
        (V3, np.array([[0, 1, 3]]), "Mesh.triangles[0][2]", "3"),
        (V3, np.array([[0, -1, 2]]), "Mesh.triangles[0][1]", "-1"),
        (V3, np.array([[0, 2**40, 2]]), "Mesh.triangles[0][1]", str(2**40)),
        (V3, np.array([[0, 1, 1]]), "Mesh.triangles[0]", "non-zero area"),
        (V3, np.zeros((0, 3), dtype=int), "Mesh.triangles", "at least one"),
    ],
)
def test_bad_meshes_raise_value_error(vertices, triangles, field, value):
    with pytest.raises(ValueError) as e:
        mp.Mesh(vertices=vertices, triangles=triangles)
    assert field in str(e.value) and value in str(e.value)


def test_a_mesh_keeps_its_arrays_and_is_listed_among_the_obstacles():
    m = mp.Mesh(vertices=V3.tolist(), triangles=[[0, 1, 2]])
    assert repr(m) == "Mesh(3 vertices, 1 triangles)"
    w = mp.World()
    assert w.add_obstacle(mp.Sphere(center=(1, 0, 0), radius=0.1)) == 0
    assert w.add_obstacle(m) == 1
    listed = w.obstacles[1]
    assert isinstance(listed, mp.Mesh)
    assert np.array_equal(listed.vertices, V3) and np.array_equal(listed.triangles, TRI)


def test_outside_a_box_its_mesh_has_the_box_distance_and_normal():
    rng = np.random.default_rng(1)
    box = mp.Box(center=(0.1, -0.05, 0.02), half_extents=(0.05, 0.02, 0.03), yaw=0.7)
    mesh = meshes.box((0.1, -0.05, 0.02), (0.05, 0.02, 0.03), 0.7)
    outside = 0
    for p in rng.uniform(-0.2, 0.2, size=(500, 3)):
        db, nb = mp.signed_distance(box, p)
        dm, nm = mp.signed_distance(mesh, p)
        assert dm >= 0.0
        if db > 0:
            outside += 1
            assert dm == pytest.approx(db, abs=1e-15) and nm == pytest.approx(nb, abs=1e-9)
        else:
            assert dm == pytest.approx(-db, abs=1e-15)  # inside: the distance to the surface
    assert outside > 300


def test_a_walking_millipede_does_not_enter_a_mesh_wall():
    w = mp.World()
    m = w.add_millipede(random_legs=True, brain=False)  # walks straight on into it
    wall = mp.Box(center=(0.12, 0.0, 0.05), half_extents=(0.01, 0.3, 0.05))  # the region it must stay out of
    w.add_obstacle(meshes.box((0.12, 0.0, 0.05), (0.01, 0.3, 0.05)))
    radius = mp.MillipedeParams().body_width / 2
    deepest, leg_worst = 0.0, np.inf
    s = np.linspace(0.0, 1.0, 12)
    for _ in range(60):
        w.step(100)
        deepest = max(deepest, radius - min(mp.signed_distance(wall, p)[0] for p in m.positions))
        hips, feet = m.leg_geometry()
        points = hips[..., None, :] + s[:, None] * (feet - hips)[..., None, :]
        leg_worst = min(leg_worst, min(mp.signed_distance(wall, p)[0] for p in points.reshape(-1, 3)))
    assert m.obstacle_hits > 0
    assert leg_worst < 2e-3  # its legs reached the wall
    assert leg_worst > 0.0  # and never went in
    assert deepest < 1.5e-3
    assert np.all(m.positions[:, 0] < 0.11)


def test_antennas_feel_a_mesh_as_they_feel_the_box():
    def touch(shape):
        w = mp.World()
        m = w.add_millipede(brain=True)
        w.add_obstacle(shape)
        w.step(1)
        return m.antenna_touch, m.perception.touch_distance

    center, half = (0.015, 0.0, 0.02), (0.003, 0.1, 0.02)
    box = touch(mp.Box(center=center, half_extents=half))
    mesh = touch(meshes.box(center, half))
    assert all(box[0]) and all(mesh[0])  # the wall is within both antennas' reach
    assert mesh[1] == pytest.approx(box[1], abs=1e-6)


def test_a_world_with_a_mesh_is_deterministic_and_draws(tmp_path):
    from millipede import plots

    def run():
        w = mp.World(mp.WorldParams(seed=4))
        w.add_millipede(random_legs=True)
        w.add_obstacle(meshes.box((0.1, 0.02, 0.02), (0.02, 0.04, 0.02), 0.4))
        w.add_food((0.3, 0.0))
        return w, mp.record(w, 4.0, every=20)

    (a, ta), (b, _) = run(), run()
    assert a.get_state() == b.get_state()
    c = mp.World(mp.WorldParams(seed=4))
    c.add_millipede(random_legs=True)
    c.add_obstacle(meshes.box((0.1, 0.02, 0.02), (0.02, 0.04, 0.02), 0.4))
    c.add_food((0.3, 0.0))
    c.set_state(a.get_state())
    a.step(500)
    c.step(500)
    assert a.get_state() == c.get_state()
    path = plots.top_view(ta, str(tmp_path / "mesh.png"))
    assert (tmp_path / "mesh.png").stat().st_size > 10_000 and path.endswith("mesh.png")


def test_meshes_box_is_the_box_and_winding_number_says_inside():
    from millipede import meshes

    rng = np.random.default_rng(2)
    box = mp.Box(center=(0.1, -0.05, 0.02), half_extents=(0.05, 0.02, 0.03), yaw=0.7)
    mesh = meshes.box((0.1, -0.05, 0.02), (0.05, 0.02, 0.03), 0.7)
    points = np.array((0.1, -0.05, 0.02)) + rng.uniform(-0.07, 0.07, size=(400, 3))
    sd = np.array([mp.signed_distance(box, p)[0] for p in points])
    w = meshes.winding_number(mesh, points)
    assert np.allclose(np.abs(w), (sd < 0).astype(float), atol=1e-9)
    assert np.array_equal(meshes.inside(mesh, points), sd < 0)
    assert (sd < 0).sum() > 20 and (sd > 0).sum() > 200


def test_icosphere_and_rock_are_closed_surfaces_of_their_size():
    from millipede import meshes

    s = meshes.icosphere((0.0, 0.0, 0.1), 0.05)
    assert s.triangles.shape == (320, 3)
    assert np.allclose(np.linalg.norm(s.vertices - (0, 0, 0.1), axis=1), 0.05)
    d, _ = mp.signed_distance(s, (0.0, 0.0, 0.1))
    assert 0.05 * 0.98 < d <= 0.05  # its faces lie just inside the sphere
    rng = np.random.default_rng(3)
    r = meshes.rock((0.2, 0.1, 0.01), 0.03, rng)
    assert r.triangles.shape == (80, 3)
    radial = np.linalg.norm((r.vertices - (0.2, 0.1, 0.01))[:, :2], axis=1)
    assert radial.max() <= 0.03 * 1.3 + 1e-12 and radial.max() > 0.03
    assert meshes.winding_number(r, [(0.2, 0.1, 0.01)])[0] == pytest.approx(1.0, abs=1e-9)  # closed, outward
    assert not meshes.inside(r, [(0.3, 0.1, 0.01)])[0]
    with pytest.raises(ValueError, match="rock size"):
        meshes.rock((0, 0, 0), -1.0, rng)


def test_load_obj_reads_polygons_and_names_a_bad_index(tmp_path):
    from millipede import meshes

    obj = tmp_path / "cube.obj"
    corners = [(x, y, z) for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)]
    faces = ["1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6"]  # quads, 1-based
    obj.write_text(
        "# a cube\n"
        + "".join(f"v {x} {y} {z}\n" for x, y, z in corners)
        + "vn 0 0 1\n"
        + "".join(f"f {' '.join(i + '/1/1' for i in f.split())}\n" for f in faces)
    )
    m = meshes.load_obj(obj, scale=0.02, offset=(0.1, 0.0, 0.02))
    assert m.triangles.shape == (12, 3)
    box = mp.Box(center=(0.1, 0.0, 0.02), half_extents=(0.02, 0.02, 0.02))
    for p in [(0.2, 0.0, 0.02), (0.1, 0.05, 0.05), (0.0, -0.1, 0.0)]:
        assert mp.signed_distance(m, p)[0] == pytest.approx(mp.signed_distance(box, p)[0], abs=1e-15)
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
    with pytest.raises(ValueError, match="line 4"):
        meshes.load_obj(obj)


def test_forage_scene_with_rocks_is_a_field_of_meshes():
    from millipede import scenes

    w = scenes.forage(seed=5, rocks=True)
    assert len(w.obstacles) == 30
    assert all(isinstance(o, mp.Mesh) and o.triangles.shape == (80, 3) for o in w.obstacles)
    # the field as scenes.forage says: rock centres in the 1.2 m square and >= 0.25 m from
    # the start, so no vertex nearer than 0.25 - 1.56 x 0.048 m (the largest rock's reach;
    # measured 0.227 m) nor farther out than 0.6 + 0.075 m; each a third sunk in the ground
    v = np.concatenate([o.vertices for o in w.obstacles])
    assert np.hypot(v[:, 0], v[:, 1]).min() > 0.25 - 1.56 * 0.048
    assert np.abs(v[:, :2]).max() < 0.6 + 0.075
    assert all(o.vertices[:, 2].min() < 0.0 < o.vertices[:, 2].max() for o in w.obstacles)
    m = w.millipedes[0]
    x0 = m.positions.copy()
    w.step(200)  # 0.4 s: it stands on its legs and sets off (measured: nodes at 9.20-9.53 mm, the head 9.3 mm on)
    z = m.positions[:, 2]
    p = m.params
    assert z.min() > p.standing_height - 2e-3 and z.max() < p.standing_height + 1e-3
    assert 0.004 < np.hypot(*(m.positions[0, :2] - x0[0, :2])) < 0.02


def _worst_rock_depths(w, steps, every=10):
    """Steps w, every ``every`` steps measuring how far a leg axis goes into a rock's solid
    and how deep a node's sphere goes (largest values over the run, <= 0: clear) [m]."""
    m = w.millipedes[0]
    r = m.params.body_width / 2
    s = np.linspace(0.0, 1.0, 7)
    node, leg = -np.inf, -np.inf
    for _ in range(steps // every):
        w.step(every)
        hips, feet = m.leg_geometry()
        legs = (hips[..., None, :] + s[:, None] * (feet - hips)[..., None, :]).reshape(-1, 3)
        for rock in w.obstacles:
            lo, hi = rock.vertices.min(axis=0) - 0.01, rock.vertices.max(axis=0) + 0.01
            for pts, is_leg in ((m.positions, False), (legs, True)):
                near = pts[np.all((pts >= lo) & (pts <= hi), axis=1)]
                if not len(near):
                    continue
                d = np.array([mp.signed_distance(rock, p)[0] for p in near])
                d = np.where(meshes.inside(rock, near), -d, d)  # distance to the rock's solid
                if is_leg:
                    leg = max(leg, float(np.max(-d)))
                else:
                    node = max(node, float(np.max(r - d)))
    return leg, node


def test_a_walker_pushed_into_a_row_of_rocks_never_enters_one():
    """No brain: it walks straight on into five rocks across its path, 12 cm ahead, and
    keeps pushing (it meets them by geometry, not by the chances of a path: measured 5
    contact onsets in 10 s)."""
    w = mp.World(mp.WorldParams(seed=1))
    rng = np.random.default_rng(3)
    for y in np.arange(-0.06, 0.061, 0.03):
        w.add_obstacle(meshes.rock((0.12, y, 0.006), 0.02, rng))
    m = w.add_millipede(random_legs=True, brain=False)
    leg, node = _worst_rock_depths(w, 5000)
    assert m.obstacle_hits >= 1  # it met them
    assert m.positions[0, 0] > 0.07  # it got there, and no further than the rocks let it
    assert leg < 0.0  # no leg axis inside one
    assert node < 1.5e-3  # nor a node's sphere in deeper than its penalty depth


@pytest.mark.parametrize("seed", [1, 5])
def test_a_forager_among_rock_meshes_never_enters_one(seed):
    """30 s among rocks (seeds where it meets them today: 17 and 24 contact onsets; whether
    it does depends on the last bits of a chaotic path, so it is not asserted here: the row
    above meets them for sure): no leg axis ever inside a rock's solid, no node's sphere
    deeper than its penalty depth."""
    from millipede import scenes

    w = scenes.forage(seed=seed, rocks=True)
    leg, node = _worst_rock_depths(w, 15000)
    assert leg < 0.0  # no leg axis inside one
    assert node < 1.5e-3  # nor a node's sphere in deeper than its penalty depth


def test_shapes_pickle_for_worker_processes():
    """Shapes travel to worker processes (multiprocessing, Dask, Ray) and come back equal."""
    import pickle

    rng = np.random.default_rng(9)
    shapes = [
        mp.Box(center=(0.1, 0.2, 0.03), half_extents=(0.01, 0.02, 0.03), yaw=0.4),
        mp.Sphere(center=(0.0, -0.1, 0.01), radius=0.02),
        mp.Cylinder(center=(0.3, 0.0, 0.02), radius=0.01, height=0.04),
        meshes.rock((0.2, 0.1, 0.01), 0.03, rng),
    ]
    for s in shapes:
        back = pickle.loads(pickle.dumps(s))
        assert type(back) is type(s) and repr(back) == repr(s)
        for p in rng.uniform(-0.2, 0.4, size=(20, 3)):
            assert mp.signed_distance(back, p)[0] == mp.signed_distance(s, p)[0]
