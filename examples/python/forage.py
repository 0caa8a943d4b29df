"""A millipede with a brain smells food, turns toward it and eats it (an obstacle stands beside the way)."""

import millipede as mp

world = mp.World(mp.WorldParams(seed=2))
world.add_obstacle(mp.Cylinder(center=(0.08, 0.1, 0.02), radius=0.02, height=0.04))  # beside the way
world.add_food((0.25, 0.15))
m = world.add_millipede(random_legs=True)  # brain=True: random_walk < track_food < avoid_obstacle
for _ in range(300):
    world.step(100)
    if world.events:
        break
print(f"t = {world.time:.1f} s, mode {m.brain_mode}, events {world.events}")
