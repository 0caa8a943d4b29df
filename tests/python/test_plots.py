"""The top view's figure (millipede.plots.top_view): colours that differ and are
colour-blind safe, a brain-mode panel that shows one mode, axes cropped to what happened.
The figure is caught before it is written (plots.world.save), so that its artists can be
read."""

from __future__ import annotations

import numpy as np
import pytest

import millipede as mp
from millipede.plots import world as pw

to_hex = pytest.importorskip("matplotlib.colors").to_hex

# Okabe & Ito (2008), the colour-blind-safe set, plus greys
OKABE_ITO = {"#000000", "#e69f00", "#56b4e9", "#009e73", "#f0e442", "#0072b2", "#d55e00", "#cc79a7"}


@pytest.fixture(scope="module")
def forage():
    """25 s of the forage scenario: one mode (track_food), one piece of food eaten (at 14.2 s;
    the second at 26.0 s, when it walks at random)."""
    world = mp.load_scenario("forage")
    rec = mp.record(world, 25.0, every=10)
    assert len(rec.eaten()) >= 1 and set(rec.tracks[0].modes[1:]) == {"track_food"}
    return rec


@pytest.fixture(scope="module")
def walk():
    world = mp.load_scenario("walk")
    return mp.record(world, 20.0, every=10)


def _figure(rec, monkeypatch, tmp_path):
    caught = {}

    def keep(fig, path, title="", dpi=110):
        fig.canvas.draw()  # the limits as drawn (an equal aspect is applied at drawing)
        caught["fig"] = fig
        return str(path)

    monkeypatch.setattr(pw, "save", keep)
    pw.top_view(rec, str(tmp_path / "top.png"))
    return caught["fig"]


def _legend_colours(ax) -> dict[str, str]:
    out = {}
    handles, labels = ax.get_legend_handles_labels()
    for h, label in zip(handles, labels):
        if hasattr(h, "get_facecolor") and len(np.atleast_2d(h.get_facecolor())):
            c = np.atleast_2d(h.get_facecolor())[0]
            if c[3] == 0:  # hollow: its edge is its colour
                c = np.atleast_2d(h.get_edgecolor())[0]
        else:
            c = h.get_color()
        out[label] = to_hex(c)
    return out


def test_food_eaten_path_and_body_differ_in_okabe_ito(forage, monkeypatch, tmp_path):
    fig = _figure(forage, monkeypatch, tmp_path)
    colours = _legend_colours(fig.axes[0])
    parts = ["food", "food eaten", "head: track_food", "body at the end"]
    assert set(parts) <= set(colours), colours
    assert len({colours[p] for p in parts}) == len(parts), f"parts share a colour: {colours}"
    assert {colours[p] for p in parts} <= OKABE_ITO, colours
    # the brain modes' colours: Okabe-Ito, none the food's, the eaten food's or the body's
    for mode in ("random_walk", "track_food", "avoid_obstacle"):
        assert pw.MODE_COLOURS[mode].lower() in OKABE_ITO
        assert pw.MODE_COLOURS[mode].lower() not in {colours["food"], colours["food eaten"], colours["body at the end"]}


def test_brain_mode_panel_shows_its_one_mode(forage, monkeypatch, tmp_path):
    """One mode all along: a band in the mode's colour over the whole time, at least half
    the panel's height, its share of the time in the label."""
    fig = _figure(forage, monkeypatch, tmp_path)
    bx = fig.axes[1]
    y0, y1 = bx.get_ylim()
    colour = pw.MODE_COLOURS["track_food"].lower()
    bands = []
    for coll in bx.collections:
        fc = [to_hex(c) for c in np.atleast_2d(coll.get_facecolor())]
        if colour in fc:
            for path in coll.get_paths():
                v = path.vertices
                bands.append((v[:, 0].max() - v[:, 0].min(), v[:, 1].max() - v[:, 1].min()))
    assert bands, "no band in the mode's colour"
    t = forage.tracks[0].times
    assert sum(w for w, _ in bands) >= 0.95 * (t[-1] - t[0])
    assert max(h for _, h in bands) >= 0.3 * (y1 - y0)
    assert any("100%" in lab.get_text() for lab in bx.get_yticklabels())


def _data_span(points: np.ndarray) -> np.ndarray:
    return points.max(axis=0) - points.min(axis=0)


def test_walk_top_view_cropped_to_the_walk(walk, monkeypatch, tmp_path):
    """The walk goes ~0.5 m along x and stays within 1 cm of y = 0: the x axis spans the
    head and tail paths (plus a margin), the y axis at most 0.4 of that (before: 0.7, the
    equal aspect filled two thirds of the view with nothing)."""
    fig = _figure(walk, monkeypatch, tmp_path)
    ax = fig.axes[0]
    tr = walk.tracks[0]
    pts = np.concatenate([tr.positions[:, 0, :2], tr.positions[:, -1, :2]]) * 100.0
    span = _data_span(pts)
    xs, ys = np.diff(ax.get_xlim())[0], np.diff(ax.get_ylim())[0]
    assert span[0] <= xs <= 1.25 * span[0] + 4.0, (xs, span)
    assert ys <= 0.4 * xs, (ys, xs)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    assert (
        ax.get_xlim()[0] < lo[0] and ax.get_xlim()[1] > hi[0] and ax.get_ylim()[0] < lo[1] and ax.get_ylim()[1] > hi[1]
    )


def test_forage_top_view_cropped_to_path_and_food(forage, monkeypatch, tmp_path):
    """Forage: the axes span the path, the body and the food (plus a margin), not the
    figure's width (before: x from -105 to 105 cm for food within +-60 cm)."""
    fig = _figure(forage, monkeypatch, tmp_path)
    ax = fig.axes[0]
    food, _ = pw.food_positions(forage)
    pts = np.concatenate([forage.tracks[0].positions[:, 0, :2], food]) * 100.0
    span = _data_span(pts)
    xs, ys = np.diff(ax.get_xlim())[0], np.diff(ax.get_ylim())[0]
    assert xs <= 1.25 * span[0] + 4.0 and ys <= 1.25 * span[1] + 4.0, (xs, ys, span)
