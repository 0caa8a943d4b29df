"""A video of a :class:`millipede.Recording` from above: obstacles, food (gone once eaten),
every recorded body with its legs (black: stance, grey: swing), the head's trail, the brain
mode and the time. MP4 through ffmpeg if it is installed, else an animated GIF (pillow, which
matplotlib brings). Lengths in cm."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np

from millipede.plots._mpl import pyplot
from millipede.plots.world import CM, PALETTE, draw_obstacles, food_positions, mode_colour, world_of


def has_ffmpeg() -> bool:
    """Whether an ffmpeg executable is on the PATH (MP4 needs it)."""
    return shutil.which("ffmpeg") is not None


def video_path(path) -> tuple[Path, str]:
    """Where a video asked for at ``path`` is written, and how: (path, "ffmpeg") for .mp4 with
    ffmpeg, else (path with .gif, "pillow")."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".gif":
        return path, "pillow"
    if suffix in (".mp4", ".m4v", ".mov"):
        return (path, "ffmpeg") if has_ffmpeg() else (path.with_suffix(".gif"), "pillow")
    raise ValueError(f"video must end in .mp4 or .gif (got {str(path)!r})")


def _legs(track, params, k: int):
    """Hip and foot positions in the ground plane [m] of frame k: two (N, 2, 2) arrays."""
    x = track.positions[k, :, :2]
    h = track.headings[k]
    fwd = np.stack([np.cos(h), np.sin(h)], axis=1)
    lat = np.stack([-np.sin(h), np.cos(h)], axis=1)
    reach = math.sqrt(max(params["leg_length"] ** 2 - params["standing_height"] ** 2, 1e-12))
    hips, feet = np.empty((x.shape[0], 2, 2)), np.empty((x.shape[0], 2, 2))
    for s, sigma in enumerate((1.0, -1.0)):
        theta = track.leg_angles[k, :, s][:, None]
        hips[:, s] = x + sigma * params["body_width"] / 2 * lat
        feet[:, s] = hips[:, s] + reach * (np.cos(theta) * sigma * lat + np.sin(theta) * fwd)
    return hips, feet


def write_video(
    rec, path, fps: int = 15, speed: float | None = None, max_seconds: float = 20.0, dpi: int = 80, title: str = ""
) -> Path:
    """Writes a video of ``rec`` to ``path`` (.mp4 with ffmpeg, otherwise a .gif next to it:
    the returned path says which). ``speed``: simulated seconds per video second (default: 1,
    or faster so that the video lasts at most ``max_seconds``)."""
    from matplotlib import animation
    from matplotlib.collections import LineCollection
    from matplotlib.colors import to_rgba

    out, writer_name = video_path(path)
    plt = pyplot()
    tracks = rec.tracks
    times = tracks[0].times
    duration = float(times[-1] - times[0]) if times.size else 0.0
    if speed is None:
        speed = max(1.0, duration / max_seconds)
    if not (speed > 0 and math.isfinite(speed)):
        raise ValueError(f"speed must be > 0 (got {speed!r})")
    n_frames = max(1, int(duration / speed * fps) + 1)
    frame_times = times[0] + np.arange(n_frames) * speed / fps
    frame_index = np.clip(np.searchsorted(times, frame_times), 0, times.size - 1)

    spec_params = [c.get("params", {}) for c in (rec.spec or {}).get("millipedes", [])]
    from millipede._core import MillipedeParams

    params = []
    for t in tracks:
        p = MillipedeParams().to_dict()
        if t.millipede < len(spec_params):
            p.update(spec_params[t.millipede])
        params.append(p)

    all_xy = np.concatenate([t.positions[:, :, :2].reshape(-1, 2) for t in tracks]) * CM
    food, eaten = food_positions(rec)
    if len(food):
        all_xy = np.concatenate([all_xy, food * CM])
    lo, hi = all_xy.min(axis=0), all_xy.max(axis=0)
    pad = 0.1 * max(float((hi - lo).max()), 3.0) + 3.0  # room for the legs
    ratio = (hi[1] - lo[1] + 2 * pad) / (hi[0] - lo[0] + 2 * pad)
    height = round(min(max(8 * ratio + 1.2, 3.0), 9.0), 1)  # 0.1 in steps: whole, even pixels at 80 dpi
    fig, ax = plt.subplots(figsize=(8, height))
    world = world_of(rec)
    if world is not None:
        draw_obstacles(ax, world.obstacles)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("y [cm]")
    eaten_at = {tuple(np.round(e["position"], 9)): e["time"] for e in rec.eaten() if e.get("position")}
    food_times = np.array([eaten_at.get(tuple(np.round(f, 9)), math.inf) for f in food])
    food_dots = (
        ax.scatter(food[:, 0] * CM, food[:, 1] * CM, s=60, color=PALETTE["food"], label="food") if len(food) else None
    )
    artists = []
    for _ in tracks:
        (trail,) = ax.plot([], [], color=PALETTE["head_path"], lw=1, alpha=0.6)
        legs = LineCollection([], linewidths=1)
        ax.add_collection(legs)
        (body,) = ax.plot([], [], "-", color="saddlebrown", lw=3, solid_capstyle="round")
        (head,) = ax.plot([], [], "o", color="k", ms=4)
        artists.append((trail, legs, body, head))
    label = ax.text(
        0.01,
        0.99,
        "",
        transform=ax.transAxes,
        va="top",
        fontsize=10,
        bbox=dict(facecolor="white", alpha=0.8, edgecolor="none"),
    )
    if title:
        ax.set_title(title, fontsize=10)

    def draw(f: int):
        k = frame_index[f]
        lines = [f"t = {times[k]:.1f} s"]
        for (trail, legs, body, head), t, p in zip(artists, tracks, params):
            xy = t.positions[: k + 1, 0, :2] * CM
            trail.set_data(xy[:, 0], xy[:, 1])
            b = t.positions[k, :, :2] * CM
            body.set_data(b[:, 0], b[:, 1])
            head.set_data([b[0, 0]], [b[0, 1]])
            if p.get("legs", True):
                hips, feet = _legs(t, p, k)
                segs = np.stack([hips, feet], axis=2).reshape(-1, 2, 2) * CM
                legs.set_segments(segs)
                legs.set_color(np.where(t.leg_stance[k].reshape(-1), "k", "0.6"))
            mode = t.modes[k]
            if mode != "none":
                lines.append(f"millipede {t.millipede}: {mode}")
                body.set_color(mode_colour(mode))
        if food_dots is not None:
            food_dots.set_alpha(None)
            food_dots.set_facecolors(
                np.where((food_times <= times[k])[:, None], [0, 0, 0, 0], to_rgba(PALETTE["food"]))
            )
        eaten_now = int(np.sum(food_times <= times[k]))
        if len(food):
            lines.append(f"{eaten_now} of {len(food)} food eaten")
        label.set_text("\n".join(lines))
        return []

    fig.tight_layout()
    anim = animation.FuncAnimation(fig, draw, frames=n_frames, blit=False)
    writer = animation.FFMpegWriter(fps=fps) if writer_name == "ffmpeg" else animation.PillowWriter(fps=fps)
    anim.save(str(out), writer=writer, dpi=dpi)
    plt.close(fig)
    return out
