#include "state/legs.hpp"

#include <cmath>
#include <limits>

namespace millipede {

LegModel LegModel::from_params(const MillipedeParams& p) {
  LegModel m;
  m.enabled = p.legs;
  m.n = p.segments;
  m.half_width = 0.5 * p.body_width;
  const double phi0 = std::asin(p.standing_height / p.leg_length);
  m.reach = p.leg_length * std::cos(phi0);
  m.drop = p.standing_height;
  m.theta_max = p.leg_swing_limit;
  m.push_speed = p.push_speed;
  m.swing_speed = p.swing_speed;
  m.gear_sum = p.push_speed + p.swing_speed;
  m.lift = p.swing_lift;
  m.radius = p.leg_radius;
  m.k_foot = p.foot_stiffness;
  m.c_foot = p.foot_damping;
  m.k_rig = p.leg_rigidity;
  m.c_rig = p.leg_rigidity_damping;
  m.mu = p.foot_friction;
  m.motor_gain = p.motor_gain;
  m.torque_limit = p.motor_torque_limit;
  m.coordination = p.leg_coordination;
  m.yield = p.leg_coordination && p.rule_yield;
  m.early = p.leg_coordination && p.rule_early_liftoff;
  m.wait = p.leg_coordination && p.rule_wait;
  m.pair = p.leg_coordination && p.rule_pair;
  m.swing_stall = p.leg_coordination && p.rule_swing_stall;
  m.retrograde = p.wave == Wave::retrograde;
  m.antiphase = p.pairing == Pairing::antiphase;
  m.pair_lift = p.pair_lift;
  m.sense_distance = 2.0 * p.leg_radius + p.sense_margin;
  m.wait_timeout = p.wait_timeout;
  m.pair_window = p.pair_window;
  m.antiphase_window = p.antiphase_window;
  m.sense_fraction = p.sense_fraction;
  m.heading_link = p.swing_heading_link;
  m.sense_distance_max = 2.0 * p.leg_radius + p.sense_fraction * 2.0 * p.leg_length;
  m.gear_from = p.gear_rules_from;
  m.gear_full = p.gear_rules_full;
  m.fast_sense_fraction = p.fast_sense_fraction;
  m.fast_heading_link = p.fast_heading_link;
  m.fast_sense_distance_max = 2.0 * p.leg_radius + p.fast_sense_fraction * 2.0 * p.leg_length;
  m.turn_speed = p.turn_speed;
  m.head_limit = p.head_turn_limit;
  m.turn_clearance = p.turn_clearance;
  m.turn_duty = p.turn_gear;
  m.turn_angle = p.turn_gear_angle;
  m.shift_rate = p.gear_shift_rate;
  m.coulomb = p.foot_slip == FootSlip::coulomb;
  m.midstep = p.rule_timing == RuleTiming::midstep;
  return m;
}

void LegState::resize(int n) {
  const auto m = static_cast<std::size_t>(2 * n);
  theta.assign(m, 0.0);
  stance.assign(m, 1);
  anchor.assign(m, Eigen::Vector3d::Zero());
  wait.assign(m, 0.0);
  slipping.assign(m, 0);
  contact.assign(m, 0);
  collisions.assign(m, 0);
  lift.assign(m, 1.0);
  objective = 0.0;
  backward = 0;
  push_speed = swing_speed = gear_set = 0.0;
}
void LegScratch::resize(int n) {
  const auto m = static_cast<std::size_t>(2 * n);
  fwd.assign(static_cast<std::size_t>(n), Eigen::Vector3d::UnitX());
  lft.assign(static_cast<std::size_t>(n), Eigen::Vector3d::UnitY());
  frame_heading.assign(static_cast<std::size_t>(n), std::numeric_limits<double>::quiet_NaN());
  hip.assign(m, Eigen::Vector3d::Zero());
  foot.assign(m, Eigen::Vector3d::Zero());
  next_foot.assign(m, Eigen::Vector3d::Zero());
  gap.assign(m, 0.0);
  next_gap.assign(m, 0.0);
  next_stance.assign(m, 0);
  next_theta.assign(m, 0.0);
  next_lift.assign(m, 1.0);
  near_ids.clear();
  near_start.assign(static_cast<std::size_t>(n) + 1, 0);
}

void FrameCache::resize(int n) {
  heading.assign(static_cast<std::size_t>(n), std::numeric_limits<double>::quiet_NaN());
  cos_sin.assign(static_cast<std::size_t>(n), Eigen::Vector2d(1.0, 0.0));
}

}  // namespace millipede
