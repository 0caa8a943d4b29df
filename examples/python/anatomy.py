"""
The body, its legs and its antennas
===================================

A millipede from above and from the side, mid-walk: the nodes (mass points, node 0 the
head) joined by spring-dampers, two rigid legs per section (planted feet black, swinging
ones open), and the two antennas at the head. The geometry is the library's own
(``Millipede.positions``, ``Millipede.leg_geometry``, ``Millipede.leg_stance``).
"""

import matplotlib.pyplot as plt
import numpy as np

import millipede as mp

world = mp.World(mp.WorldParams(seed=1))
m = world.add_millipede(random_legs=True, brain=False)
world.run(6.0)  # the wave has formed
p = m.params
x = m.positions
hips, feet = m.leg_geometry()
stance = m.leg_stance
print(f"{p.segments} sections, {2 * p.segments} legs of {p.leg_length * 100:.0f} cm; {stance.sum()} feet planted")

# %%
# From above (x along the body) and from the side.
fig, (top, side) = plt.subplots(2, 1, figsize=(9, 6), gridspec_kw={"height_ratios": [2, 1]})
for ax, (i, j) in ((top, (0, 1)), (side, (0, 2))):
    for k in range(p.segments):
        for s in (0, 1):
            ax.plot([hips[k, s, i], feet[k, s, i]], [hips[k, s, j], feet[k, s, j]], color="0.4", lw=1)
            planted = stance[k, s]
            ax.plot(feet[k, s, i], feet[k, s, j], "o", ms=4, mfc="k" if planted else "w", mec="k")
    ax.plot(x[:, i], x[:, j], "-", color="tab:brown", lw=3, solid_capstyle="round")
    ax.plot(x[0, i], x[0, j], "o", color="tab:red", ms=7, label="head (node 0)")
heading = np.arctan2(x[0, 1] - x[1, 1], x[0, 0] - x[1, 0])
for sign in (1, -1):
    a = heading + sign * p.antenna_angle
    top.plot(
        [x[0, 0], x[0, 0] + p.antenna_length * np.cos(a)],
        [x[0, 1], x[0, 1] + p.antenna_length * np.sin(a)],
        color="tab:green",
        lw=1.5,
    )
top.set_aspect("equal")
top.set_ylabel("y [m]")
top.legend(loc="upper left")
top.set_title("from above: legs grey, feet planted black, antennas green")
side.axhline(0.0, color="0.7", lw=1)
side.set_ylim(-0.002, 0.014)
side.set_xlabel("x [m]")
side.set_ylabel("z [m]")
fig.tight_layout()
