"""A millipede from a random leg start finds its metachronal wave (examples/cpp/walk.cpp)."""

import millipede as mp
from millipede import analysis, gait

world = mp.World(mp.WorldParams(seed=1))
m = world.add_millipede(random_legs=True, brain=False)  # random leg states, walk straight on
rec = world.add_recorder(0, every=5, seconds=10.0)
world.step(10_000)  # 10 s
s = analysis.summary(gait.history_of(rec, m.params.segment_length))
print(f"t = {world.time:.1f} s: head at x = {m.positions[0, 0]:.3f} m; wave R = {s['R_left']:.2f} / "
      f"{s['R_right']:.2f}, {s['direction_left']}, converged after {s['convergence_cycles']} cycles")
