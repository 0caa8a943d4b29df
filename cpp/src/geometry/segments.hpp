#pragma once
// The closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9), in 2D
// or 3D: one formula for the legs' gaps (geometry/legs.cpp) and a segment's distance to a mesh's
// edges (shapes.cpp).

#include <algorithm>

namespace millipede {

// The parameters s, t in [0, 1] of the closest points p0 + s (p1 - p0) and q0 + t (q1 - q0)
// of the segments p0-p1 and q0-q1; d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0 are given.
template <class V>
inline void closest_segment_params(const V& d1, const V& d2, const V& r, double& s, double& t) {
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  s = 0.0, t = 0.0;
  if (a <= 1e-300 && e <= 1e-300) return;
  if (a <= 1e-300) {
    t = std::clamp(f / e, 0.0, 1.0);
    return;
  }
  const double c = d1.dot(r);
  if (e <= 1e-300) {
    s = std::clamp(-c / a, 0.0, 1.0);
    return;
  }
  const double b = d1.dot(d2);
  const double denom = a * e - b * b;
  s = denom > 1e-300 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
}

}  // namespace millipede
