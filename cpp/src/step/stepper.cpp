#include "step/stepper.hpp"

#include <cmath>
#include <sstream>

#include "millipede/errors.hpp"
#include "rules/control.hpp"
#include "rules/legs.hpp"
#include "world_impl.hpp"

namespace millipede {

namespace {

// The first section whose legs' angles or planted feet are not finite, or -1 (a non-finite
// foot holds no force: the nodes alone would not show it).
int diverged_legs(const LegState& l) {
  for (std::size_t j = 0; j < l.theta.size(); ++j) {
    if (!std::isfinite(l.theta[j]) || (l.stance[j] && !l.anchor[j].allFinite())) return static_cast<int>(j / 2);
  }
  return -1;
}

// The first node that is non-finite or faster than max_speed (its speed), or -1.
int diverged_node(const BodyState& s, double max_speed, double& speed) {
  const double max2 = max_speed * max_speed;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const double v2 = s.v[i].squaredNorm();
    if (!s.x[i].allFinite() || !std::isfinite(v2) || v2 > max2) {
      speed = std::sqrt(v2);
      return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace

Stepper::Stepper(World::Impl& w) : w_(w), start_(std::chrono::steady_clock::now()), sw_(w.profiling) {
  // a control tick that a replay cannot repeat: food to eat, or a brain with a user mode
  bool ticks_act = !w.food.empty();
  for (std::size_t k = 0; k < w.creatures.size(); ++k) {
    ticks_act = ticks_act || (w.body(k).brain.enabled && !w.body(k).user_modes.empty());
  }
  w.checkpoint.begin_call(ticks_act);
}

void Stepper::lap(Stage s) {
  if (sw_.on()) sw_.lap(w_.profile[s]);
}

// One step, t -> t + dt: the stages in the order they run. The rules and the mechanics run
// group by group (native: body by body, each body's data hot in the cache from one stage to
// the next, with the same numbers as stage by stage; Bullet: one group of every body).
void Stepper::step() {
  const bool tick = w_.steps % w_.control_every == 0;
  const auto count = static_cast<int>(w_.creatures.size());
  const bool each_body = w_.mechanics && w_.mechanics->steps_each_body();
  checkpoint(tick);                                     // lap(Stage::checkpoint)
  index();                                              // lap(Stage::index)
  if (tick) control();                                  // lap(Stage::control)
  if (w_.mechanics) w_.mechanics->prepare(w_.in.data(), w_.out.data(), count);
  lap(Stage::mechanics);
  const int group = each_body ? 1 : count;
  for (int first = 0; first < count; first += group) {
    for (int k = first; k < first + group; ++k) {
      w_.checkpoint.before_body(w_, static_cast<std::size_t>(k));
      lap(Stage::checkpoint);
      rules(static_cast<std::size_t>(k));               // lap(Stage::near), lap(Stage::legs)
    }
    mechanics(first, group);                            // lap(Stage::mechanics)
    for (int k = first; k < first + group; ++k) {
      after(static_cast<std::size_t>(k));               // lap(Stage::headings), lap(Stage::check)
      // its box at t + dt for the next step's index, while its positions are in the cache (the
      // contacts between bodies, which read the boxes at t, were found in prepare)
      if (each_body && count > 1)
        w_.bodies.box(static_cast<std::size_t>(k), w_.body(static_cast<std::size_t>(k)).state.x);
    }
  }
  boxes_ = each_body && count > 1;
  ++w_.steps;
  w_.checkpoint.after_step();
  if (w_.checkpoint.replaying()) return;
  if (sw_.on()) ++w_.profile.steps;
  if (tick) eat();
  record();
  lap(Stage::other);
}

void Stepper::checkpoint(bool tick) {
  w_.checkpoint.before_step(w_, tick, w_.mechanics && w_.mechanics->steps_each_body());
  lap(Stage::checkpoint);
}

// The bodies' boxes and the grid over them, for perception and the contacts between bodies:
// on the state at t, which the stages before the mechanics do not change.
void Stepper::index() {
  const bool known = boxes_;
  boxes_ = false;  // (until every body has put its box at t + dt)
  if (w_.creatures.size() > 1) {
    w_.bodies.build(w_.creatures.size(), known, [&](std::size_t b) { w_.bodies.box(b, w_.body(b).state.x); });
  }
  lap(Stage::index);
}

void Stepper::control() {
  control_tick(w_);
  lap(Stage::control);
}

// The obstacles near body k, then the coordination rules (stance or swing, the swing's
// angles, touch-downs and lift-offs: the legs' commands), on the state at t.
void Stepper::rules(std::size_t k) {
  Millipede::Impl& c = w_.body(k);
  find_near(w_.obstacles, w_.params.dt, c);
  lap(Stage::near);
  if (c.legs.enabled) shift_gear(c.legs, w_.params.dt, c.leg_state);  // a shift to a faster gear
  follow_gear(c.legs, c.leg_state, c.state);  // the gear now (set_gear, a brain's, a blob's; a turn's)
  if (!c.theta_at_t.empty()) c.theta_at_t = c.leg_state.theta;  // (Bullet: the angles at t; no allocation)
  coordinate_legs(c.legs, c.state, w_.ground, w_.params.dt, w_.obstacles, c.near_obstacles, c.leg_state,
                  w_.scratch_of(c), c.frames.empty() ? nullptr : &c.frames);
  lap(Stage::legs);
}

// The backend moves bodies first .. first + count - 1 from t to t + dt.
void Stepper::mechanics(int first, int count) {
  if (w_.mechanics) w_.mechanics->step(first, count, w_.in.data(), w_.out.data());
  lap(Stage::mechanics);
}

// After body k's mechanics: its obstacle hits, headings, and the check.
void Stepper::after(std::size_t k) {
  Millipede::Impl& c = w_.body(k);
  const BodyOut& out = w_.out[k];
  // an obstacle hit: the body (a node or a leg) comes into contact with obstacles
  if (out.hit && !c.touching_obstacle) ++c.obstacle_hits;
  c.touching_obstacle = out.hit;
  // swinging sections follow their front links, the head its objective
  turn_sections(c.legs, w_.params.dt, w_.ground, w_.obstacles, w_.scratch_of(c), c.state, c.leg_state);
  lap(Stage::headings);
  // every node finite and slower than max_speed; else the whole step is rolled back
  double speed = 0.0;
  int bad = out.solved ? diverged_node(c.state, w_.params.max_speed, speed) : 0;
  if (out.solved && bad < 0 && c.legs.enabled) {
    bad = diverged_legs(c.leg_state);
    speed = -1.0;  // (the legs, not the node's speed)
  }
  if (!out.solved || bad >= 0) throw Diverged{k, out.solved, bad, speed};
  lap(Stage::check);
}

void Stepper::eat() {
  if (!w_.food.empty()) eat_food(w_, static_cast<double>(w_.steps) * w_.params.dt);
}

void Stepper::record() {
  const double t = static_cast<double>(w_.steps) * w_.params.dt;
  for (auto& r : w_.recorders) {
    if (w_.steps % r->every() == 0) r->sample(*w_.creatures[static_cast<std::size_t>(r->millipede())], t);
  }
}

void Stepper::polled() {
  w_.checkpoint.invalidate();
  boxes_ = false;
  lap(Stage::other);
}

void Stepper::roll_back() {
  w_.checkpoint.restore_and_replay(w_, *this);
  legless();
}

void Stepper::fail(const Diverged& d) {
  const Millipede::Impl& c = w_.body(d.k);
  const WorldParams& p = w_.params;
  const std::int64_t step = w_.steps;
  const double t0 = static_cast<double>(step) * p.dt;
  roll_back();
  const double t = static_cast<double>(w_.steps) * p.dt;
  std::ostringstream msg;
  msg.precision(6);
  msg << "simulation diverged in step " << step << " (t = " << t0 << " s -> " << t0 + p.dt << " s): millipede " << d.k
      << ", ";
  if (!d.solved) {
    msg << "the " << to_string(p.integrator) << " system became singular";
  } else if (d.speed == -1.0) {
    msg << "the legs of section " << d.bad << " became non-finite";
  } else {
    msg << "node " << d.bad << " reached speed " << d.speed << " m/s (max_speed " << p.max_speed << ")";
  }
  const double limit = std::sqrt(c.params.segment_mass / std::max(c.params.spring_stiffness, 1e-300));
  if (p.backend == Backend::bullet) {
    msg << "; under Bullet the links are explicit forces, stable only for dt below about sqrt(m/k) = " << limit
        << " s (dt = " << p.dt << " s)";
  } else if (p.integrator == Integrator::explicit_euler) {
    msg << "; the explicit integrator is stable only for dt below about sqrt(m/k) = " << limit << " s (dt = " << p.dt
        << " s)";
  }
  msg << ". The world keeps its last finite state, at t = " << t << " s.";
  throw SimulationError(msg.str(), t, static_cast<int>(d.k), d.solved ? d.bad : -1);
}

// The headings of legless bodies follow their positions alone (every section aligns with its
// front link, the head keeps its own): brought up to date once per call, and after a rollback.
void Stepper::legless() {
  for (std::size_t k = 0; k < w_.creatures.size(); ++k) {
    if (!w_.body(k).legs.enabled) update_headings(w_.body(k).model, w_.body(k).state);
  }
}

void Stepper::finish() {
  legless();
  lap(Stage::legless);
  if (sw_.on()) w_.profile.step += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

}  // namespace millipede
