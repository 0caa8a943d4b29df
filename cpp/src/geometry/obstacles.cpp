#include "geometry/obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include "util/reserved.hpp"
#include "util/validate.hpp"

namespace millipede {

namespace {

void validate_vector(const std::string& field, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) check::finite(field + "[" + std::to_string(i) + "]", v(i));
}

}  // namespace

void validate_shape(const Shape& shape) {
  if (const auto* b = std::get_if<Box>(&shape)) {
    validate_vector("Box.center", b->center);
    for (int i = 0; i < 3; ++i) check::positive("Box.half_extents[" + std::to_string(i) + "]", b->half_extents(i));
    check::finite("Box.yaw", b->yaw);
  } else if (const auto* s = std::get_if<Sphere>(&shape)) {
    validate_vector("Sphere.center", s->center);
    check::positive("Sphere.radius", s->radius);
  } else if (const auto* c = std::get_if<Cylinder>(&shape)) {
    validate_vector("Cylinder.center", c->center);
    check::positive("Cylinder.radius", c->radius);
    check::positive("Cylinder.height", c->height);
  } else {
    const auto& m = std::get<Mesh>(shape);
    const auto nv = m.vertices.rows();
    if (m.triangles.rows() < 1) check::fail("Mesh.triangles", "must hold at least one triangle", "0 rows");
    for (Eigen::Index v = 0; v < nv; ++v)
      for (int d = 0; d < 3; ++d)
        check::finite("Mesh.vertices[" + std::to_string(v) + "][" + std::to_string(d) + "]", m.vertices(v, d));
    for (Eigen::Index t = 0; t < m.triangles.rows(); ++t) {
      for (int k = 0; k < 3; ++k) {
        const int i = m.triangles(t, k);
        if (i < 0 || i >= nv) {
          check::fail("Mesh.triangles[" + std::to_string(t) + "][" + std::to_string(k) + "]",
                      "must be a vertex index in [0, " + std::to_string(nv - 1) + "]", std::to_string(i));
        }
      }
      const Eigen::Vector3d a = m.vertices.row(m.triangles(t, 0)).transpose();
      const Eigen::Vector3d ab = m.vertices.row(m.triangles(t, 1)).transpose() - a;
      const Eigen::Vector3d ac = m.vertices.row(m.triangles(t, 2)).transpose() - a;
      // zero area: coincident or collinear corners (relative to the triangle's size)
      if (!(ab.cross(ac).norm() > 1e-12 * (ab.squaredNorm() + ac.squaredNorm()))) {
        check::fail("Mesh.triangles[" + std::to_string(t) + "]", "must have a non-zero area",
                    "vertices " + std::to_string(m.triangles(t, 0)) + ", " + std::to_string(m.triangles(t, 1)) + ", " +
                        std::to_string(m.triangles(t, 2)));
      }
    }
  }
}

namespace {

std::shared_ptr<fcl::CollisionGeometryd> geometry_of(const Shape& shape, fcl::Transform3d& pose) {
  pose.setIdentity();
  if (const auto* b = std::get_if<Box>(&shape)) {
    pose.translation() = b->center;
    pose.linear() = Eigen::AngleAxisd(b->yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return std::make_shared<fcl::Boxd>(2.0 * b->half_extents);
  }
  if (const auto* s = std::get_if<Sphere>(&shape)) {
    pose.translation() = s->center;
    return std::make_shared<fcl::Sphered>(s->radius);
  }
  if (const auto* c = std::get_if<Cylinder>(&shape)) {
    pose.translation() = c->center;
    return std::make_shared<fcl::Cylinderd>(c->radius, c->height);
  }
  // a mesh: FCL's bounding-volume hierarchy of its triangles (the world's broadphase takes
  // the triangles one by one instead: ObstacleSet::add)
  const auto& m = std::get<Mesh>(shape);
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> points(static_cast<std::size_t>(m.vertices.rows()));
  for (std::size_t v = 0; v < points.size(); ++v) points[v] = m.vertices.row(static_cast<Eigen::Index>(v)).transpose();
  std::vector<fcl::Triangle> triangles(static_cast<std::size_t>(m.triangles.rows()));
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto r = static_cast<Eigen::Index>(t);
    triangles[t].set(static_cast<std::size_t>(m.triangles(r, 0)), static_cast<std::size_t>(m.triangles(r, 1)),
                     static_cast<std::size_t>(m.triangles(r, 2)));
  }
  model->beginModel();
  model->addSubModel(points, triangles);
  model->endModel();
  return model;
}

// A triangle's entry in the broadphase: its bounding box (FCL is asked only for which
// pieces are near; a triangle's narrowphase is the exact distance).
std::unique_ptr<fcl::CollisionObjectd> triangle_object(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  fcl::Transform3d pose = fcl::Transform3d::Identity();
  pose.translation() = 0.5 * (lo + hi);
  auto object = std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>((hi - lo).cwiseMax(1e-9)), pose);
  object->computeAABB();
  return object;
}

// Broadphase callback: records the id of every obstacle whose AABB overlaps the query.
struct Candidates {
  const fcl::CollisionObjectd* query;
  std::vector<int>* out;
};

bool record(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
  auto* c = static_cast<Candidates*>(data);
  const fcl::CollisionObjectd* other = a == c->query ? b : a;
  c->out->push_back(static_cast<int>(reinterpret_cast<std::intptr_t>(other->getUserData())));
  return false;  // go on
}

}  // namespace

struct ObstacleSet::Impl {
  std::vector<Shape> shapes;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  bool dirty = false;
  // a reusable query box and capsule: a query allocates nothing
  std::shared_ptr<fcl::Boxd> query_box = std::make_shared<fcl::Boxd>(1.0, 1.0, 1.0);
  fcl::CollisionObjectd query{query_box};
  std::shared_ptr<fcl::Capsuled> capsule = std::make_shared<fcl::Capsuled>(1.0, 1.0);
  fcl::CollisionObjectd capsule_object{capsule};

  void setup() {
    if (dirty) manager.setup();
    dirty = false;
  }
};

ObstacleSet::ObstacleSet() : impl_(std::make_unique<Impl>()) {}
ObstacleSet::~ObstacleSet() = default;
ObstacleSet::ObstacleSet(ObstacleSet&&) noexcept = default;
ObstacleSet& ObstacleSet::operator=(ObstacleSet&&) noexcept = default;

std::unique_ptr<fcl::CollisionObjectd> make_collision_object(const Shape& shape) {
  fcl::Transform3d pose;
  auto geometry = geometry_of(shape, pose);
  auto object = std::make_unique<fcl::CollisionObjectd>(geometry, pose);
  object->computeAABB();
  return object;
}

int ObstacleSet::add(const Shape& shape) {
  validate_shape(shape);
  const int obstacle = size();
  auto add_piece = [&](std::unique_ptr<fcl::CollisionObjectd> object, double c, double s, int triangle) {
    object->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(pieces())));
    lo_.push_back(object->getAABB().min_);
    hi_.push_back(object->getAABB().max_);
    yaw_cos_.push_back(c);
    yaw_sin_.push_back(s);
    owner_.push_back(obstacle);
    triangle_of_.push_back(triangle);
    impl_->manager.registerObject(object.get());
    impl_->objects.push_back(std::move(object));
  };
  MeshInfo info;
  if (const auto* m = std::get_if<Mesh>(&shape)) {
    info.first = pieces();
    info.count = static_cast<int>(m->triangles.rows());
    info.lo = m->vertices.colwise().minCoeff().transpose();
    info.hi = m->vertices.colwise().maxCoeff().transpose();
    // closed: every edge in exactly two triangles
    std::map<std::pair<int, int>, int> edges;
    for (Eigen::Index t = 0; t < m->triangles.rows(); ++t)
      for (int k = 0; k < 3; ++k) ++edges[std::minmax(m->triangles(t, k), m->triangles(t, (k + 1) % 3))];
    info.closed = std::all_of(edges.begin(), edges.end(), [](const auto& e) { return e.second == 2; });
    for (Eigen::Index t = 0; t < m->triangles.rows(); ++t) {
      Triangle tri;
      tri.a = m->vertices.row(m->triangles(t, 0)).transpose();
      tri.b = m->vertices.row(m->triangles(t, 1)).transpose();
      tri.c = m->vertices.row(m->triangles(t, 2)).transpose();
      tri.n = (tri.b - tri.a).cross(tri.c - tri.a).normalized();
      tri.centroid = (tri.a + tri.b + tri.c) / 3.0;
      tri.radius =
          std::max({(tri.a - tri.centroid).norm(), (tri.b - tri.centroid).norm(), (tri.c - tri.centroid).norm()});
      const Eigen::Vector3d lo = tri.a.cwiseMin(tri.b).cwiseMin(tri.c), hi = tri.a.cwiseMax(tri.b).cwiseMax(tri.c);
      add_piece(triangle_object(lo, hi), 1.0, 0.0, static_cast<int>(triangles_.size()));
      lo_.back() = lo, hi_.back() = hi;  // the triangle's own box, not FCL's padded one
      triangles_.push_back(tri);
    }
    if (info.closed) {
      // the inside test's grid: about 2 triangles a cell
      info.grid = std::clamp(static_cast<int>(std::sqrt(info.count / 2.0)), 1, 64);
      const int g = info.grid;
      std::vector<std::vector<int>> lists(static_cast<std::size_t>(g * g));
      for (int k = info.first; k < info.first + info.count; ++k) {
        const auto i = static_cast<std::size_t>(k);
        for (int cy = info.cell(lo_[i].y(), 1); cy <= info.cell(hi_[i].y(), 1); ++cy)
          for (int cx = info.cell(lo_[i].x(), 0); cx <= info.cell(hi_[i].x(), 0); ++cx)
            lists[static_cast<std::size_t>(cy * g + cx)].push_back(k);
      }
      info.start.push_back(0);
      for (const auto& l : lists) {
        info.cells.insert(info.cells.end(), l.begin(), l.end());
        info.start.push_back(static_cast<int>(info.cells.size()));
      }
    }
  } else {
    const auto* box = std::get_if<Box>(&shape);
    add_piece(make_collision_object(shape), box ? std::cos(box->yaw) : 1.0, box ? std::sin(box->yaw) : 0.0, -1);
  }
  meshes_.push_back(info);
  impl_->shapes.push_back(shape);
  impl_->dirty = true;
  memo_[0] = memo_[1] = Memo{};
  return obstacle;
}

double ObstacleSet::inside_depth(int obstacle, const Eigen::Vector3d& p, Eigen::Vector3d& q) const {
  const MeshInfo& m = meshes_[static_cast<std::size_t>(obstacle)];
  if (!m.closed || (p.array() < m.lo.array()).any() || (p.array() > m.hi.array()).any()) return -1.0;
  for (const Memo& memo : memo_) {
    if (memo.mesh == obstacle && memo.p == p) {
      q = memo.q;
      return memo.depth;
    }
  }
  // the parity of the crossings of the ray from p straight up (its cell's triangles)
  const auto c = static_cast<std::size_t>(m.cell(p.y(), 1) * m.grid + m.cell(p.x(), 0));
  int crossings = 0;
  for (int at = m.start[c]; at < m.start[c + 1]; ++at) {
    const int k = m.cells[static_cast<std::size_t>(at)];
    const auto i = static_cast<std::size_t>(k);
    if (p.x() < lo_[i].x() || p.x() > hi_[i].x() || p.y() < lo_[i].y() || p.y() > hi_[i].y() || p.z() > hi_[i].z()) {
      continue;  // the ray misses its box
    }
    const Triangle& t = triangle(k);
    if (t.n.z() == 0.0) continue;  // vertical: the ray runs along it
    auto edge = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
      return (v.x() - u.x()) * (p.y() - u.y()) - (v.y() - u.y()) * (p.x() - u.x());
    };
    const double e0 = edge(t.a, t.b), e1 = edge(t.b, t.c), e2 = edge(t.c, t.a);
    if (!((e0 > 0.0 && e1 > 0.0 && e2 > 0.0) || (e0 < 0.0 && e1 < 0.0 && e2 < 0.0))) continue;
    const double z = t.a.z() - (t.n.x() * (p.x() - t.a.x()) + t.n.y() * (p.y() - t.a.y())) / t.n.z();
    crossings += z > p.z();
  }
  double depth = -1.0;
  if (crossings % 2 == 1) {
    depth = HUGE_VAL;
    for (int k = m.first; k < m.first + m.count; ++k) {
      const Triangle& t = triangle(k);
      int feature;
      const Eigen::Vector3d on = closest_on_triangle(p, t.a, t.b, t.c, feature);
      const double d = (p - on).norm();
      if (d < depth) depth = d, q = on;
    }
  } else {
    q = p;
  }
  Memo& memo = memo_[memo_next_];
  memo_next_ = 1 - memo_next_;
  memo.mesh = obstacle, memo.p = p, memo.q = q, memo.depth = depth;
  return depth;
}

int ObstacleSet::size() const { return static_cast<int>(impl_->shapes.size()); }

std::size_t ObstacleSet::bytes() const {
  auto b = [](const auto& v) { return reserved_bytes(v); };
  std::size_t total =
      b(lo_) + b(hi_) + b(yaw_cos_) + b(yaw_sin_) + b(owner_) + b(triangle_of_) + b(triangles_) + b(meshes_);
  for (const MeshInfo& m : meshes_) total += b(m.start) + b(m.cells);
  return total;
}
const Shape& ObstacleSet::shape(int id) const { return impl_->shapes[static_cast<std::size_t>(id)]; }

void ObstacleSet::query_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::vector<int>& out) const {
  out.clear();
  if (impl_->shapes.empty()) return;
  impl_->setup();
  impl_->query_box->side = (hi - lo).cwiseMax(1e-9);
  // FCL keeps a shape's local bounding box from its construction: without this the query
  // was a cube of 1.7 m (the 1 m box it was made as), whatever [lo, hi] (found 2026-12-14:
  // every query returned most of the obstacles, which the callers' own box tests dropped)
  impl_->query_box->computeLocalAABB();
  impl_->query.setTranslation(0.5 * (lo + hi));
  impl_->query.computeAABB();
  Candidates c{&impl_->query, &out};
  impl_->manager.collide(&impl_->query, &c, record);
  std::sort(out.begin(), out.end());  // a fixed order: deterministic sums
}

bool ObstacleSet::segment_within(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const {
  double mid;
  if (apart(id, a, b, r, mid)) return false;
  Eigen::Vector3d n;
  return mid < r || nearest_along(id, a, b, n) < r;
}

bool ObstacleSet::capsule_touches(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const {
  if (is_triangle(id)) return segment_within(id, a, b, r);
  double mid;
  if (apart(id, a, b, r, mid)) return false;
  Eigen::Vector3d normal;
  if (mid < r || distance(id, a, normal) < r || distance(id, b, normal) < r) return true;
  const Eigen::Vector3d axis = b - a;
  const double length = axis.norm();
  impl_->capsule->radius = r;
  impl_->capsule->lz = std::max(length, 1e-12);
  impl_->capsule->computeLocalAABB();  // as for the query box
  fcl::Transform3d pose = fcl::Transform3d::Identity();
  pose.translation() = 0.5 * (a + b);
  if (length > 0.0)
    pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / length).toRotationMatrix();
  impl_->capsule_object.setTransform(pose);
  impl_->capsule_object.computeAABB();
  fcl::CollisionRequestd request;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  fcl::CollisionResultd result;
  fcl::collide(&impl_->capsule_object, impl_->objects[static_cast<std::size_t>(id)].get(), request, result);
  return result.isCollision();
}

namespace {

// nearest_along with the signed distance sd(p, n) of a shape
template <class Distance>
double nearest_along_by(Distance&& sd, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Vector3d& normal) {
  // f(t) = sd(a + t (b - a)) is convex (the shapes are), and n . (b - a) is a subgradient of
  // it (n: the normal sd gives, its gradient or, inside or at an edge, one of the faces'):
  // the minimum is at an end if f grows from that end inward, else where the subgradient
  // changes sign, found by bisection (16 halvings: t to 2e-5, under a micrometre along a leg)
  const Eigen::Vector3d ab = b - a;
  Eigen::Vector3d n0, n1;
  const double f0 = sd(a, n0), f1 = sd(b, n1);
  if (n0.dot(ab) >= 0.0 || n1.dot(ab) <= 0.0) {
    const bool first = f0 <= f1;
    normal = first ? n0 : n1;
    return first ? f0 : f1;
  }
  double best = f0 <= f1 ? f0 : f1;
  normal = f0 <= f1 ? n0 : n1;
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 16; ++it) {
    const double mid = 0.5 * (lo + hi);
    Eigen::Vector3d n;
    const double f = sd(a + mid * ab, n);
    if (f < best) best = f, normal = n;
    (n.dot(ab) > 0.0 ? hi : lo) = mid;
  }
  return best;
}

}  // namespace

double nearest_along(const Shape& shape, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Vector3d& normal) {
  return nearest_along_by([&](const Eigen::Vector3d& p, Eigen::Vector3d& n) { return signed_distance(shape, p, n); }, a,
                          b, normal);
}

double ObstacleSet::nearest_along(int id, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  Eigen::Vector3d& normal) const {
  if (is_triangle(id)) {
    const Triangle& t = triangle(id);
    double d = segment_triangle_distance(a, b, t.a, t.b, t.c, t.n, normal);
    if (closed(owner(id))) {
      for (const Eigen::Vector3d* p : {&a, &b}) {
        Eigen::Vector3d q;
        const double in = inside_depth(owner(id), *p, q);
        if (in >= 0.0 && -in < d) {
          d = -in;
          normal = in > 0.0 ? Eigen::Vector3d((q - *p) / in) : t.n;
        }
      }
    }
    return d;
  }
  return nearest_along_by([&](const Eigen::Vector3d& p, Eigen::Vector3d& n) { return distance(id, p, n); }, a, b,
                          normal);
}

}  // namespace millipede
