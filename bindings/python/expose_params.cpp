// MillipedeParams and WorldParams: keyword-constructible value types whose properties,
// docstrings, repr, equality and pickling are all generated from the C++ fields() lists.
#include <pybind11/stl.h>

#include <millipede/millipede.hpp>

#include <limits>
#include <sstream>
#include <type_traits>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

namespace millipede::python {

namespace {

// Python value of a field (enums as their names).
template <class T>
py::object to_python(const T& value) {
  if constexpr (std::is_enum_v<T>) {
    return py::str(to_string(value));
  } else {
    return py::cast(value);
  }
}

// C++ value of a field from a Python value, refused with an error naming the field and the
// value (convert.hpp says what each type takes: numpy scalars too, never a bool for a number).
template <class T>
T from_python(const char* struct_name, const char* field, const py::handle& value) {
  const std::string full = std::string(struct_name) + "." + field;
  if constexpr (std::is_same_v<T, Integrator>) {
    return parse_integrator(convert::to_str(value, full), full.c_str());
  } else if constexpr (std::is_same_v<T, Backend>) {
    return parse_backend(convert::to_str(value, full), full.c_str());
  } else if constexpr (std::is_same_v<T, Wave>) {
    return parse_wave(convert::to_str(value, full), full.c_str());
  } else if constexpr (std::is_same_v<T, Pairing>) {
    return parse_pairing(convert::to_str(value, full), full.c_str());
  } else if constexpr (std::is_same_v<T, FootSlip>) {
    return parse_foot_slip(convert::to_str(value, full), full.c_str());
  } else if constexpr (std::is_same_v<T, RuleTiming>) {
    return parse_rule_timing(convert::to_str(value, full), full.c_str());
  } else if constexpr (std::is_same_v<T, bool>) {
    return convert::to_bool(value, full);
  } else if constexpr (std::is_integral_v<T>) {
    return convert::to_integer<T>(value, full);
  } else {
    return convert::to_double(value, full);
  }
}

// The constructor and replace() take keyword arguments only.
void refuse_positional(const char* struct_name, const char* what, const py::args& args) {
  if (args.size() != 0) {
    throw py::type_error(std::string(struct_name) + what + " takes keyword arguments only (field=value), got " +
                         std::to_string(args.size()) + " positional: " + convert::describe(args));
  }
}

template <class P>
void set_from_kwargs(P& p, const char* struct_name, const py::kwargs& kwargs) {
  for (const auto& item : kwargs) {
    if (!PyUnicode_Check(item.first.ptr())) {
      throw py::type_error(std::string(struct_name) + " field names must be str (got " + convert::describe(item.first) +
                           ")");
    }
    const std::string key = convert::to_str(item.first, std::string(struct_name) + " field name");
    bool found = false;
    P::fields([&](const char* name, auto member, const char*) {
      if (key != name) return;
      using T = std::decay_t<decltype(p.*member)>;
      p.*member = from_python<T>(struct_name, name, item.second);
      found = true;
    });
    if (!found) {
      throw py::type_error(std::string(struct_name) + "() got an unexpected keyword argument " +
                           std::string(py::str(py::repr(item.first))));
    }
  }
}

template <class P>
py::dict to_dict(const P& p) {
  py::dict d;
  P::fields([&](const char* name, auto member, const char*) { d[name] = to_python(p.*member); });
  return d;
}

template <class P>
std::string repr(const P& p, const char* struct_name) {
  std::ostringstream s;
  s << struct_name << "(";
  bool first = true;
  P::fields([&](const char* name, auto member, const char*) {
    s << (first ? "" : ", ") << name << "=" << std::string(py::repr(to_python(p.*member)));
    first = false;
  });
  s << ")";
  return s.str();
}

template <class P>
void expose_struct(py::module_& m, const char* struct_name, const char* doc) {
  std::ostringstream full_doc;
  full_doc << doc << "\n\nFields (keyword arguments of the constructor):\n";
  P::fields(
      [&](const char* name, auto, const char* field_doc) { full_doc << "  " << name << ": " << field_doc << "\n"; });

  py::class_<P> cls(m, struct_name, full_doc.str().c_str());
  cls.def(py::init([struct_name](const py::args& args, const py::kwargs& kwargs) {
            refuse_positional(struct_name, "()", args);
            P p;
            set_from_kwargs(p, struct_name, kwargs);
            p.validate();
            return p;
          }),
          "Makes parameters from keyword arguments; the others keep their defaults. Raises "
          "ValueError naming the field and the value if the result is invalid.");
  P::fields([&](const char* name, auto member, const char* field_doc) {
    using T = std::decay_t<decltype(std::declval<P&>().*member)>;
    cls.def_property(
        name, [member](const P& p) { return to_python(p.*member); },
        [member, struct_name, name](P& p, const py::object& value) {
          // validated on assignment: a bad value is refused and the old one kept
          const T old = p.*member;
          p.*member = from_python<T>(struct_name, name, value);
          try {
            p.validate();
          } catch (...) {
            p.*member = old;
            throw;
          }
        },
        field_doc);
  });
  cls.def("validate", &P::validate, "Raises ValueError naming the first invalid field and its value.");
  cls.def("to_dict", &to_dict<P>, "The fields as a dict {name: value}.");
  cls.def(
      "replace",
      [struct_name](const P& p, const py::args& args, const py::kwargs& kwargs) {
        refuse_positional(struct_name, ".replace()", args);
        P q = p;
        set_from_kwargs(q, struct_name, kwargs);
        q.validate();
        return q;
      },
      "A copy with the given fields changed (keyword arguments), validated.");
  cls.def_static(
      "fields",
      [] {
        py::list out;
        P::fields([&](const char* name, auto, const char* field_doc) { out.append(py::make_tuple(name, field_doc)); });
        return out;
      },
      "The fields in declaration order: a list of (name, docstring).");
  cls.def("__repr__", [struct_name](const P& p) { return repr(p, struct_name); });
  cls.def("__eq__", [](const P& a, const py::object& other) -> py::object {
    if (!py::isinstance<P>(other)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
    return py::bool_(to_dict(a).equal(to_dict(other.cast<const P&>())));
  });
  cls.attr("__hash__") = py::none();
  cls.def("__copy__", [](const P& p) { return P(p); });
  cls.def("__deepcopy__", [](const P& p, const py::dict&) { return P(p); });
  // unpickled parameters are validated like constructed ones: a blob edited or from
  // another version cannot bring in a value the constructor refuses
  cls.def(py::pickle([](const P& p) { return to_dict(p); },
                     [struct_name](const py::object& state) {
                       if (!PyDict_Check(state.ptr())) {
                         throw py::type_error(std::string(struct_name) + ".__setstate__ takes a dict of fields (got " +
                                              convert::describe(state) + ")");
                       }
                       P p;
                       py::kwargs kw(py::reinterpret_borrow<py::dict>(state));
                       set_from_kwargs(p, struct_name, kw);
                       p.validate();
                       return p;
                     }));
}

}  // namespace

void expose_params(py::module_& m) {
  expose_struct<MillipedeParams>(m, "MillipedeParams",
                                 "Parameters of one millipede's body. Units SI; index 0 is the head.");
  expose_struct<WorldParams>(m, "WorldParams",
                             "Parameters of a world: time step, integrator, gravity and ground. Units SI, z up.");
}

}  // namespace millipede::python
