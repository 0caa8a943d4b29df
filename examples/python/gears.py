"""
Gears
=====

``Millipede.set_gear(duty)`` shifts gear while walking: it sets the legs' nominal duty
factor (the fraction of a cycle a foot is planted) through the push and swing speeds,
their sum held. A lower duty is a faster gear. The wave re-forms within a few cycles of
each change.
"""

import matplotlib.pyplot as plt

import millipede as mp
from millipede import analysis, gait

world = mp.World(mp.WorldParams(seed=3))
m = world.add_millipede(random_legs=True, brain=False)
rec = world.add_recorder(0, every=5, seconds=31.0)
gears = [(0.75, 10.0), (0.5, 10.0), (0.35, 10.0)]
bounds = []
for duty, seconds in gears:
    m.set_gear(duty)
    t0 = world.time
    world.run(seconds)
    bounds.append((t0, world.time))
h = gait.history_of(rec)
for (duty, _), (t0, t1) in zip(gears, bounds):
    x0 = m.params.segment_length  # speeds below in body lengths (of this body's links)
    sel = (h.times >= 0.5 * (t0 + t1)) & (h.times <= t1)
    part = analysis.GaitHistory(
        times=h.times[sel],
        leg_stance=h.leg_stance[sel],
        leg_angles=h.leg_angles[sel],
        positions=h.positions[sel],
        collisions=h.collisions[sel],
        segment_length=x0,
    )
    print(
        f"duty set {duty:.2f}: measured {analysis.duty_factor(part).mean:.2f}, "
        f"R {analysis.coherence(part, 0).R:.2f}, speed {analysis.speed(part).body_lengths_per_s:.2f} body lengths/s"
    )

# %%
# The gait diagram of the left legs through the three gears (the dashed lines: the shifts).
fig, ax = plt.subplots(figsize=(10, 3.2))
ax.imshow(
    h.leg_stance[:, :, 0].T,
    aspect="auto",
    cmap="Greys",
    interpolation="nearest",
    extent=(h.times[0], h.times[-1], h.sections - 0.5, -0.5),
)
for t0, _ in bounds[1:]:
    ax.axvline(t0, color="tab:red", linestyle="--")
ax.set_xlabel("time [s]")
ax.set_ylabel("left leg (0 = head)")
ax.set_title("duty 0.75, 0.5, 0.35: stance black")
fig.tight_layout()
