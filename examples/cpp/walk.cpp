// A millipede from a random leg start finds its metachronal wave (examples/python/walk.py).
#include <cstdio>

#include <millipede/millipede.hpp>

int main() {
  millipede::WorldParams wp;
  wp.seed = 1;
  millipede::World world(wp);
  millipede::Placement start;
  start.random_legs = true;  // every leg's angle and state drawn from the seeded stream
  start.brain = false;       // walk straight on
  millipede::Millipede& m = world.add_millipede(millipede::MillipedeParams{}, start);
  millipede::Recorder& rec = world.add_recorder(0, /*every=*/5, /*seconds=*/10.0);
  world.run(10.0);  // 10 simulated seconds: round(10 / dt) steps
  int planted = 0;
  for (int j = 0; j < 2 * m.segments(); ++j) planted += m.leg_stance_data()[j];
  std::printf("t = %.1f s: head at x = %.3f m, %d of %d feet planted, %zu samples recorded\n", world.time(),
              m.positions()(0, 0), planted, 2 * m.segments(), rec.samples());
  return m.positions()(0, 0) > 0.1 ? 0 : 1;
}
