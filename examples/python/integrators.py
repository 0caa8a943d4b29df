"""
Integrators compared
====================

The same walk from the same random start under each of the four integrators: backward
Euler with the full spring Jacobian (``"implicit"``, the default), second-order BDF
(``"bdf2"``), the source paper's scalar scheme (``"implicit_scalar"``) and symplectic Euler
(``"explicit"``). Each at the default dt = 2 ms.
"""

import time

import matplotlib.pyplot as plt

import millipede as mp
from millipede import analysis, gait

fig, ax = plt.subplots(figsize=(7, 4))
for integrator in ["implicit", "bdf2", "implicit_scalar", "explicit"]:
    world = mp.World(mp.WorldParams(seed=1, integrator=integrator))
    m = world.add_millipede(random_legs=True, brain=False)
    rec = world.add_recorder(0, every=5, seconds=15.0)
    start = time.perf_counter()
    world.run(15.0)
    wall = time.perf_counter() - start
    s = analysis.summary(gait.history_of(rec))
    print(
        f"{integrator:16s} speed {s['speed_body_lengths_per_s']:.3f} body lengths/s, "
        f"R {min(s['R_left'], s['R_right']):.2f}, {15.0 / wall:.0f}x real time"
    )
    ax.plot(rec.times, rec.positions[:, 0, 0], label=integrator)

# %%
# The head's x against time: the four agree on the gait, and differ in the last digits of
# the speed.
ax.set_xlabel("time [s]")
ax.set_ylabel("head x [m]")
ax.legend()
fig.tight_layout()
