"""The figure of a body dropped on the ground, from a :class:`millipede.Recording` (or its
track): side and top views, node heights and the energy budget. Lengths in cm, energy in mJ."""

from __future__ import annotations

import numpy as np

from millipede.plots._mpl import pyplot, save


def drop_figure(rec, path: str, title: str = "", body_width: float | None = None) -> str:
    """Writes a PNG of a drop: side view of the body at a few instants, top view at the
    start and at rest, node heights over time, and the energy budget. Returns ``path``."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(19, 4.4))
    ax = axes[0]
    picks = np.unique(np.linspace(0, len(rec.times) - 1, 6).astype(int))
    early = np.searchsorted(rec.times, [0.0, 0.05, 0.09, 0.11, 0.15])
    picks = np.unique(np.concatenate([early, picks[-1:]]).clip(0, len(rec.times) - 1))
    heading = rec.positions[0, 0, :2] - rec.positions[0, -1, :2]
    heading /= max(np.linalg.norm(heading), 1e-300)
    for k in picks:
        s = (rec.positions[k, :, :2] - rec.positions[0, 0, :2]) @ heading  # along the body [m]
        ax.plot(s * 100, rec.positions[k, :, 2] * 100, "o-", ms=3, label=f"t = {rec.times[k]:.2f} s")
    ax.axhline(0.0, color="k", lw=1)
    ax.set_xlabel("along the body [cm]")
    ax.set_ylabel("height [cm]")
    ax.set_title("side view")
    ax.legend(fontsize=7)
    ax.set_aspect("equal", adjustable="datalim")

    ax = axes[1]
    ax.plot(rec.positions[0, :, 0] * 100, rec.positions[0, :, 1] * 100, ".-", color="0.6", label="start")
    ax.plot(rec.positions[-1, :, 0] * 100, rec.positions[-1, :, 1] * 100, ".-", color="C3", label="at rest")
    ax.plot(rec.positions[-1, 0, 0] * 100, rec.positions[-1, 0, 1] * 100, "o", color="C3", ms=6, label="head")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("y [cm]")
    ax.set_title("top view")
    ax.legend(fontsize=8)

    ax = axes[2]
    ax.plot(rec.times, rec.positions[:, 0, 2] * 100, label="head")
    ax.plot(rec.times, rec.positions[:, -1, 2] * 100, label="tail")
    if body_width is not None:
        ax.axhline(body_width / 2 * 100, color="k", ls=":", lw=1, label="resting height")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("node height [cm]")
    ax.set_title("node heights")
    ax.legend(fontsize=8)

    ax = axes[3]
    names = ["kinetic", "spring", "gravity", "ground", "legs"]
    e = np.array(rec.energies, dtype=float)
    e[:, 2] -= e[-1, 2]
    for j, name in enumerate(names):
        if j == 4 and not np.any(e[:, 4]):
            continue
        ax.plot(rec.times, e[:, j] * 1000, label=name if j != 2 else "gravity (rel. to rest)")
    ax.plot(rec.times, e.sum(axis=1) * 1000, "k", lw=2, label="total")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("energy [mJ]")
    ax.set_title("energy")
    ax.legend(fontsize=8)
    return save(fig, path, title)
