// The legs' coordination rules (rules/legs.hpp: coordinate_legs), one stage of a step: from
// the state at its start, each leg's decision (stance or swing, its angle), then the rules that
// keep neighbours apart (S, Y) and legs out of obstacles, then the decisions applied.
#include <algorithm>
#include <cmath>
#include <vector>

#include "rules/legs.hpp"

namespace millipede {

namespace {

// Section frames and hips of the state at the start of the step, into the scratch.
void frames_and_hips(const LegModel& legs, const BodyState& body, LegScratch& sc, FrameCache* frames) {
  for (int k = 0; k < legs.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    // a section's frame is kept while its heading does not change (most sections have a
    // foot planted): the same heading gives the same numbers, whichever body's scratch or
    // cache they are read from
    if (!(body.heading[i] == sc.frame_heading[i])) {
      double sn, c;
      if (frames && body.heading[i] == frames->heading[i]) {
        c = frames->cos_sin[i].x();
        sn = frames->cos_sin[i].y();
      } else {
        fastmath::sincos(body.heading[i], sn, c);
        if (frames) {
          frames->heading[i] = body.heading[i];
          frames->cos_sin[i] = Eigen::Vector2d(c, sn);
        }
      }
      sc.fwd[i] = Eigen::Vector3d(c, sn, 0.0);
      sc.lft[i] = Eigen::Vector3d(-sn, c, 0.0);
      sc.frame_heading[i] = body.heading[i];
    }
    for (int s = 0; s < 2; ++s) sc.hip[leg(k, s)] = body.x[i] + (kSigma[s] * legs.half_width) * sc.lft[i];
  }
}

// Foot of a leg at angle theta, planted (on the ground along the leg) or lifted.
inline Eigen::Vector3d foot_at(const LegModel& legs, const LegScratch& sc, int k, int s, double theta, bool planted,
                               double lift, const GroundModel& ground) {
  const auto i = static_cast<std::size_t>(k);
  const std::size_t j = leg(k, s);
  double sin_t, cos_t;
  fastmath::sincos(theta, sin_t, cos_t);
  Eigen::Vector3d f = sc.hip[j] + legs.reach * (cos_t * kSigma[s] * sc.lft[i] + sin_t * sc.fwd[i]);
  const double h = ground.height_at(f.x(), f.y());
  f.z() = planted ? h : std::max(sc.hip[j].z() - legs.drop, h) + lift * legs.lift;
  return f;
}

// Sorts the body's near obstacles by section: those whose bounding box comes within the
// reach of section k's legs (hip offset, leg reach and radius, and what the node travels
// in the step, in the horizontal plane) go in section k's list.
void sort_obstacles_by_section(const LegModel& legs, const BodyState& body, double dt, const ObstacleSet& obstacles,
                               const std::vector<int>& near, LegScratch& sc) {
  sc.near_ids.clear();  // (grow-only: past the longest lists so far, no allocation)
  for (int k = 0; k < legs.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::Vector3d& x = body.x[i];
    const double reach = legs.half_width + legs.reach + legs.radius + dt * body.v[i].norm() + 1e-3;
    const Eigen::Vector3d lo(x.x() - reach, x.y() - reach, -1e300), hi(x.x() + reach, x.y() + reach, 1e300);
    sc.near_start[i] = static_cast<int>(sc.near_ids.size());
    for (int id : near) {
      if (obstacles.near_capsule(id, lo, hi, 0.0)) sc.near_ids.push_back(id);
    }
  }
  sc.near_start[static_cast<std::size_t>(legs.n)] = static_cast<int>(sc.near_ids.size());
}

}  // namespace

namespace {

// One body's rules in one step: the state at t (legs, body), what they decide into the
// scratch (next_*), and the helpers every rule reads the legs with.
struct LegRules {
  const LegModel& legs;
  const BodyState& body;
  const GroundModel& ground;
  const double dt;
  const ObstacleSet& obstacles;
  const std::vector<int>& near;
  LegState& st;
  LegScratch& sc;
  const int n = legs.n;
  // walking backward mirrors the cycle and the rules: dir = -1 swings the legs back and
  // pushes forward, and the "posterior" neighbour of a leg is its anterior one
  const double dir = st.backward ? -1.0 : 1.0;
  const int behind = st.backward ? -1 : 1;
  const double rear = -legs.theta_max + 1e-9;
  // How far leg j is through its cycle, from its lift-off (0) to its next one (1), as its
  // state and angle say at the gear's speeds (a swing takes 2 theta_max / swing_speed, a
  // stance 2 theta_max / push_speed): what rule P compares (no clock: it is read off the leg).
  const double t_swing = 2.0 * legs.theta_max / legs.swing_speed;
  const double cycle = t_swing + 2.0 * legs.theta_max / legs.push_speed;
  // rule_timing midstep: the touch-down at the front limit and rule E judged half a step on,
  // the swinging leg turned on by half_swing (0 with "start": the state at the start of the step)
  const double half_swing = legs.midstep ? 0.5 * legs.swing_speed * dt : 0.0;
  // retrograde: the leg ahead (a, swinging) has swung clear of leg j (at its rear limit): their
  // feet are farther apart than their hips by sense_margin
  const double margin = legs.sense_distance - 2.0 * legs.radius;

  // geometry at the start of the step: frames, hips, feet and the gaps between neighbours
  void start(FrameCache* frames) {
    frames_and_hips(legs, body, sc, frames);
    for (int k = 0; k < n; ++k)
      for (int s = 0; s < 2; ++s) {
        const std::size_t j = leg(k, s);
        sc.foot[j] = st.stance[j] ? st.anchor[j] : foot_at(legs, sc, k, s, st.theta[j], false, st.lift[j], ground);
      }
    for (int k = 0; k + 1 < n; ++k)
      for (int s = 0; s < 2; ++s) {
        const std::size_t a = leg(k, s), b = leg(k + 1, s);
        sc.gap[a] = leg_gap(sc.hip[a], sc.foot[a], sc.hip[b], sc.foot[b]);
      }
  }
  bool at_rear(std::size_t j) const { return st.stance[j] && dir * st.theta[j] <= rear; }
  double progress(std::size_t j) const {
    const double a = dir * st.theta[j];
    const double t =
        st.stance[j] ? t_swing + (legs.theta_max - a) / legs.push_speed : (a + legs.theta_max) / legs.swing_speed;
    return std::clamp(t / cycle, 0.0, 1.0);
  }
  // rule P: may leg j, at its rear limit, lift off as far as its partner is concerned?
  // in_phase: the partner is at its rear limit too, or swinging and at most pair_window on
  // (just lifted; pair_window 0.6 takes any swing of a gear with a duty of 0.4 or more);
  // antiphase: the partner is more than half a cycle on, by antiphase_window (so that each
  // leg waits for the other: the cycle stretches a little and the offset settles at one half);
  // of two antiphase legs both waiting at their rear limits, the one that has waited longer
  // (the left one if equal) goes
  bool partner_ready(std::size_t j, std::size_t partner) const {
    if (!legs.pair) return true;
    if (!legs.antiphase) return at_rear(partner) || (!st.stance[partner] && progress(partner) <= legs.pair_window);
    if (at_rear(partner)) return st.wait[j] > st.wait[partner] || (st.wait[j] == st.wait[partner] && j % 2 == 0);
    return progress(partner) >= 0.5 + legs.antiphase_window;
  }
  // the gap of the pair of legs (k_swing, s) and (k_other, s) with the first turned on by
  // half_swing (its foot as lifted as it is)
  double gap_half_on(int k_swing, int k_other, int s) const {
    const std::size_t m = leg(k_swing, s), o = leg(k_other, s);
    const double angle = dir * std::min(dir * st.theta[m] + half_swing, legs.theta_max);
    const Eigen::Vector3d foot = foot_at(legs, sc, k_swing, s, angle, false, st.lift[m], ground);
    return k_swing < k_other ? leg_gap(sc.hip[m], foot, sc.hip[o], sc.foot[o])
                             : leg_gap(sc.hip[o], sc.foot[o], sc.hip[m], foot);
  }
  // the swinging leg (k_swing, s) within `distance` of (k_other, s): now or, midstep, half a
  // step on (looked at only for a pair whose gap its foot can close in half a step: a foot
  // moves at most reach half_swing then)
  bool senses(int k_swing, int k_other, int s, double distance) const {
    const double gap = sc.gap[leg(std::min(k_swing, k_other), s)];
    if (gap < distance) return true;
    return legs.midstep && gap < distance + legs.reach * half_swing && gap_half_on(k_swing, k_other, s) < distance;
  }
  // midstep: a planted leg within half a step's swing of its front limit (at angle theta)
  // cannot make way by lifting off: lifted, it would touch down again at once where it is (the
  // touch-down below), over and over while its neighbour closes in. Rule E leaves it planted,
  // and rule Y stops the posterior leg that would touch down beside it instead
  bool at_front(double theta) const { return legs.midstep && dir * theta >= legs.theta_max - half_swing; }
  // In a fast gear (gear_blend b > 0) the clearance asked for shrinks with b, to none at b = 1
  // (the leg ahead swinging is enough): a slow swing takes long to clear, and a wave whose
  // legs each wait for that falls behind the head's pace (docs/gait.md, the centipede's gears)
  bool swung_clear(std::size_t a, std::size_t j) const {
    const double feet = (sc.foot[a] - sc.foot[j]).head<2>().norm();
    const double hips = (sc.hip[a] - sc.hip[j]).head<2>().norm();
    const double b = legs.gear_blend;
    return b == 0.0 ? feet >= hips + margin : feet >= (1.0 - b) * (hips + margin);
  }
  // the feet after the step, as decided so far (planted feet stay where they are)
  Eigen::Vector3d tentative(int k, int s) const {
    const std::size_t j = leg(k, s);
    if (sc.next_stance[j] && st.stance[j]) return st.anchor[j];
    return foot_at(legs, sc, k, s, sc.next_theta[j], sc.next_stance[j] != 0, sc.next_lift[j], ground);
  }
  // distance of each pair after the step; a pair of two legs that stay planted keeps its gap
  void next_gap(int k, int s) {
    const std::size_t a = leg(k, s), b = leg(k + 1, s);
    const bool unchanged = st.stance[a] && sc.next_stance[a] && st.stance[b] && sc.next_stance[b];
    sc.next_gap[a] = unchanged ? sc.gap[a] : leg_gap(sc.hip[a], sc.next_foot[a], sc.hip[b], sc.next_foot[b]);
  }
  // the gaps of the two pairs leg (k, s) is in, after its decision changed
  void regap(int k, int s) {
    if (k > 0) next_gap(k - 1, s);
    if (k + 1 < n) next_gap(k, s);
  }
  // whether leg j's capsule, with its next foot, touches the obstacles near its section
  bool blocked(std::size_t j) const {
    int count = 0;
    const int* ids = sc.section_near(static_cast<int>(j / 2), count);
    for (int c = 0; c < count; ++c) {
      if (obstacles.segment_within(ids[c], sc.hip[j], sc.next_foot[j], legs.radius)) return true;
    }
    return false;
  }
  // how deep leg j's capsule would be in the section's obstacles with this foot (<= 0: clear)
  double deepest(std::size_t j, const Eigen::Vector3d& foot) const {
    int count = 0;
    const int* ids = sc.section_near(static_cast<int>(j / 2), count);
    return deepest_intrusion(obstacles, ids, count, sc.hip[j], foot, legs.radius);
  }

  // decisions, all from the state at the start of the step (synchronous update)
  void decide() {
    for (int k = 0; k < n; ++k) {
      for (int s = 0; s < 2; ++s) {
        const std::size_t j = leg(k, s), partner = leg(k, 1 - s);
        sc.next_stance[j] = st.stance[j];
        sc.next_theta[j] = st.theta[j];
        sc.next_lift[j] = 1.0;  // a lowered swinging foot rises again unless that is into an obstacle
        const int post = k + behind, ant = k - behind;
        const bool has_posterior = post >= 0 && post < n, has_anterior = ant >= 0 && ant < n;
        if (!st.stance[j]) {
          // swing: forward at swing_speed; touch down at the front limit. Retrograde, rule E
          // anticipates Y: a swinging leg touches down where it is when the planted leg ahead
          // of it comes within the sense distance. Midstep: a leg that reaches its front limit
          // within the first half of the step touches down now, put at the limit
          if (dir * st.theta[j] >= legs.theta_max - half_swing) {
            sc.next_stance[j] = 1;
            if (legs.midstep) sc.next_theta[j] = dir * legs.theta_max;
          } else if (legs.retrograde && legs.early && has_anterior && st.stance[leg(ant, s)] &&
                     senses(k, ant, s, legs.sense_distance)) {
            sc.next_stance[j] = 1;
          } else {
            sc.next_theta[j] = dir * std::min(dir * st.theta[j] + legs.swing_speed * dt, legs.theta_max);
          }
          continue;
        }
        const bool timed_out = st.wait[j] >= legs.wait_timeout;
        if (legs.retrograde) {
          // the head's legs pace; a leg at its rear limit waits (W) until the leg ahead swings clear
          if (at_rear(j)) {
            const bool released =
                legs.wait && has_anterior ? !st.stance[leg(ant, s)] && swung_clear(leg(ant, s), j) : true;
            if ((released && partner_ready(j, partner)) || timed_out) sc.next_stance[j] = 0;
          }
          continue;
        }
        // rule E: the swinging posterior neighbour has closed sense_fraction of the way from
        // where the pair would be side by side (the posterior at this leg's angle: the gap the
        // hips' actual spacing and headings leave) to contact
        // (sense_fraction 0: within the fixed sense distance 2 leg_radius + sense_margin)
        // In a fast gear (gear_blend > 0) the distance is blended between this rule's and the
        // fast gears' fraction rule (fast_sense_fraction), linearly in gear_blend
        bool early = false;
        if (legs.early && has_posterior && !st.stance[leg(post, s)]) {
          const double gap = sc.gap[leg(std::min(k, post), s)];
          const double blend = legs.gear_blend, own_f = legs.sense_fraction, fast_f = legs.fast_sense_fraction;
          // E's reach and distance for a fraction f (0: the fixed distance), r the side-by-side
          // gap above contact
          auto reach_of = [&](double f, double f_max) { return f == 0.0 ? legs.sense_distance : f_max; };
          auto distance = [&](double f, double r) {
            return f == 0.0 ? legs.sense_distance : 2.0 * legs.radius + f * r;
          };
          double gate = reach_of(own_f, legs.sense_distance_max);
          if (blend > 0.0) gate = std::max(gate, reach_of(fast_f, legs.fast_sense_distance_max));
          if (gap < gate + legs.reach * half_swing) {
            double r = 0.0;
            if (own_f != 0.0 || (blend > 0.0 && fast_f != 0.0)) {
              const Eigen::Vector3d beside = foot_at(legs, sc, post, s, st.theta[j], false, 1.0, ground);
              r = std::max(leg_gap(sc.hip[j], sc.foot[j], sc.hip[leg(post, s)], beside) - 2.0 * legs.radius, 0.0);
            }
            const double own = distance(own_f, r);
            const double d = blend == 0.0   ? own
                             : blend == 1.0 ? distance(fast_f, r)
                                            : (1.0 - blend) * own + blend * distance(fast_f, r);
            early = senses(post, k, s, d);
          }
        }
        if (at_rear(j)) {
          const bool released = legs.wait && has_posterior ? early : true;
          if ((released && partner_ready(j, partner)) || timed_out) sc.next_stance[j] = 0;
        } else if (early && !at_front(st.theta[j])) {
          sc.next_stance[j] = 0;
        }
      }
    }
    // rule P, in_phase with the direct wave, slow gears (MillipedeParams::pair_lift): a leg
    // that lifts off (mostly early, by rule E) while its partner stays planted takes the
    // partner along, so that the pair's lift-offs do not drift one side ahead (the body would
    // walk crabwise); a partner at its front limit stays
    if (legs.pair && legs.pair_lift && !legs.antiphase && !legs.retrograde && legs.gear_blend == 0.0) {
      for (int k = 0; k < n; ++k) {
        const std::size_t l = leg(k, 0), r = leg(k, 1);
        const bool lifts_l = st.stance[l] && !sc.next_stance[l], lifts_r = st.stance[r] && !sc.next_stance[r];
        if (lifts_l == lifts_r) continue;
        const std::size_t b = lifts_l ? r : l;  // the partner of the leg that lifts off
        if (!st.stance[b]) continue;                                  // b swinging already
        if (!at_front(st.theta[b]) && dir * st.theta[b] < legs.theta_max - 1e-9) sc.next_stance[b] = 0;
      }
    }
  }
  // the feet and gaps after the step, as decided so far
  void tentative_all() {
    for (int k = 0; k < n; ++k)
      for (int s = 0; s < 2; ++s) sc.next_foot[leg(k, s)] = tentative(k, s);
    for (int k = 0; k + 1 < n; ++k)
      for (int s = 0; s < 2; ++s) next_gap(k, s);
  }
  // rule S: a swinging leg does not close in on the swinging leg ahead of it nearer than the
  // sense distance: it holds its angle (pairs taken from the front back, so that a stall
  // passes on to the legs behind in the same step)
  void stall() {
    for (int i = 0; i + 1 < n; ++i) {
      const int k = st.backward ? n - 2 - i : i;
      const int ka = st.backward ? k + 1 : k, kb = st.backward ? k : k + 1;
      for (int s = 0; s < 2; ++s) {
        const std::size_t pair = leg(k, s), a = leg(ka, s), b = leg(kb, s);
        if (sc.next_stance[a] || st.stance[a] || sc.next_stance[b] || st.stance[b]) continue;
        if (sc.next_theta[b] == st.theta[b]) continue;
        if (!(sc.next_gap[pair] < legs.sense_distance && sc.next_gap[pair] < sc.gap[pair])) continue;
        sc.next_theta[b] = st.theta[b];
        sc.next_foot[b] = tentative(kb, s);
        regap(kb, s);
      }
    }
  }
  // rule Y: no leg moves into its neighbour. Direct: the anterior leg of a pair that would
  // touch lifts off if planted (its lift clears the way), but for one at its front limit
  // under midstep (at_front), beside which a posterior leg touching down stays up; else the
  // posterior one stalls. Retrograde: the posterior leg touches down where it is if swinging;
  // else the anterior planted one lifts off.
  void yield() {
    for (int pass = 0; pass < 4; ++pass) {
      bool changed = false;
      for (int k = 0; k + 1 < n; ++k) {
        for (int s = 0; s < 2; ++s) {
          // a move into contact; or, for a pair that was already in contact after the last
          // step (a turn of the body can press legs together and hold them so), a move that
          // presses it deeper: moves that leave such a contact alone or open it are let be,
          // so that legs pressed together can come apart instead of freezing
          const std::size_t pair = leg(k, s);
          if (sc.next_gap[pair] >= 2 * legs.radius) continue;
          if (st.contact[pair] && sc.next_gap[pair] >= sc.gap[pair]) continue;
          // anterior and posterior in the direction of walking
          const int ka = st.backward ? k + 1 : k, kb = st.backward ? k : k + 1;
          const std::size_t a = leg(ka, s), b = leg(kb, s);
          if (legs.retrograde && !sc.next_stance[b] && !st.stance[b]) {
            sc.next_stance[b] = 1;  // the posterior swinging leg yields: touch-down
            sc.next_theta[b] = st.theta[b];
            sc.next_foot[b] = tentative(kb, s);
            regap(kb, s);
            changed = true;
          } else if (sc.next_stance[a] && at_front(sc.next_theta[a]) && sc.next_stance[b] && !st.stance[b]) {
            sc.next_stance[b] = 0;  // midstep: the anterior leg at its front limit stays; the posterior stays up
            sc.next_theta[b] = st.theta[b];
            sc.next_foot[b] = tentative(kb, s);
            regap(kb, s);
            changed = true;
          } else if (sc.next_stance[a]) {
            sc.next_stance[a] = 0;  // the anterior planted leg yields: lift-off
            sc.next_foot[a] = tentative(ka, s);
            regap(ka, s);
            changed = true;
          } else if (!sc.next_stance[b] && sc.next_theta[b] != st.theta[b]) {
            sc.next_theta[b] = st.theta[b];  // the posterior swinging leg stalls
            sc.next_foot[b] = tentative(kb, s);
            regap(kb, s);
            changed = true;
          }
        }
      }
      if (!changed) break;
    }
  }
  // obstacles: no leg enters one
  void avoid_obstacles() {
    if (near.empty()) {
      sc.clear_near();
      return;
    }
    sort_obstacles_by_section(legs, body, dt, obstacles, near, sc);
    for (int k = 0; k < n; ++k) {
      for (int s = 0; s < 2; ++s) {
        if (blocked(leg(k, s))) avoid(k, s);
      }
    }
  }
  // leg (k, s), blocked by an obstacle
  void avoid(int k, int s) {
    const std::size_t j = leg(k, s);
    if (st.stance[j]) {
      // planted: pushed into the obstacle by the body (it stays planted so far), it lifts
      // off; lifted by a rule, its lifted leg would touch. Either way it stays planted
      // if the lifted leg would go deeper in (its foot rising into an overhang) than the
      // planted one is: lifting must not carry a leg into an obstacle
      sc.next_stance[j] = 0;
      sc.next_foot[j] = tentative(k, s);
      const double planted = deepest(j, st.anchor[j]);
      if (deepest(j, sc.next_foot[j]) > planted) {
        // it lifts only as high as it can (bisection on the lift); if even a foot that
        // skims the ground would go deeper, it stays planted
        sc.next_lift[j] = 0.0;
        sc.next_foot[j] = tentative(k, s);
        if (deepest(j, sc.next_foot[j]) > planted) {
          sc.next_stance[j] = 1;
          sc.next_lift[j] = 1.0;
        } else {
          sc.next_lift[j] = furthest_clear(
              [&](double lift) {
                sc.next_lift[j] = lift;
                return deepest(j, tentative(k, s));
              },
              planted, 8);
        }
      }
    } else if (sc.next_stance[j]) {
      sc.next_stance[j] = 0;  // its foot would come down inside: it stays up, as low as it was, where it was
      sc.next_lift[j] = st.lift[j];
      sc.next_theta[j] = st.theta[j];
    } else {
      // a lowered foot rising into it stays as low as it was
      if (sc.next_lift[j] != st.lift[j]) {
        sc.next_lift[j] = st.lift[j];
        sc.next_foot[j] = tentative(k, s);
        if (!blocked(j)) {
          regap(k, s);
          return;
        }
      }
      // swinging into it: stall; if the body carries it in even so, retreat, or, if
      // retreating does not get it out (at its rear limit, or the obstacle behind),
      // turn whichever way leaves it least deep (a section wedged between obstacles)
      sc.next_theta[j] = st.theta[j];
      sc.next_foot[j] = tentative(k, s);
      if (blocked(j)) {
        const double stalled = deepest(j, sc.next_foot[j]);
        sc.next_theta[j] = dir * std::max(dir * st.theta[j] - legs.swing_speed * dt, -legs.theta_max);
        const double back = deepest(j, tentative(k, s));
        if (back > 0.0) {
          const double back_theta = sc.next_theta[j];
          sc.next_theta[j] = dir * std::min(dir * st.theta[j] + legs.swing_speed * dt, legs.theta_max);
          const double ahead = deepest(j, tentative(k, s));
          if (!(ahead < back && ahead < stalled)) sc.next_theta[j] = back < stalled ? back_theta : st.theta[j];
        }
      }
    }
    sc.next_foot[j] = tentative(k, s);
    regap(k, s);
  }
  // apply
  void apply() {
    for (int k = 0; k < n; ++k) {
      for (int s = 0; s < 2; ++s) {
        const std::size_t j = leg(k, s);
        const bool was = st.stance[j] != 0, now = sc.next_stance[j] != 0;
        st.theta[j] = sc.next_theta[j];
        st.lift[j] = now ? 1.0 : sc.next_lift[j];
        if (!was && now) {
          st.anchor[j] = sc.next_foot[j];  // planted where the foot came down
          st.stance[j] = 1;
          st.wait[j] = 0.0;
          st.slipping[j] = 0;
        } else if (was && !now) {
          release(st, j);
        } else if (now && dir * st.theta[j] <= rear) {
          st.wait[j] += dt;
        }
      }
    }
  }
  // contact onsets (counted with or without coordination)
  void count_contacts() {
    for (int k = 0; k + 1 < n; ++k) {
      for (int s = 0; s < 2; ++s) {
        const std::size_t a = leg(k, s), b = leg(k + 1, s);
        const bool touching = sc.next_gap[a] < 2 * legs.radius;
        if (touching && !st.contact[a]) {
          ++st.collisions[a];
          ++st.collisions[b];
        }
        st.contact[a] = touching ? 1 : 0;
      }
    }
  }
};

}  // namespace

void coordinate_legs(const LegModel& legs, const BodyState& body, const GroundModel& ground, double dt,
                     const ObstacleSet& obstacles, const std::vector<int>& near, LegState& st, LegScratch& sc,
                     FrameCache* frames) {
  if (!legs.enabled) return;
  LegRules rules{legs, body, ground, dt, obstacles, near, st, sc};
  rules.start(frames);
  rules.decide();
  rules.tentative_all();
  if (legs.swing_stall) rules.stall();
  if (legs.yield) rules.yield();
  rules.avoid_obstacles();
  rules.apply();
  rules.count_contacts();
}

}  // namespace millipede
