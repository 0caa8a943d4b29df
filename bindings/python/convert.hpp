#pragma once
// Conversions of Python values that name the field when they refuse one.
//
// pybind11's own casters refuse a bad argument with "incompatible function arguments" or
// "Unable to cast Python instance"; these say which field, what was expected and what came
// ("position[0] must be a real number (got str 'a')"). Real numbers are what numbers.Real
// admits (Python and numpy ints and floats), never bool, complex or str; integers are what
// has __index__, never bool or float.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace millipede::python {

namespace py = pybind11;

// A short picture of a value for a message: "str 'abc'", "complex (1+2j)".
inline std::string describe(py::handle v) {
  std::string r;
  try {
    r = py::repr(v).cast<std::string>();
  } catch (const py::error_already_set&) {
    r = "?";
  }
  if (r.size() > 48) r = r.substr(0, 45) + "...";
  return py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>() + " " + r;
}

inline bool is_real(py::handle v) {
  static PyObject* real = py::object(py::module_::import("numbers").attr("Real")).release().ptr();  // kept for the process
  if (PyBool_Check(v.ptr())) return false;
  const int r = PyObject_IsInstance(v.ptr(), real);
  if (r < 0) throw py::error_already_set();
  return r == 1;
}

// A real number (it may be inf or NaN: the library's validation names those).
inline double to_double(const std::string& field, py::handle v) {
  if (!is_real(v)) throw py::type_error(field + " must be a real number (got " + describe(v) + ")");
  const double d = PyFloat_AsDouble(v.ptr());
  if (d == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    throw py::value_error(field + " must be a finite real number (got " + describe(v) + ")");
  }
  return d;
}

// An integer in [lo, hi].
inline std::int64_t to_int64(const std::string& field, py::handle v,
                             std::int64_t lo = std::numeric_limits<std::int64_t>::min(),
                             std::int64_t hi = std::numeric_limits<std::int64_t>::max()) {
  const bool is_bool = PyBool_Check(v.ptr()) || py::isinstance(v, py::module_::import("numpy").attr("bool_"));
  if (is_bool || PyFloat_Check(v.ptr()) || !PyIndex_Check(v.ptr())) {
    throw py::type_error(field + " must be an integer (got " + describe(v) + ")");
  }
  py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
  if (!index) throw py::error_already_set();
  int overflow = 0;
  const long long k = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (k == -1 && PyErr_Occurred()) throw py::error_already_set();
  if (overflow != 0 || k < lo || k > hi) {
    throw py::value_error(field + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                          "] (got " + describe(v) + ")");
  }
  return static_cast<std::int64_t>(k);
}

inline int to_int(const std::string& field, py::handle v, int lo = std::numeric_limits<int>::min(),
                  int hi = std::numeric_limits<int>::max()) {
  return static_cast<int>(to_int64(field, v, lo, hi));
}

// A sequence of reals whose length is one of `sizes` (a str is not a sequence of numbers).
inline std::vector<double> to_reals(const std::string& field, py::handle v, std::vector<std::size_t> sizes,
                                    const char* shape) {
  if (PyUnicode_Check(v.ptr()) || PyBytes_Check(v.ptr()) || !PySequence_Check(v.ptr())) {
    throw py::type_error(field + " must be " + shape + " (got " + describe(v) + ")");
  }
  const auto seq = py::reinterpret_borrow<py::sequence>(v);
  const std::size_t n = seq.size();
  bool ok = false;
  for (std::size_t s : sizes) ok = ok || n == s;
  if (!ok) throw py::value_error(field + " must be " + shape + " (got " + std::to_string(n) + " values)");
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = to_double(field + "[" + std::to_string(i) + "]", seq[i]);
  return out;
}

// A C-contiguous float64 array of real numbers: ints and floats of any width convert;
// bool, complex, str and objects that are not all real numbers are refused naming `field`.
inline py::array_t<double, py::array::c_style | py::array::forcecast> to_float_array(const std::string& field,
                                                                                      py::handle v) {
  py::module_ np = py::module_::import("numpy");
  py::object a;
  try {
    a = np.attr("asarray")(v);
  } catch (const py::error_already_set& e) {
    throw py::value_error(field + " must be an array of real numbers (got " + describe(v) + ")");
  }
  const char kind = py::str(a.attr("dtype").attr("kind")).cast<std::string>()[0];
  if (kind == 'O') {
    bool real = true;
    for (py::handle x : a.attr("ravel")()) real = real && is_real(x);
    if (!real) throw py::type_error(field + " must hold real numbers only (got an object array " + describe(v) + ")");
    a = a.attr("astype")("float64");
  } else if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::type_error(field + " must be an array of real numbers (got dtype " +
                         py::str(a.attr("dtype")).cast<std::string>() + ")");
  }
  auto out = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!out) throw py::type_error(field + " must be an array of real numbers (got " + describe(v) + ")");
  return out;
}

}  // namespace millipede::python
