#include "millipede/world.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <type_traits>

#include "state/body.hpp"
#include "rules/brain.hpp"
#include "mechanics/native/contacts.hpp"
#include "util/crc32c.hpp"
#include "util/in_use.hpp"
#include "mechanics/native/integrators.hpp"
#include "mechanics/native/leg_loads.hpp"
#include "rules/legs.hpp"
#include "geometry/obstacles.hpp"
#include "util/reserved.hpp"
#include "millipede/errors.hpp"
#include "util/rng.hpp"
#include "util/state_io.hpp"
#include "util/validate.hpp"
#include "world_impl.hpp"

namespace millipede {

// ---------------------------------------------------------------------------------------
// internal data

constexpr double kMaxCoordinate = 1e6;
// The most memory one recorder may reserve when it is made [bytes] (4 GiB).
constexpr double kMaxRecorderBytes = 4.0 * 1024 * 1024 * 1024;


// ---------------------------------------------------------------------------------------
// Millipede

Millipede::Millipede(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Millipede::~Millipede() = default;

int Millipede::index() const { return impl_->index; }
const MillipedeParams& Millipede::params() const { return impl_->params; }
int Millipede::segments() const { return impl_->model.n; }

ConstNodeMap Millipede::positions() const { return ConstNodeMap(positions_data(), segments(), 3); }
ConstNodeMap Millipede::velocities() const { return ConstNodeMap(velocities_data(), segments(), 3); }
ConstSectionMap Millipede::headings() const { return ConstSectionMap(headings_data(), segments()); }
const double* Millipede::positions_data() const { return impl_->state.x.front().data(); }
const double* Millipede::velocities_data() const { return impl_->state.v.front().data(); }
const double* Millipede::headings_data() const { return impl_->state.heading.data(); }

namespace {
void copy_nodes(const char* field, int n, const double* xyz, std::size_t count,
                std::vector<Eigen::Vector3d>& out) {
  if (count != static_cast<std::size_t>(3 * n)) {
    check::fail(field, "must have shape (" + std::to_string(n) + ", 3)",
                std::to_string(count) + " values");
  }
  for (std::size_t k = 0; k < count; ++k) {
    if (!std::isfinite(xyz[k])) {
      check::fail(std::string(field) + "[" + std::to_string(k / 3) + ", " + std::to_string(k % 3) + "]",
                  "must be finite", check::show(xyz[k]));
    }
  }
  for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = Eigen::Vector3d(xyz + 3 * i);
}
}  // namespace

void Millipede::set_positions(const double* xyz, std::size_t count) {
  UseGuard guard(*impl_->user, "Millipede.set_positions");
  copy_nodes("positions", segments(), xyz, count, impl_->state.x);
  update_headings(impl_->model, impl_->state);
  impl_->history.valid = 0;  // bdf2 starts again from here
}

void Millipede::set_velocities(const double* xyz, std::size_t count) {
  UseGuard guard(*impl_->user, "Millipede.set_velocities");
  copy_nodes("velocities", segments(), xyz, count, impl_->state.v);
  impl_->history.valid = 0;
  for (int i = 0; i < segments(); ++i) {
    if (impl_->model.pinned[static_cast<std::size_t>(i)]) impl_->state.v[static_cast<std::size_t>(i)].setZero();
  }
}

void Millipede::set_pinned(int node, bool pinned) {
  UseGuard guard(*impl_->user, "Millipede.set_pinned");
  if (node < 0 || node >= segments()) {
    check::fail("node", "must be in [0, " + std::to_string(segments() - 1) + "]", std::to_string(node));
  }
  impl_->model.pinned[static_cast<std::size_t>(node)] = pinned ? 1 : 0;
  impl_->history.valid = 0;
  if (pinned) impl_->state.v[static_cast<std::size_t>(node)].setZero();
}

bool Millipede::pinned(int node) const {
  if (node < 0 || node >= segments()) {
    check::fail("node", "must be in [0, " + std::to_string(segments() - 1) + "]", std::to_string(node));
  }
  return impl_->model.pinned[static_cast<std::size_t>(node)] != 0;
}

Energy Millipede::energy() const {
  const Impl& c = *impl_;
  Energy e;
  e.kinetic = kinetic_energy(c.model, c.state);
  e.spring = spring_energy(c.model, c.state) + bending_energy(c.model, c.state);
  for (int i = 0; i < c.model.n; ++i) {
    e.gravity += c.model.mass[static_cast<std::size_t>(i)] * c.world->gravity * c.state.x[static_cast<std::size_t>(i)].z();
  }
  e.ground = ground_energy(*c.ground, c.model, c.state);
  if (c.legs.enabled) {
    for (int k = 0; k < c.model.n; ++k) {
      for (int s = 0; s < 2; ++s) {
        const auto j = static_cast<std::size_t>(2 * k + s);
        if (!c.leg_state.stance[j]) continue;
        Eigen::Vector3d hip, foot;
        leg_segment(c.legs, c.state, c.leg_state, *c.ground, k, s, hip, foot);
        const double depth = foot.z() + c.legs.drop - hip.z();
        if (depth > 0.0) e.legs += 0.5 * c.legs.k_foot * depth * depth;
        Eigen::Vector2d rho = (hip - foot).head<2>();
        const double stretch = rho.norm() - c.legs.reach;
        e.legs += 0.5 * c.legs.k_rig * stretch * stretch;
      }
    }
  }
  return e;
}

bool Millipede::has_legs() const { return impl_->legs.enabled; }
const double* Millipede::leg_angles_data() const { return impl_->leg_state.theta.data(); }
const std::uint8_t* Millipede::leg_stance_data() const { return impl_->leg_state.stance.data(); }
const std::uint8_t* Millipede::leg_slipping_data() const { return impl_->leg_state.slipping.data(); }
const std::int64_t* Millipede::leg_collisions_data() const { return impl_->leg_state.collisions.data(); }

void Millipede::leg_geometry(double* hips, double* feet) const {
  for (int k = 0; k < segments(); ++k) {
    for (int s = 0; s < 2; ++s) {
      Eigen::Vector3d hip, foot;
      leg_segment(impl_->legs, impl_->state, impl_->leg_state, *impl_->ground, k, s, hip, foot);
      Eigen::Map<Eigen::Vector3d>(hips + 6 * k + 3 * s) = hip;
      Eigen::Map<Eigen::Vector3d>(feet + 6 * k + 3 * s) = foot;
    }
  }
}

bool Millipede::has_brain() const { return impl_->brain.enabled; }
std::int64_t Millipede::obstacle_hits() const { return impl_->obstacle_hits; }
const Perception& Millipede::perception() const { return impl_->perception; }
std::string Millipede::brain_mode() const { return mode_name(impl_->brain_state.mode, impl_->user_modes); }
void Millipede::add_brain_mode(std::shared_ptr<BrainMode> mode) {
  UseGuard guard(*impl_->user, "Millipede.add_brain_mode");
  if (!impl_->brain.enabled) {
    throw std::invalid_argument("add_brain_mode: this millipede has no brain (it was added with brain=False)");
  }
  if (!mode) throw std::invalid_argument("add_brain_mode: mode is null");
  impl_->user_modes.push_back(std::move(mode));
}

void Millipede::set_objective_turn(double angle) {
  check::finite("angle", angle);
  UseGuard guard(*impl_->user, "Millipede.set_objective_turn");
  impl_->leg_state.objective = impl_->state.heading[0] + angle;
}

double Millipede::objective_turn() const {
  return std::remainder(impl_->leg_state.objective - impl_->state.heading[0], 2.0 * M_PI);
}

void Millipede::set_walking_backward(bool backward) {
  UseGuard guard(*impl_->user, "Millipede.set_walking_backward");
  impl_->leg_state.backward = backward ? 1 : 0;
}
bool Millipede::walking_backward() const { return impl_->leg_state.backward != 0; }

void Millipede::set_gear(double duty) {
  if (!impl_->legs.enabled) throw std::logic_error("Millipede.set_gear: this millipede has no legs");
  UseGuard guard(*impl_->user, "Millipede.set_gear");
  millipede::set_gear(impl_->legs, duty, impl_->leg_state, "Millipede.set_gear: duty");
}
double Millipede::gear() const {
  const LegState& l = impl_->leg_state;
  return l.swing_speed / (l.push_speed + l.swing_speed);
}
std::pair<double, double> Millipede::gear_speeds() const {
  return {impl_->leg_state.push_speed, impl_->leg_state.swing_speed};
}

// ---------------------------------------------------------------------------------------
// Recorder

Recorder::Recorder(int millipede, int every, int n, std::size_t reserve, const void* world)
    : millipede_(millipede), every_(every), n_(n), world_(world) {
  const auto un = static_cast<std::size_t>(n);
  times_.reserve(reserve);
  positions_.reserve(reserve * un * 3);
  velocities_.reserve(reserve * un * 3);
  headings_.reserve(reserve * un);
  leg_angles_.reserve(reserve * un * 2);
  leg_stance_.reserve(reserve * un * 2);
  collisions_.reserve(reserve * un * 2);
  brain_modes_.reserve(reserve);
  touch_.reserve(reserve * 2);
  energies_.reserve(reserve * 5);
}

void Recorder::check_idle(const char* what) const {
  UseGuard guard(static_cast<const World::Impl*>(world_)->user, what, UseGuard::read);
}

void Recorder::clear() {
  UseGuard guard(static_cast<const World::Impl*>(world_)->user, "Recorder.clear");
  times_.clear();
  positions_.clear();
  velocities_.clear();
  headings_.clear();
  leg_angles_.clear();
  leg_stance_.clear();
  collisions_.clear();
  brain_modes_.clear();
  touch_.clear();
  energies_.clear();
}

void Recorder::sample(const Millipede& m, double t) {
  const auto un = static_cast<std::size_t>(n_);
  times_.push_back(t);
  positions_.insert(positions_.end(), m.positions_data(), m.positions_data() + 3 * un);
  velocities_.insert(velocities_.end(), m.velocities_data(), m.velocities_data() + 3 * un);
  headings_.insert(headings_.end(), m.headings_data(), m.headings_data() + un);
  leg_angles_.insert(leg_angles_.end(), m.leg_angles_data(), m.leg_angles_data() + 2 * un);
  leg_stance_.insert(leg_stance_.end(), m.leg_stance_data(), m.leg_stance_data() + 2 * un);
  collisions_.insert(collisions_.end(), m.leg_collisions_data(), m.leg_collisions_data() + 2 * un);
  brain_modes_.push_back(m.internal().brain_state.mode);
  touch_.push_back(m.perception().touch[0] ? 1 : 0);
  touch_.push_back(m.perception().touch[1] ? 1 : 0);
  const Energy e = m.energy();
  for (double v : {e.kinetic, e.spring, e.gravity, e.ground, e.legs}) energies_.push_back(v);
}

std::vector<std::string> Recorder::brain_mode_names() const {
  const auto& c = static_cast<const World::Impl*>(world_)->creatures[static_cast<std::size_t>(millipede_)]->internal();
  std::vector<std::string> names;
  for (std::int32_t k = 0; k < 3 + static_cast<std::int32_t>(c.user_modes.size()); ++k) {
    names.push_back(mode_name(k, c.user_modes));
  }
  return names;
}

// ---------------------------------------------------------------------------------------
// World

World::World(const WorldParams& params) : impl_(std::make_unique<Impl>()) {
  params.validate();
  impl_->params = params;
  impl_->ground = GroundModel::from_params(params);
  impl_->rng.reseed(params.seed);
  // validate() bounds control_period / dt well inside the range of a 64-bit count
  impl_->control_every = std::max<std::int64_t>(1, std::llround(params.control_period / params.dt));
  impl_->events.reserve(64);
}
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

const WorldParams& World::params() const { return impl_->params; }
int World::millipede_count() const { return static_cast<int>(impl_->creatures.size()); }

Millipede& World::millipede(int index) {
  if (index < 0 || index >= millipede_count()) throw std::out_of_range("millipede index out of range");
  return *impl_->creatures[static_cast<std::size_t>(index)];
}
const Millipede& World::millipede(int index) const {
  if (index < 0 || index >= millipede_count()) throw std::out_of_range("millipede index out of range");
  return *impl_->creatures[static_cast<std::size_t>(index)];
}

Millipede& World::add_millipede(const MillipedeParams& params, const Placement& placement) {
  UseGuard guard(impl_->user, "World.add_millipede");
  params.validate();
  check::in_range("position[0]", placement.x, -kMaxCoordinate, kMaxCoordinate);
  check::in_range("position[1]", placement.y, -kMaxCoordinate, kMaxCoordinate);
  check::in_range("heading", placement.heading, -kMaxCoordinate, kMaxCoordinate);
  if (placement.height) check::in_range("height", *placement.height, -kMaxCoordinate, kMaxCoordinate);
  if (params.foot_slip == FootSlip::coulomb && impl_->params.backend != Backend::native) {
    check::fail("MillipedeParams.foot_slip",
                "'coulomb' is a law of the native mechanics (under WorldParams.backend 'bullet' the feet are "
                "Bullet's contacts)",
                "'coulomb'");
  }

  auto c = std::make_unique<Millipede::Impl>();
  c->index = millipede_count();
  c->placement = placement;
  c->params = params;
  c->world = &impl_->params;
  c->user = &impl_->user;
  c->ground = &impl_->ground;
  c->model = BodyModel::from_params(params);
  const int n = params.segments;
  c->state.resize(n);
  c->backup.resize(n);
  c->legs = LegModel::from_params(params);
  c->near_obstacles.reserve(256);
  c->near_cache.reserve(256);
  if (impl_->params.backend == Backend::native && impl_->params.integrator == Integrator::bdf2) {
    c->history.resize(n);
    c->history_backup.resize(n);
  }
  // the head at (x, y), the body trailing straight behind it along the heading; standing
  // on its legs, or lying on the ground without them
  const double rest_height = c->legs.enabled ? params.standing_height : c->model.radius;
  const double above = placement.height.value_or(rest_height);
  const Eigen::Vector3d back(-std::cos(placement.heading), -std::sin(placement.heading), 0.0);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d x = Eigen::Vector3d(placement.x, placement.y, 0.0) + (i * params.segment_length) * back;
    x.z() = impl_->ground.height_at(x.x(), x.y()) + above;  // over the ground (or the terrain) under it
    c->state.x[static_cast<std::size_t>(i)] = x;
    c->state.heading[static_cast<std::size_t>(i)] = placement.heading;
  }
  // a body so long that its tail leaves the world
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& x = c->state.x[static_cast<std::size_t>(i)];
    if (!(x.cwiseAbs().maxCoeff() <= kMaxCoordinate)) {
      check::fail("position", "must put every node within 1e6 m of the origin (node " + std::to_string(i) + " is at " +
                                  check::show(x.x()) + ", " + check::show(x.y()) + ")",
                  "(" + check::show(placement.x) + ", " + check::show(placement.y) + ")");
    }
  }
  init_legs(c->legs, c->state, impl_->ground, placement.random_legs ? &impl_->rng : nullptr,
            c->leg_state);
  c->leg_backup = c->leg_state;
  c->brain = BrainModel::from_params(params, placement.brain);
  c->brain_state.home[0] = c->state.x[0].x();  // home: where it was placed
  c->brain_state.home[1] = c->state.x[0].y();
  c->brain_state.check_time = time();
  c->brain_state.check_at[0] = c->brain_state.home[0];
  c->brain_state.check_at[1] = c->brain_state.home[1];
  c->antenna_near.reserve(64);
  c->touches.reserve(static_cast<std::size_t>(4 * n));
  const std::size_t bodies = impl_->creatures.size() + 1;
  impl_->others.reserve(bodies);
  for (auto* v : {&impl_->body_lo, &impl_->body_hi, &impl_->grid_lo, &impl_->grid_hi}) v->reserve(bodies);
  impl_->grid.reserve(bodies);
  impl_->neighbours.reserve(bodies);
  impl_->touched.reserve(bodies);
  impl_->body_radius.reserve(bodies);
  if (!impl_->mechanics) {  // the terrain is fixed from now on
    impl_->mechanics = make_mechanics(impl_->params, impl_->ground);
    for (int id = 0; id < impl_->obstacles.size(); ++id) impl_->mechanics->add_obstacle(impl_->obstacles.shape(id));
  }
  impl_->mechanics->add_body(*c);
  if (!impl_->mechanics->steps_each_body()) {
    c->leg_scratch.resize(n);
  } else if (n > impl_->scratch_n) {  // the shared scratch grows to the longest body
    impl_->leg_scratch.resize(n);
    impl_->loads.resize(n);
    impl_->ws.resize(n, impl_->params.integrator, impl_->params.implicit_bending);
    impl_->presolve.resize(n);
    if (impl_->params.integrator == Integrator::bdf2) impl_->presolve_history.resize(n);
    impl_->speculative.reserve(static_cast<std::size_t>(8 * n + 64));
    impl_->scratch_n = n;
  }
  if (impl_->mechanics->steps_each_body() && !impl_->creatures.empty()) {
    // bodies that share the scratch keep their frames by heading (FrameCache): sized once a
    // world has two, for every body with legs
    for (std::size_t k = 0; k < impl_->creatures.size(); ++k) {
      Millipede::Impl& o = impl_->body(k);
      if (o.legs.enabled && o.frames.empty()) o.frames.resize(o.legs.n);
    }
    if (c->legs.enabled) c->frames.resize(n);
  }
  if (impl_->mechanics->steps_each_body() && params.foot_slip == FootSlip::coulomb &&
      impl_->leg_scratch.slip_v0.size() < static_cast<std::size_t>(impl_->scratch_n)) {
    impl_->leg_scratch.resize_slip(impl_->scratch_n);  // (kept when the scratch grows)
  }
  // body k's radius at index k (an entry left by an add that failed after it is dropped)
  impl_->body_radius.resize(impl_->creatures.size());
  impl_->body_radius.push_back(c->model.radius);
  impl_->creatures.push_back(std::unique_ptr<Millipede>(new Millipede(std::move(c))));
  return *impl_->creatures.back();
}

void World::set_profiling(bool on) {
  UseGuard guard(impl_->user, "World.profiling");
  if (on && !impl_->profiling) impl_->profile = Profile{};  // turned on: from zero
  impl_->profiling = on;
}
bool World::profiling() const { return impl_->profiling; }
Profile World::profile() const {
  UseGuard guard(impl_->user, "World.profile", UseGuard::read);
  return impl_->profile;
}
void World::reset_profile() {
  UseGuard guard(impl_->user, "World.reset_profile");
  impl_->profile = Profile{};
}

namespace {

template <class T>
std::int64_t held(const std::vector<T>& v) {
  return static_cast<std::int64_t>(reserved_bytes(v));
}
std::int64_t held(const BodyState& s) { return held(s.x) + held(s.v) + held(s.heading); }
std::int64_t held(const LegState& s) {
  std::int64_t total = 0;
  s.arrays([&](const auto& v) { total += held(v); });
  return total;
}
std::int64_t held(const BodyHistory& h) { return held(h.dx) + held(h.dv); }
std::int64_t held(const Loads& l) { return held(l.f) + held(l.K) + held(l.C) + held(l.has); }
std::int64_t held(const LegScratch& c) {
  return held(c.fwd) + held(c.lft) + held(c.frame_heading) + held(c.hip) + held(c.foot) + held(c.next_foot) +
         held(c.gap) + held(c.next_gap) + held(c.next_stance) + held(c.next_theta) + held(c.next_lift) +
         held(c.slip_a) + held(c.slip_B) + held(c.slip_cap) + held(c.slip_v0) + held(c.slip_F) + held(c.slip_S) +
         held(c.slip_law) + held(c.slip_terms) + held(c.slip_lanes) + held(c.slip_lane_leg) + held(c.near_ids) +
         held(c.near_start);
}

}  // namespace

Memory World::memory() const {
  UseGuard guard(impl_->user, "World.memory", UseGuard::read);
  const Impl& w = *impl_;
  Memory m;
  for (const auto& creature : w.creatures) {
    const Millipede::Impl& c = creature->internal();
    // (the brain's state and the flags beside it live in the creature's own block)
    m.state += held(c.state) + held(c.leg_state) + held(c.history) + static_cast<std::int64_t>(sizeof(BrainState));
    m.backups += held(c.backup) + held(c.leg_backup) + held(c.history_backup) +
                 static_cast<std::int64_t>(sizeof(BrainState));
    m.models += held(c.model.mass) + held(c.model.rest_length) + held(c.model.pinned) +
                static_cast<std::int64_t>(sizeof(Millipede) + sizeof(Millipede::Impl) - 2 * sizeof(BrainState));
    m.lists += held(c.near_obstacles) + held(c.near_cache) + held(c.touches) + held(c.antenna_near) +
               held(c.frames.heading) + held(c.frames.cos_sin);
    m.scratch += held(c.leg_scratch);  // (a backend that steps every body at once: each body's own)
  }
  m.scratch += held(w.leg_scratch) + held(w.loads) + static_cast<std::int64_t>(w.ws.bytes()) + held(w.speculative) +
               held(w.presolve) + held(w.presolve_history);
  m.world = static_cast<std::int64_t>(w.obstacles.bytes() + w.grid.bytes()) + held(w.food) + held(w.food_added) +
            held(w.events) + held(w.others) + held(w.body_lo) + held(w.body_hi) + held(w.grid_lo) + held(w.grid_hi) +
            held(w.neighbours) + held(w.body_radius) + held(w.touched) + held(w.creatures) + held(w.recorders);
  for (const auto& r : w.recorders) {
    m.recorders += held(r->times()) + held(r->positions()) + held(r->velocities()) + held(r->headings()) +
                   held(r->leg_angles()) + held(r->leg_stance()) + held(r->leg_collisions()) + held(r->brain_modes()) +
                   held(r->antenna_touch()) + held(r->energies());
  }
  return m;
}

double World::time() const { return static_cast<double>(impl_->steps) * impl_->params.dt; }
std::int64_t World::step_count() const { return impl_->steps; }

namespace {

// The first node that is non-finite or faster than max_speed, or -1.
// The first section whose legs' angles or planted feet are not finite, or -1 (a non-finite
// foot holds no force: the nodes alone would not show it).
int diverged_legs(const LegState& l) {
  for (std::size_t j = 0; j < l.theta.size(); ++j) {
    if (!std::isfinite(l.theta[j]) || (l.stance[j] && !l.anchor[j].allFinite())) return static_cast<int>(j / 2);
  }
  return -1;
}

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

void World::step(std::int64_t n) { step_until(n, std::function<bool()>{}); }

std::int64_t World::steps_for(double seconds) const {
  if (!(seconds >= 0.0) || !std::isfinite(seconds)) check::fail("seconds", "must be finite and >= 0", check::show(seconds));
  const double steps = std::round(seconds / impl_->params.dt);
  if (!(steps <= 0x1.0p62)) {
    check::fail("seconds", "must be at most 2^62 steps of dt = " + check::show(impl_->params.dt) + " s",
                check::show(seconds));
  }
  return static_cast<std::int64_t>(steps);
}

void World::run(double seconds) { step(steps_for(seconds)); }

void World::check_idle(const char* what) const { UseGuard guard(impl_->user, what, UseGuard::read); }

bool World::stepping() const { return impl_->user.load(std::memory_order_acquire) != std::thread::id{}; }

std::int64_t World::step_until(std::int64_t n, const std::function<bool()>& stop, std::int64_t poll_every) {
  if (n < 0) check::fail("World.step: n", "must be >= 0", std::to_string(n));
  if (poll_every < 1) check::fail("World.step: poll_every", "must be >= 1", std::to_string(poll_every));
  UseGuard guard(impl_->user, "World.step");
  Impl& w = *impl_;
  const WorldParams& p = w.params;
  const bool is_explicit = p.backend == Backend::native && p.integrator == Integrator::explicit_euler;
  // Rollback without a copy a step (design.md, "Rollback"): the backups are a checkpoint, the
  // state before step ckpt_step (every body's once that step is done; bodies 0 .. backed - 1
  // while it runs, the others not yet changed in it). A failing step restores it and replays
  // the good steps since, which gives their states bit for bit (the step is deterministic
  // and reads nothing else that changes). A checkpoint is taken at the first step of a call
  // and after each poll of stop() (the caller may have changed the world), at every step
  // under a backend that steps all bodies at once (Bullet's world is not replayed), after
  // every control tick that a replay could not repeat (one that calls a user mode, or with
  // food to eat: so no user mode is called twice and no food eaten twice; the built-in
  // modes' tick is a function of the state and the random stream, restored with the
  // checkpoint, and is replayed like the rest of a step), and at most kMaxReplay steps apart
  // (preferably in a step without a tick, whose backups are copied body by body).
  constexpr std::int64_t kMaxReplay = 32;
  std::size_t backed = 0;
  bool checkpoint = false;       // the backups hold a checkpoint of this call
  std::int64_t ckpt_step = 0;    // the step before which it was taken
  bool replaying = false;
  // World::Impl::body_lo/hi hold every body's box of its state now (the step before put
  // them there; not at the start of a call: the caller may have moved the bodies)
  bool boxes = false;
  auto backup = [](Millipede::Impl& c) {
    // vectors of equal sizes: copies, no allocation
    Millipede::Impl::each_state(c, [](const char*, const auto& part, auto& saved) { saved = part; });
  };
  // a control tick that a replay cannot repeat: food to eat, or a brain with a user mode
  bool ticks_act = !w.food.empty();
  for (std::size_t k = 0; k < w.creatures.size(); ++k) {
    ticks_act = ticks_act || (w.body(k).brain.enabled && !w.body(k).user_modes.empty());
  }
  // (the diverged step's failure, thrown inside a step and raised after the rollback)
  struct Diverged {
    std::size_t k;
    bool solved;
    int bad;
    double speed;
  };
  // the stages' timers (World::profile): each lap ends one stage
  const auto call_start = std::chrono::steady_clock::now();  // (before the first lap starts)
  Stopwatch sw(w.profiling);
  Profile& prof = w.profile;
  // One step, t -> t + dt (stages 0-5, design.md). Throws Diverged, or what a user mode
  // raised, with the world part way through the step: the caller rolls back.
  auto one_step = [&] {
    const bool tick = w.steps % w.control_every == 0;
    const bool each_body = w.mechanics && w.mechanics->steps_each_body();
    bool take = false;  // this step takes a checkpoint
    if (!replaying) {
      take = !checkpoint || !each_body || w.steps - ckpt_step >= kMaxReplay ||
             (w.steps - ckpt_step >= kMaxReplay - 1 && !tick) || (ticks_act && (w.steps - 1) % w.control_every == 0);
    }
    // the backups: every body's now, before stage 0 changes a brain's state; or, in a step
    // without a control tick under a backend that steps body by body, each body's just before
    // its own stage 1, while its data is coming into the cache anyway
    const bool lazy = take && each_body && !tick;
    if (take) {
      checkpoint = false;  // (until this step is done)
      ckpt_step = w.steps;
      w.rng_backup = w.rng;
      backed = 0;
      if (!lazy) {
        for (std::size_t k = 0; k < w.creatures.size(); ++k) backup(w.body(k));
        backed = w.creatures.size();
      }
    }
    sw.lap(prof.check);
    // (1.) the bodies' boxes and the grid over them, for perception and the contacts between
    // bodies: on the state at t, which stages 0-2 do not change
    const bool boxes_known = boxes;
    boxes = false;  // (until every body has put its box at t + dt)
    if (w.creatures.size() > 1) {
      index_bodies(w, boxes_known);
      sw.lap(prof.near);
    }
    // 0. control tick (every control_period): perception, then the brain, for every
    // millipede on the state at the start of the step
    if (tick) {
      for (std::size_t k = 0; k < w.creatures.size(); ++k) {
        Millipede::Impl& c = w.body(k);
        if (!c.brain.enabled) continue;
        w.others.clear();  // capacity reserved: no allocation
        if (w.creatures.size() > 1) {
          // the other bodies an antenna can reach (the grid's candidates: a superset; the
          // nearest contact over them is the same whatever their order)
          const double reach = c.brain.antenna_length + c.brain.antenna_radius + kGridMargin;
          const Eigen::Vector3d& head = c.state.x[0];
          w.grid.query(head.array() - reach, head.array() + reach, w.neighbours);
          for (int o : w.neighbours) {
            const auto uo = static_cast<std::size_t>(o);
            if (uo != k) w.others.push_back({&w.body(uo).state.x, w.body(uo).model.radius});
          }
        }
        const double remaining = std::remainder(c.leg_state.objective - c.state.heading[0], 2.0 * M_PI);
        c.perception = sense(c.brain, c.state, time(), w.obstacles, c.antenna_near, w.others.data(),
                             static_cast<int>(w.others.size()), w.food, remaining, c.brain_state.home);
        BrainTick control(w.rng, &c.leg_state.objective, &c.leg_state.backward, c.state.heading[0], &c.legs,
                          &c.leg_state);
        think(c.brain, c.perception, c.brain_state, c.user_modes, control);
      }
      sw.lap(prof.control);
    }
    // 1-2. the obstacles near a millipede, then the coordination rules (stance or swing, the
    // swing's angles, touch-downs and lift-offs), on the state at t
    auto near_and_legs = [&](Millipede::Impl& c) {
      find_near(w.obstacles, p.dt, c);
      sw.lap(prof.near);
      follow_gear(c.legs, c.leg_state);  // the gear now (Millipede::set_gear, a brain's, a blob's)
      coordinate_legs(c.legs, c.state, w.ground, p.dt, w.obstacles, c.near_obstacles, c.leg_state,
                      w.scratch_of(c), c.frames.empty() ? nullptr : &c.frames);
      sw.lap(prof.legs);
    };
    // 4-5. after its mechanics
    auto headings_and_check = [&](std::size_t k) {
      Millipede::Impl& c = w.body(k);
      // an obstacle hit: the body (a node or a leg) comes into contact with obstacles
      if (c.step_hit && !c.touching_obstacle) ++c.obstacle_hits;
      c.touching_obstacle = c.step_hit;
      // 4. headings: swinging sections follow their front links, the head its objective
      turn_sections(c.legs, p.dt, w.ground, w.obstacles, w.scratch_of(c), c.state, c.leg_state);
      sw.lap(prof.headings);
      // 5. check; on failure roll back every millipede (to its state before this step)
      double speed = 0.0;
      int bad = c.step_solved ? diverged_node(c.state, p.max_speed, speed) : 0;
      if (c.step_solved && bad < 0 && c.legs.enabled) {
        bad = diverged_legs(c.leg_state);
        speed = -1.0;  // (the legs, not the node's speed)
      }
      if (!c.step_solved || bad >= 0) throw Diverged{k, c.step_solved, bad, speed};
      sw.lap(prof.check);
    };
    if (each_body) {
      // 3. (native) one body's mechanics needs of the others only their contacts at t, found
      // first: stages 1-5 then run body by body, each body's data hot in the cache from one
      // stage to the next; the same numbers as stage by stage (and the same first failing
      // body: a failure rolls back every body)
      w.mechanics->prepare(w);
      sw.lap(prof.mechanics);
      for (std::size_t k = 0; k < w.creatures.size(); ++k) {
        if (lazy) {
          backup(w.body(k));
          backed = k + 1;
          sw.lap(prof.check);
        }
        near_and_legs(w.body(k));
        w.mechanics->step_body(w, k);
        sw.lap(prof.mechanics);
        headings_and_check(k);
        // its box at t + dt for the next step's grid, while its positions are in the cache
        // (the contacts between bodies, which read the boxes at t, were found in prepare)
        if (w.creatures.size() > 1) box_body(w, k);
      }
      boxes = w.creatures.size() > 1;
    } else {
      for (std::size_t k = 0; k < w.creatures.size(); ++k) near_and_legs(w.body(k));
      // 3. the mechanics (Bullet: every body in one world): loads and contacts at t, the
      // integration to t + dt, the planted legs at t + dt
      if (w.mechanics) w.mechanics->step(w);
      sw.lap(prof.mechanics);
      for (std::size_t k = 0; k < w.creatures.size(); ++k) headings_and_check(k);
    }
    ++w.steps;
    if (take) checkpoint = true;
    if (replaying) return;
    if (sw.on()) ++prof.steps;
    // eating, once the step is known good: a head within its eating radius of food
    if (tick && !w.food.empty()) {
      for (std::size_t k = 0; k < w.creatures.size(); ++k) {
        Millipede::Impl& c = w.body(k);
        const Eigen::Vector2d head = c.state.x[0].head<2>();
        for (std::size_t f = 0; f < w.food.size();) {
          if ((Eigen::Vector2d(w.food[f].x, w.food[f].y) - head).norm() <= c.brain.eating_radius) {
            w.events.push_back({time(), "ate", static_cast<int>(k), w.food[f].id});
            c.brain_state.home[0] = w.food[f].x;  // home: where it last ate
            c.brain_state.home[1] = w.food[f].y;
            w.food.erase(w.food.begin() + static_cast<std::ptrdiff_t>(f));
          } else {
            ++f;
          }
        }
      }
    }
    for (auto& r : w.recorders) {
      if (w.steps % r->every() == 0) r->sample(*w.creatures[static_cast<std::size_t>(r->millipede())], time());
    }
    sw.lap(prof.other);
  };
  // Back to the state before the failing step: the checkpoint, then the good steps since
  // (none fails: they did not; were one to, the world stays at the checkpoint, a good state
  // too). The call then ends with the error.
  auto roll_back = [&] {
    const std::int64_t failed = w.steps;
    auto restore = [&] {
      for (std::size_t j = 0; j < backed; ++j) {
        Millipede::Impl& r = w.body(j);
        Millipede::Impl::each_state(r, [](const char*, auto& part, const auto& saved) { part = saved; });
      }
      w.rng = w.rng_backup;  // the random stream too: a retry draws what the failed step drew
      w.steps = ckpt_step;
      boxes = false;  // (the failed step put some bodies' boxes at t + dt)
    };
    restore();
    replaying = true;
    try {
      while (w.steps < failed) one_step();
    } catch (...) {
      restore();
    }
    replaying = false;
    for (std::size_t j = 0; j < w.creatures.size(); ++j) {
      if (!w.body(j).legs.enabled) update_headings(w.body(j).model, w.body(j).state);
    }
  };
  // a diverged step: every millipede back to its state before the step, and the error
  auto fail = [&](const Diverged& d) {
    const Millipede::Impl& c = w.body(d.k);
    const std::int64_t step = w.steps;
    const double t0 = time();
    roll_back();
    std::ostringstream msg;
    msg.precision(6);
    msg << "simulation diverged in step " << step << " (t = " << t0 << " s -> " << t0 + p.dt
        << " s): millipede " << d.k << ", ";
    if (!d.solved) {
      msg << "the " << to_string(p.integrator) << " system became singular";
    } else if (d.speed == -1.0) {
      msg << "the legs of section " << d.bad << " became non-finite";
    } else {
      msg << "node " << d.bad << " reached speed " << d.speed << " m/s (max_speed " << p.max_speed << ")";
    }
    if (p.backend == Backend::bullet) {
      const double limit = std::sqrt(c.params.segment_mass / std::max(c.params.spring_stiffness, 1e-300));
      msg << "; under Bullet the links are explicit forces, stable only for dt below about sqrt(m/k) = "
          << limit << " s (dt = " << p.dt << " s)";
    } else if (is_explicit) {
      const double limit = std::sqrt(c.params.segment_mass / std::max(c.params.spring_stiffness, 1e-300));
      msg << "; the explicit integrator is stable only for dt below about sqrt(m/k) = " << limit
          << " s (dt = " << p.dt << " s)";
    }
    msg << ". The world keeps its last finite state, at t = " << time() << " s.";
    throw SimulationError(msg.str(), time(), static_cast<int>(d.k), d.solved ? d.bad : -1);
  };
  std::int64_t done = 0;
  for (; done < n; ++done) {
    if (stop && done > 0 && done % poll_every == 0) {
      if (stop()) break;
      checkpoint = boxes = false;  // (the caller may have changed the world)
      sw.lap(prof.other);
    }
    try {
      one_step();
    } catch (const Diverged& d) {
      fail(d);
    } catch (...) {
      roll_back();  // a user mode raised: the world stays as it was before the step
      throw;
    }
  }
  // 6. headings of legless bodies follow their positions alone (every section aligns
  // with its front link, the head keeps its own): brought up to date once per call
  for (std::size_t k = 0; k < w.creatures.size(); ++k) {
    if (!w.body(k).legs.enabled) update_headings(w.body(k).model, w.body(k).state);
  }
  sw.lap(prof.legless);
  if (sw.on()) prof.step += std::chrono::duration<double>(std::chrono::steady_clock::now() - call_start).count();
  return done;
}

void World::set_height_field(const std::vector<double>& heights, int nx, int ny, double spacing, double x0,
                             double y0) {
  UseGuard guard(impl_->user, "World.set_height_field");
  if (millipede_count() > 0) {
    throw std::invalid_argument("set_height_field: the terrain must be set before any millipede is added");
  }
  check::at_least("height_field.nx", nx, 2);
  check::at_least("height_field.ny", ny, 2);
  check::positive_at_most("height_field.spacing", spacing, kMaxCoordinate);
  check::in_range("height_field.origin[0]", x0, -kMaxCoordinate, kMaxCoordinate);
  check::in_range("height_field.origin[1]", y0, -kMaxCoordinate, kMaxCoordinate);
  if (heights.size() != static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)) {
    check::fail("height_field.heights", "must have shape (ny, nx) = (" + std::to_string(ny) + ", " + std::to_string(nx) + ")",
                std::to_string(heights.size()) + " values");
  }
  for (std::size_t k = 0; k < heights.size(); ++k) {
    // a terrain within the world's extent: a body resting on it stays within 1e6 m
    if (!(std::abs(heights[k]) <= kMaxCoordinate / 2)) {
      check::fail("height_field.heights[" + std::to_string(k / static_cast<std::size_t>(nx)) + ", " +
                      std::to_string(k % static_cast<std::size_t>(nx)) + "]",
                  "must be finite and in [-5e5, 5e5] m", check::show(heights[k]));
    }
  }
  GroundModel& g = impl_->ground;
  g.nx = nx, g.ny = ny, g.spacing = spacing, g.x0 = x0, g.y0 = y0;
  g.field = heights;
}

double World::ground_height_at(double x, double y) const {
  check::finite("x", x);
  check::finite("y", y);
  return impl_->ground.height_at(x, y);
}

int World::add_food(double x, double y, double amount) {
  UseGuard guard(impl_->user, "World.add_food");
  check::in_range("position[0]", x, -kMaxCoordinate, kMaxCoordinate);
  check::in_range("position[1]", y, -kMaxCoordinate, kMaxCoordinate);
  check::positive_at_most("amount", amount, 1e12);
  if (!impl_->ground.covers(x, y)) {
    check::fail("position", "must lie over the height field", "(" + check::show(x) + ", " + check::show(y) + ")");
  }
  Food f;
  f.id = impl_->next_food_id++;
  f.x = x;
  f.y = y;
  f.amount = amount;
  impl_->food.push_back(f);
  impl_->food_added.push_back(f);
  return f.id;
}
const std::vector<Food>& World::food() const { return impl_->food; }
const std::vector<Event>& World::events() const { return impl_->events; }

int World::add_obstacle(const Shape& shape) {
  UseGuard guard(impl_->user, "World.add_obstacle");
  const int id = impl_->obstacles.add(shape);
  if (impl_->mechanics) impl_->mechanics->add_obstacle(impl_->obstacles.shape(id));
  return id;
}
int World::obstacle_count() const { return impl_->obstacles.size(); }
const Shape& World::obstacle(int id) const {
  if (id < 0 || id >= obstacle_count()) throw std::out_of_range("obstacle id out of range");
  return impl_->obstacles.shape(id);
}

Recorder& World::add_recorder(int millipede, int every, double seconds) {
  UseGuard guard(impl_->user, "World.add_recorder");
  if (millipede < 0 || millipede >= millipede_count()) {
    check::fail("millipede", "must be in [0, " + std::to_string(millipede_count() - 1) + "]", std::to_string(millipede));
  }
  check::at_least("every", every, 1);
  check::non_negative("seconds", seconds);
  const double samples = seconds / impl_->params.dt / every + 2.0;
  // a sample: time, brain mode, antenna touches, energies, then per node: positions,
  // velocities, headings, leg angles, stances, collisions
  const double n = this->millipede(millipede).segments();
  const double bytes = samples * (8.0 + 4 + 2 + 5 * 8 + n * (3 * 8 + 3 * 8 + 8 + 2 * 8 + 2 * 1 + 2 * 8));
  if (!(bytes <= kMaxRecorderBytes)) {
    check::fail("seconds", "needs room for " + check::show(std::ceil(samples)) + " samples, " +
                               check::show(std::ceil(bytes / 1048576.0)) + " MiB, more than the " +
                               check::show(kMaxRecorderBytes / 1048576.0) +
                               " MiB a recorder may reserve: record fewer seconds or sample less often (every)",
                check::show(seconds));
  }
  const auto reserve = static_cast<std::size_t>(samples);
  auto* r = new Recorder(millipede, every, this->millipede(millipede).segments(), reserve, impl_.get());
  impl_->recorders.emplace_back(r);
  r->sample(this->millipede(millipede), time());
  return *r;
}

// ---------------------------------------------------------------------------------------
// state blob

namespace {
constexpr char kMagic[4] = {'M', 'L', 'P', 'D'};
// 9: MillipedeParams.foot_slip and rule_timing; 8: WorldParams.implicit_bending; bdf2's history; the gear,
// wave, pairing
constexpr std::uint32_t kFormat = 9;
constexpr std::uint32_t kByteOrder = 0x01020304;

void put_nodes(BlobWriter& w, const std::vector<Eigen::Vector3d>& v) {
  w.put_bytes(v.front().data(), v.size() * sizeof(Eigen::Vector3d));
}

template <class T>
void put_array(BlobWriter& w, const std::vector<T>& v) {
  w.put_bytes(v.data(), v.size() * sizeof(T));
}

template <class T>
void get_array(BlobReader& r, std::vector<T>& v) {
  r.get_bytes(v.data(), v.size() * sizeof(T));
}

void put_terrain(BlobWriter& w, const GroundModel& g) {
  w.put(g.nx), w.put(g.ny), w.put(g.spacing), w.put(g.x0), w.put(g.y0);
  w.put_bytes(g.field.data(), g.field.size() * sizeof(double));
}

void put_obstacles(BlobWriter& w, const ObstacleSet& obstacles) {
  w.put(static_cast<std::uint32_t>(obstacles.size()));
  for (int id = 0; id < obstacles.size(); ++id) {
    const Shape& s = obstacles.shape(id);
    w.put(static_cast<std::uint32_t>(s.index()));
    auto vec = [&](const Eigen::Vector3d& v) { w.put_bytes(v.data(), 3 * sizeof(double)); };
    if (const auto* b = std::get_if<Box>(&s)) {
      vec(b->center), vec(b->half_extents), w.put(b->yaw);
    } else if (const auto* sp = std::get_if<Sphere>(&s)) {
      vec(sp->center), w.put(sp->radius);
    } else if (const auto* c = std::get_if<Cylinder>(&s)) {
      vec(c->center), w.put(c->radius), w.put(c->height);
    } else {
      const auto& m = std::get<Mesh>(s);
      w.put(static_cast<std::uint32_t>(m.vertices.rows())), w.put(static_cast<std::uint32_t>(m.triangles.rows()));
      w.put_bytes(m.vertices.data(), static_cast<std::size_t>(m.vertices.size()) * sizeof(double));
      w.put_bytes(m.triangles.data(), static_cast<std::size_t>(m.triangles.size()) * sizeof(int));
    }
  }
}


// A value read from a blob, refused unless it passes `ok` ("state: millipede 0:
// legs.stance[3] is 2 in the blob: must be 0 or 1").
template <class T, class Ok>
void expect(const std::string& where, const char* name, std::size_t i, const T& v, Ok ok, const char* rule) {
  if (ok(v)) return;
  std::string value;
  if constexpr (std::is_same_v<T, std::uint8_t>) value = std::to_string(static_cast<int>(v));
  else value = check::show(v);
  throw std::invalid_argument("state: " + where + name + (i == std::size_t(-1) ? "" : "[" + std::to_string(i) + "]") +
                              " is " + value + " in the blob: " + rule);
}
const auto kFinite = [](double v) { return std::isfinite(v); };
const auto kBool = [](std::uint8_t v) { return v <= 1; };

// The parts of a creature's state (Millipede::Impl::each_state) in a blob: each written
// as it is, and read back checked, naming what is wrong ("millipede 0: legs.stance[3]").
void put_part(BlobWriter& w, const BodyState& s) {
  put_nodes(w, s.x);
  put_nodes(w, s.v);
  w.put_bytes(s.heading.data(), s.heading.size() * sizeof(double));
}
void put_part(BlobWriter& w, const LegState& l) {
  l.arrays([&](const auto& v) { put_array(w, v); });
  w.put(l.objective);
  w.put(l.backward);
  w.put(l.push_speed);
  w.put(l.swing_speed);
}
void put_part(BlobWriter& w, const BrainState& b) {
  BrainState::each(b, [&](const auto& v) { w.put(v); });
}
// bdf2's history: nothing under the other integrators (their blobs are as before)
void put_part(BlobWriter& w, const BodyHistory& h) {
  if (h.dx.empty()) return;
  w.put(h.valid);
  put_nodes(w, h.dx);
  put_nodes(w, h.dv);
}
void put_part(BlobWriter& w, bool b) { w.put(static_cast<std::uint8_t>(b)); }
void put_part(BlobWriter& w, std::int64_t v) { w.put(v); }

void get_part(BlobReader& r, BodyState& s, const std::string& where) {
  r.get_bytes(s.x.front().data(), s.x.size() * sizeof(Eigen::Vector3d));
  r.get_bytes(s.v.front().data(), s.v.size() * sizeof(Eigen::Vector3d));
  r.get_bytes(s.heading.data(), s.heading.size() * sizeof(double));
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      expect(where, "positions", i, s.x[i][c], kFinite, "must be finite");
      expect(where, "velocities", i, s.v[i][c], kFinite, "must be finite");
    }
    expect(where, "headings", i, s.heading[i], kFinite, "must be finite");
  }
}
void get_part(BlobReader& r, LegState& l, const std::string& at) {
  l.arrays([&](auto& v) { get_array(r, v); });
  l.objective = r.get<double>();
  l.backward = r.get<std::uint8_t>();
  l.push_speed = r.get<double>();
  l.swing_speed = r.get<double>();
  for (std::size_t j = 0; j < l.theta.size(); ++j) {
    expect(at, "theta", j, l.theta[j], kFinite, "must be finite");
    expect(at, "stance", j, l.stance[j], kBool, "must be 0 or 1");
    for (int c = 0; c < 3; ++c) expect(at, "anchor", j, l.anchor[j][c], kFinite, "must be finite");
    expect(at, "wait", j, l.wait[j], [](double v) { return v >= 0.0 && std::isfinite(v); }, "must be finite and >= 0");
    expect(at, "slipping", j, l.slipping[j], kBool, "must be 0 or 1");
    expect(at, "contact", j, l.contact[j], kBool, "must be 0 or 1");
    expect(at, "collisions", j, l.collisions[j], [](std::int64_t v) { return v >= 0; }, "must be >= 0");
    expect(at, "lift", j, l.lift[j], [](double v) { return v >= 0.0 && v <= 1.0; }, "must be in [0, 1]");
  }
  expect(at, "objective", std::size_t(-1), l.objective, kFinite, "must be finite");
  expect(at, "backward", std::size_t(-1), l.backward, kBool, "must be 0 or 1");
  auto speed = [](double v) { return v >= 0.0 && v <= 1000.0; };
  expect(at, "push_speed", std::size_t(-1), l.push_speed, speed, "must be in [0, 1000] rad/s");
  expect(at, "swing_speed", std::size_t(-1), l.swing_speed, speed, "must be in [0, 1000] rad/s");
}
void get_part(BlobReader& r, BrainState& b, const std::string& where) {
  BrainState::each(b, [&](auto& v) { v = r.get<std::decay_t<decltype(v)>>(); });
  BrainState::each(b, [&](const auto& v) {
    if constexpr (std::is_floating_point_v<std::decay_t<decltype(v)>>) {
      expect(where, "state", std::size_t(-1), v, kFinite, "must be finite");
    }
  });
  auto sign = [](std::int32_t v) { return v >= -1 && v <= 1; };
  expect(where, "avoiding", std::size_t(-1), b.avoiding, sign, "must be -1, 0 or 1");
  expect(where, "last_side", std::size_t(-1), b.last_side, sign, "must be -1, 0 or 1");
  expect(where, "backing", std::size_t(-1), b.backing, [](std::int32_t v) { return v == 0 || v == 1; },
         "must be 0 or 1");
}
void get_part(BlobReader& r, BodyHistory& h, const std::string& where) {
  if (h.dx.empty()) return;
  h.valid = r.get<std::uint8_t>();
  expect(where, "valid", std::size_t(-1), h.valid, kBool, "must be 0 or 1");
  r.get_bytes(h.dx.front().data(), h.dx.size() * sizeof(Eigen::Vector3d));
  r.get_bytes(h.dv.front().data(), h.dv.size() * sizeof(Eigen::Vector3d));
  for (std::size_t i = 0; i < h.dx.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      expect(where, "dx", i, h.dx[i][c], kFinite, "must be finite");
      expect(where, "dv", i, h.dv[i][c], kFinite, "must be finite");
    }
  }
}
void get_part(BlobReader& r, bool& b, const std::string& where) {
  const auto v = r.get<std::uint8_t>();
  expect(where, "", std::size_t(-1), v, kBool, "must be 0 or 1");
  b = v != 0;
}
void get_part(BlobReader& r, std::int64_t& v, const std::string& where) {
  v = r.get<std::int64_t>();
  expect(where, "", std::size_t(-1), v, [](std::int64_t x) { return x >= 0; }, "must be >= 0");
}

}  // namespace

std::string World::get_state() const {
  UseGuard guard(impl_->user, "World.get_state", UseGuard::read);
  const Impl& w = *impl_;
  BlobWriter out;
  out.put_bytes(kMagic, 4);
  out.put(kFormat);
  out.put(kByteOrder);
  write_params(out, w.params);
  put_obstacles(out, w.obstacles);
  put_terrain(out, w.ground);
  out.put(static_cast<std::uint32_t>(w.creatures.size()));
  for (const auto& m : w.creatures) {
    write_params(out, m->internal().params);
    out.put_bytes(m->internal().model.pinned.data(), m->internal().model.pinned.size());
    out.put(static_cast<std::uint8_t>(m->internal().brain.enabled));
    out.put(static_cast<std::uint32_t>(m->internal().user_modes.size()));
  }
  out.put(w.steps);
  for (std::uint64_t s : w.rng.s) out.put(s);
  out.put(static_cast<std::int32_t>(w.next_food_id));
  out.put(static_cast<std::uint32_t>(w.food.size()));
  for (const Food& f : w.food) out.put(f.id), out.put(f.x), out.put(f.y), out.put(f.amount);
  out.put(static_cast<std::uint32_t>(w.events.size()));
  for (const Event& e : w.events) {
    out.put(e.time), out.put(e.millipede), out.put(e.food);
    out.put(static_cast<std::uint32_t>(e.kind.size()));
    out.put_bytes(e.kind.data(), e.kind.size());
  }
  for (const auto& m : w.creatures) {
    Millipede::Impl::each_state(m->internal(), [&](const char*, const auto& part, const auto&) { put_part(out, part); });
  }
  std::string blob = out.take();
  const std::uint32_t crc = crc32c(blob.data(), blob.size());
  blob.append(reinterpret_cast<const char*>(&crc), sizeof crc);
  return blob;
}

void World::set_state(const std::string& whole) {
  UseGuard guard(impl_->user, "World.set_state");
  Impl& w = *impl_;
  if (whole.size() < 16 || std::memcmp(whole.data(), kMagic, 4) != 0) {
    throw std::invalid_argument("state: not a millipede state blob (" + std::to_string(whole.size()) +
                                " bytes; it does not start with the magic 'MLPD')");
  }
  std::uint32_t format = 0;
  std::memcpy(&format, whole.data() + 4, sizeof format);
  if (format != kFormat) {
    throw std::invalid_argument("state: blob format " + std::to_string(format) + " is not supported (expected " +
                                std::to_string(kFormat) + ")");
  }
  std::uint32_t stored_crc = 0;
  std::memcpy(&stored_crc, whole.data() + whole.size() - 4, sizeof stored_crc);
  if (crc32c(whole.data(), whole.size() - 4) != stored_crc) {
    throw std::invalid_argument("state: the blob is damaged (its CRC-32C checksum does not match its " +
                                std::to_string(whole.size()) + " bytes)");
  }
  const std::string blob = whole.substr(0, whole.size() - 4);
  BlobReader in(blob);
  char magic[4];
  in.get_bytes(magic, 4);
  in.get<std::uint32_t>();
  if (in.get<std::uint32_t>() != kByteOrder) {
    throw std::invalid_argument("state: blob was written on a machine of another byte order");
  }
  expect_params(in, w.params, "WorldParams");
  {
    BlobWriter mine;
    put_obstacles(mine, w.obstacles);
    put_terrain(mine, w.ground);
    const std::string expected = mine.take();
    std::string stored(expected.size(), '\0');
    in.get_bytes(stored.data(), stored.size());
    if (stored != expected) {
      throw std::invalid_argument("state: the blob's obstacles or terrain differ from this world's");
    }
  }
  const auto count = in.get_count(0, "millipedes");
  if (count != w.creatures.size()) {
    throw std::invalid_argument("state: the blob holds " + std::to_string(count) + " millipedes but this world " +
                                std::to_string(w.creatures.size()));
  }
  for (std::size_t k = 0; k < count; ++k) {
    Millipede::Impl& c = w.body(k);
    expect_params(in, c.params, "millipede " + std::to_string(k) + ": MillipedeParams");
    std::vector<std::uint8_t> pinned(c.model.pinned.size());
    in.get_bytes(pinned.data(), pinned.size());
    if (pinned != c.model.pinned) {
      throw std::invalid_argument("state: millipede " + std::to_string(k) +
                                  " has other pinned nodes in the blob than in this world");
    }
    const bool brain = in.get<std::uint8_t>() != 0;
    const auto modes = in.get<std::uint32_t>();
    if (brain != c.brain.enabled || modes != c.user_modes.size()) {
      throw std::invalid_argument("state: millipede " + std::to_string(k) +
                                  " has another brain (or other user modes) in the blob than in this world");
    }
  }
  // read everything before changing anything
  const auto steps = in.get<std::int64_t>();
  if (steps < 0 || !std::isfinite(static_cast<double>(steps) * w.params.dt)) {
    throw std::invalid_argument("state: the blob's step count " + std::to_string(steps) + " is negative or too large");
  }
  Rng rng;
  for (auto& s : rng.s) s = in.get<std::uint64_t>();
  if ((rng.s[0] | rng.s[1] | rng.s[2] | rng.s[3]) == 0) {
    throw std::invalid_argument("state: the blob's random stream is all zeros (xoshiro256** never reaches it)");
  }
  const auto next_food_id = in.get<std::int32_t>();
  if (next_food_id < 0) {
    throw std::invalid_argument("state: the blob's next food id " + std::to_string(next_food_id) + " is negative");
  }
  constexpr std::size_t kFoodBytes = sizeof(int) + 3 * sizeof(double);
  std::vector<Food> food(in.get_count(kFoodBytes, "food"));
  int last_id = -1;
  for (Food& f : food) {
    f.id = in.get<int>(), f.x = in.get<double>(), f.y = in.get<double>(), f.amount = in.get<double>();
    if (f.id <= last_id || f.id >= next_food_id) {
      throw std::invalid_argument("state: the blob's food id " + std::to_string(f.id) +
                                  " is out of order or not below its next id " + std::to_string(next_food_id));
    }
    last_id = f.id;
    expect("", "food.position", static_cast<std::size_t>(f.id), f.x, kFinite, "must be finite");
    expect("", "food.position", static_cast<std::size_t>(f.id), f.y, kFinite, "must be finite");
    expect("", "food.amount", static_cast<std::size_t>(f.id), f.amount,
           [](double v) { return v > 0.0 && std::isfinite(v); }, "must be finite and > 0");
  }
  constexpr std::size_t kEventBytes = sizeof(double) + 2 * sizeof(int) + sizeof(std::uint32_t);
  std::vector<Event> events(in.get_count(kEventBytes, "events"));
  for (std::size_t i = 0; i < events.size(); ++i) {
    Event& e = events[i];
    e.time = in.get<double>(), e.millipede = in.get<int>(), e.food = in.get<int>();
    const auto size = in.get<std::uint32_t>();
    if (size > 64) throw std::invalid_argument("state: blob has a malformed event");
    e.kind.resize(size);
    in.get_bytes(e.kind.data(), size);
    expect("", "events.time", i, e.time, [](double v) { return v >= 0.0 && std::isfinite(v); }, "must be finite and >= 0");
    if (e.kind != "ate" || e.millipede < 0 || static_cast<std::size_t>(e.millipede) >= count || e.food < 0 ||
        e.food >= next_food_id) {
      throw std::invalid_argument("state: the blob's event " + std::to_string(i) +
                                  " is not an 'ate' event of one of this world's millipedes and food");
    }
  }
  for (std::size_t k = 0; k < count; ++k) {
    Millipede::Impl& c = w.body(k);
    const std::string where = "millipede " + std::to_string(k) + ": ";
    Millipede::Impl::each_state(c, [&](const char* name, const auto&, auto& staged) {
      get_part(in, staged, where + name);
    });
    if (c.brain_backup.mode < -1 || c.brain_backup.mode >= 3 + static_cast<int>(c.user_modes.size())) {
      throw std::invalid_argument("state: the blob's brain mode " + std::to_string(c.brain_backup.mode) +
                                  " is not one of this world's millipede " + std::to_string(k));
    }
  }
  if (!in.at_end()) throw std::invalid_argument("state: blob has trailing bytes; it is not a millipede state");
  // commit: copy into the existing buffers, so that views into them stay valid
  w.steps = steps;
  w.rng = rng;
  w.next_food_id = next_food_id;
  w.food = std::move(food);
  w.events = std::move(events);
  // vector assignments between equal sizes copy into the existing buffers: the views
  // into them stay valid
  for (std::size_t k = 0; k < count; ++k) {
    Millipede::Impl::each_state(w.body(k), [](const char*, auto& part, const auto& staged) { part = staged; });
  }
}

// ---------------------------------------------------------------------------------------
// what World::to_spec (Python) reads back

const Placement& Millipede::placement() const { return impl_->placement; }
int Millipede::user_mode_count() const { return static_cast<int>(impl_->user_modes.size()); }

HeightField World::height_field() const {
  const GroundModel& g = impl_->ground;
  HeightField h;
  if (!g.has_field()) return h;
  h.heights = g.field;
  h.nx = g.nx, h.ny = g.ny, h.spacing = g.spacing, h.x0 = g.x0, h.y0 = g.y0;
  return h;
}

const std::vector<Food>& World::food_added() const { return impl_->food_added; }

}  // namespace millipede
