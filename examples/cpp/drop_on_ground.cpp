// A 20-node body dropped from 5 cm comes to rest on the ground (examples/python/drop_on_ground.py).
#include <cstdio>

#include <millipede/millipede.hpp>

int main() {
  millipede::World world;  // default WorldParams: dt = 2 ms, implicit, gravity, ground
  millipede::Placement start;
  start.height = 0.05;
  millipede::MillipedeParams body_only;
  body_only.legs = false;  // the body alone
  millipede::Millipede& body = world.add_millipede(body_only, start);
  world.run(1.5);  // 1.5 simulated seconds
  const millipede::Energy e = body.energy();
  std::printf("millipede %s: t = %.3f s, head height %.5f m, kinetic energy %.3g J\n", millipede::version, world.time(),
              body.positions()(0, 2), e.kinetic);
  return body.positions()(0, 2) > 0.0 ? 0 : 1;
}
