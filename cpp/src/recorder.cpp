// The public API of a recorder: Recorder (millipede/world.hpp).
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

}  // namespace millipede
