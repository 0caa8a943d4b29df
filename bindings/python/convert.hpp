#pragma once
// Conversions of Python values to C++ for the bindings, each refusing a value it cannot
// take with an error that names the field and the value: TypeError for a value of the wrong
// kind ("Box.center[1] must be a real number (got str 'a')"), ValueError for one of the
// right kind out of range ("MillipedeParams.segment_length is out of the range of a float
// (got int 1000...000, 401 chars)"). Never pybind11's bare "Unable to cast" RuntimeError.
//
// What is taken, by C++ type:
//   double        int (not bool), float, a NumPy integer or floating scalar (or 0-d array),
//                 any numbers.Real (Fraction); not bool, complex, str, None.
//   integers      int (not bool), a NumPy integer scalar (or 0-d array), any
//                 numbers.Integral; in range of the C++ type; not float, bool.
//   bool          bool or numpy.bool_; not 0/1.
//   vec3          a sequence or 1-D array of 3 values taken as double; not str.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace millipede::python::convert {

namespace py = pybind11;

// "<type> <repr>", the repr cut to ~64 characters (a 400-digit int, a large array), cut
// between characters (never inside a UTF-8 sequence).
inline std::string describe(py::handle v) {
  std::string type = "?";
  std::string text = "?";
  try {
    type = py::str(py::type::handle_of(v).attr("__name__"));
    py::str r = py::repr(v);
    const auto n = py::len(r);
    if (n > 64) {
      r = py::str(r[py::slice(0, 40, 1)]) + py::str("...") + py::str(r[py::slice(n - 12, n, 1)]) +
          py::str(", " + std::to_string(n) + " chars");
    }
    // a lone surrogate in a str: shown escaped
    PyObject* utf8 = PyUnicode_AsEncodedString(r.ptr(), "utf-8", "backslashreplace");
    if (utf8) {
      text = py::reinterpret_steal<py::bytes>(utf8);
    } else {
      PyErr_Clear();
    }
  } catch (const py::error_already_set&) {}
  return type + " " + text;
}

// The dtype kind of a NumPy scalar or array ('b', 'i', 'u', 'f', 'c', 'O', 'U', ...), 0 if
// `v` is neither.
inline char numpy_kind(py::handle v) {
  if (py::isinstance<py::array>(v)) return py::reinterpret_borrow<py::array>(v).dtype().kind();
  static const py::handle generic = py::object(py::module_::import("numpy").attr("generic")).release();
  if (PyObject_IsInstance(v.ptr(), generic.ptr()) == 1) {
    return py::reinterpret_borrow<py::object>(v).attr("dtype").cast<py::dtype>().kind();
  }
  PyErr_Clear();
  return 0;
}

// A NumPy array of more than 0 dimensions (not a scalar).
inline bool is_nd_array(py::handle v) {
  return py::isinstance<py::array>(v) && py::reinterpret_borrow<py::array>(v).ndim() > 0;
}

inline bool is_instance_of(py::handle v, const char* module, const char* name) {
  const int r = PyObject_IsInstance(v.ptr(), py::module_::import(module).attr(name).ptr());
  if (r < 0) PyErr_Clear();
  return r == 1;
}

inline bool is_bool(py::handle v) { return PyBool_Check(v.ptr()) || (numpy_kind(v) == 'b' && !is_nd_array(v)); }

[[noreturn]] inline void type_error(const std::string& field, const std::string& rule, py::handle v) {
  throw py::type_error(field + " " + rule + " (got " + describe(v) + ")");
}
[[noreturn]] inline void value_error(const std::string& field, const std::string& rule, py::handle v) {
  throw py::value_error(field + " " + rule + " (got " + describe(v) + ")");
}

inline double to_double(py::handle v, const std::string& field) {
  if (is_bool(v)) type_error(field, "must be a real number, not a bool", v);
  if (PyFloat_Check(v.ptr())) return PyFloat_AsDouble(v.ptr());
  if (PyLong_Check(v.ptr())) {
    const double d = PyLong_AsDouble(v.ptr());
    if (d == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      value_error(field, "is out of the range of a float", v);
    }
    return d;
  }
  const char kind = numpy_kind(v);
  const bool numpy_real = (kind == 'i' || kind == 'u' || kind == 'f') && !is_nd_array(v);
  if (numpy_real || (kind == 0 && is_instance_of(v, "numbers", "Real"))) {
    PyObject* f = PyNumber_Float(v.ptr());
    if (!f) {
      PyErr_Clear();
      value_error(field, "does not convert to a float", v);
    }
    const double d = PyFloat_AsDouble(f);
    Py_DECREF(f);
    return d;
  }
  if (is_nd_array(v)) type_error(field, "must be a real number, not an array", v);
  type_error(field, "must be a real number", v);
}

template <class T>
T to_integer(py::handle v, const std::string& field) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
  if (is_bool(v)) type_error(field, "must be an int, not a bool", v);
  const char kind = numpy_kind(v);
  const bool numpy_int = (kind == 'i' || kind == 'u') && !is_nd_array(v);
  if (!PyLong_Check(v.ptr()) && !numpy_int && !(kind == 0 && is_instance_of(v, "numbers", "Integral"))) {
    type_error(field, "must be an int", v);
  }
  PyObject* i = PyNumber_Index(v.ptr());
  if (!i) {
    PyErr_Clear();
    type_error(field, "must be an int", v);
  }
  const py::int_ big = py::reinterpret_steal<py::int_>(i);
  const py::int_ lo(std::numeric_limits<T>::min()), hi(std::numeric_limits<T>::max());
  if (PyObject_RichCompareBool(big.ptr(), lo.ptr(), Py_LT) == 1 ||
      PyObject_RichCompareBool(big.ptr(), hi.ptr(), Py_GT) == 1) {
    value_error(field,
                "must be in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
                    std::to_string(std::numeric_limits<T>::max()) + "]",
                v);
  }
  return big.cast<T>();
}

inline bool to_bool(py::handle v, const std::string& field) {
  if (!is_bool(v)) type_error(field, "must be a bool", v);
  return PyObject_IsTrue(v.ptr()) == 1;
}

inline std::string to_str(py::handle v, const std::string& field) {
  if (!PyUnicode_Check(v.ptr())) type_error(field, "must be a str", v);
  Py_ssize_t size = 0;
  const char* data = PyUnicode_AsUTF8AndSize(v.ptr(), &size);
  if (!data) {  // a lone surrogate
    PyErr_Clear();
    value_error(field, "must be valid text", v);
  }
  return std::string(data, static_cast<std::size_t>(size));
}

// A point or vector: a sequence (list, tuple, 1-D array) of exactly 3 real numbers.
inline Eigen::Vector3d to_vec3(py::handle v, const std::string& field) {
  if (PyUnicode_Check(v.ptr()) || PyBytes_Check(v.ptr()) || PyByteArray_Check(v.ptr())) {
    type_error(field, "must be a sequence of 3 real numbers, not text", v);
  }
  if (py::isinstance<py::array>(v) && py::reinterpret_borrow<py::array>(v).ndim() != 1) {
    value_error(field, "must be a sequence of 3 real numbers (a 1-D array)", v);
  }
  if (!PySequence_Check(v.ptr())) type_error(field, "must be a sequence of 3 real numbers", v);
  const Py_ssize_t n = PySequence_Size(v.ptr());
  if (n < 0) {
    PyErr_Clear();
    type_error(field, "must be a sequence of 3 real numbers", v);
  }
  if (n != 3) value_error(field, "must have 3 values, not " + std::to_string(n), v);
  Eigen::Vector3d out;
  for (Py_ssize_t i = 0; i < 3; ++i) {
    PyObject* item = PySequence_GetItem(v.ptr(), i);
    if (!item) throw py::error_already_set();
    const py::object held = py::reinterpret_steal<py::object>(item);
    out[i] = to_double(held, field + "[" + std::to_string(i) + "]");
  }
  return out;
}

// An integer in [lo, hi] (a step count, an index): refused naming the field and the range.
inline std::int64_t to_int64(py::handle v, const std::string& field, std::int64_t lo, std::int64_t hi) {
  const auto k = to_integer<std::int64_t>(v, field);
  if (k < lo || k > hi) {
    value_error(field, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v);
  }
  return k;
}
inline int to_int(py::handle v, const std::string& field, int lo = std::numeric_limits<int>::min(),
                  int hi = std::numeric_limits<int>::max()) {
  return static_cast<int>(to_int64(v, field, lo, hi));
}

// A sequence (list, tuple, 1-D array) of real numbers whose length is one of `sizes`;
// `shape` says what is expected ("(x, y) [m]").
inline std::vector<double> to_reals(py::handle v, const std::string& field, std::vector<std::size_t> sizes,
                                    const char* shape) {
  if (PyUnicode_Check(v.ptr()) || PyBytes_Check(v.ptr()) || PyByteArray_Check(v.ptr())) {
    type_error(field, std::string("must be ") + shape + ", not text", v);
  }
  if (py::isinstance<py::array>(v) && py::reinterpret_borrow<py::array>(v).ndim() != 1) {
    value_error(field, std::string("must be ") + shape + " (a 1-D array)", v);
  }
  if (!PySequence_Check(v.ptr())) type_error(field, std::string("must be ") + shape, v);
  const Py_ssize_t n = PySequence_Size(v.ptr());
  if (n < 0) {
    PyErr_Clear();
    type_error(field, std::string("must be ") + shape, v);
  }
  bool ok = false;
  for (std::size_t s : sizes) ok = ok || static_cast<std::size_t>(n) == s;
  if (!ok) value_error(field, std::string("must be ") + shape + ", not " + std::to_string(n) + " values", v);
  std::vector<double> out(static_cast<std::size_t>(n));
  for (Py_ssize_t i = 0; i < n; ++i) {
    PyObject* item = PySequence_GetItem(v.ptr(), i);
    if (!item) throw py::error_already_set();
    const py::object held = py::reinterpret_steal<py::object>(item);
    out[static_cast<std::size_t>(i)] = to_double(held, field + "[" + std::to_string(i) + "]");
  }
  return out;
}

// A C-contiguous float64 array of real numbers: ints and floats of any width convert;
// bool, complex, text and object arrays that are not all real numbers are refused.
inline py::array_t<double, py::array::c_style | py::array::forcecast> to_float_array(py::handle v,
                                                                                     const std::string& field) {
  py::module_ np = py::module_::import("numpy");
  py::object a;
  try {
    a = np.attr("asarray")(v);
  } catch (const py::error_already_set&) {
    value_error(field, "must be an array of real numbers", v);
  }
  const char kind = numpy_kind(a);
  if (kind == 'O') {
    for (py::handle x : a.attr("ravel")()) {
      if (is_bool(x) || !is_instance_of(x, "numbers", "Real")) type_error(field, "must hold real numbers only", v);
    }
    a = a.attr("astype")("float64");
  } else if (kind != 'f' && kind != 'i' && kind != 'u') {
    type_error(field, "must be an array of real numbers, not of dtype " + py::str(a.attr("dtype")).cast<std::string>(),
               v);
  }
  auto out = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!out) type_error(field, "must be an array of real numbers", v);
  return out;
}

}  // namespace millipede::python::convert
