// Exact signed distances of the obstacle shapes (used for contact forces and antennas).
#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "geometry/segments.hpp"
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

Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c, int& feature) {
  // p's Voronoi region of the triangle, from the barycentric signs (Ericson 5.1.5)
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  feature = 2;
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  feature = 1;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  feature = 0;
  const double denom = 1.0 / (va + vb + vc);
  return a + (vb * denom) * ab + (vc * denom) * ac;
}

double triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c, const Eigen::Vector3d& face_normal, Eigen::Vector3d& normal,
                         int& feature) {
  const Eigen::Vector3d r = p - closest_on_triangle(p, a, b, c, feature);
  const double l = r.norm();
  if (l > 0.0) {
    normal = r / l;
  } else {
    normal = face_normal;  // on the surface: the face's own normal
  }
  return l;
}

namespace {

// The closest points c1, c2 of the segments p1-q1 and p2-q2 (segments.hpp); returns their
// squared distance.
double closest_of_segments(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                           const Eigen::Vector3d& q2, Eigen::Vector3d& c1, Eigen::Vector3d& c2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2;
  double s, t;
  closest_segment_params<Eigen::Vector3d>(d1, d2, p1 - p2, s, t);
  c1 = p1 + s * d1;
  c2 = p2 + t * d2;
  return (c1 - c2).squaredNorm();
}

}  // namespace

double segment_triangle_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& ta,
                                 const Eigen::Vector3d& tb, const Eigen::Vector3d& tc,
                                 const Eigen::Vector3d& face_normal, Eigen::Vector3d& normal) {
  // the segment through the triangle: distance 0, pushed back toward a's side
  const double da = (a - ta).dot(face_normal), db = (b - ta).dot(face_normal);
  if (da != db && ((da <= 0.0 && db >= 0.0) || (da >= 0.0 && db <= 0.0))) {
    const Eigen::Vector3d p = a + (da / (da - db)) * (b - a);
    int feature;
    const Eigen::Vector3d q = closest_on_triangle(p, ta, tb, tc, feature);
    if (feature == 0 || (p - q).squaredNorm() == 0.0) {
      normal = da >= 0.0 ? face_normal : Eigen::Vector3d(-face_normal);
      return 0.0;
    }
  }
  // otherwise the nearest pair is an end of the segment and the triangle, or the segment
  // and an edge (a nearest point inside both would make the segment parallel to the
  // triangle, and then an end is as near)
  int feature;
  Eigen::Vector3d n;
  double best = triangle_distance(a, ta, tb, tc, face_normal, normal, feature);
  const double at_b = triangle_distance(b, ta, tb, tc, face_normal, n, feature);
  if (at_b < best) best = at_b, normal = n;
  const Eigen::Vector3d* corners[4] = {&ta, &tb, &tc, &ta};
  for (int e = 0; e < 3; ++e) {
    Eigen::Vector3d on_segment, on_edge;
    const double d2 = closest_of_segments(a, b, *corners[e], *corners[e + 1], on_segment, on_edge);
    if (d2 < best * best) {
      best = std::sqrt(d2);
      normal = best > 0.0 ? Eigen::Vector3d((on_segment - on_edge) / best) : face_normal;
    }
  }
  return best;
}

double signed_distance(const Shape& shape, const Eigen::Vector3d& p, Eigen::Vector3d& normal) {
  if (const auto* m = std::get_if<Mesh>(&shape)) {
    double best = HUGE_VAL;
    normal = Eigen::Vector3d::UnitZ();
    for (Eigen::Index t = 0; t < m->triangles.rows(); ++t) {
      const Eigen::Vector3d a = m->vertices.row(m->triangles(t, 0)).transpose();
      const Eigen::Vector3d b = m->vertices.row(m->triangles(t, 1)).transpose();
      const Eigen::Vector3d c = m->vertices.row(m->triangles(t, 2)).transpose();
      const Eigen::Vector3d face = (b - a).cross(c - a).normalized();
      Eigen::Vector3d n;
      int feature;
      const double d = triangle_distance(p, a, b, c, face, n, feature);
      if (d < best) best = d, normal = n;
    }
    return best;
  }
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
  const double d =
      box_distance(Eigen::Vector3d(rho, r.z(), 0.0), Eigen::Vector3d(cyl.radius, 0.5 * cyl.height, 1e300), n2);
  normal = n2.x() * radial + n2.y() * Eigen::Vector3d::UnitZ();
  return d;
}

}  // namespace millipede
