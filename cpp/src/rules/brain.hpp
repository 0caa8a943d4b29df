#pragma once
// Perception (antennas: touch and smell) and the brain's modes (MODEL.md 6-7). See the
// public header millipede/brain.hpp for what a mode is.
//
// Touch: each antenna is a thin capsule from the head, at antenna_angle to either side of
// the heading, in the horizontal plane. The obstacles near it come from the broadphase;
// whether it touches one is FCL's narrowphase (capsule against the shape); where along it
// the first contact lies is found by marching the exact signed distance along its axis.
// Other millipedes' nodes are spheres, intersected exactly.
// Smell: the nearest food within smell_range gives distance and bearing; the antenna tips
// also sample a concentration sum amount exp(-d / (smell_range / 3)) over the food in
// range, whose left-right difference is reported too.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/obstacles.hpp"
#include "millipede/brain.hpp"
#include "millipede/params.hpp"
#include "millipede/world.hpp"
#include "rules/legs.hpp"
#include "state/body.hpp"
#include "state/creature.hpp"
#include "util/rng.hpp"
#include "util/validate.hpp"

namespace millipede {

struct BrainModel {
  bool enabled = true;
  double antenna_length = 0.0, antenna_angle = 0.0, antenna_radius = 0.0;
  double smell_range = 0.0, eating_radius = 0.0;
  double random_turn_max = 0.0, random_turn_interval = 0.0, avoid_turn = 0.0, avoid_hold = 0.0;
  double home_range = 0.0, turn_radius = 0.0;
  double stuck_time = 0.0, stuck_distance = 0.0;
  bool follow_walls = true;
  double follow_fraction = 0.0, back_off_distance = 0.0, back_off_time = 0.0;
  static BrainModel from_params(const MillipedeParams& p, bool enabled);
};

// Another body, as antennas see it.
struct BodyView {
  const std::vector<Eigen::Vector3d>* x = nullptr;
  double radius = 0.0;
};

// Antenna axes of the head now: base (the head) and the two tips, [left, right].
void antenna_axes(const BrainModel& brain, const BodyState& body, Eigen::Vector3d& base, Eigen::Vector3d tips[2]);

// Senses: touch against the obstacles (with `near_scratch` as the broadphase buffer) and
// the other bodies, and smell of the food.
Perception sense(const BrainModel& brain, const BodyState& body, double time, const ObstacleSet& obstacles,
                 std::vector<int>& near_scratch, const BodyView* others, int other_count, const std::vector<Food>& food,
                 double objective_turn, const double home[2]);

// The brain's door for its modes: objective turns relative to the heading now, and the
// world's random stream.
class BrainTick : public BrainControl {
 public:
  BrainTick(Rng& rng, double* objective, std::uint8_t* backward, double heading, const LegModel* legs = nullptr,
            LegState* leg_state = nullptr)
      : rng_(rng), objective_(objective), backward_(backward), heading_(heading), legs_(legs), leg_state_(leg_state) {}
  void set_objective_turn(double angle) override {
    // (the field's name is a std::string made only for the error: a tick allocates nothing)
    if (!std::isfinite(angle)) check::finite("BrainControl.set_objective_turn: angle", angle);
    *objective_ = heading_ + angle;
  }
  double uniform() override { return rng_.uniform(); }
  void set_backward(bool backward) override { *backward_ = backward ? 1 : 0; }
  void set_gear(double duty) override {
    if (!legs_ || !legs_->enabled) throw std::logic_error("BrainControl.set_gear: this millipede has no legs");
    millipede::set_gear(*legs_, duty, *leg_state_, "BrainControl.set_gear: duty");
  }

 private:
  Rng& rng_;
  double* objective_;
  std::uint8_t* backward_;
  double heading_;
  const LegModel* legs_;
  LegState* leg_state_;
};

void think(const BrainModel& brain, const Perception& p, BrainState& state,
           const std::vector<std::shared_ptr<BrainMode>>& user_modes, BrainControl& control);

// Name of mode index `mode` (built-ins, then user modes); "none" for -1.
// One brain tick: picks the highest-priority mode that wants control (state.mode) and lets
// it steer.
std::string mode_name(std::int32_t mode, const std::vector<std::shared_ptr<BrainMode>>& user_modes);

}  // namespace millipede
