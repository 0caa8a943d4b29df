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

/// A triangle mesh: a static surface of triangles (a rock, a scanned log, a maze), as a
/// shell: bodies touch its triangles from either side, by the distance to the nearest point
/// of the surface (unsigned; like Bullet's static triangle meshes, a closed mesh has no
/// solid inside: contacts keep bodies out, ~0.15 mm deep at most in the studies, but a body
/// placed inside stays inside). `vertices` [m], one row (x, y, z) per vertex;
/// `triangles`, one row of three vertex indices (0-based) per triangle, of non-zero area.
/// Each triangle is an entry of the world's broadphase, so large meshes stay cheap where
/// the body is not.
struct Mesh {
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> vertices;
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> triangles;
};

/// Any obstacle shape.
using Shape = std::variant<Box, Sphere, Cylinder, Mesh>;

/// Throws std::invalid_argument naming the first bad field ("Box.half_extents[1] must be
/// finite and > 0 (got -0.1)").
void validate_shape(const Shape& shape);

/// Signed distance from point p to the shape's surface [m] (< 0 inside), and the outward
/// unit normal of the nearest surface point in `normal` (exact for every shape). A mesh is a
/// surface: its distance is unsigned (>= 0), its normal points from the nearest surface
/// point to p (the triangle's own normal, turned toward p, when p is on it).
double signed_distance(const Shape& shape, const Eigen::Vector3d& p, Eigen::Vector3d& normal);

/// The point of triangle (a, b, c) nearest to p, and where it lies: 0 inside the face, 1 on
/// an edge, 2 at a vertex (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c, int& feature);

}  // namespace millipede
