"""
A sweep and its plot
====================

``mp.sweep(run, grid, seeds)`` maps a run function over every combination of a grid and
seeds, on any executor (threads of this process by default: stepping releases the GIL),
and returns a table. Here: the gait's speed against the legs' push speed, from three
random starts each, with the gait study's own run function.
"""

import matplotlib.pyplot as plt

import millipede as mp
from millipede import gait

grid = {"push_speed": [0.6, 0.8, 1.0, 1.25, 1.5], "seconds": [8.0]}
table = mp.sweep(gait.sweep_run, grid, seeds=3, progress=False)
print(table[["push_speed", "seed", "duty", "R", "speed_bl_s"]].round(3).to_string(index=False))

# %%
# Mean and spread over the seeds.
stats = table.groupby("push_speed")["speed_bl_s"].agg(["mean", "min", "max"])
fig, ax = plt.subplots(figsize=(6, 4))
ax.errorbar(
    stats.index, stats["mean"], yerr=[stats["mean"] - stats["min"], stats["max"] - stats["mean"]], marker="o", capsize=3
)
ax.set_xlabel("push_speed [rad/s]")
ax.set_ylabel("speed [body lengths/s]")
ax.set_title("walking speed, 3 random starts each")
fig.tight_layout()
