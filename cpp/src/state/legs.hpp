#pragma once
// The legs' model, state and per-step scratch (the data; MODEL.md 3-4): what the rules
// (rules/legs.hpp) decide on and the mechanics (mechanics/native/leg_loads.hpp, Bullet) move.
// Legs: a left and a right rigid one-DOF leg per section, their stance/swing cycle, the
// forces of planted legs on the body, and the local coordination rules (MODEL.md 3-4;
// docs/gait.md has the rules, their reasons and the measurements).
//
// Geometry. Section k has a heading psi_k (forward f, left l). Leg s (0 = left, sigma = +1;
// 1 = right, sigma = -1) is hinged at the hip h = x_k + sigma (w/2) l. It is a rigid rod of
// length l_leg at a fixed elevation phi0 = asin(standing_height / l_leg) below the
// horizontal, turning about the vertical axis through the hip: its one DOF is the angle
// theta in [-theta_max, theta_max] (+ = forward), the foot at horizontal reach
// r0 = l_leg cos phi0 in the direction u(theta) = cos(theta) sigma l + sin(theta) f.
//
// Stance. The foot is planted at an anchor a on the ground. Three forces act on the node,
// each with its Jacobian, so that the implicit integrators take them implicitly and the
// solve stays O(N) (they only touch the node's own diagonal block):
//   support  the foot's normal contact: the rigid leg puts the foot standing_height below
//            the node, so the foot's depth is ground + standing_height - z (penalty
//            k_foot, c_foot, pushing only): stance legs carry the weight;
//   rigidity the hip is held at reach r0 from the foot (a stiff horizontal spring,
//            k_rig, c_rig): with the foot held, the leg is a lever about it;
//   motor    a velocity servo with a torque limit turns the leg backward at push_speed:
//            at the hip a force motor_gain (push_speed r - v . e_t) along the sweep
//            direction e_t, capped at motor_torque_limit / r: it pushes the node forward.
// The leg is massless, so the foot transmits the sum; if its horizontal part exceeds
// foot_friction times the normal load, the foot slips: the horizontal force is capped at
// the Coulomb limit and the foot slides so that the leg keeps turning at its motor's
// speed. The section's orientation is kinematic (as in the paper): the torques of the
// legs about the node are taken by it, not simulated.
//
// Swing. The foot is lifted to swing_lift above the ground and the leg turns forward at
// swing_speed; the node then feels only its links, gravity and, if it sags that far, the
// ground. At the front limit the foot is put down on the ground: under a section that
// sagged, the planted leg then pushes it back up (lifting costs effort).
//
// Headings (MODEL.md 4). A section whose two legs both swing aligns its heading with its
// front link; the head instead turns toward its objective at turn_speed. A section with a
// planted foot keeps its heading.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "millipede/params.hpp"
#include "state/body.hpp"

namespace millipede {

struct LegModel {
  bool enabled = false;
  int n = 0;                // sections
  double half_width = 0.0;  // hip offset [m]
  double reach = 0.0;       // horizontal reach r0 [m]
  double drop = 0.0;        // foot below the hip, standing_height [m]
  double theta_max = 0.0, push_speed = 0.0, swing_speed = 0.0, lift = 0.0, radius = 0.0;
  double k_foot = 0.0, c_foot = 0.0, k_rig = 0.0, c_rig = 0.0, mu = 0.0;
  double motor_gain = 0.0, torque_limit = 0.0;
  bool coordination = true, yield = true, early = true, wait = true, pair = true;
  bool swing_stall = true;      // rule S
  bool retrograde = false;      // MillipedeParams::wave: the posterior leg yields, the head paces
  bool antiphase = false;       // MillipedeParams::pairing: the two legs of a section half a cycle apart
  bool pair_lift = false;       // MillipedeParams::pair_lift: in_phase, slow gears: an early lift takes the partner
  double sense_distance = 0.0;  // E fires below this distance between leg axes [m]
  double wait_timeout = 0.0;
  double pair_window = 0.0;       // rule P's window, in_phase [cycle]
  double antiphase_window = 0.0;  // rule P's window, antiphase [cycle]
  double sense_fraction = 0.0;  // rule E fires this far from side by side to contact (0: at sense_distance)
  double sense_distance_max = 0.0;  // no pair farther apart than this can fire E [m]
  double gear_sum = 0.0;  // push_speed + swing_speed of the params: what set_gear holds [rad/s]
  double turn_speed = 0.0;
  double head_limit = 0.0;  // the head's largest angle off its neck [rad] (0: none)
  bool turn_clearance = false;  // MillipedeParams::turn_clearance: turns keep the legs clear of their neighbours'
  double turn_duty = 0.0;  // MillipedeParams::turn_gear: the gear of a turning head (0: none)
  double turn_angle = 0.0;  // MillipedeParams::turn_gear_angle: more turn left than this is turning [rad]
  double shift_rate = 0.0;  // MillipedeParams::gear_shift_rate: how fast the duty walked falls [1/s] (0: at once)
  double heading_link = 1.0;  // a swinging section's heading: from the anterior's (0) to its front link's (1)
  // the fast gears' rules (MillipedeParams::gear_rules_from ...): the settings E and the
  // headings move toward as the duty falls from gear_from to gear_full, and how far they are
  // now (follow_gear: 0 = sense_fraction and heading_link as they are, 1 = the fast ones)
  double gear_from = 0.75, gear_full = 0.5, fast_sense_fraction = 0.45, fast_heading_link = 0.05;
  double fast_sense_distance_max = 0.0;  // no pair farther apart than this can fire the fast E [m]
  double gear_blend = 0.0;
  // the swinging sections' heading link in the current gear
  double link() const {
    return gear_blend == 0.0 ? heading_link : (1.0 - gear_blend) * heading_link + gear_blend * fast_heading_link;
  }
  bool coulomb = false;       // MillipedeParams::foot_slip == coulomb: the return mapping of a slipping foot
  bool midstep = false;       // MillipedeParams::rule_timing == midstep: touch-down and rule E half a step on

  static LegModel from_params(const MillipedeParams& p);
};

// State of the legs; arrays are (N x 2), leg (k, s) at index 2 k + s.
struct LegState {
  std::vector<double> theta;             // leg angle [rad]
  std::vector<std::uint8_t> stance;      // 1 = foot planted
  std::vector<Eigen::Vector3d> anchor;   // planted foot position [m]
  std::vector<double> wait;              // time spent waiting at the rear limit [s]
  std::vector<std::uint8_t> slipping;    // planted foot slipping in this step
  std::vector<std::uint8_t> contact;     // leg (k, s) touching leg (k+1, s) now
  std::vector<std::int64_t> collisions;  // cumulative leg-leg contact onsets of each leg
  std::vector<double> lift;  // a swinging foot's lift, as a fraction of the full lift (1 but under an overhang)
  double objective = 0.0;  // the head's objective heading [rad]
  std::uint8_t backward = 0;  // 1 = walking backward (the cycle and the rules mirrored)
  double push_speed = 0.0, swing_speed = 0.0;  // the gear walked now [rad/s] (the LegModel follows)
  double gear_set = 0.0;  // the gear set (set_gear) [nominal duty]: a faster one is shifted into (shift_gear)

  void resize(int n);
  // Calls f(vector) for every per-leg array above, in a fixed order (the blob, copies,
  // memory). Self: LegState or const LegState.
  template <class Self, class F>
  static void visit(Self& s, F&& f) {
    f(s.theta), f(s.stance), f(s.anchor), f(s.wait), f(s.slipping), f(s.contact), f(s.collisions), f(s.lift);
  }
};

// A body's section frames, kept with the body by the heading they were computed for: a cache
// of a pure function of the headings (not state: no blob or backup holds it). Bodies that
// share one LegScratch (the native backend's, stepped one after the other) find their own
// frames here when the scratch last held another body's, instead of recomputing them.
struct FrameCache {
  std::vector<double> heading;  // the heading each section's frame is for (N; NaN: none) [rad]
  std::vector<Eigen::Vector2d> cos_sin;  // its cosine and sine (N)

  void resize(int n);
  bool empty() const { return heading.empty(); }
};

// Per-step scratch of the legs' rules: the frames, hips and feet they worked from and what
// they decided (the mechanics read it: mechanics.hpp, BodyIn::commands).
struct LegScratch {
  std::vector<Eigen::Vector3d> fwd, lft;  // section frames: forward, left (N)
  std::vector<double> frame_heading;  // the heading fwd, lft were computed for (N; NaN: none)
  std::vector<Eigen::Vector3d> hip, foot;  // at the start of the step (N x 2)
  std::vector<Eigen::Vector3d> next_foot;  // after the step's decisions (N x 2)
  std::vector<double> gap;  // distance between leg (k,s) and (k+1,s) axes, (N x 2)
  std::vector<double> next_gap;  // the same after the step's decisions (N x 2)
  std::vector<std::uint8_t> next_stance;  // (N x 2)
  std::vector<double> next_theta;  // (N x 2)
  std::vector<double> next_lift;  // (N x 2)
  // Obstacles near each section's legs (a subset of the body's broadphase list `near`), the
  // sections' lists one after the other: section k's ids are near_ids[near_start[k] ..
  // near_start[k + 1]). Sized to what is used: near_ids grows (and never shrinks) to the
  // longest a step has needed, so a warm step allocates nothing and a body far from
  // obstacles holds none.
  std::vector<int> near_ids;
  std::vector<int> near_start;  // (N + 1)

  void resize(int n);
  // No obstacles near any section.
  void clear_near() {
    near_ids.clear();
    std::fill(near_start.begin(), near_start.end(), 0);
  }
  // The obstacles near section k's legs.
  const int* section_near(int k, int& count) const {
    const auto i = static_cast<std::size_t>(k);
    count = near_start[i + 1] - near_start[i];
    return near_ids.data() + near_start[i];
  }
};

// The gear's bounds (Millipede::set_gear): nominal duty factors.
inline constexpr double kMinGear = 0.2, kMaxGear = 0.85;

// Sets the gear `duty` (checked: in [kMinGear, kMaxGear], finite; `field` names it in the
// error) into the state: swing = S duty, push = S (1 - duty), S = gear_sum, at once if it is
// not faster than the gear walked (or shift_rate is 0), else over the steps to come
// (shift_gear).
void set_gear(const LegModel& legs, double duty, LegState& state, const char* field);

// The nominal duty of the gear walked: swing / (push + swing) (1 with no speeds).
inline double walked_duty(const LegState& state) {
  const double sum = state.push_speed + state.swing_speed;
  return sum > 0.0 ? state.swing_speed / sum : 1.0;
}

// A step of a shift to a faster gear (each step, before the rules): the duty walked falls
// toward the gear set by at most shift_rate dt, reaching it exactly. No clock: the state's
// gear walked is what moves.
inline void shift_gear(const LegModel& legs, double dt, LegState& state) {
  const double now = walked_duty(state);
  if (!(state.gear_set < now)) return;
  const double duty = legs.shift_rate > 0.0 ? std::max(state.gear_set, now - legs.shift_rate * dt) : state.gear_set;
  state.swing_speed = legs.gear_sum * duty;
  state.push_speed = legs.gear_sum * (1.0 - duty);
}

// The LegModel's leg speeds from the state's gear (before each step's rules), or from the
// turning gear while the head has more than turn_angle left to turn to its objective, if that
// gear is faster, and how far the fast gears' rules apply at the nominal duty walked
// (swing / (push + swing)). A function of the state at t: no clock, nothing kept.
inline void follow_gear(LegModel& legs, const LegState& state, const BodyState& body) {
  legs.push_speed = state.push_speed;
  legs.swing_speed = state.swing_speed;
  double duty = walked_duty(state);
  if (legs.turn_duty > 0.0 && legs.turn_duty < duty && !body.heading.empty() &&
      std::abs(std::remainder(state.objective - body.heading[0], 2.0 * M_PI)) > legs.turn_angle) {
    duty = legs.turn_duty;  // (as set_gear makes it)
    legs.swing_speed = legs.gear_sum * duty;
    legs.push_speed = legs.gear_sum * (1.0 - duty);
  }
  if (!(duty < legs.gear_from)) {
    legs.gear_blend = 0.0;
  } else if (duty <= legs.gear_full) {
    legs.gear_blend = 1.0;
  } else {
    legs.gear_blend = (legs.gear_from - duty) / (legs.gear_from - legs.gear_full);
  }
}

}  // namespace millipede
