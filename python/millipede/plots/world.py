"""The world from above, drawn from a :class:`millipede.Recording`: obstacles, food (eaten or
not), the head's path coloured by brain mode, antenna touches, and the brain mode over time.
Lengths in cm."""

from __future__ import annotations

import math

import numpy as np

from millipede.plots._mpl import pyplot, save

#: The Okabe-Ito palette (Okabe & Ito 2008), safe for the common colour-vision deficiencies:
#: name -> hex colour. :data:`PALETTE` and :data:`MODE_COLOURS` draw from it only.
OKABE_ITO = {
    "black": "#000000",
    "orange": "#E69F00",
    "sky_blue": "#56B4E9",
    "bluish_green": "#009E73",
    "yellow": "#F0E442",
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "reddish_purple": "#CC79A7",
}

#: The colour of each part of a top view (and of the video from above): food, eaten food,
#: the body, the paths of head and tail without a brain, antenna touches; all differ from one
#: another and from :data:`MODE_COLOURS` (food green is no brain mode's colour).
PALETTE = {
    "food": OKABE_ITO["bluish_green"],
    "eaten": OKABE_ITO["reddish_purple"],
    "body": OKABE_ITO["black"],
    "head_path": OKABE_ITO["vermillion"],
    "tail_path": OKABE_ITO["blue"],
    "touch": OKABE_ITO["black"],
    "obstacle": "#8C8C8C",
}

#: The colour of the head's path while a brain mode is in control (Okabe-Ito, none of them
#: the food's, the eaten food's or the body's).
MODE_COLOURS = {
    "random_walk": OKABE_ITO["blue"],
    "track_food": OKABE_ITO["orange"],
    "avoid_obstacle": OKABE_ITO["vermillion"],
    "none": "#777777",
}
_USER_MODE_COLOURS = (OKABE_ITO["sky_blue"], OKABE_ITO["yellow"], "#9B6A00", "#004C77")
CM = 100.0


def mode_colour(mode: str, k: int = 0) -> str:
    """The colour of a brain mode (hex): MODE_COLOURS for the library's, for the k-th user
    mode (k >= 0, default 0) a further Okabe-Ito colour or a darker shade, cycling."""
    return MODE_COLOURS.get(mode, _USER_MODE_COLOURS[k % len(_USER_MODE_COLOURS)])


def draw_obstacles(ax, shapes, colour: str = PALETTE["obstacle"]) -> None:
    """Draws obstacles (Box, Sphere, Cylinder, Mesh) from above, in cm, in ``colour`` (default
    PALETTE["obstacle"], a mid grey under the black body)."""
    from matplotlib.patches import Circle, Polygon

    from millipede._core import Box, Cylinder, Mesh, Sphere

    for shape in shapes:
        if isinstance(shape, Box):
            c, h, yaw = shape.center, shape.half_extents, shape.yaw
            corners = np.array([[-h[0], -h[1]], [h[0], -h[1]], [h[0], h[1]], [-h[0], h[1]]])
            rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
            ax.add_patch(Polygon((corners @ rot.T + c[:2]) * CM, color=colour))
        elif isinstance(shape, (Sphere, Cylinder)):
            ax.add_patch(Circle(np.asarray(shape.center[:2]) * CM, shape.radius * CM, color=colour))
        elif isinstance(shape, Mesh):
            v = shape.vertices * CM
            for tri in shape.triangles:
                ax.add_patch(Polygon(v[tri, :2], closed=True, facecolor=colour, edgecolor="0.4", lw=0.3))


def world_of(rec):
    """The world a recording began with (built from its spec), or None without a spec."""
    if not rec.spec:
        return None
    from millipede.spec import from_spec

    return from_spec(rec.spec)


def food_positions(rec) -> tuple[np.ndarray, np.ndarray]:
    """(food there at the start, (F, 2) [m]; eaten during the recording, (E, 2) [m])."""
    spec_food = [f["position"] for f in (rec.spec or {}).get("food", [])]
    eaten = np.array([e["position"] for e in rec.eaten() if e.get("position") is not None]).reshape(-1, 2)
    return np.array(spec_food, dtype=float).reshape(-1, 2), eaten


def _limits(points: np.ndarray, min_aspect: float = 0.3) -> tuple[tuple[float, float], tuple[float, float]]:
    """Axis limits [cm] around (P, 2) points: a margin of 6% of the larger span (at least
    2 cm), the smaller span widened to ``min_aspect`` (default 0.3) of the larger."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    span = hi - lo
    big = float(max(span.max(), 1.0))
    half = 0.5 * np.maximum(span, min_aspect * big) + max(0.06 * big, 2.0)
    mid = 0.5 * (lo + hi)
    return (float(mid[0] - half[0]), float(mid[0] + half[0])), (float(mid[1] - half[1]), float(mid[1] + half[1]))


def _mode_runs(times: np.ndarray, modes: np.ndarray) -> list[tuple[str, float, float]]:
    """(mode, start [s], end [s]) of each run of one mode (the last sample's run ends at the
    last time plus one sample interval)."""
    if len(times) == 0:
        return []
    dt = float(np.median(np.diff(times))) if len(times) > 1 else 0.0
    change = np.flatnonzero(modes[1:] != modes[:-1]) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(times)]])
    return [
        (str(modes[a]), float(times[a]), float(times[b] if b < len(times) else times[-1] + dt))
        for a, b in zip(starts, ends)
    ]


def top_view(rec, path: str, title: str = "", millipede: int = 0) -> str:
    """Writes a PNG: the world from above with millipede ``millipede``'s (default 0) head path
    coloured by brain mode (:data:`MODE_COLOURS`), where an antenna touched, the food (eaten:
    crosses), the body at the end (:data:`PALETTE`, Okabe-Ito), and its brain mode over time
    (a band per mode, its share of the time in the label). The axes are cropped to the
    path, the body and the food (lengths in cm), the obstacles drawn within. Returns ``path``."""
    plt = pyplot()
    track = rec.tracks[millipede]
    has_modes = bool((track.brain_modes >= 0).any())
    head = track.positions[:, 0, :2] * CM
    tail = track.positions[:, -1, :2] * CM
    body = track.positions[-1, :, :2] * CM
    food, eaten = food_positions(rec)
    left = np.array([f for f in food if not any(np.allclose(f, e) for e in eaten)]).reshape(-1, 2)
    pts = [head, body] + ([] if has_modes else [tail]) + [food * CM, eaten * CM]
    (x0, x1), (y0, y1) = _limits(np.concatenate([p for p in pts if len(p)]))
    aspect = (y1 - y0) / (x1 - x0)
    if has_modes:
        fig, (ax, bx) = plt.subplots(
            1, 2, figsize=(15, float(np.clip(9.0 * aspect + 1.4, 4.0, 8.0))), gridspec_kw={"width_ratios": [2.2, 1]}
        )
    else:
        fig, ax = plt.subplots(figsize=(10, float(np.clip(9.0 * aspect + 1.6, 3.2, 9.0))))
    world = world_of(rec)
    if world is not None:
        draw_obstacles(ax, world.obstacles)
    modes = track.modes
    occurring = [m for m in dict.fromkeys(modes.tolist())]
    names = [m for m in occurring if m != "none"]
    colour = {m: mode_colour(m, k) for k, m in enumerate(n for n in names if n not in MODE_COLOURS)}
    colour.update({m: MODE_COLOURS[m] for m in names if m in MODE_COLOURS})
    if has_modes:
        for mode in names:
            sel = modes == mode
            ax.scatter(head[sel, 0], head[sel, 1], s=3, color=colour[mode], label=f"head: {mode}")
    else:
        ax.plot(head[:, 0], head[:, 1], color=PALETTE["head_path"], lw=2, label="head path")
        ax.plot(tail[:, 0], tail[:, 1], color=PALETTE["tail_path"], lw=1.5, ls="--", label="tail path")
    touch = track.antenna_touch.any(axis=1)
    if touch.any():
        ax.scatter(
            head[touch, 0],
            head[touch, 1],
            s=18,
            facecolors="none",
            edgecolors=PALETTE["touch"],
            lw=0.6,
            label="antenna touching",
        )
    if len(left):
        ax.scatter(left[:, 0] * CM, left[:, 1] * CM, s=60, color=PALETTE["food"], marker="o", label="food")
    if len(eaten):
        ax.scatter(
            eaten[:, 0] * CM,
            eaten[:, 1] * CM,
            s=90,
            color=PALETTE["eaten"],
            marker="X",
            lw=0.5,
            edgecolors="k",
            label="food eaten",
            zorder=4,
        )
    ax.plot(body[:, 0], body[:, 1], "-", color=PALETTE["body"], lw=3, label="body at the end", zorder=5)
    ax.plot(body[0, 0], body[0, 1], "o", color=PALETTE["body"], ms=5, zorder=5)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("y [cm]")
    ax.legend(fontsize=8, loc="best", framealpha=0.9)
    ax.set_title("top view")
    if has_modes:
        sel = track.brain_modes >= 0
        level = {m: k for k, m in enumerate(names)}
        total = float(track.times[-1] - track.times[0]) or 1.0
        share = dict.fromkeys(names, 0.0)
        for mode, a, b in _mode_runs(track.times[sel], modes[sel]):
            bx.broken_barh([(a, b - a)], (level[mode] - 0.3, 0.6), facecolors=colour[mode], edgecolors="none")
            share[mode] += b - a
        bx.set_yticks(range(len(names)))
        bx.set_yticklabels([f"{m}\n{100.0 * min(share[m] / total, 1.0):.0f}% of the time" for m in names])
        bx.set_ylim(-0.9, len(names) - 0.1)
        bx.set_xlim(float(track.times[0]), float(track.times[-1]))
        for e in rec.eaten(track.millipede):
            bx.axvline(e["time"], color=PALETTE["eaten"], lw=1.5, ls=":")
        bx.set_xlabel("time [s] (dotted: food eaten)")
        bx.set_title("brain mode in control")
    return save(fig, path, title, dpi=100)
