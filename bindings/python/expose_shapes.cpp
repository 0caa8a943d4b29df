// Box, Sphere, Cylinder, Mesh: keyword-constructible, validated on construction.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <millipede/millipede.hpp>

#include "bindings.hpp"

namespace py = pybind11;

namespace millipede::python {

namespace {
Eigen::Vector3d vec3(const py::sequence& s, const char* field) {
  if (s.size() != 3) {
    throw std::invalid_argument(std::string(field) + " must have 3 values (got " + std::to_string(s.size()) + ")");
  }
  return {s[0].cast<double>(), s[1].cast<double>(), s[2].cast<double>()};
}
// An (n, 3) array of `field`, as a NumPy array of T (floats: any real values; integers:
// integer values only, not floats silently truncated).
template <class T>
py::array_t<T, py::array::c_style> rows3(const py::object& o, const char* field) {
  py::array a = py::array::ensure(o);
  if (!a) throw std::invalid_argument(std::string(field) + " must be an array of shape (n, 3)");
  std::string got;
  for (py::ssize_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
  if (a.ndim() != 2 || a.shape(1) != 3) {
    throw std::invalid_argument(std::string(field) + " must have shape (n, 3) (got (" + got + "))");
  }
  const char kind = a.dtype().kind();
  if constexpr (std::is_integral_v<T>) {
    if (kind != 'i' && kind != 'u') {
      throw std::invalid_argument(std::string(field) + " must hold integers (got dtype " +
                                  py::str(a.dtype()).cast<std::string>() + ")");
    }
  } else if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw std::invalid_argument(std::string(field) + " must hold real numbers (got dtype " +
                                py::str(a.dtype()).cast<std::string>() + ")");
  }
  return py::array_t<T, py::array::c_style>::ensure(a);
}

std::string str(const Eigen::Vector3d& v) {
  return "(" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) + ")";
}
}  // namespace

void expose_shapes(py::module_& m) {
  py::class_<Box>(m, "Box", "A box obstacle: centre [m], half extents along its own axes [m], yaw about z [rad].")
      .def(py::init([](const py::sequence& center, const py::sequence& half_extents, double yaw) {
             Box b{vec3(center, "Box.center"), vec3(half_extents, "Box.half_extents"), yaw};
             validate_shape(b);
             return b;
           }),
           py::kw_only(), py::arg("center"), py::arg("half_extents"), py::arg("yaw") = 0.0,
           "Raises ValueError naming the field if a half extent is <= 0 or a value is not finite.")
      .def_property_readonly("center", [](const Box& b) { return b.center; }, "Centre [m], (3,).")
      .def_property_readonly("half_extents", [](const Box& b) { return b.half_extents; }, "Half extents [m], (3,).")
      .def_property_readonly("yaw", [](const Box& b) { return b.yaw; }, "Rotation about z [rad].")
      .def(py::pickle([](const Box& b) { return py::make_tuple(b.center, b.half_extents, b.yaw); },
                      [](const py::tuple& t) {
                        Box b{t[0].cast<Eigen::Vector3d>(), t[1].cast<Eigen::Vector3d>(), t[2].cast<double>()};
                        validate_shape(b);
                        return b;
                      }))
      .def("__repr__", [](const Box& b) {
        return "Box(center=" + str(b.center) + ", half_extents=" + str(b.half_extents) + ", yaw=" + std::to_string(b.yaw) + ")";
      });
  py::class_<Sphere>(m, "Sphere", "A sphere obstacle: centre [m], radius [m].")
      .def(py::init([](const py::sequence& center, double radius) {
             Sphere s{vec3(center, "Sphere.center"), radius};
             validate_shape(s);
             return s;
           }),
           py::kw_only(), py::arg("center"), py::arg("radius"),
           "Raises ValueError naming the field if the radius is <= 0 or a value is not finite.")
      .def_property_readonly("center", [](const Sphere& s) { return s.center; }, "Centre [m], (3,).")
      .def_property_readonly("radius", [](const Sphere& s) { return s.radius; }, "Radius [m].")
      .def(py::pickle([](const Sphere& s) { return py::make_tuple(s.center, s.radius); },
                      [](const py::tuple& t) {
                        Sphere s{t[0].cast<Eigen::Vector3d>(), t[1].cast<double>()};
                        validate_shape(s);
                        return s;
                      }))
      .def("__repr__", [](const Sphere& s) { return "Sphere(center=" + str(s.center) + ", radius=" + std::to_string(s.radius) + ")"; });
  py::class_<Cylinder>(m, "Cylinder", "An upright cylinder obstacle (axis z): centre [m] (half way up), radius [m], height [m].")
      .def(py::init([](const py::sequence& center, double radius, double height) {
             Cylinder c{vec3(center, "Cylinder.center"), radius, height};
             validate_shape(c);
             return c;
           }),
           py::kw_only(), py::arg("center"), py::arg("radius"), py::arg("height"),
           "Raises ValueError naming the field if the radius or height is <= 0 or a value is not finite.")
      .def_property_readonly("center", [](const Cylinder& c) { return c.center; }, "Centre [m], (3,).")
      .def_property_readonly("radius", [](const Cylinder& c) { return c.radius; }, "Radius [m].")
      .def_property_readonly("height", [](const Cylinder& c) { return c.height; }, "Height [m].")
      .def(py::pickle([](const Cylinder& c) { return py::make_tuple(c.center, c.radius, c.height); },
                      [](const py::tuple& t) {
                        Cylinder c{t[0].cast<Eigen::Vector3d>(), t[1].cast<double>(), t[2].cast<double>()};
                        validate_shape(c);
                        return c;
                      }))
      .def("__repr__", [](const Cylinder& c) {
        return "Cylinder(center=" + str(c.center) + ", radius=" + std::to_string(c.radius) + ", height=" + std::to_string(c.height) + ")";
      });
  py::class_<Mesh>(m, "Mesh",
                   "A triangle-mesh obstacle: a static surface (a shell, touched from either side; a closed mesh\n"
                   "has no solid inside). vertices [m], (n, 3); triangles, (m, 3) 0-based vertex indices, each of\n"
                   "non-zero area. Each triangle is a broadphase entry of the world: large meshes stay cheap.")
      .def(py::init([](const py::object& vertices, const py::object& triangles) {
             const auto v = rows3<double>(vertices, "Mesh.vertices");
             const auto t = rows3<std::int64_t>(triangles, "Mesh.triangles");
             Mesh mesh;
             mesh.vertices.resize(v.shape(0), 3);
             mesh.triangles.resize(t.shape(0), 3);
             const auto vv = v.unchecked<2>();
             const auto tt = t.unchecked<2>();
             for (py::ssize_t r = 0; r < v.shape(0); ++r)
               for (py::ssize_t d = 0; d < 3; ++d) mesh.vertices(r, d) = vv(r, d);
             for (py::ssize_t r = 0; r < t.shape(0); ++r)
               for (py::ssize_t d = 0; d < 3; ++d) {
                 const std::int64_t i = tt(r, d);
                 if (i < 0 || i >= v.shape(0)) {  // before narrowing to int: the message shows i itself
                   throw std::invalid_argument("Mesh.triangles[" + std::to_string(r) + "][" + std::to_string(d) +
                                               "] must be a vertex index in [0, " + std::to_string(v.shape(0) - 1) +
                                               "] (got " + std::to_string(i) + ")");
                 }
                 mesh.triangles(r, d) = static_cast<int>(i);
               }
             validate_shape(mesh);
             return mesh;
           }),
           py::kw_only(), py::arg("vertices"), py::arg("triangles"),
           "Raises ValueError naming the field: a wrong shape, a non-finite vertex, an index outside the\n"
           "vertices, a triangle of zero area, no triangle.")
      .def_property_readonly("vertices", [](const Mesh& m) { return m.vertices; }, "Vertices [m], (n, 3) (a copy).")
      .def_property_readonly("triangles", [](const Mesh& m) { return m.triangles; },
                             "Triangles, (m, 3) vertex indices (a copy).")
      .def(py::pickle([](const Mesh& m) { return py::make_tuple(m.vertices, m.triangles); },
                      [](const py::tuple& t) {
                        Mesh m;
                        m.vertices = t[0].cast<decltype(m.vertices)>();
                        m.triangles = t[1].cast<decltype(m.triangles)>();
                        validate_shape(m);
                        return m;
                      }))
      .def("__repr__", [](const Mesh& m) {
        return "Mesh(" + std::to_string(m.vertices.rows()) + " vertices, " + std::to_string(m.triangles.rows()) +
               " triangles)";
      });
  m.def(
      "signed_distance",
      [](const Shape& shape, const Eigen::Vector3d& p) {
        Eigen::Vector3d n;
        const double d = signed_distance(shape, p, n);
        return py::make_tuple(d, n);
      },
      py::arg("shape"), py::arg("point"),
      "Signed distance [m] from a point to the shape's surface (< 0 inside) and the outward unit normal.\n"
      "A Mesh is a surface: its distance is unsigned (>= 0), the normal points from its nearest point to the point.");
}

}  // namespace millipede::python
