"""
Gears
=====

``Millipede.set_gear(duty)`` shifts gear while walking: it sets the legs' nominal duty
factor (the fraction of a cycle a foot is planted) through the push and swing speeds,
their sum held. A lower duty is a faster gear. The default creature holds its wave in every
gear: below its own gear (0.75) rule E, rule W and the swinging sections' headings follow the
duty (MODEL.md 3, "The fast gears' rules"). The wave re-forms within a few cycles of each
change.
"""

import matplotlib.pyplot as plt
import numpy as np

import millipede as mp
from millipede import gait

gears = [(0.75, 10.0), (0.5, 10.0), (0.3, 10.0)]  # (duty, seconds)

# the gait study's run: each gear's measured duty, coherence R and speed over its second half
result = gait.gear_change_run(mp.MillipedeParams(), seed=3, gears=gears)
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
m = world.add_millipede(random_legs=True, brain=False)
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
ax.set_title("duty 0.75, 0.5, 0.3: stance black")
fig.tight_layout()


# %%
# A brain mode that shifts gear: while food is smelled it steers toward it (as track_food
# does) in the fast gear while the food is far, and in the default gear once it is near.
# ``BrainControl.set_gear`` is the mode's door to the gear; the mode ranks above track_food.
class Hurry(mp.BrainMode):
    name, priority = "hurry", 12  # above track_food (10), below avoid_obstacle (20)

    def wants_control(self, p):  # p: a millipede.Perception
        return p.smells_food

    def control(self, p, brain):  # brain: a millipede.BrainControl
        brain.set_gear(0.3 if p.food_distance > 0.12 else 0.75)
        brain.set_objective_turn(p.food_bearing)


def time_to_food(hurry: bool) -> float:
    w = mp.World(mp.WorldParams(seed=5))
    c = w.add_millipede(random_legs=True)  # brain=True
    if hurry:
        c.add_brain_mode(Hurry())
    w.add_food((0.25, 0.05))
    while w.food and w.time < 120.0:
        w.run(0.5)
    return w.time if not w.food else np.inf


plain, fast = time_to_food(False), time_to_food(True)
print(f"food 25 cm ahead eaten after {plain:.1f} s with the default brain, {fast:.1f} s with Hurry")
