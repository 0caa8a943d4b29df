#include "rules/legs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/validate.hpp"

namespace millipede {

void set_gear(const LegModel& legs, double duty, LegState& st, const char* field) {
  if (!(duty >= kMinGear && duty <= kMaxGear)) {
    check::fail(field, "must be a duty factor in [0.2, 0.85]", check::show(duty));
  }
  st.gear_set = duty;
  if (!(legs.shift_rate > 0.0) || !(duty < walked_duty(st))) {
    st.swing_speed = legs.gear_sum * duty;
    st.push_speed = legs.gear_sum * (1.0 - duty);
  }
}

void init_legs(const LegModel& legs, const BodyState& body, const GroundModel& ground, Rng* rng, LegState& st) {
  st.resize(legs.n);
  st.objective = body.heading.empty() ? 0.0 : body.heading[0];
  st.push_speed = legs.push_speed;
  st.swing_speed = legs.swing_speed;
  st.gear_set = walked_duty(st);
  if (!legs.enabled) return;
  for (int k = 0; k < legs.n; ++k) {
    for (int s = 0; s < 2; ++s) {
      const std::size_t j = leg(k, s);
      if (rng) {
        st.theta[j] = rng->uniform(-legs.theta_max, legs.theta_max);
        st.stance[j] = rng->uniform() < 0.5 ? 1 : 0;
      }
      if (st.stance[j]) {
        plant(legs, body, ground, k, s, st);
      } else {
        release(st, j);
      }
    }
  }
}

namespace {

// How far section k, its legs both swinging, turns toward `heading` without turning a leg
// into the same side's leg of section k - 1 or k + 1: a turn that would bring one of its legs
// into contact with such a neighbour, or deeper into a contact it is in, goes only as far as
// it can (bisection on the turn, 8 halvings; MillipedeParams::turn_clearance). The heading it
// may take (the old one: none of the turn).
// The ground-plane segments hip -> foot of section k's two legs with the section at heading
// psi (what leg_gap reads: the same x and y as leg_segment gives, bit for bit, without the
// foot's height; the heading's sine and cosine once for both legs).
void section_legs_xy(const LegModel& legs, const BodyState& body, const LegState& st, int k, double psi,
                     Eigen::Vector3d hip[2], Eigen::Vector3d foot[2]) {
  double sp, cp;
  fastmath::sincos(psi, sp, cp);
  const Eigen::Vector3d left(-sp, cp, 0.0), fwd(cp, sp, 0.0);
  for (int s = 0; s < 2; ++s) {
    const std::size_t j = leg(k, s);
    hip[s] = body.x[static_cast<std::size_t>(k)] + (kSigma[s] * legs.half_width) * left;
    if (st.stance[j]) {
      foot[s] = st.anchor[j];
    } else {
      double sin_t, cos_t;
      fastmath::sincos(st.theta[j], sin_t, cos_t);
      foot[s] = hip[s] + legs.reach * (cos_t * kSigma[s] * left + sin_t * fwd);
    }
  }
}

// How far section k, its legs both swinging, turns toward `heading` without turning a leg
// into the same side's leg of section k - 1 or k + 1: a turn that would bring one of its legs
// into contact with such a neighbour, or deeper into a contact it is in, goes only as far as
// it can (bisection on the turn, 8 halvings; MillipedeParams::turn_clearance). The heading it
// may take (the old one: none of the turn).
double turn_clear_of_legs(const LegModel& legs, const BodyState& body, const LegState& st, int k, double heading) {
  const double old = body.heading[static_cast<std::size_t>(k)], turn = wrap(heading - old);
  const double contact = 2.0 * legs.radius;
  Eigen::Vector3d hip_n[2][2], foot_n[2][2];  // the neighbours' legs [ahead, behind][side]
  const bool has[2] = {k > 0, k + 1 < legs.n};
  for (int d = 0; d < 2; ++d) {
    const int kn = d == 0 ? k - 1 : k + 1;
    if (has[d]) section_legs_xy(legs, body, st, kn, body.heading[static_cast<std::size_t>(kn)], hip_n[d], foot_n[d]);
  }
  auto gaps = [&](double h, double g[2][2]) {
    Eigen::Vector3d hip[2], foot[2];
    section_legs_xy(legs, body, st, k, h, hip, foot);
    for (int s = 0; s < 2; ++s)
      for (int d = 0; d < 2; ++d) g[s][d] = has[d] ? leg_gap(hip[s], foot[s], hip_n[d][s], foot_n[d][s]) : 1e300;
  };
  double gap0[2][2];
  gaps(old, gap0);
  // a leg's axis moves at most (half_width + reach) |turn|: farther from every neighbour than
  // that and the contact it could make, the whole turn is clear
  const double moved = (legs.half_width + legs.reach) * std::abs(turn);
  bool near = false;
  for (int s = 0; s < 2; ++s)
    for (int d = 0; d < 2; ++d) near = near || gap0[s][d] - moved < contact;
  if (!near) return heading;
  auto fits = [&](double h) {
    double g[2][2];
    gaps(h, g);
    for (int s = 0; s < 2; ++s)
      for (int d = 0; d < 2; ++d)
        if (g[s][d] < contact && g[s][d] < gap0[s][d]) return false;  // into a contact, or deeper
    return true;
  };
  if (fits(heading)) return heading;
  const double t = furthest_clear([&](double f) { return fits(wrap(old + f * turn)) ? 0.0 : 1.0; }, 0.0, 8);
  return t > 0.0 ? wrap(old + t * turn) : old;
}

}  // namespace

void turn_sections(const LegModel& legs, double dt, const GroundModel& ground, const ObstacleSet& obstacles,
                   const LegScratch& sc, BodyState& body, const LegState& st) {
  if (!legs.enabled) return;
  const int n = legs.n;
  // headings: sections with both legs in swing follow their front link (or, with
  // heading_link < 1, part of the way from the heading of the section ahead to it); the head turns toward its
  // objective (the angles of the swinging legs are relative to the heading). From the tail
  // forward, so that a section reads the heading its anterior neighbour had at the start
  // of the stage (synchronous: no update order leaks along the body).
  for (int k = n - 1; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    if (st.stance[leg(k, 0)] || st.stance[leg(k, 1)]) continue;
    double heading = body.heading[i];
    if (k == 0) {
      const double remaining = wrap(st.objective - body.heading[0]);
      double turn = std::clamp(remaining, -legs.turn_speed * dt, legs.turn_speed * dt);
      // the head turns at most head_turn_limit off its neck (the link to section 1); a head
      // that the body has swung past the limit (it cannot turn while a foot is planted)
      // turns back within it, at turn_speed, as soon as it can
      const Eigen::Vector3d neck = body.x[0] - body.x[1];
      if (n > 1 && legs.head_limit > 0.0 && (neck.x() != 0.0 || neck.y() != 0.0)) {
        const double axis = fastmath::atan2(neck.y(), neck.x());
        const double now = wrap(body.heading[0] - axis), next = wrap(body.heading[0] + turn - axis);
        if (std::abs(next) > legs.head_limit) {
          const double allowed = std::clamp(next, -legs.head_limit, legs.head_limit);
          turn = std::clamp(allowed - now, -legs.turn_speed * dt, legs.turn_speed * dt);
        }
      }
      heading = wrap(body.heading[0] + turn);
    } else {
      const Eigen::Vector3d d = body.x[i - 1] - body.x[i];
      if (d.x() != 0.0 || d.y() != 0.0) heading = fastmath::atan2(d.y(), d.x());
      const double link = legs.link();  // the gear's (LegModel::gear_blend)
      if (link < 1.0) {  // part of the way from the anterior's heading to the link's
        const double ahead = body.heading[i - 1];
        heading = wrap(ahead + link * wrap(heading - ahead));
      }
    }
    if (heading == body.heading[i]) continue;
    // nor into a neighbour's leg (with rule Y: legs that do not yield may cross anyway)
    if (legs.turn_clearance && legs.yield) heading = turn_clear_of_legs(legs, body, st, k, heading);
    if (heading == body.heading[i]) continue;
    bool clear = true;
    // no section swings a leg into an obstacle by turning: a turn that would bring a leg
    // into contact, or deeper into one it touches, is not made (a leg already touching may
    // turn away from it)
    int count = 0;
    const int* ids = sc.section_near(k, count);
    if (count > 0) {
      const double old = body.heading[i];
      for (int s = 0; s < 2 && clear; ++s) {
        Eigen::Vector3d hip, foot;
        body.heading[i] = heading;
        leg_segment(legs, body, st, ground, k, s, hip, foot);
        for (int c = 0; c < count; ++c) {
          const int id = ids[c];
          if (!obstacles.segment_within(id, hip, foot, legs.radius)) continue;
          Eigen::Vector3d hip0, foot0;
          body.heading[i] = old;
          leg_segment(legs, body, st, ground, k, s, hip0, foot0);
          if (leg_intrusion(obstacles, id, hip, foot, legs.radius) >
              std::max(leg_intrusion(obstacles, id, hip0, foot0, legs.radius), 0.0)) {
            clear = false;
            break;
          }
          body.heading[i] = heading;
        }
      }
      body.heading[i] = old;
    }
    if (clear) body.heading[i] = heading;
  }
}

}  // namespace millipede
