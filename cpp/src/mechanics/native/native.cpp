// The native mechanics backend (mechanics.hpp): stage 3 of a step with the library's own
// dynamics (MODEL.md 1-5): the loads of every body at t, each with its Jacobian, then the
// chosen integrator, then the planted legs.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mechanics/native/obstacle_contacts.hpp"
#include "world_impl.hpp"

namespace millipede {

namespace {

// The first n nodes' positions and velocities, and under bdf2 its history, from one body
// state to another (the state before the solve, kept and put back).
void copy_body(const BodyState& from, const BodyHistory& from_history, BodyState& to, BodyHistory& to_history,
               std::size_t n, bool history) {
  std::copy_n(from.x.begin(), n, to.x.begin());
  std::copy_n(from.v.begin(), n, to.v.begin());
  if (!history) return;
  std::copy_n(from_history.dx.begin(), n, to_history.dx.begin());
  std::copy_n(from_history.dv.begin(), n, to_history.dv.begin());
  to_history.valid = from_history.valid;
}

class NativeMechanics final : public Mechanics {
 public:
  void add_obstacle(const Shape&) override {}  // World's ObstacleSet is what the loads read
  void add_body(Millipede::Impl&) override {}
  // (World steps the native backend body by body: its bodies share one scratch)
  void step(World::Impl&) override { throw std::logic_error("NativeMechanics::step: use prepare and step_body"); }
  bool steps_each_body() const override { return true; }
  void prepare(World::Impl& w) override;
  void step_body(World::Impl& w, std::size_t k) override;
};

void NativeMechanics::prepare(World::Impl& w) {
  // millipedes touch each other: node spheres, found on the state at the start of the
  // step. The pairs (a, b > a) in increasing order, as a loop over every pair takes them,
  // but only those the grid of stage 1 proposes (near.cpp): a pair of bodies whose
  // bounding boxes do not meet is skipped, as before, by the same test
  if (w.creatures.size() > 1) {
    // (only the bodies given contacts in the last step have any to clear, and the box tests
    // read the world's arrays: a body far from all others is not touched here)
    for (int a : w.touched) w.body(static_cast<std::size_t>(a)).touches.clear();
    w.touched.clear();
    auto touch = [&](std::size_t k, Millipede::Impl& c, const Millipede::Impl::Touch& t) {
      if (c.touches.size() >= c.touches.capacity()) return;
      if (c.touches.empty()) w.touched.push_back(static_cast<int>(k));
      c.touches.push_back(t);
    };
    for (std::size_t a = 0; a < w.creatures.size(); ++a) {
      bodies_near(w, a);
      for (int near_b : w.neighbours) {
        const auto b = static_cast<std::size_t>(near_b);
        if (b <= a) continue;
        const double reach = w.body_radius[a] + w.body_radius[b];
        const Eigen::Vector3d &alo = w.body_lo[a], &ahi = w.body_hi[a], &blo = w.body_lo[b], &bhi = w.body_hi[b];
        if ((alo.array() > bhi.array() + reach).any() || (blo.array() > ahi.array() + reach).any()) continue;
        Millipede::Impl& A = w.body(a);
        Millipede::Impl& B = w.body(b);
        for (int i = 0; i < A.model.n; ++i) {
          for (int j = 0; j < B.model.n; ++j) {
            const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
            if ((A.state.x[ui] - B.state.x[uj]).squaredNorm() >= reach * reach) continue;
            touch(a, A, {i, B.state.x[uj], B.state.v[uj], reach});
            touch(b, B, {j, A.state.x[ui], A.state.v[ui], reach});
          }
        }
      }
    }
  }
}

void NativeMechanics::step_body(World::Impl& w, std::size_t k) {
  const WorldParams& p = w.params;
  const bool is_explicit = p.integrator == Integrator::explicit_euler;
  Stopwatch sw(w.profiling);  // stages 3a-3c of World::profile
  {
    Millipede::Impl& c = w.body(k);

    // 3a. loads
    start_loads(c.model, p.gravity, w.loads);
    add_bending_forces(c.model, c.state, w.loads);
    if (w.ground.enabled) {  // with no ground a foot has nothing to push on
      w.leg_scratch.slip_euler = p.integrator != Integrator::bdf2;
      add_leg_loads(c.legs, c.model, c.state, p.dt, is_explicit, w.leg_scratch, c.leg_state,
                    w.loads);
    }
    add_ground_contacts(w.ground, c.model, c.state, p.dt, is_explicit, w.loads);
    w.speculative.clear();
    SpeculativeContacts* speculative = is_explicit ? nullptr : &w.speculative;
    bool hit = add_obstacle_contacts(w.obstacles, c.near_obstacles, w.ground, c.model, c.state, p.dt, is_explicit,
                                     w.loads, speculative);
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
      w.loads.f[i] += fn * dir;
      const Eigen::Matrix3d P = dir * dir.transpose();
      w.loads.add_jacobian(t.node, w.ground.stiffness * P, w.ground.damping * P);
    }
    if (c.legs.enabled && !c.near_obstacles.empty()) {
      // rigid legs pressed against an obstacle push their node back
      for (int node = 0; node < c.model.n; ++node) {
        int count = 0;
        const int* ids = w.leg_scratch.section_near(node, count);
        if (count == 0) continue;
        for (int side = 0; side < 2; ++side) {
          const auto j = static_cast<std::size_t>(2 * node + side);
          hit = add_leg_obstacle_contact(w.obstacles, ids, count, w.ground, c.model, node, w.leg_scratch.hip[j],
                                         w.leg_scratch.next_foot[j], c.legs.radius,
                                         c.state.v[static_cast<std::size_t>(node)], p.dt, is_explicit, w.loads,
                                         speculative, !c.leg_state.stance[j]) ||
                hit;
        }
      }
    }
    c.step_hit = hit;
    sw.lap(w.profile.loads);

    // 3b. integrate
    const auto n = static_cast<std::size_t>(c.model.n);
    const bool bdf2 = p.integrator == Integrator::bdf2;
    const bool speculating = !w.speculative.empty();
    // the state before the solve, to solve again from it
    if (speculating) copy_body(c.state, c.history, w.presolve, w.presolve_history, n, bdf2);
    auto solve = [&]() {
      switch (p.integrator) {
        case Integrator::implicit: return step_implicit(c.model, w.loads, p.dt, c.state, w.ws, p.implicit_bending);
        case Integrator::implicit_scalar: return step_implicit_scalar(c.model, w.loads, p.dt, c.state, w.ws);
        case Integrator::explicit_euler: return step_explicit(c.model, w.loads, p.dt, c.state, w.ws);
        case Integrator::bdf2: return step_bdf2(c.model, w.loads, p.dt, c.state, c.history, w.ws);
      }
      return true;
    };
    bool solved = solve();
    // The speculative contacts after the solve (obstacles.hpp): one that acts but ends the
    // step outside the obstacle, or whose force there would pull (the penalty, linearised,
    // drew the node on to an obstacle it did not reach), is taken out; one withheld that
    // ends in contact with a force that pushes (the node did not leave as predicted) is put
    // in; and the step solved again from the same state (a few rounds at most). If the
    // rounds run out with the last solve unchecked, every one that ends in contact acts
    // (solved once more): no contact missed.
    auto restart = [&]() {
      copy_body(w.presolve, w.presolve_history, c.state, c.history, n, bdf2);
      return solve();
    };
    auto end_depth = [&](const SpeculativeContact& s) {
      const auto i = static_cast<std::size_t>(s.node);
      return speculative_depth(w.obstacles, s, c.state.x[i] - w.presolve.x[i]);
    };
    auto set_active = [&](SpeculativeContact& s, bool on) {
      const auto i = static_cast<std::size_t>(s.node);
      const double sign = on ? 1.0 : -1.0;
      s.active = on;
      w.loads.f[i] += sign * s.f;
      w.loads.K[i] += sign * s.K;
      w.loads.C[i] += sign * s.C;
      if (on) w.loads.has[i] = 1;  // (a withheld contact may be the node's first Jacobian)
    };
    bool unchecked = speculating && solved;
    for (int round = 0; unchecked && round < 4; ++round) {
      bool changed = false;
      for (SpeculativeContact& s : w.speculative) {
        const auto i = static_cast<std::size_t>(s.node);
        const double depth = end_depth(s);
        const bool acts = depth > 0.0 && w.ground.stiffness * depth - w.ground.damping * s.n.dot(c.state.v[i]) >= 0.0;
        if (acts == s.active) continue;
        set_active(s, acts);
        changed = true;
      }
      if (!changed) {
        unchecked = false;
        break;
      }
      if (w.profiling) ++w.profile.resolves;
      solved = restart();
      unchecked = solved;
    }
    if (unchecked) {
      bool added = false;
      for (SpeculativeContact& s : w.speculative) {
        if (s.active || !(end_depth(s) > 0.0)) continue;
        set_active(s, true);
        added = true;
      }
      if (added) {
        if (w.profiling) ++w.profile.resolves;
        solved = restart();
      }
    }

    sw.lap(w.profile.solve);

    // 3c. planted legs after the step: their angles from their feet, slipping feet slid
    update_planted_legs(c.legs, p.dt, w.ground, w.obstacles, w.leg_scratch, c.state, c.leg_state);
    c.step_solved = solved;
    sw.lap(w.profile.update);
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
