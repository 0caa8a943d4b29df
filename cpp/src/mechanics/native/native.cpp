// The native mechanics backend (mechanics.hpp): a body's step with the library's own dynamics
// (MODEL.md 1-5): its loads at t, each with its Jacobian (loads()), then the chosen integrator
// with the speculative obstacle contacts checked after the solve (solve()), then the planted
// legs at t + dt (update()). The bodies step one after the other, sharing this backend's
// scratch (sized to the longest body); what one body's step needs of the others is their
// contacts at t, found first (prepare()).
#include <algorithm>
#include <cmath>
#include <vector>

#include "mechanics/mechanics.hpp"
#include "mechanics/native/contacts.hpp"
#include "mechanics/native/integrators.hpp"
#include "mechanics/native/leg_loads.hpp"
#include "mechanics/native/obstacle_contacts.hpp"
#include "util/reserved.hpp"
#include "util/stopwatch.hpp"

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

template <class T>
std::int64_t held(const std::vector<T>& v) {
  return static_cast<std::int64_t>(reserved_bytes(v));
}

// A contact with another millipede's node found at the start of the step: the node, the other
// node's position and velocity, the sum of the two radii [m].
struct Touch {
  int node;
  Eigen::Vector3d other_x, other_v;
  double reach;
};

class NativeMechanics final : public Mechanics {
 public:
  explicit NativeMechanics(const Scene& scene) : scene_(scene) {}
  void add_obstacle(const Shape&) override {}  // the scene's ObstacleSet is what the loads read
  void add_body(const BodyIn& in, const BodyOut& out) override;
  bool steps_each_body() const override { return true; }
  void prepare(const BodyIn* in, const BodyOut* out, int count) override;
  void step(int first, int count, const BodyIn* in, BodyOut* out) override {
    for (int k = first; k < first + count; ++k) step_body(k, in[k], out[k]);
  }
  std::int64_t scratch_bytes() const override {
    std::int64_t slip = held(slip_.slip_a) + held(slip_.slip_B) + held(slip_.slip_cap) + held(slip_.slip_v0) +
                        held(slip_.slip_F) + held(slip_.slip_S) + held(slip_.slip_law) + held(slip_.slip_terms) +
                        held(slip_.slip_lanes) + held(slip_.slip_lane_leg);
    return slip + held(loads_.f) + held(loads_.K) + held(loads_.C) + held(loads_.has) +
           static_cast<std::int64_t>(ws_.bytes()) + held(speculative_) + held(presolve_.x) + held(presolve_.v) +
           held(presolve_.heading) + held(presolve_history_.dx) + held(presolve_history_.dv);
  }
  std::int64_t list_bytes() const override {
    std::int64_t total = held(touched_) + held(neighbours_) + held(touches_) + held(sections_);
    for (const auto& t : touches_) total += held(t);
    return total;
  }

 private:
  void step_body(int k, const BodyIn& in, BodyOut& out);
  // a body's step in three parts (World::profile's loads, solve, update)
  bool loads(int k, const BodyIn& in, BodyOut& out);
  bool solve(const BodyIn& in, BodyOut& out);
  void update(const BodyIn& in, BodyOut& out);

  Scene scene_;
  // the scratch every body's step uses in turn, sized to the longest body
  Loads loads_;
  Workspace ws_;
  SlipScratch slip_;
  // the step's speculative contacts (obstacle_contacts.hpp), and the body's state before its
  // solve, to solve again without those that would pull (implicit integrators)
  SpeculativeContacts speculative_;
  BodyState presolve_;
  BodyHistory presolve_history_;
  int scratch_n_ = 0;  // sections the scratch is sized for
  // each body's contacts with other bodies at t (capacity reserved: 4 N, from the second body
  // on), the bodies given
  // any in this step (the next clears only theirs), and a query's buffer (capacity: K)
  std::vector<std::vector<Touch>> touches_;
  std::vector<int> sections_;  // each body's sections (its touches' room: 4 a node)
  std::vector<int> touched_, neighbours_;
};

void NativeMechanics::add_body(const BodyIn& in, const BodyOut&) {
  const WorldParams& p = *scene_.params;
  const int n = in.model->n;
  touches_.emplace_back();
  sections_.push_back(n);
  // room for 4 contacts a node, once there is another body to touch (a world of one body
  // has none: prepare() finds none)
  if (touches_.size() >= 2) {
    for (std::size_t k = 0; k < touches_.size(); ++k) {
      const auto room = static_cast<std::size_t>(4 * sections_[k]);
      if (touches_[k].capacity() < room) touches_[k].reserve(room);
    }
  }
  touched_.reserve(touches_.size());
  neighbours_.reserve(touches_.size());
  if (n > scratch_n_) {  // the shared scratch grows to the longest body
    loads_.resize(n);
    ws_.resize(n, p.integrator, p.implicit_bending);
    presolve_.resize(n);
    if (p.integrator == Integrator::bdf2) presolve_history_.resize(n);
    speculative_.reserve(static_cast<std::size_t>(8 * n + 64));
    if (!slip_.empty()) slip_.resize(n);  // (kept when the scratch grows)
    scratch_n_ = n;
  }
  if (in.legs->coulomb && slip_.slip_v0.size() < static_cast<std::size_t>(scratch_n_)) slip_.resize(scratch_n_);
}

void NativeMechanics::prepare(const BodyIn* in, const BodyOut* out, int count) {
  // millipedes touch each other: node spheres, found on the state at the start of the
  // step. The pairs (a, b > a) in increasing order, as a loop over every pair takes them,
  // but only those the bodies' grid proposes (geometry/body_index.hpp): a pair of bodies
  // whose bounding boxes do not meet is skipped, as before, by the same test
  if (count < 2) return;
  const BodyIndex& index = *scene_.bodies;
  // (only the bodies given contacts in the last step have any to clear, and the box tests
  // read the index's arrays: a body far from all others is not touched here)
  for (int a : touched_) touches_[static_cast<std::size_t>(a)].clear();
  touched_.clear();
  auto touch = [&](std::size_t k, const Touch& t) {
    std::vector<Touch>& list = touches_[k];
    if (list.size() >= list.capacity()) return;
    if (list.empty()) touched_.push_back(static_cast<int>(k));
    list.push_back(t);
  };
  for (std::size_t a = 0; a < static_cast<std::size_t>(count); ++a) {
    index.near(a, neighbours_);
    for (int near_b : neighbours_) {
      const auto b = static_cast<std::size_t>(near_b);
      if (b <= a) continue;
      const double reach = index.radius[a] + index.radius[b];
      const Eigen::Vector3d &alo = index.lo[a], &ahi = index.hi[a], &blo = index.lo[b], &bhi = index.hi[b];
      if ((alo.array() > bhi.array() + reach).any() || (blo.array() > ahi.array() + reach).any()) continue;
      const BodyState& A = *out[a].state;
      const BodyState& B = *out[b].state;
      for (int i = 0; i < in[a].model->n; ++i) {
        for (int j = 0; j < in[b].model->n; ++j) {
          const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
          if ((A.x[ui] - B.x[uj]).squaredNorm() >= reach * reach) continue;
          touch(a, {i, B.x[uj], B.v[uj], reach});
          touch(b, {j, A.x[ui], A.v[ui], reach});
        }
      }
    }
  }
}

void NativeMechanics::step_body(int k, const BodyIn& in, BodyOut& out) {
  Stopwatch sw(*scene_.profiling);  // World::profile's loads, solve, update
  out.hit = loads(k, in, out);
  sw.lap(scene_.profile->loads);
  out.solved = solve(in, out);
  sw.lap(scene_.profile->solve);
  update(in, out);
  sw.lap(scene_.profile->update);
}

// The loads at t with their Jacobians; whether a node or leg touched an obstacle.
bool NativeMechanics::loads(int k, const BodyIn& in, BodyOut& out) {
  const WorldParams& p = *scene_.params;
  const GroundModel& ground = *scene_.ground;
  const ObstacleSet& obstacles = *scene_.obstacles;
  const bool is_explicit = p.integrator == Integrator::explicit_euler;
  const BodyModel& model = *in.model;
  const LegModel& legs = *in.legs;
  const LegScratch& sc = *in.commands;
  const BodyState& state = *out.state;
  start_loads(model, p.gravity, loads_);
  add_bending_forces(model, state, loads_);
  if (ground.enabled) {  // with no ground a foot has nothing to push on
    slip_.slip_euler = p.integrator != Integrator::bdf2;
    add_leg_loads(legs, model, state, p.dt, is_explicit, sc, slip_, *out.legs, loads_);
  }
  add_ground_contacts(ground, model, state, p.dt, is_explicit, loads_);
  speculative_.clear();
  SpeculativeContacts* speculative = is_explicit ? nullptr : &speculative_;
  bool hit = add_obstacle_contacts(obstacles, *in.near, ground, model, state, p.dt, is_explicit, loads_, speculative);
  // the other millipedes: a penalty between node spheres (the ground's contact
  // parameters), the other node held where it was at the start of the step
  for (const Touch& t : touches_[static_cast<std::size_t>(k)]) {
    const auto i = static_cast<std::size_t>(t.node);
    Eigen::Vector3d d = state.x[i] - t.other_x;
    const double l = d.norm();
    if (!(l > 0.0)) continue;
    const Eigen::Vector3d dir = d / l;
    const double depth = t.reach - l;
    const double fn = ground.stiffness * depth - ground.damping * dir.dot(state.v[i] - t.other_v);
    if (fn <= 0.0) continue;
    loads_.f[i] += fn * dir;
    const Eigen::Matrix3d P = dir * dir.transpose();
    loads_.add_jacobian(t.node, ground.stiffness * P, ground.damping * P);
  }
  if (legs.enabled && !in.near->empty()) {
    // rigid legs pressed against an obstacle push their node back
    for (int node = 0; node < model.n; ++node) {
      int count = 0;
      const int* ids = sc.section_near(node, count);
      if (count == 0) continue;
      for (int side = 0; side < 2; ++side) {
        const auto j = static_cast<std::size_t>(2 * node + side);
        hit = add_leg_obstacle_contact(obstacles, ids, count, ground, model, node, sc.hip[j], sc.next_foot[j],
                                       legs.radius, state.v[static_cast<std::size_t>(node)], p.dt, is_explicit, loads_,
                                       speculative, !out.legs->stance[j]) ||
              hit;
      }
    }
  }
  return hit;
}

// The integration to t + dt. The speculative contacts after the solve (obstacle_contacts.hpp):
// one that acts but ends the step outside the obstacle, or whose force there would pull (the
// penalty, linearised, drew the node on to an obstacle it did not reach), is taken out; one
// withheld that ends in contact with a force that pushes (the node did not leave as predicted)
// is put in; and the step solved again from the same state (a few rounds at most). If the
// rounds run out with the last solve unchecked, every one that ends in contact acts (solved
// once more): no contact missed. Whether the system was regular.
bool NativeMechanics::solve(const BodyIn& in, BodyOut& out) {
  const WorldParams& p = *scene_.params;
  const GroundModel& ground = *scene_.ground;
  const BodyModel& model = *in.model;
  BodyState& state = *out.state;
  BodyHistory& history = *out.history;
  const auto n = static_cast<std::size_t>(model.n);
  const bool bdf2 = p.integrator == Integrator::bdf2;
  const bool speculating = !speculative_.empty();
  // the state before the solve, to solve again from it
  if (speculating) copy_body(state, history, presolve_, presolve_history_, n, bdf2);
  auto integrate = [&]() {
    switch (p.integrator) {
      case Integrator::implicit:
        return step_implicit(model, loads_, p.dt, state, ws_, p.implicit_bending);
      case Integrator::implicit_scalar:
        return step_implicit_scalar(model, loads_, p.dt, state, ws_);
      case Integrator::explicit_euler:
        return step_explicit(model, loads_, p.dt, state, ws_);
      case Integrator::bdf2:
        return step_bdf2(model, loads_, p.dt, state, history, ws_);
    }
    return true;
  };
  bool solved = integrate();
  auto restart = [&]() {
    copy_body(presolve_, presolve_history_, state, history, n, bdf2);
    if (*scene_.profiling) ++scene_.profile->resolves;
    return integrate();
  };
  auto end_depth = [&](const SpeculativeContact& s) {
    const auto i = static_cast<std::size_t>(s.node);
    return speculative_depth(*scene_.obstacles, s, state.x[i] - presolve_.x[i]);
  };
  auto set_active = [&](SpeculativeContact& s, bool on) {
    const auto i = static_cast<std::size_t>(s.node);
    const double sign = on ? 1.0 : -1.0;
    s.active = on;
    loads_.f[i] += sign * s.f;
    loads_.K[i] += sign * s.K();
    loads_.C[i] += sign * s.C();
    if (on) loads_.has[i] = 1;  // (a withheld contact may be the node's first Jacobian)
  };
  bool unchecked = speculating && solved;
  for (int round = 0; unchecked && round < 4; ++round) {
    bool changed = false;
    for (SpeculativeContact& s : speculative_) {
      const auto i = static_cast<std::size_t>(s.node);
      const double depth = end_depth(s);
      const bool acts = depth > 0.0 && ground.stiffness * depth - ground.damping * s.n.dot(state.v[i]) >= 0.0;
      if (acts == s.active) continue;
      set_active(s, acts);
      changed = true;
    }
    if (!changed) {
      unchecked = false;
      break;
    }
    solved = restart();
    unchecked = solved;
  }
  if (unchecked) {
    bool added = false;
    for (SpeculativeContact& s : speculative_) {
      if (s.active || !(end_depth(s) > 0.0)) continue;
      set_active(s, true);
      added = true;
    }
    if (added) solved = restart();
  }
  return solved;
}

// The planted legs after the step: their angles from their feet, slipping feet slid.
void NativeMechanics::update(const BodyIn& in, BodyOut& out) {
  update_planted_legs(*in.legs, scene_.params->dt, *scene_.ground, *scene_.obstacles, *in.commands, slip_, *out.state,
                      *out.legs);
}

}  // namespace

std::unique_ptr<Mechanics> make_native_mechanics(const Scene& scene) {
  return std::make_unique<NativeMechanics>(scene);
}

std::unique_ptr<Mechanics> make_mechanics(const Scene& scene) {
#ifdef MILLIPEDE_HAS_BULLET
  if (scene.params->backend == Backend::bullet) return make_bullet_mechanics(scene);
#endif
  return make_native_mechanics(scene);
}

}  // namespace millipede
