"""The world from above, drawn from a :class:`millipede.Recording`: obstacles, food (eaten or
not), the head's path coloured by brain mode, antenna touches, and the brain mode over time.
Lengths in cm."""

from __future__ import annotations

import math

import numpy as np

from millipede.plots._mpl import pyplot, save

MODE_COLOURS = {"random_walk": "0.55", "track_food": "tab:green", "avoid_obstacle": "tab:red", "none": "0.3"}
CM = 100.0


def mode_colour(mode: str, k: int = 0) -> str:
    """The colour of a brain mode (user modes: the tab10 cycle)."""
    return MODE_COLOURS.get(mode, f"C{(k + 4) % 10}")


def draw_obstacles(ax, shapes, colour: str = "0.25") -> None:
    """Draws obstacles (Box, Sphere, Cylinder, Mesh) from above, in cm."""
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


def top_view(rec, path: str, title: str = "", millipede: int = 0) -> str:
    """Writes a PNG: the world from above with millipede ``millipede``'s head path coloured by
    brain mode, where an antenna touched, the food (eaten: crosses), the body at the end, and
    its brain mode over time. Returns ``path``."""
    plt = pyplot()
    track = rec.tracks[millipede]
    has_modes = bool((track.brain_modes >= 0).any())
    if has_modes:
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(15, 7), gridspec_kw={"width_ratios": [2.2, 1]})
    else:
        fig, ax = plt.subplots(figsize=(10, 7))
    world = world_of(rec)
    if world is not None:
        draw_obstacles(ax, world.obstacles)
    head = track.positions[:, 0, :2] * CM
    modes = track.modes
    occurring = [m for m in dict.fromkeys(modes.tolist())]
    if has_modes:
        for k, mode in enumerate(m for m in occurring if m != "none"):
            sel = modes == mode
            ax.scatter(head[sel, 0], head[sel, 1], s=3, color=mode_colour(mode, k), label=f"head: {mode}")
    else:
        ax.plot(head[:, 0], head[:, 1], color="C3", lw=2, label="head path")
        ax.plot(
            track.positions[:, -1, 0] * CM,
            track.positions[:, -1, 1] * CM,
            color="C0",
            lw=1.5,
            ls="--",
            label="tail path",
        )
    touch = track.antenna_touch.any(axis=1)
    if touch.any():
        ax.scatter(
            head[touch, 0], head[touch, 1], s=18, facecolors="none", edgecolors="tab:orange", label="antenna touching"
        )
    food, eaten = food_positions(rec)
    left = np.array([f for f in food if not any(np.allclose(f, e) for e in eaten)]).reshape(-1, 2)
    if len(left):
        ax.scatter(left[:, 0] * CM, left[:, 1] * CM, s=60, color="tab:green", marker="o", label="food")
    if len(eaten):
        ax.scatter(eaten[:, 0] * CM, eaten[:, 1] * CM, s=80, color="tab:green", marker="x", label="food eaten")
    body = track.positions[-1, :, :2] * CM
    ax.plot(body[:, 0], body[:, 1], "k-", lw=3, label="body at the end")
    ax.plot(body[0, 0], body[0, 1], "ko", ms=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("y [cm]")
    ax.legend(fontsize=8, loc="best")
    ax.set_title("top view")
    if has_modes:
        sel = track.brain_modes >= 0
        names = [m for m in occurring if m != "none"]
        level = {m: k for k, m in enumerate(names)}
        bx.plot(track.times[sel], [level[m] for m in modes[sel]], drawstyle="steps-post", color="0.2")
        bx.set_yticks(range(len(names)))
        bx.set_yticklabels(names)
        bx.set_ylim(-0.5, len(names) - 0.5)
        for e in rec.eaten(track.millipede):
            bx.axvline(e["time"], color="tab:green", lw=1, ls=":")
        bx.set_xlabel("time [s] (dotted: food eaten)")
        bx.set_title("brain mode in control")
    return save(fig, path, title, dpi=100)
