"""
Bullet and native mechanics
===========================

The same creature under the library's own mechanics and under Bullet Physics
(``WorldParams(backend="bullet")``, where this copy was built with Bullet:
``mp.backends()``). The rules, brain and sensing are the library's; only the mechanics
differ.
"""

import time

import matplotlib.pyplot as plt

import millipede as mp
from millipede import analysis, gait

backends = [b for b in ("native", "bullet") if b in mp.backends()]
fig, axes = plt.subplots(len(backends), 1, figsize=(9, 2.2 * len(backends) + 0.8), sharex=True, squeeze=False)
for ax, backend in zip(axes[:, 0], backends):
    world = mp.World(mp.WorldParams(seed=2, backend=backend))
    m = world.add_millipede(random_legs=True, brain=False)
    rec = world.add_recorder(0, every=5, seconds=8.0)
    start = time.perf_counter()
    world.run(8.0)
    wall = time.perf_counter() - start
    h = gait.history_of(rec)
    s = analysis.summary(h)
    print(
        f"{backend:7s} speed {s['speed_body_lengths_per_s']:.3f} body lengths/s, R {s['R_left']:.2f} (left), "
        f"duty {s['duty_factor']:.2f}, {8.0 / wall:.0f}x real time"
    )
    ax.imshow(
        h.leg_stance[:, :, 0].T,
        aspect="auto",
        cmap="Greys",
        interpolation="nearest",
        extent=(h.times[0], h.times[-1], h.sections - 0.5, -0.5),
    )
    ax.set_ylabel(f"{backend}\nleft leg")

# %%
# The left legs' gait diagrams, from the same random start.
axes[-1, 0].set_xlabel("time [s]")
fig.tight_layout()
