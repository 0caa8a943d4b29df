// The public API of a world: World (millipede/world.hpp).
#include "millipede/world.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <type_traits>

#include "geometry/obstacles.hpp"
#include "mechanics/native/contacts.hpp"
#include "millipede/errors.hpp"
#include "rules/brain.hpp"
#include "rules/legs.hpp"
#include "state/body.hpp"
#include "util/in_use.hpp"
#include "util/reserved.hpp"
#include "util/rng.hpp"
#include "util/validate.hpp"
#include "world_impl.hpp"

#include "step/stepper.hpp"

namespace millipede {

// ---------------------------------------------------------------------------------------
// internal data

constexpr double kMaxCoordinate = 1e6;
// The most memory one recorder may reserve when it is made [bytes] (4 GiB).
constexpr double kMaxRecorderBytes = 4.0 * 1024 * 1024 * 1024;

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

namespace {

// A body's lists of the obstacles near it and near its antennas (their capacity is what a
// step may fill without allocating): room for as many pieces as the world has, up to 256
// and 64; a world without obstacles reserves none (each grows as obstacles are added).
void reserve_near_lists(Millipede::Impl& c, int pieces) {
  const auto near = static_cast<std::size_t>(std::min(pieces, 256));
  const auto antenna = static_cast<std::size_t>(std::min(pieces, 64));
  if (c.near_obstacles.capacity() < near) c.near_obstacles.reserve(near);
  if (c.near_cache.capacity() < near) c.near_cache.reserve(near);
  if (c.antenna_near.capacity() < antenna) c.antenna_near.reserve(antenna);
}

// The largest body the Bullet backend takes: sections [20000: added in ~25 s, a step ~1 s].
constexpr int kMaxBulletSegments = 20000;

std::string shape_kind(const Shape& s) {
  if (std::holds_alternative<Box>(s)) return "box";
  if (std::holds_alternative<Sphere>(s)) return "sphere";
  if (std::holds_alternative<Cylinder>(s)) return "cylinder";
  return "mesh";
}

std::string point(const Eigen::Vector3d& x) {
  return "(" + check::show(x.x()) + ", " + check::show(x.y()) + ", " + check::show(x.z()) + ")";
}

// A placement that would put a node's centre inside an obstacle is refused, naming the obstacle: its contact would throw the body out at metres a second (a
// body placed into a box reached 4.67 m/s in one step). (Legs that start in an obstacle are
// the rules' to free: a planted leg pushed into one lifts off, MODEL.md 3.)
void check_clear_of_obstacles(const ObstacleSet& obstacles, const Millipede::Impl& c) {
  if (obstacles.size() == 0) return;
  auto refuse = [&](int owner, int k, const Eigen::Vector3d& x) {
    check::fail("position",
                "puts the millipede into obstacle " + std::to_string(owner) + " (a " +
                    shape_kind(obstacles.shape(owner)) + "): node " + std::to_string(k) + " at " + point(x) +
                    " is inside it; place it clear of it",
                "(" + check::show(c.placement.x) + ", " + check::show(c.placement.y) + ")");
  };
  std::vector<int> near;
  for (int k = 0; k < c.model.n; ++k) {
    const Eigen::Vector3d& x = c.state.x[static_cast<std::size_t>(k)];
    obstacles.query_box(x.array() - c.model.radius, x.array() + c.model.radius, near);
    for (int id : near) {
      Eigen::Vector3d n;
      const int owner = obstacles.owner(id);
      // (the node's centre inside: a sphere that only overlaps the surface is a contact the
      // penalty takes, as in any step; closed meshes below)
      if (obstacles.is_triangle(id) || !(obstacles.distance(id, x, n) < 0.0)) continue;
      refuse(owner, k, x);
    }
    // a closed mesh holds a node deep inside it far from every one of its triangles
    for (int owner = 0; owner < obstacles.size(); ++owner) {
      if (!std::holds_alternative<Mesh>(obstacles.shape(owner)) || !obstacles.closed(owner)) continue;
      Eigen::Vector3d q;
      if (obstacles.inside_depth(owner, x, q) > 0.0) refuse(owner, k, x);
    }
  }
}

}  // namespace

Millipede& World::add_millipede(const MillipedeParams& params, const Placement& placement) {
  UseGuard guard(impl_->user, "World.add_millipede");
  params.validate();
  check::in_range("position[0]", placement.x, -kMaxCoordinate, kMaxCoordinate);
  check::in_range("position[1]", placement.y, -kMaxCoordinate, kMaxCoordinate);
  check::in_range("heading", placement.heading, -kMaxCoordinate, kMaxCoordinate);
  if (placement.height) check::in_range("height", *placement.height, -kMaxCoordinate, kMaxCoordinate);
  if (impl_->params.backend == Backend::bullet && params.segments > kMaxBulletSegments) {
    check::fail("MillipedeParams.segments",
                "must be at most " + std::to_string(kMaxBulletSegments) +
                    " under WorldParams.backend 'bullet' (3 Bullet bodies and 2 hinges a section, in one "
                    "broadphase whose insertion of a long body grows faster than its length)",
                std::to_string(params.segments));
  }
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
  c->legs = LegModel::from_params(params);
  reserve_near_lists(*c, impl_->obstacles.pieces());
  if (impl_->params.backend == Backend::native && impl_->params.integrator == Integrator::bdf2) c->history.resize(n);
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
      check::fail("position",
                  "must put every node within 1e6 m of the origin (node " + std::to_string(i) + " is at " +
                      check::show(x.x()) + ", " + check::show(x.y()) + ")",
                  "(" + check::show(placement.x) + ", " + check::show(placement.y) + ")");
    }
  }
  check_clear_of_obstacles(impl_->obstacles, *c);
  init_legs(c->legs, c->state, impl_->ground, placement.random_legs ? &impl_->rng : nullptr, c->leg_state);
  c->brain = BrainModel::from_params(params, placement.brain);
  c->brain_state.home[0] = c->state.x[0].x();  // home: where it was placed
  c->brain_state.home[1] = c->state.x[0].y();
  c->brain_state.check_time = time();
  c->brain_state.check_at[0] = c->brain_state.home[0];
  c->brain_state.check_at[1] = c->brain_state.home[1];
  Impl& w = *impl_;
  const std::size_t bodies = w.creatures.size() + 1;
  w.others.reserve(bodies);
  w.bodies.reserve(bodies);
  w.neighbours.reserve(bodies);
  if (!w.mechanics) {  // the terrain is fixed from now on
    w.scene = Scene{&w.params, &w.ground, &w.obstacles, &w.bodies, &w.profile, &w.profiling};
    w.mechanics = make_mechanics(w.scene);
    for (int id = 0; id < w.obstacles.size(); ++id) w.mechanics->add_obstacle(w.obstacles.shape(id));
  }
  if (!w.mechanics->steps_each_body()) {
    c->leg_scratch.resize(n);
    if (c->legs.enabled) c->theta_at_t.assign(static_cast<std::size_t>(2 * n), 0.0);
  } else if (n > w.scratch_n) {  // the shared scratch grows to the longest body
    w.leg_scratch.resize(n);
    w.scratch_n = n;
  }
  if (w.mechanics->steps_each_body() && !w.creatures.empty()) {
    // bodies that share the scratch keep their frames by heading (FrameCache): sized once a
    // world has two, for every body with legs
    for (std::size_t k = 0; k < w.creatures.size(); ++k) {
      Millipede::Impl& o = w.body(k);
      if (o.legs.enabled && o.frames.empty()) o.frames.resize(o.legs.n);
    }
    if (c->legs.enabled) c->frames.resize(n);
  }
  // what the backend reads and writes of it (mechanics.hpp)
  BodyIn in{&c->model, &c->legs, &w.scratch_of(*c), &c->near_obstacles, &c->theta_at_t};
  BodyOut out{&c->state, &c->leg_state, &c->history};
  w.mechanics->add_body(in, out);
  w.in.push_back(in);
  w.out.push_back(out);
  w.checkpoint.add_body(c->now);
  // body k's radius at index k (an entry left by an add that failed after it is dropped)
  w.bodies.radius.resize(w.creatures.size());
  w.bodies.radius.push_back(c->model.radius);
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
std::int64_t held(const LegScratch& c) {
  return held(c.fwd) + held(c.lft) + held(c.frame_heading) + held(c.hip) + held(c.foot) + held(c.next_foot) +
         held(c.gap) + held(c.next_gap) + held(c.next_stance) + held(c.next_theta) + held(c.next_lift) +
         held(c.near_ids) + held(c.near_start);
}

}  // namespace

Memory World::memory() const {
  UseGuard guard(impl_->user, "World.memory", UseGuard::read);
  const Impl& w = *impl_;
  Memory m;
  for (std::size_t k = 0; k < w.creatures.size(); ++k) {
    const Millipede::Impl& c = w.creatures[k]->internal();
    m.state += held_bytes(c.now);
    m.backups += held_bytes(w.checkpoint.saved(k));
    // (the state's fixed-size parts live in the creature's own block: counted in state)
    m.models += held(c.model.mass) + held(c.model.rest_length) + held(c.model.pinned) +
                static_cast<std::int64_t>(sizeof(Millipede) + sizeof(Millipede::Impl) + sizeof(CreatureState)) -
                held_bytes(CreatureState{}) * 2;
    m.lists += held(c.near_obstacles) + held(c.near_cache) + held(c.antenna_near) + held(c.frames.heading) +
               held(c.frames.cos_sin);
    m.scratch +=
        held(c.leg_scratch) + held(c.theta_at_t);  // (a backend that steps every body at once: each body's own)
  }
  if (w.mechanics) {
    m.scratch += w.mechanics->scratch_bytes();
    m.lists += w.mechanics->list_bytes();
  }
  m.scratch += held(w.leg_scratch);
  m.world = static_cast<std::int64_t>(w.obstacles.bytes()) + w.bodies.bytes() + held(w.food) + held(w.food_added) +
            held(w.events) + held(w.others) + held(w.neighbours) + held(w.creatures) + held(w.recorders) + held(w.in) +
            held(w.out);
  for (const auto& r : w.recorders) {
    m.recorders += held(r->times()) + held(r->positions()) + held(r->velocities()) + held(r->headings()) +
                   held(r->leg_angles()) + held(r->leg_stance()) + held(r->leg_collisions()) + held(r->brain_modes()) +
                   held(r->antenna_touch()) + held(r->energies());
  }
  return m;
}

double World::time() const { return static_cast<double>(impl_->steps) * impl_->params.dt; }
std::int64_t World::step_count() const { return impl_->steps; }

void World::step(std::int64_t n) { step_until(n, std::function<bool()>{}); }

std::int64_t World::steps_for(double seconds) const {
  if (!(seconds >= 0.0) || !std::isfinite(seconds))
    check::fail("seconds", "must be finite and >= 0", check::show(seconds));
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
namespace {

void check_step_arguments(std::int64_t n, std::int64_t poll_every) {
  if (n < 0) check::fail("World.step: n", "must be >= 0", std::to_string(n));
  if (poll_every < 1) check::fail("World.step: poll_every", "must be >= 1", std::to_string(poll_every));
}

}  // namespace

std::int64_t World::step_until(std::int64_t n, const std::function<bool()>& stop, std::int64_t poll_every) {
  check_step_arguments(n, poll_every);
  UseGuard guard(impl_->user, "World.step");
  Stepper stepper(*impl_);  // (the stages: step/stepper.cpp)
  std::int64_t done = 0;
  for (; done < n; ++done) {
    if (stop && done > 0 && done % poll_every == 0) {
      if (stop()) break;
      stepper.polled();  // (the caller may have changed the world)
    }
    try {
      stepper.step();
    } catch (const Diverged& d) {
      stepper.fail(d);  // the checkpoint restored, the good steps replayed, SimulationError
    } catch (...) {
      stepper.roll_back();  // a user mode raised: the world stays as it was before the step
      throw;
    }
  }
  stepper.finish();
  return done;
}

void World::set_height_field(const std::vector<double>& heights, int nx, int ny, double spacing, double x0, double y0) {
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
    check::fail("height_field.heights",
                "must have shape (ny, nx) = (" + std::to_string(ny) + ", " + std::to_string(nx) + ")",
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
  for (auto& c : impl_->creatures) reserve_near_lists(c->internal(), impl_->obstacles.pieces());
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
    check::fail("millipede", "must be in [0, " + std::to_string(millipede_count() - 1) + "]",
                std::to_string(millipede));
  }
  check::at_least("every", every, 1);
  check::non_negative("seconds", seconds);
  const double samples = seconds / impl_->params.dt / every + 2.0;
  // a sample: time, brain mode, antenna touches, energies, then per node: positions,
  // velocities, headings, leg angles, stances, collisions
  const double n = this->millipede(millipede).segments();
  const double bytes = samples * (8.0 + 4 + 2 + 5 * 8 + n * (3 * 8 + 3 * 8 + 8 + 2 * 8 + 2 * 1 + 2 * 8));
  if (!(bytes <= kMaxRecorderBytes)) {
    check::fail("seconds",
                "needs room for " + check::show(std::ceil(samples)) + " samples, " +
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
