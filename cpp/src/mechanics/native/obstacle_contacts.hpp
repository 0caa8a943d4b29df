#pragma once
// The contacts of the nodes and the rigid legs with obstacles under the native backend
// (MODEL.md 5): penalty forces with their Jacobians, the speculative ones of a step.

#include <vector>

#include <Eigen/Core>

#include "geometry/ground.hpp"
#include "geometry/obstacles.hpp"
#include "state/body.hpp"

namespace millipede {

// The speculative contacts of a step: those decided on the prediction (predictive
// activation, implicit integrators). Active: a contact that acts on a node, or a leg and
// its node, that is outside the obstacle at the start of the step, because it is predicted
// to be in contact at its end. Withheld (not active): a contact within the node's reach
// that does not act because the prediction says it ends the step out. The prediction (the
// node's velocity and its loads so far, as in free flight) ignores what the solve will
// hold the node with (its links, its planted legs), so at a large dt it can activate a
// contact that the node does not reach (linearised, its penalty then pulls the node onto
// the obstacle), or withhold one that the node does not leave (a leg then goes into the
// obstacle, step after step). Each is kept here with what it adds to the loads, so that
// after the solve one whose end-of-step force would pull is taken out of the loads, one
// that ends in contact is put in, and the step solved again (native.cpp). Sized
// once (reserve): an entry past the capacity is not kept (its contact stays as the
// prediction decided).
struct SpeculativeContact {
  Eigen::Vector3d n;  // outward normal
  Eigen::Vector3d f;  // what it added to loads.f[node] [N]
  Eigen::Vector3d a;  // the node at the start of the step, or the leg's hip [m]
  Eigen::Vector3d b;  // the leg's foot at the end of the step (as the contact saw it) [m]
  // what it added to the node's Jacobian blocks, as coefficients (K(), C(): the blocks
  // rebuilt by the very expressions that made them, so bit for bit the same)
  double stiffness;   // K = stiffness n n^T [N/m]
  double damping;     // C = damping n n^T ...
  double friction;    // ... + friction (I - n n^T) if tangential [N s/m]
  double radius;      // of the node's sphere or the leg's capsule [m]
  int node;
  int obstacle;       // the piece (a mesh: the triangle) it was found with
  bool leg;
  bool foot_moves;    // a swinging leg: the foot moves with its node (a planted one stays)
  bool active;        // in the loads (the prediction's choice at first)
  bool tangential;    // C has the friction term

  Eigen::Matrix3d K() const;
  Eigen::Matrix3d C() const;
};
using SpeculativeContacts = std::vector<SpeculativeContact>;

// The depth [m] of a speculative contact at the end of the step, its node moved by dx: the
// node's sphere, or the leg from its hip moved by dx to its foot (moved too if it swings).
double speculative_depth(const ObstacleSet& obstacles, const SpeculativeContact& s, const Eigen::Vector3d& dx);

// Adds the contacts of the nodes with the pieces in `candidates` (see ObstacleSet::
// query_box) to loads, with the ground's contact parameters. Returns whether any node
// touched one. A mesh touches a node once per face it presses on (a node in a concave
// corner feels both walls) or, if it presses on no face, once at its nearest edge or
// vertex: not once per triangle, which would double the push along every shared edge.
bool add_obstacle_contacts(const ObstacleSet& obstacles, const std::vector<int>& candidates, const GroundModel& contact,
                           const BodyModel& model, const BodyState& state, double dt, bool is_explicit, Loads& loads,
                           SpeculativeContacts* speculative = nullptr);

// Contact of a rigid leg (the segment hip-foot, radius r, carried by node `node`) with the
// `count` obstacles in `candidates`: at the deepest point of the leg's axis (nearest_along)
// a penalty force along the obstacle's normal acts on the node (the leg is rigid and
// massless: it passes the push on), with its Jacobian; under the implicit integrators it
// acts, as a node's does, in a step at whose end the leg would be in contact (v: the node's
// velocity). A mesh acts once, at the deepest point over its triangles. Returns whether it
// touched.
bool add_leg_obstacle_contact(const ObstacleSet& obstacles, const int* candidates, int count,
                              const GroundModel& contact, const BodyModel& model, int node, const Eigen::Vector3d& hip,
                              const Eigen::Vector3d& foot, double r, const Eigen::Vector3d& v, double dt,
                              bool is_explicit, Loads& loads, SpeculativeContacts* speculative = nullptr,
                              bool foot_moves = false);

}  // namespace millipede
