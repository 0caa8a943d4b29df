#include "millipede/params.hpp"

#include "validate.hpp"

namespace millipede {

const char* to_string(Integrator integrator) {
  switch (integrator) {
    case Integrator::implicit: return "implicit";
    case Integrator::implicit_scalar: return "implicit_scalar";
    case Integrator::explicit_euler: return "explicit";
  }
  return "unknown";
}

const char* to_string(Backend backend) {
  switch (backend) {
    case Backend::native: return "native";
    case Backend::bullet: return "bullet";
  }
  return "unknown";
}

Integrator parse_integrator(const std::string& name, const char* field) {
  if (name == "implicit") return Integrator::implicit;
  if (name == "implicit_scalar") return Integrator::implicit_scalar;
  if (name == "explicit") return Integrator::explicit_euler;
  check::fail(field, "must be one of 'implicit', 'implicit_scalar', 'explicit'", "'" + name + "'");
}

Backend parse_backend(const std::string& name, const char* field) {
  if (name == "native") return Backend::native;
  if (name == "bullet") return Backend::bullet;
  check::fail(field, "must be one of 'native', 'bullet'", "'" + name + "'");
}

void MillipedeParams::validate() const {
  check::at_least("MillipedeParams.segments", segments, 2);
  check::positive("MillipedeParams.segment_length", segment_length);
  check::positive("MillipedeParams.segment_mass", segment_mass);
  check::non_negative("MillipedeParams.spring_stiffness", spring_stiffness);
  check::non_negative("MillipedeParams.spring_damping", spring_damping);
  check::positive("MillipedeParams.body_width", body_width);
  check::non_negative("MillipedeParams.bending_stiffness", bending_stiffness);
  check::positive("MillipedeParams.leg_length", leg_length);
  check::positive("MillipedeParams.standing_height", standing_height);
  if (!(standing_height < leg_length)) {
    check::fail("MillipedeParams.standing_height", "must be < leg_length (" + check::show(leg_length) + ")",
                check::show(standing_height));
  }
  if (!(leg_swing_limit > 0.0 && leg_swing_limit < 1.5707963267948966)) {
    check::fail("MillipedeParams.leg_swing_limit", "must be in (0, pi/2) rad", check::show(leg_swing_limit));
  }
  check::positive("MillipedeParams.push_speed", push_speed);
  check::positive("MillipedeParams.swing_speed", swing_speed);
  check::non_negative("MillipedeParams.swing_lift", swing_lift);
  check::positive("MillipedeParams.leg_radius", leg_radius);
  check::positive("MillipedeParams.foot_stiffness", foot_stiffness);
  check::non_negative("MillipedeParams.foot_damping", foot_damping);
  check::positive("MillipedeParams.leg_rigidity", leg_rigidity);
  check::non_negative("MillipedeParams.leg_rigidity_damping", leg_rigidity_damping);
  check::non_negative("MillipedeParams.foot_friction", foot_friction);
  check::positive("MillipedeParams.motor_gain", motor_gain);
  check::positive("MillipedeParams.motor_torque_limit", motor_torque_limit);
  check::non_negative("MillipedeParams.sense_margin", sense_margin);
  check::positive("MillipedeParams.wait_timeout", wait_timeout);
  check::non_negative("MillipedeParams.turn_speed", turn_speed);
  if (!(head_turn_limit >= 0.0 && head_turn_limit <= 3.141592653589793)) {
    check::fail("MillipedeParams.head_turn_limit", "must be in [0, pi] rad", check::show(head_turn_limit));
  }
  check::positive("MillipedeParams.antenna_length", antenna_length);
  if (!(antenna_angle >= 0.0 && antenna_angle <= 1.5707963267948966)) {
    check::fail("MillipedeParams.antenna_angle", "must be in [0, pi/2] rad", check::show(antenna_angle));
  }
  check::positive("MillipedeParams.antenna_radius", antenna_radius);
  check::non_negative("MillipedeParams.smell_range", smell_range);
  check::positive("MillipedeParams.eating_radius", eating_radius);
  check::non_negative("MillipedeParams.random_turn_max", random_turn_max);
  check::positive("MillipedeParams.random_turn_interval", random_turn_interval);
  check::non_negative("MillipedeParams.home_range", home_range);
  check::positive("MillipedeParams.avoid_turn", avoid_turn);
  check::non_negative("MillipedeParams.avoid_hold", avoid_hold);
  if (!(follow_fraction > 0.0 && follow_fraction <= 1.0)) {
    check::fail("MillipedeParams.follow_fraction", "must be in (0, 1]", check::show(follow_fraction));
  }
  check::non_negative("MillipedeParams.back_off_distance", back_off_distance);
  check::non_negative("MillipedeParams.back_off_time", back_off_time);
  check::positive("MillipedeParams.stuck_time", stuck_time);
  check::non_negative("MillipedeParams.stuck_distance", stuck_distance);
}

void WorldParams::validate() const {
  check::positive("WorldParams.dt", dt);
  const auto i = static_cast<std::int32_t>(integrator);
  if (i < 0 || i > 2) check::fail("WorldParams.integrator", "is not a known integrator", check::show(i));
  const auto b = static_cast<std::int32_t>(backend);
  if (b < 0 || b > 1) check::fail("WorldParams.backend", "is not a known backend", check::show(b));
  if (backend == Backend::bullet) {
    check::fail("WorldParams.backend", "'bullet' is not available in this build yet (use 'native')",
                "'bullet'");
  }
  check::non_negative("WorldParams.gravity", gravity);
  check::finite("WorldParams.ground_height", ground_height);
  check::positive("WorldParams.ground_stiffness", ground_stiffness);
  check::non_negative("WorldParams.ground_damping", ground_damping);
  check::non_negative("WorldParams.ground_friction", ground_friction);
  check::positive("WorldParams.friction_slip_speed", friction_slip_speed);
  check::positive("WorldParams.max_speed", max_speed);
  check::positive("WorldParams.control_period", control_period);
}

}  // namespace millipede
