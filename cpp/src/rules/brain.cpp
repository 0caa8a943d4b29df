#include "rules/brain.hpp"

#include <algorithm>
#include <cmath>

namespace millipede {

namespace {

constexpr const char* kBuiltin[3] = {"random_walk", "track_food", "avoid_obstacle"};
constexpr int kBuiltinPriority[3] = {0, 10, 20};

// First parameter t in [0, 1] at which the segment a + t (b - a) meets the sphere (c, r), or -1.
double segment_sphere(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d d = b - a, f = a - c;
  const double A = d.squaredNorm(), B = 2.0 * f.dot(d), C = f.squaredNorm() - r * r;
  if (C <= 0.0) return 0.0;  // starts inside
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0 || A <= 0.0) return -1.0;
  const double t = (-B - std::sqrt(disc)) / (2.0 * A);
  return t >= 0.0 && t <= 1.0 ? t : -1.0;
}

}  // namespace

BrainModel BrainModel::from_params(const MillipedeParams& p, bool enabled) {
  BrainModel b;
  b.enabled = enabled;
  b.antenna_length = p.antenna_length;
  b.antenna_angle = p.antenna_angle;
  b.antenna_radius = p.antenna_radius;
  b.smell_range = p.smell_range;
  b.eating_radius = p.eating_radius;
  b.random_turn_max = p.random_turn_max;
  b.random_turn_interval = p.random_turn_interval;
  b.home_range = p.home_range;
  b.turn_radius = p.turn_radius;
  b.stuck_time = p.stuck_time;
  b.stuck_distance = p.stuck_distance;
  b.avoid_turn = p.avoid_turn;
  b.avoid_hold = p.avoid_hold;
  b.follow_walls = p.follow_walls;
  b.follow_fraction = p.follow_fraction;
  b.back_off_distance = p.back_off_distance;
  b.back_off_time = p.back_off_time;
  return b;
}

void antenna_axes(const BrainModel& brain, const BodyState& body, Eigen::Vector3d& base, Eigen::Vector3d tips[2]) {
  base = body.x[0];
  for (int s = 0; s < 2; ++s) {
    const double a = body.heading[0] + (s == 0 ? brain.antenna_angle : -brain.antenna_angle);
    tips[s] = base + brain.antenna_length * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
  }
}

Perception sense(const BrainModel& brain, const BodyState& body, double time, const ObstacleSet& obstacles,
                 std::vector<int>& near, const BodyView* others, int other_count, const std::vector<Food>& food,
                 double objective_turn, const double home[2]) {
  Perception p;
  p.time = time;
  p.objective_turn = objective_turn;
  // path integration: the vector home, in the ground plane
  p.position[0] = body.x[0].x();
  p.position[1] = body.x[0].y();
  const double hx = home[0] - body.x[0].x(), hy = home[1] - body.x[0].y();
  p.home_distance = std::hypot(hx, hy);
  p.home_bearing = p.home_distance > 0.0 ? std::remainder(std::atan2(hy, hx) - body.heading[0], 2.0 * M_PI) : 0.0;
  Eigen::Vector3d base, tips[2];
  antenna_axes(brain, body, base, tips);
  const double r = brain.antenna_radius;
  for (int s = 0; s < 2; ++s) {
    double first = 1.0;  // fraction of the antenna to the first contact
    // obstacles: broadphase for the antenna's box, FCL narrowphase, then the exact distance
    if (obstacles.size() > 0) {
      obstacles.query_box(base.cwiseMin(tips[s]).array() - r, base.cwiseMax(tips[s]).array() + r, near);
      for (int id : near) {
        if (!obstacles.capsule_touches(id, base, tips[s], r)) continue;
        // march along the axis with the signed distance (exact shapes: no overshoot)
        double t = 0.0;
        const double step_min = 1e-5 / brain.antenna_length;
        for (int it = 0; it < 200 && t <= 1.0; ++it) {
          Eigen::Vector3d n;
          const double sd = obstacles.distance(id, base + t * (tips[s] - base), n) - r;
          if (sd <= 1e-7) break;
          t += std::max(sd / brain.antenna_length, step_min);
        }
        first = std::min(first, std::min(t, 1.0));
      }
    }
    // other bodies: spheres of their nodes
    for (int o = 0; o < other_count; ++o) {
      for (const Eigen::Vector3d& c : *others[o].x) {
        const double t = segment_sphere(base, tips[s], c, others[o].radius + r);
        if (t >= 0.0) first = std::min(first, t);
      }
    }
    p.touch[s] = first < 1.0;
    p.touch_distance[s] = first * brain.antenna_length;
  }
  // smell
  const Eigen::Vector2d head = base.head<2>();
  double best = brain.smell_range;
  double conc[2] = {0.0, 0.0};
  const double lambda = std::max(brain.smell_range / 3.0, 1e-12);
  for (const Food& f : food) {
    const Eigen::Vector2d at(f.x, f.y);
    const double d = (at - head).norm();
    if (d > brain.smell_range) continue;
    for (int s = 0; s < 2; ++s) conc[s] += f.amount * std::exp(-(at - tips[s].head<2>()).norm() / lambda);
    if (d <= best) {
      best = d;
      p.smells_food = true;
      p.food_distance = d;
      const Eigen::Vector2d to = at - head;
      p.food_bearing = std::remainder(std::atan2(to.y(), to.x()) - body.heading[0], 2.0 * M_PI);
    }
  }
  p.left_minus_right = conc[0] - conc[1];
  return p;
}

std::string mode_name(std::int32_t mode, const std::vector<std::shared_ptr<BrainMode>>& user_modes) {
  if (mode < 0) return "none";
  if (mode < 3) return kBuiltin[mode];
  return user_modes[static_cast<std::size_t>(mode - 3)]->name();
}

void think(const BrainModel& brain, const Perception& p, BrainState& st,
           const std::vector<std::shared_ptr<BrainMode>>& user_modes, BrainControl& control) {
  // an encounter with an obstacle (avoid_obstacle): its side st.avoiding (+1: turning left,
  // the obstacle on the right) is chosen when an antenna first touches, away from the
  // nearer contact, or kept from the last encounter if that one touched within 2 avoid_hold.
  const bool touching = p.touch[0] || p.touch[1];
  const double recent = p.time - st.last_touch;
  if (touching) {
    const double nearest = std::min(p.touch[0] ? p.touch_distance[0] : brain.antenna_length,
                                    p.touch[1] ? p.touch_distance[1] : brain.antenna_length);
    if (nearest < brain.back_off_distance) st.back_until = p.time + brain.back_off_time;
    if (st.avoiding == 0) {
      const bool left = p.touch[0] && (!p.touch[1] || p.touch_distance[0] <= p.touch_distance[1]);
      st.avoiding = st.last_side != 0 && recent < 2.0 * brain.avoid_hold ? st.last_side : (left ? -1 : 1);
    }
    st.last_touch = p.time;
  }
  // progress: a head that has not moved stuck_distance in stuck_time is stuck; it backs up,
  // turning to a random side (unless an encounter has already chosen one)
  if (p.time >= st.check_time + brain.stuck_time) {
    const double moved = std::hypot(p.position[0] - st.check_at[0], p.position[1] - st.check_at[1]);
    if (brain.stuck_distance > 0.0 && moved < brain.stuck_distance && p.time >= st.back_until) {
      st.back_until = p.time + brain.back_off_time;
      if (st.avoiding == 0) st.last_side = control.uniform() < 0.5 ? 1 : -1;
    }
    st.check_time = p.time;
    st.check_at[0] = p.position[0];
    st.check_at[1] = p.position[1];
  }
  const bool backing = p.time < st.back_until;
  // the encounter ends when both antennas are free and the food is smelled on the free
  // side, or when they have been free for avoid_hold; never while an antenna touches (the
  // paper: avoiding "can always interrupt other modes"), nor while backing up
  if (st.avoiding != 0 && !backing && !touching) {
    const bool food_free = p.smells_food && st.avoiding * p.food_bearing > 0.0;
    const bool lost = !touching && p.time - st.last_touch >= brain.avoid_hold;
    if (food_free || lost) {
      st.last_side = st.avoiding;
      st.avoiding = 0;
    }
  }
  // who wants control: built-ins, then user modes; the highest priority wins, ties go to
  // the earlier one
  const bool wants[3] = {true, p.smells_food, st.avoiding != 0 || backing};
  int best = -1, best_priority = 0;
  for (int i = 0; i < 3; ++i) {
    if (wants[i] && (best < 0 || kBuiltinPriority[i] > best_priority)) best = i, best_priority = kBuiltinPriority[i];
  }
  for (std::size_t u = 0; u < user_modes.size(); ++u) {
    BrainMode& mode = *user_modes[u];
    const int priority = mode.priority();
    if (priority > best_priority && mode.wants_control(p)) best = static_cast<int>(3 + u), best_priority = priority;
  }
  st.mode = best;
  switch (best) {
    case 0:  // random walk: a new random turn at exponentially distributed times, toward
      // home if it is beyond the home range
      if (p.time >= st.next_random) {
        const double u = 2.0 * control.uniform() - 1.0;
        const bool far = brain.home_range > 0.0 && p.home_distance > brain.home_range;
        control.set_objective_turn(far ? p.home_bearing + 0.5 * brain.random_turn_max * u : brain.random_turn_max * u);
        st.next_random = p.time - brain.random_turn_interval * std::log(1.0 - control.uniform());
      }
      break;
    case 1: {  // track food: toward the nearest food smelled, unless it lies inside the
      // tightest circle the body walks, tangent to its heading on the food's side (a turn
      // toward it would circle it): then straight on, until it is outside (a wider approach)
      const bool inside = p.food_distance < 2.0 * brain.turn_radius * std::abs(std::sin(p.food_bearing));
      control.set_objective_turn(inside ? 0.0 : p.food_bearing);
      break;
    }
    case 2: {  // avoid: back up from a near contact, then follow the obstacle (thigmotaxis)
      const double away = st.avoiding != 0 ? st.avoiding : st.last_side;
      const int wall_side = away > 0 ? 1 : 0;  // the antenna on the obstacle's side
      double turn = 0.0;
      if (!brain.follow_walls) {
        turn = touching || backing ? brain.avoid_turn : 0.0;  // the paper's rule: away while touching
      } else if (backing || p.touch[1 - wall_side]) {
        turn = brain.avoid_turn;  // the free side touches too (a corner, head-on): away
      } else if (p.touch[wall_side]) {
        // keep the contact at follow_fraction of the antenna: nearer, turn away; farther,
        // toward the obstacle
        const double set = brain.follow_fraction * brain.antenna_length;
        turn = brain.avoid_turn * std::clamp((set - p.touch_distance[wall_side]) / set, -0.5, 1.0);
      } else {
        turn = -0.5 * brain.avoid_turn;  // lost it (its end or a corner): round it
      }
      control.set_objective_turn(away * turn);
      break;
    }
    default:
      user_modes[static_cast<std::size_t>(best - 3)]->control(p, control);
  }
  // walking backward only while avoid_obstacle backs up
  const bool back = best == 2 && backing;
  if (back != (st.backing != 0)) {
    control.set_backward(back);
    st.backing = back ? 1 : 0;
  }
}

}  // namespace millipede
