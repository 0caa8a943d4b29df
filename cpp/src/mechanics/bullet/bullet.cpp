// The Bullet mechanics backend (mechanics.hpp) over BulletMechanics (bullet_world.hpp): the
// step of every millipede in one Bullet step.
#include "mechanics/bullet/bullet_world.hpp"
#include "mechanics/mechanics.hpp"

namespace millipede {

namespace {

class BulletBackend final : public Mechanics {
 public:
  explicit BulletBackend(const Scene& scene)
      : bullet_(*scene.params, *scene.ground), dt_(scene.params->dt), scene_(scene) {}
  void add_obstacle(const Shape& shape) override { bullet_.add_obstacle(shape); }
  void add_body(const BodyIn& in, const BodyOut& out) override {
    bullet_.add_body(*in.model, *in.legs, *out.state);
    steps_.emplace_back();
  }
  void step(int first, int count, const BodyIn* in, BodyOut* out) override;

 private:
  BulletMechanics bullet_;
  double dt_;
  Scene scene_;
  std::vector<BulletBodyStep> steps_;  // (millipedes)
};

void BulletBackend::step(int first, int count, const BodyIn* in, BodyOut* out) {
  for (int k = first; k < first + count; ++k) {
    BulletBodyStep& b = steps_[static_cast<std::size_t>(k)];
    b.model = in[k].model;
    b.legs = in[k].legs;
    b.state = out[k].state;
    b.theta_at_t = in[k].theta_at_t;  // the legs at t (the rules have moved the swinging ones on)
    b.legs_state = out[k].legs;
  }
  bullet_.step(dt_, steps_.data() + first, count);  // (first is 0: one step of every body)
  for (int k = first; k < first + count; ++k) {
    out[k].hit = steps_[static_cast<std::size_t>(k)].hit;
    out[k].solved = true;  // no linear system of ours to fail
  }
  if (*scene_.profiling) scene_.profile->motor_capped += bullet_.motor_capped();
}

}  // namespace

std::unique_ptr<Mechanics> make_bullet_mechanics(const Scene& scene) { return std::make_unique<BulletBackend>(scene); }

}  // namespace millipede
