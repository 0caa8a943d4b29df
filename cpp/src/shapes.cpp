// Exact signed distances of the obstacle shapes (used for contact forces and antennas).
#include <algorithm>
#include <cmath>

#include "millipede/shapes.hpp"

namespace millipede {

namespace {

// A 2D or 3D "box" distance from the per-axis excess d (|q| - h), with the signs of q.
double box_distance(const Eigen::Vector3d& q, const Eigen::Vector3d& h, Eigen::Vector3d& normal) {
  const Eigen::Vector3d d = q.cwiseAbs() - h;
  const Eigen::Vector3d outside = d.cwiseMax(0.0);
  const double out = outside.norm();
  const Eigen::Vector3d sign(q.x() >= 0 ? 1.0 : -1.0, q.y() >= 0 ? 1.0 : -1.0, q.z() >= 0 ? 1.0 : -1.0);
  if (out > 0.0) {
    normal = outside.cwiseProduct(sign) / out;
    return out;
  }
  int axis = 0;
  d.maxCoeff(&axis);
  normal.setZero();
  normal(axis) = sign(axis);
  return d(axis);
}

}  // namespace

double box_signed_distance(const Box& b, double c, double s, const Eigen::Vector3d& p, Eigen::Vector3d& normal) {
  const Eigen::Vector3d r = p - b.center;
  const Eigen::Vector3d q(c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z());  // into the box frame
  Eigen::Vector3d n;
  const double d = box_distance(q, b.half_extents, n);
  normal = Eigen::Vector3d(c * n.x() - s * n.y(), s * n.x() + c * n.y(), n.z());
  return d;
}

double signed_distance(const Shape& shape, const Eigen::Vector3d& p, Eigen::Vector3d& normal) {
  if (const auto* b = std::get_if<Box>(&shape)) {
    return box_signed_distance(*b, std::cos(b->yaw), std::sin(b->yaw), p, normal);
  }
  if (const auto* s = std::get_if<Sphere>(&shape)) {
    const Eigen::Vector3d r = p - s->center;
    const double l = r.norm();
    normal = l > 0.0 ? Eigen::Vector3d(r / l) : Eigen::Vector3d::UnitZ();
    return l - s->radius;
  }
  const auto& cyl = std::get<Cylinder>(shape);
  const Eigen::Vector3d r = p - cyl.center;
  const double rho = std::hypot(r.x(), r.y());
  const Eigen::Vector3d radial = rho > 0.0 ? Eigen::Vector3d(r.x() / rho, r.y() / rho, 0.0) : Eigen::Vector3d::UnitX();
  // the 2D box in (radial distance, height)
  Eigen::Vector3d n2;
  const double d = box_distance(Eigen::Vector3d(rho, r.z(), 0.0), Eigen::Vector3d(cyl.radius, 0.5 * cyl.height, 1e300), n2);
  normal = n2.x() * radial + n2.y() * Eigen::Vector3d::UnitZ();
  return d;
}

}  // namespace millipede
