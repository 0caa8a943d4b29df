#include "mechanics/native/obstacle_contacts.hpp"

#include <algorithm>
#include <cmath>

namespace millipede {

namespace {

// Whether a speculative contact can be kept (within the capacity reserved; past it, its
// contact stays as the prediction decided).
bool room(const SpeculativeContacts* speculative) {
  return speculative != nullptr && speculative->size() < speculative->capacity();
}

}  // namespace

bool add_obstacle_contacts(const ObstacleSet& obstacles, const std::vector<int>& candidates, const GroundModel& contact,
                           const BodyModel& model, const BodyState& state, double dt, bool is_explicit, Loads& loads,
                           SpeculativeContacts* speculative) {
  if (candidates.empty()) return false;
  bool touched = false;
  const auto count = candidates.size();
  for (int k = 0; k < model.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::Vector3d& x = state.x[i];
    const Eigen::Vector3d& v = state.v[i];
    const double reach = model.radius + dt * v.norm();
    // the contact of node k at signed distance sd along the surface's normal n (piece id)
    auto press = [&](double sd, const Eigen::Vector3d& n, int id) {
      const double depth = model.radius - sd;
      const double vn = v.dot(n);
      const double fn = contact.stiffness * depth - contact.damping * vn;
      double normal = 0.0;
      if (is_explicit) {
        if (depth <= 0.0 || fn <= 0.0) return;
        normal = fn;
      } else {
        // predictive, as for the ground (contacts.cpp): acts in a step at whose end the
        // node would be in contact
        const double vn_free = vn + dt * loads.f[i].dot(n) / model.mass[i];
        if (depth - dt * vn_free <= 0.0) {
          // withheld on the prediction: kept, to act after all if the node ends in contact
          if (room(speculative) && depth >= model.radius - reach) {
            speculative->push_back({n, fn * n, x, x, contact.stiffness, contact.damping, 0.0, model.radius, k, id,
                                    false, false, false, false});
          }
          return;
        }
        normal = std::max(0.0, contact.stiffness * (depth - dt * vn_free));
      }
      const Eigen::Matrix3d P = n * n.transpose();
      Eigen::Matrix3d K = contact.stiffness * P;
      Eigen::Matrix3d C = contact.damping * P;
      loads.f[i] += fn * n;
      Eigen::Vector3d f = fn * n;  // (what it adds, for a speculative contact's record)
      double ct = 0.0;
      if (contact.friction > 0.0) {
        const Eigen::Vector3d vt = v - vn * n;
        ct = contact.friction * normal / std::max(vt.norm(), contact.slip_speed);
        if (is_explicit) ct = std::min(ct, model.mass[i] / dt);
        loads.f[i] -= ct * vt;
        f -= ct * vt;
        C += ct * (Eigen::Matrix3d::Identity() - P);
      }
      loads.add_jacobian(k, K, C);
      if (room(speculative) && depth < 0.0)
        speculative->push_back({n, f, x, x, contact.stiffness, contact.damping, ct, model.radius, k, id, false, false,
                                true, contact.friction > 0.0});
      touched = touched || depth > 0.0;
    };
    for (std::size_t c = 0; c < count;) {
      const int id = candidates[c];
      if (!obstacles.is_triangle(id)) {
        ++c;
        if (!obstacles.near_capsule(id, x, x, reach)) continue;
        Eigen::Vector3d n;
        const double sd = obstacles.distance(id, x, n);
        press(sd, n, id);
        continue;
      }
      // a mesh: its triangles among the candidates come together (consecutive ids). Every
      // face within reach presses; if none is, the nearest edge or vertex does, once.
      const int mesh = obstacles.owner(id);
      std::size_t end = c;
      while (end < count && obstacles.owner(candidates[end]) == mesh) ++end;
      bool face = false;
      double nearest = HUGE_VAL;
      int nearest_id = -1;
      Eigen::Vector3d nearest_n = Eigen::Vector3d::UnitZ();
      for (; c < end; ++c) {
        const int t = candidates[c];
        if (!obstacles.near_capsule(t, x, x, reach)) continue;
        const Triangle& tri = obstacles.triangle(t);
        if (std::abs((x - tri.a).dot(tri.n)) > reach || (x - tri.centroid).norm() > tri.radius + reach) continue;
        Eigen::Vector3d n;
        int feature;
        const double d = triangle_distance(x, tri.a, tri.b, tri.c, tri.n, n, feature);
        if (d > reach) continue;
        if (feature == 0) {
          face = true;
          press(d, n, t);
        } else if (d < nearest) {
          nearest = d, nearest_n = n, nearest_id = t;
        }
      }
      if (!face && nearest < HUGE_VAL) press(nearest, nearest_n, nearest_id);
    }
  }
  return touched;
}

// (the expressions of add_obstacle_contacts and add_leg_obstacle_contact, as they are there)
Eigen::Matrix3d SpeculativeContact::K() const {
  if (leg) return stiffness * (n * n.transpose());
  const Eigen::Matrix3d P = n * n.transpose();
  return stiffness * P;
}

Eigen::Matrix3d SpeculativeContact::C() const {
  if (leg) return damping * (n * n.transpose());
  const Eigen::Matrix3d P = n * n.transpose();
  Eigen::Matrix3d c = damping * P;
  if (tangential) c += friction * (Eigen::Matrix3d::Identity() - P);
  return c;
}

double speculative_depth(const ObstacleSet& obstacles, const SpeculativeContact& s, const Eigen::Vector3d& dx) {
  Eigen::Vector3d n;
  if (!s.leg) return s.radius - obstacles.distance(s.obstacle, s.a + dx, n);
  return s.radius - obstacles.nearest_along(s.obstacle, s.a + dx, s.foot_moves ? Eigen::Vector3d(s.b + dx) : s.b, n);
}

bool add_leg_obstacle_contact(const ObstacleSet& obstacles, const int* candidates, int count,
                              const GroundModel& contact, const BodyModel& model, int node, const Eigen::Vector3d& hip,
                              const Eigen::Vector3d& foot, double r, const Eigen::Vector3d& v, double dt,
                              bool is_explicit, Loads& loads, SpeculativeContacts* speculative, bool foot_moves) {
  bool touched = false;
  const auto i = static_cast<std::size_t>(node);
  // what the leg, carried by its node, can travel in the step (implicit: a contact that
  // begins within the step acts in it)
  const double reach = is_explicit ? r : r + dt * v.norm();
  for (int c = 0; c < count;) {
    const int id = candidates[c];
    double mid;
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    double depth;
    int piece = id;
    if (!obstacles.is_triangle(id)) {
      ++c;
      if (obstacles.apart(id, hip, foot, reach, mid)) continue;
      // the deepest point of the leg's axis (exact: a corner between two samples counts too)
      depth = r - obstacles.nearest_along(id, hip, foot, n);
    } else {
      // a mesh acts once, at the deepest point of the leg's axis over its triangles within
      // reach (as a node's: exactly those, whatever the cheap tests let through)
      const int mesh = obstacles.owner(id);
      double nearest = HUGE_VAL;
      for (; c < count && obstacles.owner(candidates[c]) == mesh; ++c) {
        if (obstacles.apart(candidates[c], hip, foot, reach, mid)) continue;
        Eigen::Vector3d nt;
        const double d = obstacles.nearest_along(candidates[c], hip, foot, nt);
        if (d <= reach && d < nearest) nearest = d, n = nt, piece = candidates[c];
      }
      if (nearest == HUGE_VAL) continue;
      depth = r - nearest;
    }
    const double vn = v.dot(n);
    const double fn = contact.stiffness * depth - contact.damping * vn;
    bool acts = true;
    if (is_explicit) {
      // explicit: the contact acts while the leg is in it and is pushed out
      if (depth <= 0.0 || fn <= 0.0) continue;
    } else {
      // implicit, as for a node (predictive): the contact acts in a step at whose end the
      // leg would be in it, the node's speed along n under the loads so far carrying it.
      // Taken with its Jacobian, the solve gives the force at the end of the step; begun
      // only once the leg was in, a node flung at the obstacle (0.4 m/s, a section whose
      // legs had all lifted) carried its leg 0.16 mm in before the push began.
      const double vn_free = vn + dt * loads.f[i].dot(n) / model.mass[i];
      acts = depth - dt * vn_free > 0.0;
    }
    // (the product written out: a projector formed first rounds differently)
    const Eigen::Matrix3d K = contact.stiffness * (n * n.transpose());
    const Eigen::Matrix3d C = contact.damping * (n * n.transpose());
    // kept for the check after the solve: one that acts from outside the obstacle, or one
    // within reach that the prediction withholds (the node's free flight taking the leg out)
    if (room(speculative) && (acts ? depth < 0.0 : depth >= r - reach))
      speculative->push_back({n, fn * n, hip, foot, contact.stiffness, contact.damping, 0.0, r, node, piece, true,
                              foot_moves, acts, false});
    if (!acts) continue;
    loads.f[i] += fn * n;
    loads.add_jacobian(node, K, C);
    touched = touched || depth > 0.0;
  }
  return touched;
}

}  // namespace millipede
