"""
The centipede
=============

The same local rules with the yield reversed (``wave="retrograde"``) and the two legs of a
section in antiphase (``pairing="antiphase"``) give a centipede's gait: a retrograde wave,
running from head to tail, its two sides half a cycle apart.
"""

import matplotlib.pyplot as plt

import millipede as mp
from millipede import analysis, gait

world = mp.World(mp.WorldParams(seed=1))
p = mp.MillipedeParams(wave="retrograde", pairing="antiphase")
m = world.add_millipede(p, random_legs=True, brain=False)
rec = world.add_recorder(0, every=5, seconds=20.0)
world.run(20.0)
s = analysis.summary(gait.history_of(rec))
print(
    f"R {s['R_left']:.2f} / {s['R_right']:.2f}, {s['direction_left']} / {s['direction_right']}, "
    f"left-right phase {s['left_right_median_abs_phase']:.2f} cycle"
)

# %%
# Left and right legs over the last 6 s: the stripes slope the other way than a
# millipede's, and the two sides alternate.
h = gait.history_of(rec)
last = h.times >= h.times[-1] - 6.0
fig, axes = plt.subplots(2, 1, figsize=(9, 4.5), sharex=True)
for side, ax in enumerate(axes):
    ax.imshow(
        h.leg_stance[last, :, side].T,
        aspect="auto",
        cmap="Greys",
        interpolation="nearest",
        extent=(h.times[last][0], h.times[-1], h.sections - 0.5, -0.5),
    )
    ax.set_ylabel(["left", "right"][side] + " leg")
axes[-1].set_xlabel("time [s]")
fig.suptitle("a centipede's retrograde wave, sides in antiphase")
fig.tight_layout()
