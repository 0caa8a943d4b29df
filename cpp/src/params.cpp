#include "millipede/params.hpp"

#include "util/validate.hpp"

#include <array>
#include <string>
#include <utility>

namespace millipede {

namespace {

// The names of an enumeration's values, as Python and the messages spell them.
template <class E, std::size_t N>
using Names = std::array<std::pair<E, const char*>, N>;

constexpr Names<Integrator, 4> kIntegrators{{{Integrator::implicit, "implicit"},
                                             {Integrator::implicit_scalar, "implicit_scalar"},
                                             {Integrator::explicit_euler, "explicit"},
                                             {Integrator::bdf2, "bdf2"}}};
constexpr Names<Backend, 2> kBackends{{{Backend::native, "native"}, {Backend::bullet, "bullet"}}};
constexpr Names<Wave, 2> kWaves{{{Wave::direct, "direct"}, {Wave::retrograde, "retrograde"}}};
constexpr Names<FootSlip, 2> kFootSlips{{{FootSlip::motor, "motor"}, {FootSlip::coulomb, "coulomb"}}};
constexpr Names<Pairing, 2> kPairings{{{Pairing::in_phase, "in_phase"}, {Pairing::antiphase, "antiphase"}}};
constexpr Names<RuleTiming, 2> kRuleTimings{{{RuleTiming::start, "start"}, {RuleTiming::midstep, "midstep"}}};

template <class E, std::size_t N>
const char* name_of(const Names<E, N>& names, E value) {
  for (const auto& [v, name] : names)
    if (v == value) return name;
  return "unknown";
}

// The value named `name`; else std::invalid_argument naming `field`, the names and the value.
template <class E, std::size_t N>
E parse_name(const Names<E, N>& names, const std::string& name, const char* field) {
  std::string known;
  for (const auto& [v, n] : names) {
    if (name == n) return v;
    known += (known.empty() ? "'" : ", '") + std::string(n) + "'";
  }
  check::fail(field, "must be one of " + known, "'" + name + "'");
}

// A value of the enumeration that none of its names names (an integer cast to it): refused,
// naming `field`, the names and the value.
template <class E, std::size_t N>
void check_named(const Names<E, N>& names, E value, const char* field) {
  std::string known;
  for (const auto& [v, n] : names) {
    if (v == value) return;
    known += (known.empty() ? "'" : ", '") + std::string(n) + "'";
  }
  check::fail(field, "must be one of " + known, check::show(static_cast<std::int32_t>(value)));
}

}  // namespace

const char* to_string(Integrator integrator) { return name_of(kIntegrators, integrator); }
const char* to_string(Backend backend) { return name_of(kBackends, backend); }
const char* to_string(Wave wave) { return name_of(kWaves, wave); }
const char* to_string(Pairing pairing) { return name_of(kPairings, pairing); }
const char* to_string(FootSlip slip) { return name_of(kFootSlips, slip); }
const char* to_string(RuleTiming timing) { return name_of(kRuleTimings, timing); }

Integrator parse_integrator(const std::string& name, const char* field) {
  return parse_name(kIntegrators, name, field);
}
Backend parse_backend(const std::string& name, const char* field) { return parse_name(kBackends, name, field); }
Wave parse_wave(const std::string& name, const char* field) { return parse_name(kWaves, name, field); }
Pairing parse_pairing(const std::string& name, const char* field) { return parse_name(kPairings, name, field); }
FootSlip parse_foot_slip(const std::string& name, const char* field) { return parse_name(kFootSlips, name, field); }
RuleTiming parse_rule_timing(const std::string& name, const char* field) {
  return parse_name(kRuleTimings, name, field);
}

void MillipedeParams::validate() const {
  check::in_range("MillipedeParams.segments", segments, 2, kMaxSegments);
  check::positive_at_most("MillipedeParams.segment_length", segment_length, 10.0);
  check::positive_at_most("MillipedeParams.segment_mass", segment_mass, 1000.0);
  check::non_negative_at_most("MillipedeParams.spring_stiffness", spring_stiffness, 1e9);
  check::non_negative_at_most("MillipedeParams.spring_damping", spring_damping, 1e9);
  check::positive_at_most("MillipedeParams.body_width", body_width, 10.0);
  check::non_negative_at_most("MillipedeParams.bending_stiffness", bending_stiffness, 1e6);
  check::positive_at_most("MillipedeParams.leg_length", leg_length, 10.0);
  check::positive("MillipedeParams.standing_height", standing_height);
  if (!(standing_height < leg_length)) {
    check::fail("MillipedeParams.standing_height", "must be < leg_length (" + check::show(leg_length) + ")",
                check::show(standing_height));
  }
  if (!(leg_swing_limit > 0.0 && leg_swing_limit < 1.5707963267948966)) {
    check::fail("MillipedeParams.leg_swing_limit", "must be in (0, pi/2) rad", check::show(leg_swing_limit));
  }
  check::positive_at_most("MillipedeParams.push_speed", push_speed, 1000.0);
  check::positive_at_most("MillipedeParams.swing_speed", swing_speed, 1000.0);
  check::non_negative_at_most("MillipedeParams.swing_lift", swing_lift, 10.0);
  check::positive_at_most("MillipedeParams.leg_radius", leg_radius, 1.0);
  check::positive_at_most("MillipedeParams.foot_stiffness", foot_stiffness, 1e9);
  check::non_negative_at_most("MillipedeParams.foot_damping", foot_damping, 1e9);
  check::positive_at_most("MillipedeParams.leg_rigidity", leg_rigidity, 1e9);
  check::non_negative_at_most("MillipedeParams.leg_rigidity_damping", leg_rigidity_damping, 1e9);
  check::non_negative_at_most("MillipedeParams.foot_friction", foot_friction, 100.0);
  check::positive_at_most("MillipedeParams.motor_gain", motor_gain, 1e9);
  check::positive_at_most("MillipedeParams.motor_torque_limit", motor_torque_limit, 1e6);
  check::non_negative_at_most("MillipedeParams.sense_margin", sense_margin, 10.0);
  check::positive_at_most("MillipedeParams.wait_timeout", wait_timeout, 1e6);
  if (!(swing_heading_link >= 0.0 && swing_heading_link <= 1.0)) {
    check::fail("MillipedeParams.swing_heading_link", "must be in [0, 1]", check::show(swing_heading_link));
  }
  if (!(sense_fraction >= 0.0 && sense_fraction < 1.0)) {
    check::fail("MillipedeParams.sense_fraction", "must be in [0, 1)", check::show(sense_fraction));
  }
  if (!(gear_rules_from >= 0.2 && gear_rules_from <= 0.85)) {
    check::fail("MillipedeParams.gear_rules_from", "must be a duty factor in [0.2, 0.85]",
                check::show(gear_rules_from));
  }
  if (!(gear_rules_full >= 0.2 && gear_rules_full <= gear_rules_from)) {
    check::fail("MillipedeParams.gear_rules_full",
                "must be a duty factor in [0.2, gear_rules_from = " + check::show(gear_rules_from) + "]",
                check::show(gear_rules_full));
  }
  if (!(fast_sense_fraction >= 0.0 && fast_sense_fraction < 1.0)) {
    check::fail("MillipedeParams.fast_sense_fraction", "must be in [0, 1)", check::show(fast_sense_fraction));
  }
  check::non_negative_at_most("MillipedeParams.gear_shift_rate", gear_shift_rate, 1000.0);
  if (!(fast_heading_link >= 0.0 && fast_heading_link <= 1.0)) {
    check::fail("MillipedeParams.fast_heading_link", "must be in [0, 1]", check::show(fast_heading_link));
  }
  if (!(pair_window > 0.0 && pair_window <= 1.0)) {
    check::fail("MillipedeParams.pair_window", "must be in (0, 1] cycle", check::show(pair_window));
  }
  if (!(antiphase_window > 0.0 && antiphase_window < 0.5)) {
    check::fail("MillipedeParams.antiphase_window", "must be in (0, 0.5) cycle", check::show(antiphase_window));
  }
  check_named(kWaves, wave, "MillipedeParams.wave");
  check_named(kPairings, pairing, "MillipedeParams.pairing");
  check_named(kFootSlips, foot_slip, "MillipedeParams.foot_slip");
  check_named(kRuleTimings, rule_timing, "MillipedeParams.rule_timing");
  check::non_negative_at_most("MillipedeParams.turn_speed", turn_speed, 1000.0);
  if (!(head_turn_limit >= 0.0 && head_turn_limit <= 3.141592653589793)) {
    check::fail("MillipedeParams.head_turn_limit", "must be in [0, pi] rad", check::show(head_turn_limit));
  }
  check::positive_at_most("MillipedeParams.antenna_length", antenna_length, 10.0);
  if (!(antenna_angle >= 0.0 && antenna_angle <= 1.5707963267948966)) {
    check::fail("MillipedeParams.antenna_angle", "must be in [0, pi/2] rad", check::show(antenna_angle));
  }
  check::positive_at_most("MillipedeParams.antenna_radius", antenna_radius, 1.0);
  check::non_negative_at_most("MillipedeParams.smell_range", smell_range, 1e4);
  check::positive_at_most("MillipedeParams.eating_radius", eating_radius, 100.0);
  check::non_negative_at_most("MillipedeParams.random_turn_max", random_turn_max, 3.141592653589793);
  check::positive_at_most("MillipedeParams.random_turn_interval", random_turn_interval, 1e6);
  check::non_negative_at_most("MillipedeParams.home_range", home_range, 1e4);
  check::non_negative_at_most("MillipedeParams.turn_radius", turn_radius, 100.0);
  if (!(turn_gear == 0.0 || (turn_gear >= 0.2 && turn_gear <= 0.85))) {
    check::fail("MillipedeParams.turn_gear", "must be 0 (off) or a duty factor in [0.2, 0.85]", check::show(turn_gear));
  }
  if (!(turn_gear_angle >= 0.0 && turn_gear_angle <= 3.141592653589793)) {
    check::fail("MillipedeParams.turn_gear_angle", "must be in [0, pi] rad", check::show(turn_gear_angle));
  }
  check::positive_at_most("MillipedeParams.avoid_turn", avoid_turn, 3.141592653589793);
  check::non_negative_at_most("MillipedeParams.avoid_hold", avoid_hold, 1e6);
  if (!(follow_fraction > 0.0 && follow_fraction <= 1.0)) {
    check::fail("MillipedeParams.follow_fraction", "must be in (0, 1]", check::show(follow_fraction));
  }
  check::non_negative_at_most("MillipedeParams.back_off_distance", back_off_distance, 10.0);
  check::non_negative_at_most("MillipedeParams.back_off_time", back_off_time, 1e6);
  check::positive_at_most("MillipedeParams.stuck_time", stuck_time, 1e6);
  check::non_negative_at_most("MillipedeParams.stuck_distance", stuck_distance, 100.0);
}

bool backend_available(Backend backend) {
#ifdef MILLIPEDE_HAS_BULLET
  return backend == Backend::native || backend == Backend::bullet;
#else
  return backend == Backend::native;
#endif
}

std::vector<std::string> available_backends() {
  std::vector<std::string> names;
  for (Backend b : {Backend::native, Backend::bullet}) {
    if (backend_available(b)) names.emplace_back(to_string(b));
  }
  return names;
}

void WorldParams::validate() const {
  check::in_range("WorldParams.dt", dt, 1e-9, 10.0);
  check_named(kIntegrators, integrator, "WorldParams.integrator");
  check_named(kBackends, backend, "WorldParams.backend");
  if (backend == Backend::bullet && !backend_available(Backend::bullet)) {
    check::fail("WorldParams.backend",
                "'bullet' is not built into this copy of millipede (use 'native'; to get it, install Bullet "
                "in double precision, e.g. apt-get install libbullet-dev pkg-config, and rebuild: "
                "pip install . or cmake -DMILLIPEDE_WITH_BULLET=ON)",
                "'bullet'");
  }
  check::non_negative_at_most("WorldParams.gravity", gravity, 1000.0);
  check::in_range("WorldParams.ground_height", ground_height, -1e6, 1e6);
  check::positive_at_most("WorldParams.ground_stiffness", ground_stiffness, 1e12);
  check::non_negative_at_most("WorldParams.ground_damping", ground_damping, 1e9);
  check::non_negative_at_most("WorldParams.ground_friction", ground_friction, 100.0);
  check::positive_at_most("WorldParams.friction_slip_speed", friction_slip_speed, 1000.0);
  check::positive_at_most("WorldParams.max_speed", max_speed, 1e8);
  check::positive_at_most("WorldParams.control_period", control_period, 1e6);
}

}  // namespace millipede
