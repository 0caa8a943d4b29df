// Stage "near" of a step (design.md): the obstacles near each body.
#include <algorithm>
#include <cmath>

#include "rules/control.hpp"
#include "world_impl.hpp"

namespace millipede {

// Stage near: the obstacles near the body, one broadphase query for its bounding box, grown by
// the legs' reach and by what a node can travel in a step.
void find_near(const ObstacleSet& obstacles, double dt, Millipede::Impl& c) {
  c.near_obstacles.clear();
  if (obstacles.size() > 0) {
    Eigen::Vector3d lo = c.state.x[0], hi = c.state.x[0];
    double vmax = 0.0;
    for (std::size_t i = 0; i < c.state.x.size(); ++i) {
      lo = lo.cwiseMin(c.state.x[i]);
      hi = hi.cwiseMax(c.state.x[i]);
      vmax = std::max(vmax, c.state.v[i].squaredNorm());
    }
    const double reach = c.legs.enabled ? c.legs.half_width + c.legs.reach + c.legs.radius : 0.0;
    const double grow = std::max(c.model.radius, reach) + dt * std::sqrt(vmax) + 1e-3;
    lo.z() -= c.legs.enabled ? c.legs.drop : 0.0;
    const Eigen::Vector3d qlo = lo.array() - grow, qhi = hi.array() + grow;
    // the tree is asked again only when the body leaves the grown box found last (or
    // obstacles were added); the list is then the cached one filtered by the same box
    // test, in the same (id) order: the same obstacles as a query of its own would give
    // that can come into contact in the step, so the same numbers
    if (c.cache_obstacles != obstacles.size() || (qlo.array() < c.cache_lo.array()).any() ||
        (qhi.array() > c.cache_hi.array()).any()) {
      c.cache_lo = qlo.array() - kNearMargin;
      c.cache_hi = qhi.array() + kNearMargin;
      obstacles.query_box(c.cache_lo, c.cache_hi, c.near_cache);
      c.cache_obstacles = obstacles.size();
    }
    for (int id : c.near_cache) {
      if (obstacles.overlaps_box(id, qlo, qhi)) c.near_obstacles.push_back(id);
    }
  }
}

}  // namespace millipede
