#pragma once
// The bodies' index (stage "index" of a step): each body's bounding box at t and the grid over
// them grown by its node radius (body_grid.hpp), for perception (the other bodies an antenna
// can reach) and the contacts between bodies (the native mechanics). Rebuilt every step when a
// world has two or more bodies; its buffers are reserved for every body: no allocation.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "geometry/body_grid.hpp"
#include "util/reserved.hpp"

namespace millipede {

// How much more the boxes of the bodies' grid are grown than the tests on its candidates
// need [m]: far above the rounding of coordinates within 1e6 m (~1e-10 m), so that the grid
// never drops a pair that the tests would keep.
constexpr double kGridMargin = 1e-6;

struct BodyIndex {
  // each body's bounding box at t (K) and the same grown by its radius and kGridMargin
  std::vector<Eigen::Vector3d> lo, hi, grid_lo, grid_hi;
  // each body's node radius (K; fixed once added) [m]
  std::vector<double> radius;
  BodyGrid grid;

  // Room for `bodies` bodies (build, box, the callers' query buffers).
  void reserve(std::size_t bodies) {
    for (auto* v : {&lo, &hi, &grid_lo, &grid_hi}) v->reserve(bodies);
    radius.reserve(bodies);
    grid.reserve(bodies);
  }
  // Body b's box now (its nodes' positions x[0 .. n)).
  void box(std::size_t b, const std::vector<Eigen::Vector3d>& x) {
    Eigen::Vector3d l = x[0], h = l;
    for (const auto& p : x) l = l.cwiseMin(p), h = h.cwiseMax(p);
    lo[b] = l, hi[b] = h;
  }
  // The grid over `count` bodies' boxes; `known`: the boxes are already those of the bodies'
  // states (box() put them there at the end of each body's last step), else box_of(b) is
  // called for each (it calls box(b, ...)).
  template <class BoxOf>
  void build(std::size_t count, bool known, BoxOf&& box_of) {
    lo.resize(count), hi.resize(count);  // within the capacity reserved
    grid_lo.resize(count), grid_hi.resize(count);
    for (std::size_t b = 0; b < count; ++b) {
      if (!known) box_of(b);
      const double grow = radius[b] + kGridMargin;
      grid_lo[b] = lo[b].array() - grow;
      grid_hi[b] = hi[b].array() + grow;
    }
    grid.build(grid_lo.data(), grid_hi.data(), static_cast<int>(count));
  }
  // The bodies whose boxes may come within their radii of body k's (a superset, in increasing
  // order, k among them) into out.
  void near(std::size_t k, std::vector<int>& out) const { grid.query(grid_lo[k], grid_hi[k], out); }
  std::int64_t bytes() const {
    return static_cast<std::int64_t>(grid.bytes() + reserved_bytes(lo) + reserved_bytes(hi) + reserved_bytes(grid_lo) +
                                     reserved_bytes(grid_hi) + reserved_bytes(radius));
  }
};

}  // namespace millipede
