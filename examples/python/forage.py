"""
Foraging: smell, turn, eat
==========================

A millipede with a brain smells food, turns toward it and eats it (an obstacle stands beside the way).
"""

import millipede as mp

world = mp.World(mp.WorldParams(seed=2))
world.add_obstacle(mp.Cylinder(center=(0.08, 0.1, 0.02), radius=0.02, height=0.04))  # beside the way
world.add_food((0.25, 0.15))
m = world.add_millipede(random_legs=True)  # brain=True: random_walk < track_food < avoid_obstacle
rec = world.add_recorder(0, every=10, seconds=60.0)
while world.time < 60.0 and not world.events:
    world.run(0.2)  # 0.2 simulated seconds at a time, until it has eaten
print(f"t = {world.time:.1f} s, mode {m.brain_mode}, events {world.events}")
mp.save_scenario(world, "forage_after.toml")  # the world as it is now (with its state): mp.load_scenario

# %%
# The head's path from above, coloured by the brain mode in control.
import matplotlib.pyplot as plt

head = rec.positions[:, 0, :2]  # (samples, nodes, 3): node 0 is the head
modes = rec.brain_modes  # an index into rec.brain_mode_names per sample
fig, ax = plt.subplots(figsize=(6, 5))
ax.add_patch(plt.Circle((0.08, 0.1), 0.02, color="0.6"))
ax.plot(0.25, 0.15, "g*", markersize=14, label="food")
sc = ax.scatter(head[:, 0], head[:, 1], c=modes, s=4, cmap="viridis")
ax.set_aspect("equal")
ax.set_xlabel("x [m]")
ax.set_ylabel("y [m]")
ax.legend(loc="upper left")
ax.set_title("the head's path, coloured by brain mode")
fig.tight_layout()
