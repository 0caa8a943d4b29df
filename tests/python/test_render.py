"""millipede.render: the 3D offscreen renderer (VTK through EGL, no X server)."""

import numpy as np
import pytest

pytest.importorskip("vtk")
import millipede as mp  # noqa: E402
from millipede import render, scenes  # noqa: E402

CREATURE = [render.COLOURS[k] for k in ("body", "head", "stance", "swing", "antenna")]


def walker():
    w = mp.World(mp.WorldParams(seed=3))
    w.add_millipede(mp.MillipedeParams(segments=12), random_legs=True, brain=False)
    w.millipedes[0].set_objective_turn(0.6)
    w.run(1.0)
    return w


def creature_points(m, per_leg=24):
    """Points along everything the creature draws: nodes, legs hip to foot, antennas."""
    hips, feet = m.leg_geometry()
    s = np.linspace(0, 1, per_leg)[:, None]
    legs = (hips.reshape(-1, 1, 3) + s * (feet - hips).reshape(-1, 1, 3)).reshape(-1, 3)
    x = m.positions
    links = (x[:-1, None] + s * (x[1:] - x[:-1])[:, None]).reshape(-1, 3)
    tips = render._antenna_tips(x[0], float(m.headings[0]), m.params)
    ants = (x[0] + s[:, :, None] * (tips - x[0])[None]).reshape(-1, 3)
    return np.concatenate([x, legs, links, ants])


@pytest.mark.parametrize("camera", ["follow", "fixed"])
def test_the_creatures_pixels_are_where_its_projected_parts_are(camera):
    w = walker()
    m = w.millipedes[0]
    r = render.Renderer(320, 240, camera=camera, lighting=False, text=False)
    img = r.render(w)
    assert img.shape == (240, 320, 3) and img.dtype == np.uint8
    is_creature = np.zeros(img.shape[:2], dtype=bool)
    for c in CREATURE:
        is_creature |= (img == c).all(axis=-1)
    # every node's projection is a body (or head) pixel
    uv = r.project(m.positions)
    cols, rows = np.round(uv[:, 0] - 0.5).astype(int), np.round(uv[:, 1] - 0.5).astype(int)
    assert ((0 <= cols) & (cols < 320) & (0 <= rows) & (rows < 240)).all()
    body = [render.COLOURS["body"], render.COLOURS["head"]]
    hits = [any((img[i, j] == c).all() for c in body) for i, j in zip(rows, cols)]
    assert all(hits), hits
    # and no creature pixel is far from its projected parts
    ys, xs = np.nonzero(is_creature)
    parts = r.project(creature_points(m))
    radius_px = np.linalg.norm(r.project(m.positions[:1] + [[0, 0, m.params.body_width * 0.625]]) - uv[:1])
    d = np.min(np.hypot(xs[:, None] + 0.5 - parts[None, :, 0], ys[:, None] + 0.5 - parts[None, :, 1]), axis=1)
    assert len(xs) > 30 and d.max() < radius_px + 3, (len(xs), d.max(), radius_px)
    # a scene without the creature has none of its pixels
    empty = mp.World()
    img0 = render.Renderer(320, 240, camera=camera, lighting=False, text=False).render(empty)
    assert not any((img0 == c).all(axis=-1).any() for c in CREATURE)
    r.close()


def test_stance_and_swing_legs_differ_and_food_and_obstacles_show():
    w = scenes.forage(obstacles=6, food=6, half_size=0.4, seed=1)
    w.run(0.5)
    img = render.Renderer(400, 300, camera="fixed", lighting=False, text=False).render(w)
    colours = {tuple(c) for c in img.reshape(-1, 3)}
    for part in ("stance", "food", "obstacle", "body"):
        assert render.COLOURS[part] in colours, part
    m = w.millipedes[0]
    assert m.leg_stance.any() and (~m.leg_stance).any()


def test_a_video_of_a_recording(tmp_path):
    w = scenes.forage(obstacles=3, food=3, half_size=0.4, seed=0)
    rec = mp.record(w, 0.5, every=5)
    out = render.write_video(rec, tmp_path / "v.gif", fps=10, width=160, height=120)
    from PIL import Image

    with Image.open(out) as im:
        assert im.size == (160, 120) and im.n_frames == 6
    with pytest.raises(ValueError, match="fps"):
        render.write_video(rec, tmp_path / "v.gif", fps=0)
    with pytest.raises(ValueError, match="camera"):
        render.Renderer(camera="side")
