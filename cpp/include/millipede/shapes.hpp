#pragma once
/// \file shapes.hpp
/// Obstacle shapes of a world (MODEL.md 5). Units SI, z up. Every size must be > 0 and
/// every coordinate finite; World::add_obstacle checks them and names the bad field.

#include <variant>

#include <Eigen/Core>

namespace millipede {

/// A box: centre [m], half extents along its own axes [m], turned by `yaw` [rad] about z.
struct Box {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.05);
  double yaw = 0.0;
};

/// A sphere: centre [m], radius [m].
struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.05;
};

/// An upright cylinder (axis z): centre [m] (half way up), radius [m], height [m].
struct Cylinder {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.05;
  double height = 0.1;
};

/// Any obstacle shape.
using Shape = std::variant<Box, Sphere, Cylinder>;

/// Throws std::invalid_argument naming the first bad field ("Box.half_extents[1] must be
/// finite and > 0 (got -0.1)").
void validate_shape(const Shape& shape);

/// Signed distance from point p to the shape's surface [m] (< 0 inside), and the outward
/// unit normal of the nearest surface point in `normal` (exact for all three shapes).
double signed_distance(const Shape& shape, const Eigen::Vector3d& p, Eigen::Vector3d& normal);

}  // namespace millipede
