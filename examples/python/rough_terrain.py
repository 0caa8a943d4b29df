"""
Rough terrain
=============

A height field (``World.set_height_field``) instead of the plane: a grid of heights,
bilinear in between. The millipede walks over random bumps a few millimetres high; its
legs plant on the ground below each foot.
"""

import matplotlib.pyplot as plt
import numpy as np

import millipede as mp

rng = np.random.default_rng(0)
spacing = 0.01  # a 1 cm grid
n = 81  # 0.8 m square
bumps = rng.normal(0.0, 1.0, (n, n))
kernel = np.ones(5) / 5  # smooth the noise over 5 cm
for axis in (0, 1):
    bumps = np.apply_along_axis(lambda r: np.convolve(r, kernel, mode="same"), axis, bumps)
heights = 0.004 * bumps / np.abs(bumps).max()  # up to 4 mm
world = mp.World(mp.WorldParams(seed=1))
world.set_height_field(heights, spacing, origin=(-0.2, -0.4))  # before adding millipedes
m = world.add_millipede(random_legs=True, brain=False)
rec = world.add_recorder(0, every=10, seconds=20.0)
world.run(20.0)
print(
    f"t = {world.time:.1f} s: head at ({m.positions[0, 0]:.3f}, {m.positions[0, 1]:.3f}) m, "
    f"ground there {world.ground_height_at(m.positions[0, 0], m.positions[0, 1]) * 1000:.2f} mm"
)

# %%
# The terrain from above, and the head's path over it.
fig, ax = plt.subplots(figsize=(6.5, 5))
im = ax.imshow(
    heights * 1000,
    origin="lower",
    cmap="terrain",
    extent=(-0.2, -0.2 + (n - 1) * spacing, -0.4, -0.4 + (n - 1) * spacing),
)
fig.colorbar(im, label="height [mm]")
ax.plot(rec.positions[:, 0, 0], rec.positions[:, 0, 1], "k-", lw=1.5, label="head")
ax.set_xlabel("x [m]")
ax.set_ylabel("y [m]")
ax.legend()
fig.tight_layout()
