// The Bullet mechanics backend (mechanics.hpp) over BulletMechanics (bullet_backend.hpp):
// stage 3 of a step for every millipede in one Bullet step.
#include "mechanics/bullet/bullet_world.hpp"
#include "world_impl.hpp"

namespace millipede {

namespace {

class BulletBackend final : public Mechanics {
 public:
  BulletBackend(const WorldParams& params, const GroundModel& ground) : bullet_(params, ground) {}
  void add_obstacle(const Shape& shape) override { bullet_.add_obstacle(shape); }
  void add_body(Millipede::Impl& body) override {
    bullet_.add_body(body.model, body.legs);
    steps_.emplace_back();
  }
  void step(World::Impl& w) override;

 private:
  BulletMechanics bullet_;
  std::vector<BulletBodyStep> steps_;  // (millipedes)
};

void BulletBackend::step(World::Impl& w) {
  for (std::size_t k = 0; k < w.creatures.size(); ++k) {
    Millipede::Impl& c = w.body(k);
    BulletBodyStep& b = steps_[k];
    b.model = &c.model;
    b.legs = &c.legs;
    b.state = &c.state;
    b.before = &c.leg_backup;  // the legs at t (the rules have moved the swinging ones on)
    b.legs_state = &c.leg_state;
  }
  bullet_.step(w.params.dt, steps_.data(), static_cast<int>(steps_.size()));
  for (std::size_t k = 0; k < w.creatures.size(); ++k) {
    w.body(k).step_hit = steps_[k].hit;
    w.body(k).step_solved = true;  // no linear system of ours to fail
  }
}

}  // namespace

std::unique_ptr<Mechanics> make_bullet_mechanics(const WorldParams& params, const GroundModel& ground) {
  return std::make_unique<BulletBackend>(params, ground);
}

}  // namespace millipede
