"""
The first walk
==============

A millipede from a random leg start finds its metachronal wave (examples/cpp/walk.cpp).
"""

import millipede as mp
from millipede import analysis, gait

world = mp.World(mp.WorldParams(seed=1))
m = world.add_millipede(random_legs=True, brain=False)  # random leg states, walk straight on
rec = world.add_recorder(0, every=5, seconds=10.0)  # a sample every 5 steps, room for 10 s
world.run(10.0)  # 10 simulated seconds (round(10 / dt) steps)
s = analysis.summary(gait.history_of(rec))  # speeds in body lengths of this millipede's links
print(
    f"t = {world.time:.1f} s: head at x = {m.positions[0, 0]:.3f} m; wave R (left / right) = "
    f"{s['R_left']:.2f} / {s['R_right']:.2f}, {s['direction_left']}, converged after "
    f"{s['convergence_cycles']} cycles"
)
rec.save("walk.npz")  # the recording, with the world's spec: mp.Recording.load("walk.npz")

# %%
# The gait diagram: one row per leg (left side, head at the top), black while the foot is
# planted. From the random start, diagonal stripes form: the direct metachronal wave,
# running from tail to head.
import matplotlib.pyplot as plt

h = gait.history_of(rec)
fig, ax = plt.subplots(figsize=(9, 3.2))
ax.imshow(
    h.leg_stance[:, :, 0].T,
    aspect="auto",
    cmap="Greys",
    interpolation="nearest",
    extent=(h.times[0], h.times[-1], h.sections - 0.5, -0.5),
)
ax.set_xlabel("time [s]")
ax.set_ylabel("left leg (0 = head)")
ax.set_title(f"walk from a random start: R = {s['R_left']:.2f}")
fig.tight_layout()
