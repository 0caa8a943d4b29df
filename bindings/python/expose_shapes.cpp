// Box, Sphere, Cylinder: keyword-constructible, validated on construction.
#include <pybind11/eigen.h>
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
      .def("__repr__", [](const Cylinder& c) {
        return "Cylinder(center=" + str(c.center) + ", radius=" + std::to_string(c.radius) + ", height=" + std::to_string(c.height) + ")";
      });
  m.def(
      "signed_distance",
      [](const Shape& shape, const Eigen::Vector3d& p) {
        Eigen::Vector3d n;
        const double d = signed_distance(shape, p, n);
        return py::make_tuple(d, n);
      },
      py::arg("shape"), py::arg("point"),
      "Signed distance [m] from a point to the shape's surface (< 0 inside) and the outward unit normal.");
}

}  // namespace millipede::python
