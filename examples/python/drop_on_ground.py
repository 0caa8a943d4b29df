"""
A body dropped on the ground
============================

A 20-node body dropped from 5 cm comes to rest on the ground (examples/cpp/drop_on_ground.cpp).
"""

import millipede as mp

world = mp.World()  # default WorldParams: dt = 2 ms, implicit, gravity, ground
body = world.add_millipede(mp.MillipedeParams(legs=False), position=(0.0, 0.0, 0.05))
world.run(1.5)  # 1.5 simulated seconds
e = body.energy()
print(
    f"millipede {mp.__version__}: t = {world.time:.3f} s, head height {body.positions[0, 2]:.5f} m, "
    f"kinetic energy {e.kinetic:.3g} J"
)
