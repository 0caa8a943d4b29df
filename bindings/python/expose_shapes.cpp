// Box, Sphere, Cylinder, Mesh: keyword-constructible, validated on construction.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <millipede/millipede.hpp>

#include <cmath>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

namespace millipede::python {

namespace {
using convert::describe;
using convert::to_double;
using convert::to_vec3;

using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Triangles = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

// `o` as an (n, 3) NumPy array (any dtype yet), or TypeError/ValueError naming `field`.
py::array rows3(const py::handle& o, const std::string& field) {
  if (PyUnicode_Check(o.ptr()) || PyBytes_Check(o.ptr())) {
    throw py::type_error(field + " must be an array of shape (n, 3), not text (got " + describe(o) + ")");
  }
  py::array a = py::array::ensure(o);  // nullptr (error cleared) for a ragged list
  if (!a) throw py::value_error(field + " must be an array of shape (n, 3) (got " + describe(o) + ")");
  if (a.ndim() != 2 || a.shape(1) != 3) {
    std::string got;
    for (py::ssize_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
    throw py::value_error(field + " must have shape (n, 3) (got shape (" + got + "))");
  }
  return a;
}

std::string dtype_name(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

// Element [r, c] of a 2-D array, as a Python object (for object arrays).
py::object item(const py::array& a, py::ssize_t r, py::ssize_t c) {
  return a.attr("__getitem__")(py::make_tuple(r, c));
}

std::string at(const std::string& field, py::ssize_t r, py::ssize_t c) {
  return field + "[" + std::to_string(r) + "][" + std::to_string(c) + "]";
}

// Vertices [m]: an (n, 3) array of real numbers of any integer or floating dtype (long double
// included: rounded to double), or an object array of real numbers; never bool, complex, text.
Vertices vertices_from(const py::handle& o, const std::string& field) {
  const py::array a = rows3(o, field);
  Vertices v(a.shape(0), 3);
  const char kind = a.dtype().kind();
  if (kind == 'O') {
    for (py::ssize_t r = 0; r < a.shape(0); ++r)
      for (py::ssize_t c = 0; c < 3; ++c) v(r, c) = to_double(item(a, r, c), at(field, r, c));
    return v;
  }
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::value_error(field + " must hold real numbers (got dtype " + dtype_name(a) + ")");
  }
  // forcecast: long double to double rounds; a value beyond double's range fails the cast
  // (numpy's overflow warning, an error under -W error) or becomes inf, refused below
  const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!d) throw py::value_error(field + " of dtype " + dtype_name(a) + " does not convert to float64");
  const auto dd = d.unchecked<2>();
  for (py::ssize_t r = 0; r < a.shape(0); ++r)
    for (py::ssize_t c = 0; c < 3; ++c) v(r, c) = dd(r, c);
  return v;
}

// Triangles: an (m, 3) array of vertex indices in [0, vertex_count) of any integer dtype
// (uint64 included), or an object array of ints; never floats (not truncated), bool, text.
Triangles triangles_from(const py::handle& o, const std::string& field, py::ssize_t vertex_count) {
  const py::array a = rows3(o, field);
  Triangles t(a.shape(0), 3);
  const char kind = a.dtype().kind();
  auto set = [&](py::ssize_t r, py::ssize_t c, bool negative, std::uint64_t magnitude, const std::string& shown) {
    if (negative || magnitude >= static_cast<std::uint64_t>(vertex_count)) {  // before narrowing to int
      throw py::value_error(at(field, r, c) + " must be a vertex index in [0, " + std::to_string(vertex_count - 1) +
                            "] (got " + shown + ")");
    }
    t(r, c) = static_cast<int>(magnitude);
  };
  if (kind == 'O') {
    for (py::ssize_t r = 0; r < a.shape(0); ++r)
      for (py::ssize_t c = 0; c < 3; ++c) {
        const py::object x = item(a, r, c);
        const auto i = convert::to_integer<std::int64_t>(x, at(field, r, c));
        set(r, c, i < 0, static_cast<std::uint64_t>(i < 0 ? 0 : i), std::to_string(i));
      }
  } else if (kind == 'u') {
    const auto u = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!u) throw py::value_error(field + " of dtype " + dtype_name(a) + " does not convert to uint64");
    const auto uu = u.unchecked<2>();
    for (py::ssize_t r = 0; r < a.shape(0); ++r)
      for (py::ssize_t c = 0; c < 3; ++c) set(r, c, false, uu(r, c), std::to_string(uu(r, c)));
  } else if (kind == 'i') {
    const auto s = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!s) throw py::value_error(field + " of dtype " + dtype_name(a) + " does not convert to int64");
    const auto ss = s.unchecked<2>();
    for (py::ssize_t r = 0; r < a.shape(0); ++r)
      for (py::ssize_t c = 0; c < 3; ++c) {
        const std::int64_t i = ss(r, c);
        set(r, c, i < 0, static_cast<std::uint64_t>(i < 0 ? 0 : i), std::to_string(i));
      }
  } else {
    throw py::value_error(field + " must hold integers (got dtype " + dtype_name(a) + ")");
  }
  return t;
}

Mesh mesh_from(const py::handle& vertices, const py::handle& triangles) {
  Mesh mesh;
  mesh.vertices = vertices_from(vertices, "Mesh.vertices");
  mesh.triangles = triangles_from(triangles, "Mesh.triangles", mesh.vertices.rows());
  validate_shape(mesh);
  return mesh;
}

// The tuple of a pickled shape, of `n` items.
py::tuple state_tuple(const py::handle& state, std::size_t n, const char* type) {
  if (!PyTuple_Check(state.ptr()) || py::len(state) != n) {
    throw py::type_error(std::string(type) + ".__setstate__ takes a tuple of " + std::to_string(n) + " values (got " +
                         describe(state) + ")");
  }
  return py::reinterpret_borrow<py::tuple>(state);
}

Box make_box(const py::handle& center, const py::handle& half_extents, const py::handle& yaw) {
  Box b{to_vec3(center, "Box.center"), to_vec3(half_extents, "Box.half_extents"), to_double(yaw, "Box.yaw")};
  validate_shape(b);
  return b;
}
Sphere make_sphere(const py::handle& center, const py::handle& radius) {
  Sphere s{to_vec3(center, "Sphere.center"), to_double(radius, "Sphere.radius")};
  validate_shape(s);
  return s;
}
Cylinder make_cylinder(const py::handle& center, const py::handle& radius, const py::handle& height) {
  Cylinder c{to_vec3(center, "Cylinder.center"), to_double(radius, "Cylinder.radius"),
             to_double(height, "Cylinder.height")};
  validate_shape(c);
  return c;
}

std::string str(const Eigen::Vector3d& v) {
  return "(" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) + ")";
}
}  // namespace

namespace {

void expose_primitives(py::module_& m) {
  py::class_<Box>(m, "Box", "A box obstacle: centre [m], half extents along its own axes [m], yaw about z [rad].")
      .def(py::init(&make_box), py::kw_only(), py::arg("center"), py::arg("half_extents"), py::arg("yaw") = 0.0,
           "Raises ValueError naming the field if a half extent is <= 0 or a value is not finite.")
      .def_property_readonly(
          "center", [](const Box& b) { return b.center; }, "Centre [m], (3,).")
      .def_property_readonly(
          "half_extents", [](const Box& b) { return b.half_extents; }, "Half extents [m], (3,).")
      .def_property_readonly(
          "yaw", [](const Box& b) { return b.yaw; }, "Rotation about z [rad].")
      .def(py::pickle([](const Box& b) { return py::make_tuple(b.center, b.half_extents, b.yaw); },
                      [](const py::object& state) {
                        const py::tuple t = state_tuple(state, 3, "Box");
                        return make_box(t[0], t[1], t[2]);
                      }))
      .def("__repr__", [](const Box& b) {
        return "Box(center=" + str(b.center) + ", half_extents=" + str(b.half_extents) +
               ", yaw=" + std::to_string(b.yaw) + ")";
      });
  py::class_<Sphere>(m, "Sphere", "A sphere obstacle: centre [m], radius [m].")
      .def(py::init(&make_sphere), py::kw_only(), py::arg("center"), py::arg("radius"),
           "Raises ValueError naming the field if the radius is <= 0 or a value is not finite.")
      .def_property_readonly(
          "center", [](const Sphere& s) { return s.center; }, "Centre [m], (3,).")
      .def_property_readonly(
          "radius", [](const Sphere& s) { return s.radius; }, "Radius [m].")
      .def(py::pickle([](const Sphere& s) { return py::make_tuple(s.center, s.radius); },
                      [](const py::object& state) {
                        const py::tuple t = state_tuple(state, 2, "Sphere");
                        return make_sphere(t[0], t[1]);
                      }))
      .def("__repr__", [](const Sphere& s) {
        return "Sphere(center=" + str(s.center) + ", radius=" + std::to_string(s.radius) + ")";
      });
  py::class_<Cylinder>(m, "Cylinder",
                       "An upright cylinder obstacle (axis z): centre [m] (half way up), radius [m], height [m].")
      .def(py::init(&make_cylinder), py::kw_only(), py::arg("center"), py::arg("radius"), py::arg("height"),
           "Raises ValueError naming the field if the radius or height is <= 0 or a value is not finite.")
      .def_property_readonly(
          "center", [](const Cylinder& c) { return c.center; }, "Centre [m], (3,).")
      .def_property_readonly(
          "radius", [](const Cylinder& c) { return c.radius; }, "Radius [m].")
      .def_property_readonly(
          "height", [](const Cylinder& c) { return c.height; }, "Height [m].")
      .def(py::pickle([](const Cylinder& c) { return py::make_tuple(c.center, c.radius, c.height); },
                      [](const py::object& state) {
                        const py::tuple t = state_tuple(state, 3, "Cylinder");
                        return make_cylinder(t[0], t[1], t[2]);
                      }))
      .def("__repr__", [](const Cylinder& c) {
        return "Cylinder(center=" + str(c.center) + ", radius=" + std::to_string(c.radius) +
               ", height=" + std::to_string(c.height) + ")";
      });
}

void expose_mesh(py::module_& m) {
  py::class_<Mesh>(m, "Mesh",
                   "A triangle-mesh obstacle: a static surface (a shell, touched from either side; a closed mesh\n"
                   "has no solid inside). vertices [m], (n, 3); triangles, (m, 3) 0-based vertex indices, each of\n"
                   "non-zero area. Each triangle is a broadphase entry of the world: large meshes stay cheap.")
      .def(py::init(&mesh_from), py::kw_only(), py::arg("vertices"), py::arg("triangles"),
           "Raises ValueError naming the field: a wrong shape, a non-finite vertex, an index outside the\n"
           "vertices, a triangle of zero area, no triangle.")
      .def_property_readonly(
          "vertices", [](const Mesh& m) { return m.vertices; }, "Vertices [m], (n, 3) (a copy).")
      .def_property_readonly(
          "triangles", [](const Mesh& m) { return m.triangles; }, "Triangles, (m, 3) vertex indices (a copy).")
      .def(py::pickle([](const Mesh& m) { return py::make_tuple(m.vertices, m.triangles); },
                      [](const py::object& state) {
                        const py::tuple t = state_tuple(state, 2, "Mesh");
                        return mesh_from(t[0], t[1]);
                      }))
      .def("__repr__", [](const Mesh& m) {
        return "Mesh(" + std::to_string(m.vertices.rows()) + " vertices, " + std::to_string(m.triangles.rows()) +
               " triangles)";
      });
  auto shape_of = [](const py::object& shape_object) {
    Shape shape;
    if (py::isinstance<Box>(shape_object))
      shape = shape_object.cast<Box>();
    else if (py::isinstance<Sphere>(shape_object))
      shape = shape_object.cast<Sphere>();
    else if (py::isinstance<Cylinder>(shape_object))
      shape = shape_object.cast<Cylinder>();
    else if (py::isinstance<Mesh>(shape_object))
      shape = shape_object.cast<Mesh>();
    else
      throw py::type_error("shape must be a Box, Sphere, Cylinder or Mesh (got " + describe(shape_object) + ")");
    return shape;
  };
  m.def(
      "signed_distances",
      [shape_of](const py::object& shape_object, const py::object& points) {
        const Shape shape = shape_of(shape_object);
        const Vertices p = vertices_from(points, "points");
        for (Eigen::Index r = 0; r < p.rows(); ++r)
          for (int c = 0; c < 3; ++c)
            if (!std::isfinite(p(r, c))) {
              throw py::value_error(at("points", r, c) + " must be finite (got " + describe(py::float_(p(r, c))) + ")");
            }
        py::array_t<double> d(p.rows());
        py::array_t<double> normals({static_cast<py::ssize_t>(p.rows()), static_cast<py::ssize_t>(3)});
        auto dd = d.mutable_unchecked<1>();
        auto nn = normals.mutable_unchecked<2>();
        for (Eigen::Index r = 0; r < p.rows(); ++r) {
          Eigen::Vector3d n;
          dd(r) = signed_distance(shape, p.row(r).transpose(), n);
          for (int c = 0; c < 3; ++c) nn(r, c) = n[c];
        }
        return py::make_tuple(d, normals);
      },
      py::arg("shape"), py::arg("points"),
      "signed_distance of many points at once: points [m], an (n, 3) array of finite real numbers (else\n"
      "ValueError naming the entry); returns (distances [m], (n,), < 0 inside; outward unit normals, (n, 3)),\n"
      "each row the same numbers as signed_distance(shape, points[i]).");
  m.def(
      "signed_distance",
      [shape_of](const py::object& shape_object, const py::object& point) {
        const Shape shape = shape_of(shape_object);
        const Eigen::Vector3d p = to_vec3(point, "point");
        for (int i = 0; i < 3; ++i) {
          if (!std::isfinite(p[i])) {
            throw py::value_error("point[" + std::to_string(i) + "] must be finite (got " + describe(py::float_(p[i])) +
                                  ")");
          }
        }
        Eigen::Vector3d n;
        const double d = signed_distance(shape, p, n);
        return py::make_tuple(d, n);
      },
      py::arg("shape"), py::arg("point"),
      "Signed distance [m] from a point (finite, else ValueError) to the shape's surface (< 0 inside) and the outward "
      "unit normal.\n"
      "A Mesh is a surface: its distance is unsigned (>= 0), the normal points from its nearest point to the point.");
}

}  // namespace

void expose_shapes(py::module_& m) {
  expose_primitives(m);
  expose_mesh(m);
}

}  // namespace millipede::python
