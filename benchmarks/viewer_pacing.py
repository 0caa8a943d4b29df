"""How well the browser viewer paces a live world to the speed asked: the real-time factor
reached (simulated seconds per wall-clock second, over a few seconds of running) for a few
speeds, against the fastest the world steps on its own. No browser is needed (the viewer
steps and sends frames whether or not one is connected).

    .venv/bin/python benchmarks/viewer_pacing.py [--seconds 3]
"""

from __future__ import annotations

import argparse
import os
import time

from millipede import viewer


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=3.0, help="wall-clock seconds per speed (default 3)")
    args = p.parse_args()

    world = viewer.demo_world()
    t = time.perf_counter()
    world.step(2000)
    raw = 2000 * world.params.dt / (time.perf_counter() - t)
    print(f"load average {os.getloadavg()[0]:.1f}; dt = {world.params.dt * 1e3:g} ms")
    print(f"stepping alone: {raw:.1f}x real time")
    v = viewer.serve(world, port=0, block=False, paused=True)
    try:
        for speed in (0.5, 1.0, 4.0, 20.0, 500.0):
            v.speed = speed
            t0, w0 = world.time, time.perf_counter()
            v.resume()
            time.sleep(args.seconds)
            v.pause()
            w1 = time.perf_counter()
            v.step(1)  # returns after an iteration that saw the pause
            reached = (world.time - world.params.dt - t0) / (w1 - w0)
            print(f"speed {speed:5.1f}x asked: {reached:6.2f}x reached (ratio {reached / speed:.3f})")
    finally:
        v.stop()


if __name__ == "__main__":
    main()
