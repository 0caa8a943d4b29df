// The native mechanics backend (mechanics.hpp): stage 3 of a step with the library's own
// dynamics (MODEL.md 1-5): the loads of every body at t, each with its Jacobian, then the
// chosen integrator, then the planted legs.
#include <cmath>

#include "world_impl.hpp"

namespace millipede {

namespace {

class NativeMechanics final : public Mechanics {
 public:
  void add_obstacle(const Shape&) override {}  // World's ObstacleSet is what the loads read
  void add_body(Millipede::Impl&) override {}
  void step(World::Impl& w) override;
};

void NativeMechanics::step(World::Impl& w) {
  const WorldParams& p = w.params;
  const bool is_explicit = p.integrator == Integrator::explicit_euler;
  // millipedes touch each other: node spheres, found on the state at the start of the
  // step (a pair of bodies whose bounding boxes do not meet is skipped)
  if (w.creatures.size() > 1) {
    for (std::size_t a = 0; a < w.creatures.size(); ++a) w.body(a).touches.clear();
    for (std::size_t a = 0; a < w.creatures.size(); ++a) {
      for (std::size_t b = a + 1; b < w.creatures.size(); ++b) {
        Millipede::Impl& A = w.body(a);
        Millipede::Impl& B = w.body(b);
        const double reach = A.model.radius + B.model.radius;
        Eigen::Vector3d alo = A.state.x[0], ahi = alo, blo = B.state.x[0], bhi = blo;
        for (const auto& x : A.state.x) alo = alo.cwiseMin(x), ahi = ahi.cwiseMax(x);
        for (const auto& x : B.state.x) blo = blo.cwiseMin(x), bhi = bhi.cwiseMax(x);
        if ((alo.array() > bhi.array() + reach).any() || (blo.array() > ahi.array() + reach).any()) continue;
        for (int i = 0; i < A.model.n; ++i) {
          for (int j = 0; j < B.model.n; ++j) {
            const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
            if ((A.state.x[ui] - B.state.x[uj]).squaredNorm() >= reach * reach) continue;
            if (A.touches.size() < A.touches.capacity()) A.touches.push_back({i, B.state.x[uj], B.state.v[uj], reach});
            if (B.touches.size() < B.touches.capacity()) B.touches.push_back({j, A.state.x[ui], A.state.v[ui], reach});
          }
        }
      }
    }
  }
  for (std::size_t k = 0; k < w.creatures.size(); ++k) {
    Millipede::Impl& c = w.body(k);

    // 3a. loads
    start_loads(c.model, p.gravity, c.loads);
    add_bending_forces(c.model, c.state, c.loads);
    if (w.ground.enabled) {  // with no ground a foot has nothing to push on
      add_leg_loads(c.legs, c.model, c.state, p.dt, is_explicit, c.leg_scratch, c.leg_state,
                    c.loads);
    }
    add_ground_contacts(w.ground, c.model, c.state, p.dt, is_explicit, c.loads);
    bool hit = add_obstacle_contacts(w.obstacles, c.near_obstacles, w.ground, c.model, c.state, p.dt, is_explicit,
                                     c.loads);
    // the other millipedes: a penalty between node spheres (the ground's contact
    // parameters), the other node held where it was at the start of the step
    for (const auto& t : c.touches) {
      const auto i = static_cast<std::size_t>(t.node);
      Eigen::Vector3d d = c.state.x[i] - t.other_x;
      const double l = d.norm();
      if (!(l > 0.0)) continue;
      const Eigen::Vector3d dir = d / l;
      const double depth = t.reach - l;
      const double fn = w.ground.stiffness * depth - w.ground.damping * dir.dot(c.state.v[i] - t.other_v);
      if (fn <= 0.0) continue;
      c.loads.f[i] += fn * dir;
      const Eigen::Matrix3d P = dir * dir.transpose();
      c.loads.add_jacobian(t.node, w.ground.stiffness * P, w.ground.damping * P);
    }
    if (c.legs.enabled && !c.near_obstacles.empty()) {
      // rigid legs pressed against an obstacle push their node back
      for (int node = 0; node < c.model.n; ++node) {
        int count = 0;
        const int* ids = c.leg_scratch.section_near(node, count);
        if (count == 0) continue;
        for (int side = 0; side < 2; ++side) {
          const auto j = static_cast<std::size_t>(2 * node + side);
          hit = add_leg_obstacle_contact(w.obstacles, ids, count, w.ground, c.model, node, c.leg_scratch.hip[j],
                                         c.leg_scratch.next_foot[j], c.legs.radius,
                                         c.state.v[static_cast<std::size_t>(node)], p.dt, is_explicit, c.loads) ||
                hit;
        }
      }
    }
    c.step_hit = hit;

    // 3b. integrate
    bool solved = true;
    switch (p.integrator) {
      case Integrator::implicit:
        solved = step_implicit(c.model, c.loads, p.dt, c.state, c.ws, p.implicit_bending);
        break;
      case Integrator::implicit_scalar:
        solved = step_implicit_scalar(c.model, c.loads, p.dt, c.state, c.ws);
        break;
      case Integrator::explicit_euler: solved = step_explicit(c.model, c.loads, p.dt, c.state, c.ws); break;
      case Integrator::bdf2: solved = step_bdf2(c.model, c.loads, p.dt, c.state, c.history, c.ws); break;
    }

    // 3c. planted legs after the step: their angles from their feet, slipping feet slid
    update_planted_legs(c.legs, p.dt, w.ground, w.obstacles, c.leg_scratch, c.state, c.leg_state);
    c.step_solved = solved;
  }
}

}  // namespace

std::unique_ptr<Mechanics> make_native_mechanics() { return std::make_unique<NativeMechanics>(); }

std::unique_ptr<Mechanics> make_mechanics(const WorldParams& params, const GroundModel& ground) {
#ifdef MILLIPEDE_HAS_BULLET
  if (params.backend == Backend::bullet) return make_bullet_mechanics(params, ground);
#else
  (void)ground;
#endif
  (void)params;
  return make_native_mechanics();
}

}  // namespace millipede
