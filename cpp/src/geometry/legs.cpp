#include "geometry/legs.hpp"

#include "geometry/segments.hpp"

namespace millipede {

namespace {

// The distance of two segments, in 2D or 3D (segments.hpp).
template <class V>
inline double segment_distance_impl(const V& p0, const V& p1, const V& q0, const V& q1) {
  const V d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  double s, t;
  closest_segment_params(d1, d2, r, s, t);
  return (r + s * d1 - t * d2).norm();
}

}  // namespace

double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1) {
  return segment_distance_impl(p0, p1, q0, q1);
}

double segment_distance(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& q0,
                        const Eigen::Vector2d& q1) {
  return segment_distance_impl(p0, p1, q0, q1);
}

double leg_gap(const Eigen::Vector3d& hip_a, const Eigen::Vector3d& foot_a, const Eigen::Vector3d& hip_b,
               const Eigen::Vector3d& foot_b) {
  return segment_distance_impl<Eigen::Vector2d>(hip_a.head<2>(), foot_a.head<2>(), hip_b.head<2>(), foot_b.head<2>());
}

void leg_segment(const LegModel& legs, const BodyState& body, const LegState& state, const GroundModel& ground, int k,
                 int s, Eigen::Vector3d& hip, Eigen::Vector3d& foot) {
  const std::size_t j = leg(k, s);
  hip = hip_of(legs, body, k, s);
  if (state.stance[j]) {
    foot = state.anchor[j];
  } else {
    foot = hip + legs.reach * leg_direction(body, k, s, state.theta[j]);
    foot.z() = std::max(hip.z() - legs.drop, ground.height_at(foot.x(), foot.y())) + state.lift[j] * legs.lift;
  }
}

}  // namespace millipede
