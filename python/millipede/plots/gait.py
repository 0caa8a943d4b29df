"""Plots of a :class:`~millipede.analysis.GaitHistory` (or of a recording's track, via
``GaitHistory.from_recording``): the gait diagram, the wave
coherence over time, the body's path and the leg-leg collision rate (matplotlib,
headless: the Agg backend is chosen unless ``MPLBACKEND`` is set). Each function writes
a PNG to ``path`` and returns ``path``."""

from __future__ import annotations

from typing import Any

import numpy as np

from millipede.analysis import (
    SIDES,
    GaitHistory,
    coherence_over_time,
    collision_rate_over_time,
    convergence_time,
    stance_intervals,
)
from millipede.plots._mpl import pyplot, save

_DPI = 120


def _sides(side: str) -> tuple[int, ...]:
    choices = {"left": (0,), "right": (1,), "both": (0, 1)}
    if side not in choices:
        raise ValueError(f"side must be 'left', 'right' or 'both', got {side!r}")
    return choices[side]


def _time_axis(ax: Any, h: GaitHistory, t_range: tuple[float, float] | None = None) -> None:
    """Time on the x axis over ``t_range`` (default: the whole history, if it spans any)."""
    lo, hi = t_range if t_range is not None else (h.times[0], h.times[-1])
    if hi > lo:
        ax.set_xlim(lo, hi)
    ax.set_xlabel("time [s]")


def _draw_gait(ax: Any, h: GaitHistory, side: str, t_range: tuple[float, float] | None) -> None:
    """Stance bars (black) per leg against time; one row per leg, head at the top, the
    left block above the right one with a gap of a fifth of N rows between them."""
    sides = _sides(side)
    n = h.sections
    gap = max(1, n // 5)
    intervals = stance_intervals(h)
    ticks, labels = [], []
    for block, s in enumerate(sides):
        top = block * (n + gap)
        for k, (starts, ends) in enumerate(intervals[s]):
            bars = np.column_stack([starts, ends - starts])
            ax.broken_barh(bars, (top + k - 0.4, 0.8), facecolors="k", edgecolors="none")
        ticks += [top, top + n - 1]
        labels += [f"{SIDES[s]} 0 (head)", f"{SIDES[s]} {n - 1}"]
    ax.set_yticks(ticks)
    ax.set_yticklabels(labels, fontsize=8)
    rows = len(sides) * n + (len(sides) - 1) * gap
    ax.set_ylim(rows - 0.5, -0.5)  # head at the top
    _time_axis(ax, h, t_range)
    ax.set_title("gait diagram (black = stance; a direct wave climbs toward the head)")


def _draw_coherence(ax: Any, h: GaitHistory, threshold: float = 0.9) -> None:
    for s, name in enumerate(SIDES):
        t, r = coherence_over_time(h, s)
        ax.plot(t, r, label=name)
    ax.axhline(threshold, color="k", ls=":", lw=1, label=f"R = {threshold:g}")
    conv = convergence_time(h, threshold=threshold)
    if conv.time is not None:
        ax.axvline(conv.time, color="C3", lw=1, label=f"converged {conv.time:.1f} s ({conv.cycles:.1f} cycles)")
    ax.set_ylim(0, 1.05)
    _time_axis(ax, h)
    ax.set_ylabel("wave coherence R (left, right)")
    ax.set_title("coherence (2-cycle window)")
    ax.legend(fontsize=7, loc="lower right")


def _draw_path(ax: Any, h: GaitHistory, instants: int = 5) -> None:
    """Top view in cm: the head's and the tail's paths (drawn over the body outlines) and the
    body at a few instants; the axes fit the whole path (equal scale)."""
    xy = h.positions[:, :, :2] * 100  # [cm]
    for j, i in enumerate(np.unique(np.linspace(0, h.times.size - 1, instants).astype(int))):
        shade = str(0.75 - 0.5 * j / max(instants - 1, 1))
        ax.plot(xy[i, :, 0], xy[i, :, 1], ".-", color=shade, ms=3, lw=1, zorder=1)
        ax.plot(xy[i, 0, 0], xy[i, 0, 1], "o", color=shade, ms=4, zorder=1)
        ax.annotate(f"{h.times[i]:.0f} s", xy[i, 0], fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.plot(xy[:, 0, 0], xy[:, 0, 1], color="C3", lw=2, label="head path", zorder=3)
    ax.plot(xy[:, -1, 0], xy[:, -1, 1], color="C0", lw=2, ls="--", label="tail path", zorder=2)
    ax.margins(0.05)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("y [cm]")
    ax.set_title("top view (grey: the body at a few instants, dot = head)")
    ax.legend(fontsize=7, loc="best")


def _draw_collisions(ax: Any, h: GaitHistory) -> None:
    t, rate = collision_rate_over_time(h)
    ax.plot(t, rate, color="C2")
    ax.set_ylim(bottom=0)
    _time_axis(ax, h)
    ax.set_ylabel("collisions per leg per cycle")
    ax.set_title("leg-leg collisions (2-cycle window)")


def _save(fig: Any, path: str) -> str:
    return save(fig, path, dpi=_DPI)


def _one_panel(draw: Any, h: GaitHistory, path: str, size: tuple[float, float]) -> str:
    """A figure of one panel drawn by ``draw(ax, h)``, saved to ``path``."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=size)
    draw(ax, h)
    return _save(fig, path)


def gait_diagram(h: GaitHistory, path: str, side: str = "both", t_range: tuple[float, float] | None = None) -> str:
    """Gait diagram: stance (black) of each leg against time, one row per leg, head at
    the top; a metachronal wave shows as diagonal stripes (rising toward the head over
    time for a direct wave). ``side`` is "left", "right" or "both" (stacked, left on top);
    ``t_range`` = (t0, t1) [s] limits the time axis. Returns ``path``."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(12, 2 + 0.12 * h.sections * len(_sides(side))))
    _draw_gait(ax, h, side, t_range)
    return _save(fig, path)


def coherence_plot(h: GaitHistory, path: str) -> str:
    """Windowed wave coherence R of both sides over time, with the 0.9 threshold and the
    convergence time (:func:`~millipede.analysis.convergence_time`). Returns ``path``."""
    return _one_panel(_draw_coherence, h, path, (7, 4))


def path_plot(h: GaitHistory, path: str) -> str:
    """Top view of the head and tail paths with the body drawn at a few instants.
    Returns ``path``."""
    return _one_panel(_draw_path, h, path, (6, 5))


def collisions_plot(h: GaitHistory, path: str) -> str:
    """Leg-leg collisions per leg per cycle over time, in a 2-cycle sliding window.
    Returns ``path``."""
    return _one_panel(_draw_collisions, h, path, (7, 4))


def gait_figure(h: GaitHistory, path: str, title: str = "") -> str:
    """One PNG with the gait diagram (both sides, top, full width) above the coherence,
    path and collision panels. Returns ``path``."""
    plt = pyplot()
    fig = plt.figure(figsize=(17, 13))
    grid = fig.add_gridspec(3, 2, height_ratios=[1.6, 1, 1])
    _draw_gait(fig.add_subplot(grid[0, :]), h, "both", None)
    _draw_path(fig.add_subplot(grid[1, :]), h)
    _draw_coherence(fig.add_subplot(grid[2, 0]), h)
    _draw_collisions(fig.add_subplot(grid[2, 1]), h)
    if title:
        fig.suptitle(title)
    return _save(fig, path)
