"""Wall time of a 30 s forage video: the 3D renderer (millipede.render, 640x480, 30 fps)
against the old matplotlib top view (plots.write_video, its defaults), both in one run.

    .venv/bin/python benchmarks/video_render.py [--seconds 30] [--out DIR] [--quick]

Prints both wall times, the ratio (top / 3D: > 1 means the 3D video is faster) and the load
average (other processes share the cores).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import millipede as mp
from millipede import plots, render, scenes


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--out", default=None)
    ap.add_argument("--quick", action="store_true", help="2 simulated seconds")
    a = ap.parse_args(argv)
    if a.quick:
        a.seconds = 2.0
    out = Path(a.out or tempfile.mkdtemp(prefix="mp-video-"))
    out.mkdir(parents=True, exist_ok=True)
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    world = scenes.forage(seed=0)
    t0 = time.perf_counter()
    rec = mp.record(world, a.seconds, every=5)
    sim = time.perf_counter() - t0
    t0 = time.perf_counter()
    p3 = render.write_video(rec, out / "forage_3d.mp4", fps=30, width=640, height=480)
    wall3 = time.perf_counter() - t0
    t0 = time.perf_counter()
    pt = plots.write_video(rec, out / "forage_top.mp4")
    wallt = time.perf_counter() - t0
    print(f"| simulation {a.seconds:g} s | {sim:.2f} s wall |")
    print(f"| 3D, 640x480, 30 fps, {int(a.seconds * 30) + 1} frames | {wall3:.1f} s | {p3} |")
    print(f"| top view (matplotlib, its defaults) | {wallt:.1f} s | {pt} |")
    print(f"ratio top / 3D: {wallt / wall3:.2f}x (goal > 1)")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
