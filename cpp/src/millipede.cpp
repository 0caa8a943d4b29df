// The public API of one creature: Millipede (millipede/world.hpp).
#include "millipede/world.hpp"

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

namespace millipede {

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
void copy_nodes(const char* field, int n, const double* xyz, std::size_t count, std::vector<Eigen::Vector3d>& out) {
  if (count != static_cast<std::size_t>(3 * n)) {
    check::fail(field, "must have shape (" + std::to_string(n) + ", 3)", std::to_string(count) + " values");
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
    e.gravity +=
        c.model.mass[static_cast<std::size_t>(i)] * c.world->gravity * c.state.x[static_cast<std::size_t>(i)].z();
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
double Millipede::gear_set() const { return impl_->leg_state.gear_set; }
std::pair<double, double> Millipede::gear_speeds() const {
  return {impl_->leg_state.push_speed, impl_->leg_state.swing_speed};
}

// what World::to_spec (Python) reads back

const Placement& Millipede::placement() const { return impl_->placement; }
int Millipede::user_mode_count() const { return static_cast<int>(impl_->user_modes.size()); }
const BrainMode& Millipede::user_mode(int i) const {
  if (i < 0 || i >= user_mode_count()) {
    throw std::out_of_range("Millipede::user_mode: i = " + std::to_string(i) + " but it has " +
                            std::to_string(user_mode_count()) + " user modes");
  }
  return *impl_->user_modes[static_cast<std::size_t>(i)];
}
}  // namespace millipede
