"""
Gears
=====

``Millipede.set_gear(duty)`` shifts gear while walking: it sets the legs' nominal duty
factor (the fraction of a cycle a foot is planted) through the push and swing speeds,
their sum held. A lower duty is a faster gear. The wave re-forms within a few cycles of
each change. The fast gears need the gear rules: E firing at a fraction of the gap the
legs would have side by side (``sense_fraction``), and swinging sections turning only part
of the way to their front link (``swing_heading_link``); docs/gait.md, "Gears".
"""

import matplotlib.pyplot as plt

import millipede as mp
from millipede import gait

gears = [(0.75, 10.0), (0.5, 10.0), (0.4, 10.0)]  # (duty, seconds)
p = mp.MillipedeParams(sense_fraction=0.4, swing_heading_link=0.3)  # the gear rules

# the gait study's run: each gear's measured duty, coherence R and speed over its second half
result = gait.gear_change_run(p, seed=3, gears=gears)
for s in result["stretches"]:
    print(
        f"duty set {s['duty_set']:.2f}: measured {s['duty']:.2f}, R {s['R']:.2f}, "
        f"speed {s['speed_bl_cycle']:.3f} body lengths a cycle"
    )
print("cycles to recover R >= 0.9 after each change:", result["recovery_cycles"])

# %%
# The same walk, recorded, drawn as a gait diagram of the left legs (the dashed lines: the
# shifts).
world = mp.World(mp.WorldParams(seed=3))
m = world.add_millipede(p, random_legs=True, brain=False)
rec = world.add_recorder(0, every=5, seconds=31.0)
shifts = []
for duty, seconds in gears:
    m.set_gear(duty)
    shifts.append(world.time)
    world.run(seconds)
h = gait.history_of(rec)
fig, ax = plt.subplots(figsize=(10, 3.2))
ax.imshow(
    h.leg_stance[:, :, 0].T,
    aspect="auto",
    cmap="Greys",
    interpolation="nearest",
    extent=(h.times[0], h.times[-1], h.sections - 0.5, -0.5),
)
for t in shifts[1:]:
    ax.axvline(t, color="tab:red", linestyle="--")
ax.set_xlabel("time [s]")
ax.set_ylabel("left leg (0 = head)")
ax.set_title("duty 0.75, 0.5, 0.4: stance black")
fig.tight_layout()
