// leg_geometry and headings_from_positions (millipede/geometry.hpp): a pose's geometry from
// its arrays, one frame (N, ...) or a batch of T frames (T, N, ...), computed by the
// library's leg and heading model. The results are new arrays.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <millipede/geometry.hpp>
#include <millipede/millipede.hpp>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

namespace millipede::python {

namespace {

using Floats = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Flags = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

std::string shape_text(const std::vector<py::ssize_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

std::vector<py::ssize_t> shape_of(const py::array& a) { return {a.shape(), a.shape() + a.ndim()}; }

// The frames of a pose: positions (N, 3) (one frame: batch = false) or (T, N, 3).
struct Frames {
  bool batch = false;
  py::ssize_t frames = 1, n = 0;
  // the shape of an array of the frames' nodes, `tail` values each: (N, *tail) or (T, N, *tail)
  std::vector<py::ssize_t> shape(std::vector<py::ssize_t> tail) const {
    std::vector<py::ssize_t> s;
    if (batch) s.push_back(frames);
    s.push_back(n);
    s.insert(s.end(), tail.begin(), tail.end());
    return s;
  }
};

Frames frames_of(const Floats& positions) {
  const auto shape = shape_of(positions);
  if ((shape.size() != 2 && shape.size() != 3) || shape.back() != 3) {
    throw py::value_error("positions must have shape (N, 3) or (T, N, 3) [m] (got shape " + shape_text(shape) + ")");
  }
  Frames f;
  f.batch = shape.size() == 3;
  f.frames = f.batch ? shape[0] : 1;
  f.n = shape[shape.size() - 2];
  if (f.n < 1) throw py::value_error("positions must hold at least one node (got shape " + shape_text(shape) + ")");
  if (f.frames > std::numeric_limits<int>::max() || f.n > std::numeric_limits<int>::max()) {
    throw py::value_error("positions is too large (got shape " + shape_text(shape) + ")");
  }
  return f;
}

// `a` shaped as the frames need: the frames' leading dimensions, then `tail`.
template <class Array>
void check_shape(const Array& a, const char* field, const Frames& f, std::vector<py::ssize_t> tail) {
  const auto want = f.shape(std::move(tail));
  if (shape_of(a) != want) {
    throw py::value_error(std::string(field) + " must have shape " + shape_text(want) + " to match positions " +
                          shape_text(f.shape({3})) + " (got shape " + shape_text(shape_of(a)) + ")");
  }
}

// Leg states: an array of bools (True = stance), or of the integers 0 and 1.
Flags to_flags(py::handle v, const char* field) {
  py::object a;
  try {
    a = py::module_::import("numpy").attr("asarray")(v);
  } catch (const py::error_already_set&) {
    convert::type_error(field, "must be an array of bools", v);
  }
  const char kind = convert::numpy_kind(a);
  if (kind == 'i' || kind == 'u') {
    const py::object ok = ((a.attr("__eq__")(0)).attr("__or__")(a.attr("__eq__")(1))).attr("all")();
    if (!ok.cast<bool>()) convert::value_error(field, "must hold bools (or only the integers 0 and 1)", v);
  } else if (kind != 'b') {
    convert::type_error(field,
                        "must be an array of bools, not of dtype " + py::str(a.attr("dtype")).cast<std::string>(), v);
  }
  return Flags::ensure(a.attr("astype")("uint8"));
}

template <class P>
const P& instance_of(const py::object& v, const char* field, const char* type) {
  if (!py::isinstance<P>(v))
    throw py::type_error(std::string(field) + " must be a " + type + " (got " + convert::describe(v) + ")");
  return v.cast<const P&>();
}

py::tuple legs_of_pose(const py::object& params, const py::object& positions, const py::object& headings,
                       const py::object& angles, const py::object& stance, const py::object& world) {
  const MillipedeParams& p = instance_of<MillipedeParams>(params, "params", "MillipedeParams");
  const World* ground = world.is_none() ? nullptr : &instance_of<World>(world, "world", "World or None");
  const Floats x = convert::to_float_array(positions, "positions");
  const Frames f = frames_of(x);
  if (f.n != p.segments) {
    throw py::value_error("positions must hold params.segments = " + std::to_string(p.segments) + " nodes (got shape " +
                          shape_text(shape_of(x)) + ")");
  }
  const Floats psi = convert::to_float_array(headings, "headings");
  check_shape(psi, "headings", f, {});
  const Floats theta = convert::to_float_array(angles, "angles");
  check_shape(theta, "angles", f, {2});
  const Flags planted = to_flags(stance, "stance");
  check_shape(planted, "stance", f, {2});
  py::array_t<double> hips(f.shape({2, 3})), feet(f.shape({2, 3}));
  leg_geometry(p, static_cast<int>(f.n), x.data(), psi.data(), theta.data(), planted.data(), ground,
               hips.mutable_data(), feet.mutable_data(), static_cast<int>(f.frames));
  return py::make_tuple(hips, feet);
}

py::array headings_of_pose(const py::object& positions, const py::object& previous) {
  const Floats x = convert::to_float_array(positions, "positions");
  const Frames f = frames_of(x);
  Floats before;
  if (!previous.is_none()) {
    before = convert::to_float_array(previous, "previous");
    check_shape(before, "previous", f, {});
  }
  py::array_t<double> out(f.shape({}));
  headings_from_positions(static_cast<int>(f.n), x.data(), previous.is_none() ? nullptr : before.data(),
                          out.mutable_data(), static_cast<int>(f.frames));
  return std::move(out);
}

}  // namespace

void expose_geometry(py::module_& m) {
  m.def("leg_geometry", &legs_of_pose, py::arg("params"), py::arg("positions"), py::arg("headings"), py::arg("angles"),
        py::arg("stance"), py::arg("world") = py::none(),
        "The hips and feet of the legs [m] in a pose given by its arrays (a recorded frame), as\n"
        "Millipede.leg_geometry() places them, by the library's own leg model.\n\n"
        "params: the MillipedeParams the millipede was made with (legs=True).\n"
        "positions: node positions [m], (N, 3) with N = params.segments, or (T, N, 3) for T frames.\n"
        "headings: section headings [rad], (N,) or (T, N) (Recorder.headings).\n"
        "angles: leg angles [rad], (N, 2) or (T, N, 2): column 0 = left, 1 = right, + = forward.\n"
        "stance: leg states, (N, 2) or (T, N, 2) bool (or 0/1 integers): True = planted.\n"
        "world: the World whose ground the feet stand on (ground_height and height field);\n"
        "    None (default): the plane z = 0.\n"
        "Returns (hips, feet), two new arrays (N, 2, 3) or (T, N, 2, 3) [m].\n\n"
        "A swinging foot is where the live one is, bit for bit (at the full swing_lift: under an\n"
        "overhanging obstacle a live foot may be lifted less). A planted foot stands at its anchor,\n"
        "which the arrays do not hold: it is put where the leg would plant it now (at its reach along\n"
        "its angle, on the ground), on the same ray from the hip as the live anchor, within the leg's\n"
        "rigidity compliance of it (a leg held at its joint limit: on the limit's ray, its anchor\n"
        "off it by as far as the body walked past). ValueError naming the argument on a bad shape, a mismatched N or\n"
        "a NaN; TypeError on a wrong type.");
  m.def("headings_from_positions", &headings_of_pose, py::arg("positions"), py::arg("previous") = py::none(),
        "The section headings [rad] that node positions alone give, as the library turns a legless\n"
        "body's sections (and Millipede.set_positions sets them): section k >= 1 along its front link,\n"
        "atan2 of x[k-1] - x[k] in the ground plane. (A legged body's sections with a planted foot keep\n"
        "their heading: use the recorded headings where there are some.)\n\n"
        "positions: node positions [m], (N, 3) or (T, N, 3) for T frames.\n"
        "previous: headings [rad], (N,) or (T, N), kept where the positions give none (the head, which\n"
        "    turns by itself, and any section whose front link is vertical): then bit for bit what the\n"
        "    library computes. None (default): the head takes the heading of the first section behind\n"
        "    it that has one, such a section its front neighbour's (a lone node: 0).\n"
        "Returns a new array (N,) or (T, N) [rad]. ValueError naming the argument on a bad shape or a NaN.");
}

}  // namespace millipede::python
