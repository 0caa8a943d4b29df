// Millipede and its Energy. Arrays reach Python as read-only zero-copy numpy views whose base
// is the Millipede handle (which keeps its World alive).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <millipede/millipede.hpp>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

namespace millipede::python {

namespace {

// A read-only view of `rows` x `cols` values (cols == 0: a 1-D view) owned by `owner`.
template <class T>
py::array view(const T* data, py::ssize_t rows, py::ssize_t cols, const py::object& owner) {
  const auto size = static_cast<py::ssize_t>(sizeof(T));
  std::vector<py::ssize_t> shape{rows}, strides{size};
  if (cols > 0) shape = {rows, cols}, strides = {cols * size, size};
  py::array a(py::dtype::of<T>(), shape, strides, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// uint8 storage seen as numpy bool (both one byte)
py::array bool_view(const std::uint8_t* data, py::ssize_t rows, py::ssize_t cols, const py::object& owner) {
  py::array a(py::dtype::of<bool>(), {rows, cols}, {cols, py::ssize_t{1}}, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// (N, 3) float array from any array-like, checked for shape.
py::array_t<double, py::array::c_style | py::array::forcecast> nodes_array(const Millipede& m, const py::object& value,
                                                                           const char* field) {
  auto a = convert::to_float_array(value, field);
  if (a.ndim() != 2 || a.shape(0) != m.segments() || a.shape(1) != 3) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
    shape += a.ndim() == 1 ? ",)" : ")";
    throw std::invalid_argument(std::string(field) + " must have shape (" + std::to_string(m.segments()) +
                                ", 3) (got shape " + shape + ")");
  }
  return a;
}

using MillipedeClass = py::class_<Millipede>;

// The body: index, parameters, the nodes' arrays and their setters, pins, energy.
void millipede_body(MillipedeClass& cls) {
  cls.def_property_readonly("index", &Millipede::index, "Index in the world's insertion order.")
      .def_property_readonly("params", &Millipede::params, "The MillipedeParams it was made with (a copy).")
      .def_property_readonly("segments", &Millipede::segments, "Number of sections N.")
      .def_property_readonly(
          "positions",
          [](const py::object& self) {
            const auto& b = self.cast<const Millipede&>();
            return view(b.positions_data(), b.segments(), 3, self);
          },
          "Node positions [m], (N, 3) float64, index 0 = head; a read-only view that follows step().")
      .def_property_readonly(
          "velocities",
          [](const py::object& self) {
            const auto& b = self.cast<const Millipede&>();
            return view(b.velocities_data(), b.segments(), 3, self);
          },
          "Node velocities [m/s], (N, 3) float64; a read-only view.")
      .def_property_readonly(
          "headings",
          [](const py::object& self) {
            const auto& b = self.cast<const Millipede&>();
            return view(b.headings_data(), b.segments(), 0, self);
          },
          "Section headings [rad], (N,) float64: the head's own, the others that of their front link.")
      .def(
          "set_positions",
          [](Millipede& b, const py::object& value) {
            auto a = nodes_array(b, value, "positions");
            b.set_positions(a.data(), static_cast<std::size_t>(a.size()));
          },
          py::arg("positions"), "Overwrites the node positions [m], an (N, 3) array; ValueError on NaN or shape.")
      .def(
          "set_velocities",
          [](Millipede& b, const py::object& value) {
            auto a = nodes_array(b, value, "velocities");
            b.set_velocities(a.data(), static_cast<std::size_t>(a.size()));
          },
          py::arg("velocities"), "Overwrites the node velocities [m/s], an (N, 3) array.")
      .def(
          "set_pinned",
          [](Millipede& b, const py::object& node, const py::object& pinned) {
            b.set_pinned(convert::to_int(node, "node", 0, b.segments() - 1), convert::to_bool(pinned, "pinned"));
          },
          py::arg("node"), py::arg("pinned") = true,
          "Pins node `node` (0..N-1) where it is (it no longer moves), or frees it with pinned=False.")
      .def(
          "is_pinned",
          [](const Millipede& b, const py::object& node) {
            return b.pinned(convert::to_int(node, "node", 0, b.segments() - 1));
          },
          py::arg("node"), "Whether node `node` (0..N-1) is pinned.")
      .def("energy", &Millipede::energy, "Mechanical energy now [J], an Energy.");
}

// The legs: their arrays (views) and their geometry now.
void millipede_legs(MillipedeClass& cls) {
  cls.def_property_readonly("has_legs", &Millipede::has_legs, "Whether the sections carry legs.")
      .def_property_readonly(
          "leg_angles",
          [](const py::object& self) {
            const auto& b = self.cast<const Millipede&>();
            return view(b.leg_angles_data(), b.segments(), 2, self);
          },
          "Leg angles [rad], (N, 2) float64: column 0 = left, 1 = right, + = forward; a read-only view.")
      .def_property_readonly(
          "leg_stance",
          [](const py::object& self) {
            const auto& b = self.cast<const Millipede&>();
            return bool_view(b.leg_stance_data(), b.segments(), 2, self);
          },
          "Leg states, (N, 2) bool: True = foot on the ground (stance); a read-only view.")
      .def_property_readonly(
          "leg_slipping",
          [](const py::object& self) {
            const auto& b = self.cast<const Millipede&>();
            return bool_view(b.leg_slipping_data(), b.segments(), 2, self);
          },
          "Feet that slipped in the last step, (N, 2) bool: True = the planted foot's horizontal force "
          "reached foot_friction times its normal load and the foot slid (MODEL.md 3); False for a "
          "swinging leg; a read-only view.")
      .def_property_readonly(
          "leg_collisions",
          [](const py::object& self) {
            const auto& b = self.cast<const Millipede&>();
            return view(b.leg_collisions_data(), b.segments(), 2, self);
          },
          "Cumulative counts of leg-leg contact onsets of each leg, (N, 2) int64; a read-only view.")
      .def(
          "leg_geometry",
          [](const Millipede& b) {
            py::array_t<double> hips({b.segments(), 2, 3}), feet({b.segments(), 2, 3});
            b.leg_geometry(hips.mutable_data(), feet.mutable_data());
            return py::make_tuple(hips, feet);
          },
          "Hips and feet of the legs now [m]: a pair of (N, 2, 3) arrays (copies).");
}

// The brain and its modes, the objective, the gear, the placement.
void millipede_brain(MillipedeClass& cls) {
  cls.def_property_readonly("has_brain", &Millipede::has_brain, "Whether it has a brain.")
      .def_property_readonly("obstacle_hits", &Millipede::obstacle_hits,
                             "How many times its body (a node or a leg) came into contact with an obstacle.")
      .def_property_readonly("brain_mode", &Millipede::brain_mode,
                             "The brain mode in control at the last control tick: 'random_walk', 'track_food', "
                             "'avoid_obstacle', a user mode's name, or 'none'.")
      .def_property_readonly("perception", &Millipede::perception, "What it sensed at the last control tick (a copy).")
      .def_property_readonly(
          "antenna_touch",
          [](const py::object& self) {
            const auto& b = self.cast<const Millipede&>();
            py::array a(py::dtype::of<bool>(), {py::ssize_t{2}}, {py::ssize_t{1}}, &b.perception().touch[0], self);
            py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
            return a;
          },
          "(2,) bool, [left, right]: whether each antenna touched something at the last control tick; a view.")
      .def(
          "add_brain_mode", [](Millipede& b, py::object mode) { b.add_brain_mode(python_mode(std::move(mode))); },
          py::arg("mode"),
          "Adds a user brain mode (a millipede.CommandMode, a millipede.BrainMode or any object with name, priority, "
          "wants_control(perception) and control(perception, brain)). It competes by priority with "
          "random_walk (0), track_food (10) and avoid_obstacle (20).")
      .def(
          "set_objective_turn",
          [](Millipede& b, const py::object& angle) { b.set_objective_turn(convert::to_double(angle, "angle")); },
          py::arg("angle"),
          "Sets the objective turn [rad], + = left, relative to the head's current heading: the head "
          "turns toward it at turn_speed while its legs swing; the body follows.")
      .def_property_readonly("objective_turn", &Millipede::objective_turn,
                             "What is left of the objective turn [rad], + = left.")
      .def(
          "set_gear",
          [](Millipede& b, const py::object& duty) {
            b.set_gear(convert::to_double(duty, "Millipede.set_gear: duty"));
          },
          py::arg("duty"),
          "Shifts gear while walking: sets the legs' nominal duty factor (the fraction of a cycle a leg is planted) to "
          "duty, in [0.2, 0.85], through the leg speeds: swing_speed = S duty, push_speed = S (1 - duty) [rad/s], S = "
          "the MillipedeParams' push_speed + swing_speed (4 rad/s by default), held constant. A slower gear acts from "
          "the next step; a faster one is shifted into at MillipedeParams.gear_shift_rate (0.17 a second by default: "
          "gear falls step by step to it, gear_set is the gear asked for). It stays until changed; the measured duty "
          "runs above the nominal one in the faster gears (docs/gait.md). ValueError naming the value outside the "
          "range, TypeError if not a number.")
      .def_property_readonly("gear", &Millipede::gear,
                             "The nominal duty factor walked now: swing / (push + swing) of gear_speeds (during a "
                             "shift to a faster gear, between the old gear and gear_set). A turning head's legs "
                             "walk in MillipedeParams.turn_gear instead while it is faster, which this does not show.")
      .def_property_readonly("gear_set", &Millipede::gear_set,
                             "The gear set: the nominal duty of the last set_gear (the creature's own until then); "
                             "gear reaches it at once if it is slower, at gear_shift_rate if faster.")
      .def_property_readonly("gear_speeds", &Millipede::gear_speeds,
                             "The leg speeds walked now, (push_speed, swing_speed) [rad/s]: the "
                             "MillipedeParams' until set_gear changes them.")
      .def_property(
          "walking_backward", &Millipede::walking_backward,
          [](Millipede& b, const py::object& v) { b.set_walking_backward(convert::to_bool(v, "walking_backward")); },
          "Whether it walks backward: every leg pushes forward and swings back, the "
          "coordination rules mirrored; the head still steers. Default False (a brain "
          "sets it through BrainControl.set_backward).")
      .def_property_readonly(
          "placement",
          [](const Millipede& b) {
            const Placement& p = b.placement();
            py::dict d;
            d["position"] = py::make_tuple(p.x, p.y);
            d["height"] = p.height ? py::cast(*p.height) : py::none();
            d["heading"] = p.heading;
            d["random_legs"] = p.random_legs;
            d["brain"] = p.brain;
            return d;
          },
          "Where and how it was added (a new dict): position (x, y) [m], height [m] or None (resting "
          "on the ground), heading [rad], random_legs, brain.")
      .def_property_readonly("user_mode_count", &Millipede::user_mode_count,
                             "Number of user brain modes added with add_brain_mode.")
      .def_property_readonly(
          "python_mode_count",
          [](const Millipede& b) {
            int n = 0;
            for (int i = 0; i < b.user_mode_count(); ++i) n += is_python_mode(b.user_mode(i)) ? 1 : 0;
            return n;
          },
          "Number of its user brain modes written in Python (not CommandModes): a world with one is "
          "stepped by Python threads in millipede.rollout (the C++ pool's threads would call into Python).")
      .def("__repr__", [](const Millipede& b) {
        return "<millipede.Millipede index=" + std::to_string(b.index()) + " segments=" + std::to_string(b.segments()) +
               ">";
      });
}

}  // namespace

void expose_millipede(py::module_& m) {
  py::class_<Energy>(m, "Energy", "Mechanical energy of one millipede [J]; gravity energy m g z is relative to z = 0.")
      .def_readonly("kinetic", &Energy::kinetic, "Sum of m |v|^2 / 2 [J].")
      .def_readonly("spring", &Energy::spring, "Sum of k_s (l - L)^2 / 2 over the links [J].")
      .def_readonly("gravity", &Energy::gravity, "Sum of m g z [J].")
      .def_readonly("ground", &Energy::ground, "Penalty energy of ground contacts, sum of k_g depth^2 / 2 [J].")
      .def_readonly("legs", &Energy::legs, "Penalty energy of the planted legs (foot contact, rigidity) [J].")
      .def_property_readonly("total", &Energy::total, "kinetic + spring + gravity + ground [J].")
      .def("__repr__", [](const Energy& e) {
        return "Energy(kinetic=" + std::to_string(e.kinetic) + ", spring=" + std::to_string(e.spring) +
               ", gravity=" + std::to_string(e.gravity) + ", ground=" + std::to_string(e.ground) +
               ", legs=" + std::to_string(e.legs) + ")";
      });

  MillipedeClass cls(m, "Millipede",
                     "A handle to one millipede of a World (made by World.add_millipede). Its arrays are "
                     "read-only views into the simulation that change in place on every step. `world` is "
                     "the World that owns it.",
                     py::dynamic_attr());
  millipede_body(cls);
  millipede_legs(cls);
  millipede_brain(cls);
}

}  // namespace millipede::python
