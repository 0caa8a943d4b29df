"""Top view of a world: obstacles, food, a millipede's path coloured by its brain mode,
antenna contacts, and the mode over time (matplotlib, headless)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from millipede._core import Box, Cylinder, Mesh, Sphere, World
from millipede._mpl import pyplot, save

MODE_COLOURS = {"random_walk": "0.55", "track_food": "tab:green", "avoid_obstacle": "tab:red", "none": "0.3"}


@dataclass
class Trace:
    """A millipede's history sampled from Python: times (T,) [s], head and tail (T, 2) [m],
    brain modes (T,), antenna touches (T, 2)."""

    times: list = field(default_factory=list)
    head: list = field(default_factory=list)
    tail: list = field(default_factory=list)
    modes: list = field(default_factory=list)
    touch: list = field(default_factory=list)


def trace(world: World, seconds: float, every: int = 20, millipede: int = 0) -> Trace:
    """Steps ``world`` for ``seconds`` [s], sampling millipede ``millipede`` every ``every`` steps."""
    m = world.millipedes[millipede]
    t = Trace()
    for _ in range(int(round(seconds / world.params.dt / every))):
        world.step(every)
        t.times.append(world.time)
        t.head.append(np.array(m.positions[0, :2]))
        t.tail.append(np.array(m.positions[-1, :2]))
        t.modes.append(m.brain_mode)
        t.touch.append(np.array(m.antenna_touch))
    return t



def top_view(world: World, tr: Trace, path: str, eaten_positions=(), title: str = "") -> str:
    """Writes a PNG: the world from above with the head's path coloured by brain mode, the
    places where an antenna touched, the food (eaten: crosses), and the mode over time."""
    plt = pyplot()
    from matplotlib.patches import Circle, Polygon

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(15, 7), gridspec_kw={"width_ratios": [2.2, 1]})
    for shape in world.obstacles:
        if isinstance(shape, Box):
            c, h, yaw = shape.center, shape.half_extents, shape.yaw
            corners = np.array([[-h[0], -h[1]], [h[0], -h[1]], [h[0], h[1]], [-h[0], h[1]]])
            rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
            ax.add_patch(Polygon(corners @ rot.T + c[:2], color="0.25"))
        elif isinstance(shape, (Sphere, Cylinder)):
            ax.add_patch(Circle(shape.center[:2], shape.radius, color="0.25"))
        elif isinstance(shape, Mesh):
            v = shape.vertices
            for tri in shape.triangles:
                ax.add_patch(Polygon(v[tri, :2], closed=True, facecolor="0.25", edgecolor="0.4", lw=0.3))
    head = np.array(tr.head)
    modes = np.array(tr.modes)
    for mode, colour in MODE_COLOURS.items():
        sel = modes == mode
        if sel.any():
            ax.scatter(head[sel, 0], head[sel, 1], s=3, color=colour, label=mode)
    touch = np.array(tr.touch).any(axis=1)
    if touch.any():
        ax.scatter(head[touch, 0], head[touch, 1], s=18, facecolors="none", edgecolors="tab:orange",
                   label="antenna touching")
    food = np.array([f.position for f in world.food]).reshape(-1, 2)
    if len(food):
        ax.scatter(food[:, 0], food[:, 1], s=60, color="tab:green", marker="o", label="food")
    eaten = np.array(eaten_positions).reshape(-1, 2)
    if len(eaten):
        ax.scatter(eaten[:, 0], eaten[:, 1], s=80, color="tab:green", marker="x", label="food eaten")
    m = world.millipedes[0]
    ax.plot(m.positions[:, 0], m.positions[:, 1], "k-", lw=3, label="body at the end")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=8, loc="best")
    ax.set_title("top view")
    names = list(MODE_COLOURS)
    bx.plot(tr.times, [names.index(mm) if mm in names else len(names) for mm in tr.modes], drawstyle="steps-post")
    bx.set_yticks(range(len(names)))
    bx.set_yticklabels(names)
    bx.set_xlabel("time [s]")
    bx.set_title("brain mode")
    return save(fig, path, title, dpi=100)
