#pragma once
// Obstacles: the world's static shapes, in an FCL broadphase (a dynamic AABB tree), and
// their contacts with the body's nodes.
//
// Why two geometries: FCL does what it is for, the broadphase (which obstacles are near a
// body, an antenna: one query per body per step, whatever the number of obstacles) and
// the narrowphase of thin capsules (antennas, legs); the contact force of a node needs a
// signed distance and a normal, which for boxes, spheres and cylinders are exact in
// closed form (shapes.cpp), cheaper and smooth. Both are built from the same Shape.
//
// Obstacles and pieces: an obstacle is what the user added (World::add_obstacle, its id
// 0, 1, ...); a piece is an entry of the broadphase. A box, sphere or cylinder is one piece,
// a mesh one piece per triangle (its pieces have consecutive ids, so in a sorted candidate
// list they come together). Everything below that takes an `id` but shape() and owner()
// takes a piece id; with no mesh in the world the two numberings are the same.
//
// A node touches an obstacle as a sphere of radius body_width/2, with the same penalty
// model as the ground (stiffness, damping, regularised Coulomb friction, predictive
// activation under the implicit integrators): bodies never pass through obstacles, they
// are pushed out by contact forces, taken implicitly.

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <fcl/narrowphase/collision_object.h>
#include <Eigen/Core>

#include "geometry/ground.hpp"
#include "millipede/shapes.hpp"
#include "state/body.hpp"

namespace millipede {

// signed_distance of a box whose yaw's cosine c and sine s are given (shapes.cpp).
double box_signed_distance(const Box& b, double c, double s, const Eigen::Vector3d& p, Eigen::Vector3d& normal);

// Distance from p to the triangle (a, b, c) [m] (unsigned), the unit normal from its nearest
// point toward p (`face_normal` when p is on the triangle) and where that point lies
// (closest_on_triangle's feature: 0 face, 1 edge, 2 vertex) (shapes.cpp).
double triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c, const Eigen::Vector3d& face_normal, Eigen::Vector3d& normal,
                         int& feature);

// The smallest distance from the segment a-b to the triangle (ta, tb, tc) with unit normal
// face_normal [m] (unsigned), and the unit normal there, from the triangle toward the
// segment (if the segment passes through it: 0, and the face's normal turned toward a).
// Exact, in closed form: the ends against the triangle and the segment against its edges
// (shapes.cpp).
double segment_triangle_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& ta,
                                 const Eigen::Vector3d& tb, const Eigen::Vector3d& tc,
                                 const Eigen::Vector3d& face_normal, Eigen::Vector3d& normal);

// A mesh's triangle as a piece: its corners, its unit normal, and a sphere around it (the
// centroid and the largest distance to a corner), for cheap tests before the exact ones.
struct Triangle {
  Eigen::Vector3d a, b, c, n, centroid;
  double radius;
};

// The distance from point p to the segment a-b [m].
inline double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// The FCL object of a shape (its geometry and pose), as the broadphase and the
// narrowphase use it.
std::unique_ptr<fcl::CollisionObjectd> make_collision_object(const Shape& shape);

class ObstacleSet {
 public:
  ObstacleSet();
  ~ObstacleSet();
  ObstacleSet(ObstacleSet&&) noexcept;
  ObstacleSet& operator=(ObstacleSet&&) noexcept;

  // Validates (naming the field) and adds a shape; returns its obstacle id (0, 1, ...).
  int add(const Shape& shape);
  int size() const;  // obstacles
  int pieces() const { return static_cast<int>(owner_.size()); }
  const Shape& shape(int obstacle) const;
  // The obstacle a piece belongs to.
  int owner(int id) const { return owner_[static_cast<std::size_t>(id)]; }
  // Whether a piece is a mesh's triangle, and which (valid only if it is).
  bool is_triangle(int id) const { return triangle_of_[static_cast<std::size_t>(id)] >= 0; }
  const Triangle& triangle(int id) const {
    return triangles_[static_cast<std::size_t>(triangle_of_[static_cast<std::size_t>(id)])];
  }
  // Whether obstacle `obstacle` is a closed mesh (every edge shared by exactly two
  // triangles): one with an inside, which its triangles' queries then see (below).
  bool closed(int obstacle) const { return meshes_[static_cast<std::size_t>(obstacle)].closed; }
  // For a closed mesh and a point inside it: the distance to its surface [m] (>= 0) and the
  // nearest surface point q; -1 if the point is outside (or the mesh not closed). Inside
  // by the parity of an upward ray's crossings; remembered for the last two points asked
  // (a leg's hip and foot, asked for each triangle of the mesh in turn).
  double inside_depth(int obstacle, const Eigen::Vector3d& p, Eigen::Vector3d& q) const;

  // Ids of the pieces whose bounding boxes overlap the box [lo, hi], into `out` in
  // increasing order (cleared first; its capacity is kept).
  void query_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::vector<int>& out) const;

  // Whether piece `id`'s bounding box overlaps the box [lo, hi].
  bool overlaps_box(int id, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
    const auto i = static_cast<std::size_t>(id);
    return !((lo.array() > hi_[i].array()).any() || (hi.array() < lo_[i].array()).any());
  }

  // Whether the axis-aligned box of obstacle `id` overlaps the box of the capsule (segment
  // a-b, radius r): a cheap test before the narrowphase.
  bool near_capsule(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const {
    const auto i = static_cast<std::size_t>(id);
    const Eigen::Vector3d& lo = lo_[i];
    const Eigen::Vector3d& hi = hi_[i];
    for (int d = 0; d < 3; ++d) {
      if (std::min(a[d], b[d]) - r > hi[d] || std::max(a[d], b[d]) + r < lo[d]) return false;
    }
    return true;
  }

  // signed_distance (shapes.hpp) of obstacle `id` [m], with its normal: the same numbers,
  // a box's yaw turned into its cosine and sine once, when it was added.
  // A triangle's distance is unsigned (triangle_distance).
  double distance(int id, const Eigen::Vector3d& p, Eigen::Vector3d& normal) const {
    const auto i = static_cast<std::size_t>(id);
    if (triangle_of_[i] >= 0) {
      const Triangle& t = triangle(id);
      int feature;
      return triangle_distance(p, t.a, t.b, t.c, t.n, normal, feature);
    }
    const Shape& s = shape(owner_[i]);
    if (const auto* b = std::get_if<Box>(&s)) return box_signed_distance(*b, yaw_cos_[i], yaw_sin_[i], p, normal);
    return signed_distance(s, p, normal);
  }

  // Whether no point of the segment a-b can be within `reach` of obstacle `id`, by the box
  // test and then, the signed distance being 1-Lipschitz, by the midpoint's distance
  // (left in `mid`, or +inf if the box test settled it): farther than reach + |b - a| / 2.
  // The cheap test before every exact one of a segment (legs, antennas).
  // A triangle is tested instead by its plane (both ends beyond reach on one side) and its
  // sphere (the segment farther than reach from it), `mid` left +inf.
  // A triangle of a closed mesh whose box the segment's meets is not apart if an end of the
  // segment is inside the mesh (a leg in it is seen by every triangle near it).
  bool apart(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double reach, double& mid) const {
    mid = HUGE_VAL;
    if (triangle_of_[static_cast<std::size_t>(id)] >= 0) {
      if (!near_capsule(id, a, b, reach)) return true;
      if (closed(owner(id))) {
        Eigen::Vector3d q;
        if (inside_depth(owner(id), a, q) >= 0.0 || inside_depth(owner(id), b, q) >= 0.0) return false;
      }
      const Triangle& t = triangle(id);
      const double da = (a - t.a).dot(t.n), db = (b - t.a).dot(t.n);
      if ((da > reach && db > reach) || (da < -reach && db < -reach)) return true;
      return point_segment_distance(t.centroid, a, b) > t.radius + reach;
    }
    if (!near_capsule(id, a, b, reach)) return true;
    Eigen::Vector3d n;
    mid = distance(id, 0.5 * (a + b), n);
    return mid > reach + 0.5 * (b - a).norm();
  }

  // Whether the segment a-b comes within r of obstacle `id` (a leg's capsule touches it):
  // the legs' own test, by the signed distance their contact force uses (nearest_along),
  // after the box test and the midpoint's bound. (Antennas ask FCL: capsule_touches.)
  bool segment_within(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const;

  // nearest_along (below) for piece `id`; a triangle's in closed form (segment_triangle_distance)
  // and, for a closed mesh, an end of the segment inside it as deep as it is from the surface
  // (signed distance -inside_depth, the normal toward that surface): a leg that is in stays
  // seen as in, however far, and a move that takes it farther in is deeper.
  double nearest_along(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Vector3d& normal) const;

  // Whether the capsule (segment a-b, radius r) touches obstacle `id`. After the box test
  // above, the exact signed distance d (1-Lipschitz) settles most cases: no point of the
  // axis is within r if d(midpoint) > r + |b - a| / 2, and it touches if d < r at the
  // midpoint or an end; what is left goes to FCL's narrowphase (GJK, GST_LIBCCD). A
  // triangle is settled by segment_within (FCL 0.7 has no capsule-triangle narrowphase).
  bool capsule_touches(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const;

  // The bytes its own arrays reserve (boxes, triangles, the meshes' grids; FCL's tree and
  // shapes not counted) (World::memory).
  std::size_t bytes() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::vector<Eigen::Vector3d> lo_, hi_;  // axis-aligned bounding boxes of the pieces
  std::vector<double> yaw_cos_, yaw_sin_;  // a box's cos(yaw), sin(yaw) (1, 0 for the others)
  std::vector<int> owner_;                 // piece -> obstacle
  std::vector<int> triangle_of_;           // piece -> its index in triangles_, -1: not a triangle
  std::vector<Triangle> triangles_;
  struct MeshInfo {
    int first = 0, count = 0;  // its pieces
    bool closed = false;
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  // its bounding box
    // a grid of cells over its box in x, y, each listing the pieces whose boxes meet it (the
    // upward ray from a point meets only its cell's): cell c's are cells[start[c] .. start[c+1])
    int grid = 0;
    std::vector<int> start, cells;
    // the column (x or y: d = 0 or 1) of the grid that holds coordinate v
    int cell(double v, int d) const {
      const double size = std::max(hi[d] - lo[d], 1e-12);
      return std::clamp(static_cast<int>((v - lo[d]) / size * grid), 0, grid - 1);
    }
  };
  std::vector<MeshInfo> meshes_;  // per obstacle (count 0: not a mesh)
  struct Memo {
    int mesh = -1;
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), q = Eigen::Vector3d::Zero();
    double depth = -1.0;
  };
  // a cache of inside_depth (no number depends on it); it makes the const queries of one
  // set unsafe to share between threads: each World has its own set, stepped by one thread
  mutable Memo memo_[2];
  mutable int memo_next_ = 0;
};

// The smallest signed distance from the segment a-b to the shape [m], and the outward normal
// there. The shapes are convex, so the signed distance is convex along the segment: its
// minimum is at an end (two evaluations, the usual case of a leg touching with its foot) or
// where its slope n . (b - a) changes sign (bisection, t to 2e-5, under a micrometre along
// a leg), at a corner or an edge too.
double nearest_along(const Shape& shape, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Vector3d& normal);

}  // namespace millipede
