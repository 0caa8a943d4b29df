"""
A brain mode of your own
========================

A Python brain mode competes with the built-in ones (random_walk 0, track_food 10,
avoid_obstacle 20) by its priority; at each control tick (20 ms) the highest-priority mode
that wants control steers. This one keeps the millipede on a leash: beyond 12 cm from home
it turns back toward it.
"""

import matplotlib.pyplot as plt
import numpy as np

import millipede as mp


class Leash(mp.BrainMode):
    name, priority = "leash", 15  # above track_food, below avoid_obstacle

    def wants_control(self, p):  # p: a millipede.Perception
        return p.home_distance > 0.12

    def control(self, p, brain):  # brain: a millipede.BrainControl
        brain.set_objective_turn(p.home_bearing)  # turn toward home [rad, + = left]


world = mp.World(mp.WorldParams(seed=4))
m = world.add_millipede(random_legs=True)  # brain=True
m.add_brain_mode(Leash())
rec = world.add_recorder(0, every=10, seconds=90.0)
world.run(90.0)
r = np.hypot(rec.positions[:, 0, 0], rec.positions[:, 0, 1])
names = rec.brain_mode_names
share = {n: float(np.mean(rec.brain_modes == i)) for i, n in enumerate(names)}
print(
    f"farthest from home {r.max():.3f} m; time in each mode: "
    + ", ".join(f"{n} {100 * v:.0f}%" for n, v in share.items() if v)
)

# %%
# The head's path, coloured by the mode in control; the circle is the leash.
fig, ax = plt.subplots(figsize=(5.5, 5))
for i, n in enumerate(names):
    sel = rec.brain_modes == i
    if sel.any():
        ax.plot(rec.positions[sel, 0, 0], rec.positions[sel, 0, 1], ".", ms=2, label=n)
ax.add_patch(plt.Circle((0, 0), 0.12, fill=False, ls="--", color="k"))
ax.set_aspect("equal")
ax.set_xlabel("x [m]")
ax.set_ylabel("y [m]")
ax.legend(markerscale=6)
fig.tight_layout()
