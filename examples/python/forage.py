"""A millipede with a brain smells food, turns toward it and eats it (an obstacle stands beside the way)."""

import millipede as mp

world = mp.World(mp.WorldParams(seed=2))
world.add_obstacle(mp.Cylinder(center=(0.08, 0.1, 0.02), radius=0.02, height=0.04))  # beside the way
world.add_food((0.25, 0.15))
m = world.add_millipede(random_legs=True)  # brain=True: random_walk < track_food < avoid_obstacle
while world.time < 60.0 and not world.events:
    world.run(0.2)  # 0.2 simulated seconds at a time, until it has eaten
print(f"t = {world.time:.1f} s, mode {m.brain_mode}, events {world.events}")
mp.save_scenario(world, "forage_after.toml")  # the world as it is now (with its state): mp.load_scenario
