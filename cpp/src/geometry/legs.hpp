#pragma once
// The legs' geometry (MODEL.md 3): hips, feet, the distance between legs and between segments,
// and the small functions every stage computes a leg's frame with (the same numbers on every
// path: fastmath.hpp's sines, cosines and arc tangents).

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "geometry/ground.hpp"
#include "geometry/obstacles.hpp"
#include "state/body.hpp"
#include "state/legs.hpp"
#include "util/fastmath.hpp"

namespace millipede {

// Hip and foot of leg (k, s) in the current state [m].
// A swinging foot is held swing_lift above the ground (the lift is the swing's second,
// kinematic, degree of freedom: under a sagging section the leg lifts higher).
void leg_segment(const LegModel& legs, const BodyState& body, const LegState& state, const GroundModel& ground, int k,
                 int s, Eigen::Vector3d& hip, Eigen::Vector3d& foot);

// Distance between two legs, hip to foot, as the legs move: in the horizontal plane. A
// swinging foot is lifted only enough to clear the ground, not to pass over its
// neighbour's leg, so two legs whose horizontal projections come within 2 leg_radius
// touch: the legs are capsules extruded vertically [m].
double leg_gap(const Eigen::Vector3d& hip_a, const Eigen::Vector3d& foot_a, const Eigen::Vector3d& hip_b,
               const Eigen::Vector3d& foot_b);

// Distance between segments [p0, p1] and [q0, q1] (exact), in 3D and in the plane [m].
double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1);
double segment_distance(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& q0,
                        const Eigen::Vector2d& q1);

// (internal to the legs' stages: a leg's index, frame, hip, direction and angle; its depth in
// obstacles)
namespace {
constexpr double kSigma[2] = {1.0, -1.0};  // left, right

inline std::size_t leg(int k, int s) { return static_cast<std::size_t>(2 * k + s); }

// (sines, cosines and arc tangents of the legs: fastmath.hpp's, everywhere in this file, so
// that every path computes a leg's geometry with the same numbers)
inline Eigen::Vector3d forward(double psi) {
  double s, c;
  fastmath::sincos(psi, s, c);
  return {c, s, 0.0};
}
inline Eigen::Vector3d leftward(double psi) {
  double s, c;
  fastmath::sincos(psi, s, c);
  return {-s, c, 0.0};
}

inline Eigen::Vector3d hip_of(const LegModel& legs, const BodyState& body, int k, int s) {
  const auto i = static_cast<std::size_t>(k);
  return body.x[i] + (kSigma[s] * legs.half_width) * leftward(body.heading[i]);
}

// Horizontal unit direction of leg (k, s) at angle theta.
inline Eigen::Vector3d leg_direction(const BodyState& body, int k, int s, double theta) {
  const double psi = body.heading[static_cast<std::size_t>(k)];
  double sin_t, cos_t;
  fastmath::sincos(theta, sin_t, cos_t);
  return cos_t * kSigma[s] * leftward(psi) + sin_t * forward(psi);
}

// Angle of the horizontal vector rho (hip -> foot) in the frame of section k, side s.
inline double angle_of(const BodyState& body, int k, int s, const Eigen::Vector3d& rho) {
  const double psi = body.heading[static_cast<std::size_t>(k)];
  return fastmath::atan2(rho.dot(forward(psi)), kSigma[s] * rho.dot(leftward(psi)));
}

inline double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

inline void plant(const LegModel& legs, const BodyState& body, const GroundModel& ground, int k, int s, LegState& st) {
  const std::size_t j = leg(k, s);
  Eigen::Vector3d a = hip_of(legs, body, k, s) + legs.reach * leg_direction(body, k, s, st.theta[j]);
  a.z() = ground.height_at(a.x(), a.y());
  st.anchor[j] = a;
  st.stance[j] = 1;
  st.wait[j] = 0.0;
  st.slipping[j] = 0;
}

// How deep the capsule (hip-foot, radius r) is in obstacle `id`: r - its axis's smallest
// signed distance (as the leg's contact force takes it) [m]; <= 0: clear.
inline double leg_intrusion(const ObstacleSet& obstacles, int id, const Eigen::Vector3d& hip,
                            const Eigen::Vector3d& foot, double r) {
  Eigen::Vector3d n;
  return r - obstacles.nearest_along(id, hip, foot, n);
}

// How deep the leg (hip-foot) would be in the deepest of the obstacles ids[0..count) [m];
// 0: clear of them all.
inline double deepest_intrusion(const ObstacleSet& obstacles, const int* ids, int count, const Eigen::Vector3d& hip,
                                const Eigen::Vector3d& foot, double r) {
  double depth = 0.0;
  for (int c = 0; c < count; ++c) {
    double mid;
    if (obstacles.apart(ids[c], hip, foot, r, mid)) continue;  // it would be < 0
    depth = std::max(depth, leg_intrusion(obstacles, ids[c], hip, foot, r));
  }
  return depth;
}

// The largest t in [0, 1] (bisection, `iterations` halvings) at which depth(t) <= allowed,
// for a move t of a leg that is clear enough at t = 0: how far the move can go without
// taking the leg deeper into an obstacle.
template <class Depth>
double furthest_clear(Depth&& depth, double allowed, int iterations) {
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < iterations; ++it) {
    const double mid = 0.5 * (lo + hi);
    (depth(mid) > allowed ? hi : lo) = mid;
  }
  return lo;
}

// Angle of a planted leg from its foot, in the section's frame (fwd, lft), clamped to the
// joint's limits.
inline double held_angle(const LegModel& legs, const Eigen::Vector3d& fwd, const Eigen::Vector3d& lft, int s,
                         const Eigen::Vector3d& hip, const Eigen::Vector3d& foot) {
  const Eigen::Vector3d rho = foot - hip;
  const double ahead = rho.x() * fwd.x() + rho.y() * fwd.y();
  const double out = kSigma[s] * (rho.x() * lft.x() + rho.y() * lft.y());
  return std::clamp(fastmath::atan2(ahead, out), -legs.theta_max, legs.theta_max);
}

inline void release(LegState& st, std::size_t j) {
  st.stance[j] = 0;
  st.wait[j] = 0.0;
  st.slipping[j] = 0;
}
}  // namespace

}  // namespace millipede
