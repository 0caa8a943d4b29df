// World and Millipede. Arrays reach Python as read-only zero-copy numpy views whose base
// is the Millipede handle (which keeps its World alive); step(n) releases the GIL.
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

Placement placement_from(const py::object& position, const py::object& heading) {
  const std::vector<double> xy = convert::to_reals(position, "position", {2, 3}, "(x, y) or (x, y, height) [m]");
  Placement p;
  p.x = xy[0];
  p.y = xy[1];
  if (xy.size() == 3) p.height = xy[2];
  p.heading = convert::to_double(heading, "heading");
  return p;
}

// Parameters given as None (the defaults) or as an instance of P; anything else is refused
// naming the argument.
template <class P>
P params_or_default(const py::object& v, const char* field) {
  if (v.is_none()) return P{};
  if (!py::isinstance<P>(v)) {
    throw py::type_error(std::string(field) + " must be a " + py::str(py::type::of<P>().attr("__name__")).cast<std::string>() +
                         " or None (got " + convert::describe(v) + ")");
  }
  return v.cast<P>();
}

// Steps `steps` steps without the GIL, taking it back every 1000 steps to run Python's
// signal handlers: Ctrl-C stops the world at a step boundary and raises KeyboardInterrupt.
void step_answering_signals(World& w, std::int64_t steps) {
  bool stopped = false;
  {
    py::gil_scoped_release release;
    const auto poll = [] {
      py::gil_scoped_acquire gil;
      return PyErr_CheckSignals() != 0;
    };
    stopped = w.step_until(steps, poll, 1000) < steps;
  }
  if (stopped) throw py::error_already_set();
}

// The BrainControl a Python mode is handed: valid during its control() call only (the
// C++ control lives on the step's stack); used later it raises instead of touching it.
struct ControlHandle {
  BrainControl* target = nullptr;
  BrainControl& get() {
    if (!target) {
      throw std::runtime_error(
          "BrainControl: used outside the control() call it was given to (keep no reference to it; "
          "steer in control(), or use Millipede.set_objective_turn between steps)");
    }
    return *target;
  }
};

}  // namespace

// A brain mode written in Python: any object with `name`, `priority`, `wants_control(p)`
// and `control(p, brain)` (millipede.BrainMode documents them). The step runs without the
// GIL; calls into the mode take it.
class PythonMode : public BrainMode {
 public:
  explicit PythonMode(py::object mode) : mode_(std::move(mode)) {
    for (const char* method : {"wants_control", "control"}) {
      if (!py::hasattr(mode_, method) || !PyCallable_Check(mode_.attr(method).ptr())) {
        throw py::type_error(std::string("add_brain_mode: mode must have a callable ") + method +
                             (std::string(method) == "control" ? "(perception, brain)" : "(perception)") + " (got " +
                             convert::describe(mode_) + ")");
      }
    }
    if (!py::hasattr(mode_, "name") || !py::isinstance<py::str>(mode_.attr("name"))) {
      throw py::type_error("add_brain_mode: mode.name must be a str (got " +
                           (py::hasattr(mode_, "name") ? convert::describe(mode_.attr("name")) : std::string("none")) + ")");
    }
    name_ = convert::to_str(mode_.attr("name"), "add_brain_mode: mode.name");
    if (!py::hasattr(mode_, "priority")) throw py::type_error("add_brain_mode: mode.priority must be an int (got none)");
    priority_ = convert::to_int(mode_.attr("priority"), "add_brain_mode: mode.priority");
  }
  ~PythonMode() override {
    py::gil_scoped_acquire gil;
    mode_ = py::object();
  }
  std::string name() const override { return name_; }
  int priority() const override { return priority_; }
  bool wants_control(const Perception& p) override {
    py::gil_scoped_acquire gil;
    const py::object wants = mode_.attr("wants_control")(p);
    const int truth = PyObject_IsTrue(wants.ptr());
    if (truth < 0) throw py::error_already_set();
    return truth == 1;
  }
  void control(const Perception& p, BrainControl& brain) override {
    py::gil_scoped_acquire gil;
    auto handle = std::make_shared<ControlHandle>();
    handle->target = &brain;
    try {
      mode_.attr("control")(p, py::cast(handle));
    } catch (...) {
      handle->target = nullptr;
      throw;
    }
    handle->target = nullptr;
  }

 private:
  py::object mode_;
  std::string name_;
  int priority_ = 0;
};

void expose_world(py::module_& m) {
  py::class_<Perception>(m, "Perception", "What a millipede sensed at a control tick. Angles rad (+ = left), distances m.")
      .def_readonly("time", &Perception::time, "Simulated time [s].")
      .def_property_readonly("touch", [](const Perception& p) { return py::make_tuple(p.touch[0], p.touch[1]); },
                             "Whether each antenna touches something: (left, right).")
      .def_property_readonly(
          "touch_distance", [](const Perception& p) { return py::make_tuple(p.touch_distance[0], p.touch_distance[1]); },
          "Distance along each antenna to its first contact [m] (its length if none): (left, right).")
      .def_readonly("smells_food", &Perception::smells_food, "Whether food is within smell_range.")
      .def_readonly("food_distance", &Perception::food_distance, "Distance to the nearest food smelled [m].")
      .def_readonly("food_bearing", &Perception::food_bearing, "Direction of the nearest food, relative to the heading [rad].")
      .def_readonly("left_minus_right", &Perception::left_minus_right,
                    "Smell concentration at the left antenna tip minus the right one.")
      .def_readonly("objective_turn", &Perception::objective_turn, "What is left of the objective turn [rad].")
      .def_readonly("home_distance", &Perception::home_distance,
                    "Distance from the head to home (where the millipede was placed, then where it last ate), "
                    "in the ground plane [m]: the path integrator's vector.")
      .def_readonly("home_bearing", &Perception::home_bearing,
                    "Direction of home relative to the head's heading [rad], + = left.")
      .def_property_readonly("position", [](const Perception& p) { return py::make_tuple(p.position[0], p.position[1]); },
                             "Where the head is in the ground plane: (x, y) [m].");
  py::class_<ControlHandle, std::shared_ptr<ControlHandle>>(
      m, "BrainControl",
      "The door through which a brain mode steers, handed to its control(perception, brain); "
      "valid during that call only (used later it raises RuntimeError).")
      .def(
          "set_objective_turn",
          [](ControlHandle& h, const py::object& angle) {
            h.get().set_objective_turn(convert::to_double(angle, "BrainControl.set_objective_turn: angle"));
          },
          py::arg("angle"), "Sets the objective turn [rad], + = left, relative to the head's heading now; finite.")
      .def(
          "uniform", [](ControlHandle& h) { return h.get().uniform(); },
          "A uniform number in [0, 1) from the world's seeded stream.")
      .def(
          "set_backward",
          [](ControlHandle& h, const py::object& backward) {
            h.get().set_backward(convert::to_bool(backward, "BrainControl.set_backward: backward"));
          }, py::arg("backward"),
           "Walks backward (True: the legs push forward and swing back, the coordination rules "
           "mirrored) or forward (False). It stays so until changed.")
      .def(
          "set_gear",
          [](ControlHandle& h, const py::object& duty) {
            h.get().set_gear(convert::to_double(duty, "BrainControl.set_gear: duty"));
          }, py::arg("duty"),
          "Shifts gear while walking: sets the legs' nominal duty factor (the fraction of a cycle a leg is planted) to duty, in [0.2, 0.85], through the leg speeds: swing_speed = S duty, push_speed = S (1 - duty) [rad/s], S = the MillipedeParams' push_speed + swing_speed (4 rad/s by default), held constant. It acts from the next step and stays until changed; the measured duty runs above the nominal one in the faster gears (docs/gait.md). ValueError naming the value outside the range, TypeError if not a number.");
  py::class_<Food>(m, "Food", "A food source: id, position (x, y) [m], amount.")
      .def_readonly("id", &Food::id, "Id given by World.add_food.")
      .def_property_readonly("position", [](const Food& f) { return py::make_tuple(f.x, f.y); }, "(x, y) [m].")
      .def_readonly("amount", &Food::amount, "Amount (> 0).")
      .def("__repr__", [](const Food& f) {
        return "Food(id=" + std::to_string(f.id) + ", position=(" + std::to_string(f.x) + ", " + std::to_string(f.y) +
               "), amount=" + std::to_string(f.amount) + ")";
      });
  py::class_<Event>(m, "Event", "Something that happened: time [s], kind ('ate'), millipede index, food id.")
      .def_readonly("time", &Event::time, "[s]")
      .def_readonly("kind", &Event::kind, "'ate'")
      .def_readonly("millipede", &Event::millipede, "Index of the millipede.")
      .def_readonly("food", &Event::food, "Id of the food.")
      .def("__repr__", [](const Event& e) {
        return "Event(time=" + std::to_string(e.time) + ", kind='" + e.kind + "', millipede=" + std::to_string(e.millipede) +
               ", food=" + std::to_string(e.food) + ")";
      });

  py::class_<Energy>(m, "Energy", "Mechanical energy of one millipede [J]; gravity energy m g z is relative to z = 0.")
      .def_readonly("kinetic", &Energy::kinetic, "Sum of m |v|^2 / 2 [J].")
      .def_readonly("spring", &Energy::spring, "Sum of k_s (l - L)^2 / 2 over the links [J].")
      .def_readonly("gravity", &Energy::gravity, "Sum of m g z [J].")
      .def_readonly("ground", &Energy::ground, "Penalty energy of ground contacts, sum of k_g depth^2 / 2 [J].")
      .def_readonly("legs", &Energy::legs, "Penalty energy of the planted legs (foot contact, rigidity) [J].")
      .def_property_readonly("total", &Energy::total, "kinetic + spring + gravity + ground [J].")
      .def("__repr__", [](const Energy& e) {
        return "Energy(kinetic=" + std::to_string(e.kinetic) + ", spring=" + std::to_string(e.spring) +
               ", gravity=" + std::to_string(e.gravity) + ", ground=" + std::to_string(e.ground) + ", legs=" + std::to_string(e.legs) + ")";
      });

  py::class_<Millipede>(m, "Millipede",
                        "A handle to one millipede of a World (made by World.add_millipede). Its arrays are "
                        "read-only views into the simulation that change in place on every step. `world` is "
                        "the World that owns it.",
                        py::dynamic_attr())
      .def_property_readonly("index", &Millipede::index, "Index in the world's insertion order.")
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
          "is_pinned", [](const Millipede& b, const py::object& node) { return b.pinned(convert::to_int(node, "node", 0, b.segments() - 1)); },
          py::arg("node"), "Whether node `node` (0..N-1) is pinned.")
      .def("energy", &Millipede::energy, "Mechanical energy now [J], an Energy.")
      .def_property_readonly("has_legs", &Millipede::has_legs, "Whether the sections carry legs.")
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
          "Hips and feet of the legs now [m]: a pair of (N, 2, 3) arrays (copies).")
      .def_property_readonly("has_brain", &Millipede::has_brain, "Whether it has a brain.")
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
          "add_brain_mode",
          [](Millipede& b, py::object mode) { b.add_brain_mode(std::make_shared<PythonMode>(std::move(mode))); },
          py::arg("mode"),
          "Adds a user brain mode (a millipede.BrainMode or any object with name, priority, "
          "wants_control(perception) and control(perception, brain)). It competes by priority with "
          "random_walk (0), track_food (10) and avoid_obstacle (20).")
      .def(
          "set_objective_turn", [](Millipede& b, const py::object& angle) { b.set_objective_turn(convert::to_double(angle, "angle")); },
          py::arg("angle"),
           "Sets the objective turn [rad], + = left, relative to the head's current heading: the head "
           "turns toward it at turn_speed while its legs swing; the body follows.")
      .def_property_readonly("objective_turn", &Millipede::objective_turn,
                             "What is left of the objective turn [rad], + = left.")
      .def(
          "set_gear", [](Millipede& b, const py::object& duty) { b.set_gear(convert::to_double(duty, "Millipede.set_gear: duty")); },
          py::arg("duty"), "Shifts gear while walking: sets the legs' nominal duty factor (the fraction of a cycle a leg is planted) to duty, in [0.2, 0.85], through the leg speeds: swing_speed = S duty, push_speed = S (1 - duty) [rad/s], S = the MillipedeParams' push_speed + swing_speed (4 rad/s by default), held constant. It acts from the next step and stays until changed; the measured duty runs above the nominal one in the faster gears (docs/gait.md). ValueError naming the value outside the range, TypeError if not a number.")
      .def_property_readonly("gear", &Millipede::gear,
                             "The nominal duty factor of the current gear: swing / (push + swing) of gear_speeds.")
      .def_property_readonly("gear_speeds", &Millipede::gear_speeds,
                             "The leg speeds of the current gear, (push_speed, swing_speed) [rad/s]: the "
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
      .def("__repr__", [](const Millipede& b) {
        return "<millipede.Millipede index=" + std::to_string(b.index()) + " segments=" + std::to_string(b.segments()) +
               ">";
      });

  auto copy = [](const auto& v, std::vector<py::ssize_t> shape) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    py::array_t<T> a(shape);
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
  };
  py::class_<Recorder>(m, "Recorder",
                       "A history of one millipede sampled every `every` steps, kept in C++. Its arrays are "
                       "copies (the history grows), shaped (T, ...) with T samples. `world` is the World "
                       "that made it; save(path) writes it (with the world's spec) to .npz or .h5.",
                       py::dynamic_attr())
      .def_property_readonly("millipede", &Recorder::millipede, "Index of the recorded millipede.")
      .def_property_readonly("every", &Recorder::every, "Sampling interval [steps].")
      .def_property_readonly("samples", &Recorder::samples, "Number of samples T.")
      .def_property_readonly(
          "times", [copy](const Recorder& r) {
            r.check_idle("Recorder"); return copy(r.times(), {static_cast<py::ssize_t>(r.samples())}); },
          "Sample times [s], (T,).")
      .def_property_readonly(
          "positions",
          [copy](const Recorder& r) {
            r.check_idle("Recorder");
            return copy(r.positions(), {static_cast<py::ssize_t>(r.samples()), r.segments(), 3});
          },
          "Node positions [m], (T, N, 3).")
      .def_property_readonly(
          "velocities",
          [copy](const Recorder& r) {
            r.check_idle("Recorder");
            return copy(r.velocities(), {static_cast<py::ssize_t>(r.samples()), r.segments(), 3});
          },
          "Node velocities [m/s], (T, N, 3).")
      .def_property_readonly(
          "headings",
          [copy](const Recorder& r) {
            r.check_idle("Recorder"); return copy(r.headings(), {static_cast<py::ssize_t>(r.samples()), r.segments()}); },
          "Section headings [rad], (T, N).")
      .def_property_readonly(
          "leg_angles",
          [copy](const Recorder& r) {
            r.check_idle("Recorder");
            return copy(r.leg_angles(), {static_cast<py::ssize_t>(r.samples()), r.segments(), 2});
          },
          "Leg angles [rad], (T, N, 2).")
      .def_property_readonly(
          "leg_stance",
          [copy](const Recorder& r) {
            r.check_idle("Recorder");
            return copy(r.leg_stance(), {static_cast<py::ssize_t>(r.samples()), r.segments(), 2}).attr("astype")("bool");
          },
          "Leg states, (T, N, 2) bool, True = stance.")
      .def_property_readonly(
          "collisions",
          [copy](const Recorder& r) {
            r.check_idle("Recorder");
            return copy(r.leg_collisions(), {static_cast<py::ssize_t>(r.samples()), r.segments(), 2});
          },
          "Cumulative leg-leg contact onsets of each leg, (T, N, 2) int64.")
      .def_property_readonly(
          "brain_modes",
          [copy](const Recorder& r) {
            r.check_idle("Recorder");
            return copy(r.brain_modes(), {static_cast<py::ssize_t>(r.samples())});
          },
          "Brain mode in control at each sample, (T,) int32: -1 = none, else an index into brain_mode_names.")
      .def_property_readonly("brain_mode_names", &Recorder::brain_mode_names,
                             "Names of the brain modes by index: random_walk, track_food, avoid_obstacle, then "
                             "the millipede's user modes.")
      .def_property_readonly(
          "antenna_touch",
          [copy](const Recorder& r) {
            r.check_idle("Recorder");
            return copy(r.antenna_touch(), {static_cast<py::ssize_t>(r.samples()), 2}).attr("astype")("bool");
          },
          "Antenna touches at each sample, (T, 2) bool: [left, right].")
      .def_property_readonly(
          "energies",
          [copy](const Recorder& r) {
            r.check_idle("Recorder");
            return copy(r.energies(), {static_cast<py::ssize_t>(r.samples()), 5});
          },
          "Energy at each sample [J], (T, 5): kinetic, spring, gravity, ground, legs.")
      .def_property_readonly("segments", &Recorder::segments, "Number of sections N of the recorded millipede.")
      .def("clear", &Recorder::clear, "Drops the samples taken so far.");

  py::class_<Profile>(m, "Profile",
                      "Where World.step's time went (like Box2D's b2Profile): seconds of the steady clock\n"
                      "(wall time of the stepping thread) in each stage of a step, summed over the steps taken\n"
                      "while World.profiling is on, since it was turned on or World.reset_profile() was called.")
      .def_readonly("control", &Profile::control, "0. perception and the brains, on control ticks [s].")
      .def_readonly("near", &Profile::near, "1. the obstacles near each body [s].")
      .def_readonly("legs", &Profile::legs, "2. the coordination rules, swing motion, touch-downs and lift-offs [s].")
      .def_readonly("mechanics", &Profile::mechanics,
                    "3. the backend's step, whole (loads + solve + update, and the contacts between bodies) [s].")
      .def_readonly("loads", &Profile::loads, "3a. loads and their Jacobians (native backend; 0 under Bullet) [s].")
      .def_readonly("solve", &Profile::solve, "3b. the integrator (native backend; 0 under Bullet) [s].")
      .def_readonly("update", &Profile::update,
                    "3c. planted legs after the integration (native backend; 0 under Bullet) [s].")
      .def_readonly("headings", &Profile::headings, "4. headings and obstacle hits [s].")
      .def_readonly("check", &Profile::check, "5. the divergence check, and the checkpoints a rollback needs [s].")
      .def_readonly("legless", &Profile::legless, "6. the headings of legless bodies, once per step(n) call [s].")
      .def_readonly("other", &Profile::other, "Eating and the recorders [s].")
      .def_readonly("step", &Profile::step, "All of World.step (the stages above and the rest) [s].")
      .def_readonly("steps", &Profile::steps, "Steps taken while profiling.")
      .def_readonly("resolves", &Profile::resolves,
                    "3b. solves of a body's step repeated while profiling (native backend): a speculative obstacle\n"
                    "contact that the node did not reach, or whose force would pull, taken out, or one the prediction\n"
                    "withheld that the node did not leave put in, and the step solved again (MODEL.md 5).")
      .def(
          "as_dict",
          [](const Profile& p) {
            py::dict d;
            d["control"] = p.control, d["near"] = p.near, d["legs"] = p.legs, d["mechanics"] = p.mechanics;
            d["loads"] = p.loads, d["solve"] = p.solve, d["update"] = p.update, d["headings"] = p.headings;
            d["check"] = p.check, d["legless"] = p.legless, d["other"] = p.other, d["step"] = p.step;
            d["steps"] = p.steps, d["resolves"] = p.resolves;
            return d;
          },
          "The timers as a dict {name: seconds} (and the counts 'steps' and 'resolves').")
      .def("__repr__", [](const Profile& p) {
        auto f = [](double v) { return std::to_string(v); };
        return "Profile(steps=" + std::to_string(p.steps) + ", resolves=" + std::to_string(p.resolves) +
               ", step=" + f(p.step) + ", control=" + f(p.control) +
               ", near=" + f(p.near) + ", legs=" + f(p.legs) + ", mechanics=" + f(p.mechanics) +
               " (loads=" + f(p.loads) + ", solve=" + f(p.solve) + ", update=" + f(p.update) +
               "), headings=" + f(p.headings) + ", check=" + f(p.check) + ", legless=" + f(p.legless) +
               ", other=" + f(p.other) + ")";
      });

  py::class_<Memory>(m, "Memory",
                     "What a world holds in memory, part by part (World.memory): the bytes of the library's own\n"
                     "arrays at their capacity, i.e. what they reserve. Capacity a step has not yet touched (the\n"
                     "contacts' records, reserved for the worst case) is reserved but not resident: measured RSS can\n"
                     "be lower. FCL's structures (the obstacles' tree and shapes) and the Bullet backend's are not\n"
                     "counted.")
      .def_readonly("state", &Memory::state,
                    "What a step changes, of every millipede: node positions, velocities and headings, the legs'\n"
                    "state, the brain's, bdf2's history; what World.get_state serialises [bytes].")
      .def_readonly("backups", &Memory::backups,
                    "The rollback's checkpoint of that state, a copy (a failing step restores it) [bytes].")
      .def_readonly("models", &Memory::models,
                    "What is fixed once a millipede is added: masses, rest lengths, pinned flags, and each\n"
                    "millipede's block of fixed size (its parameters, models and perception) [bytes].")
      .def_readonly("lists", &Memory::lists,
                    "Each millipede's own lists and caches: the obstacles near it, its contacts with other bodies,\n"
                    "the antennas' broadphase buffer, its section frames by heading [bytes].")
      .def_readonly("scratch", &Memory::scratch,
                    "The step's working arrays: the legs' scratch, the loads and their Jacobians, the integrator's\n"
                    "workspace, the records of the contacts decided after the solve and the state before the solve\n"
                    "(under the native backend one set, shared by the bodies and sized to the longest; under\n"
                    "Bullet the legs' scratch is each body's) [bytes].")
      .def_readonly("world", &Memory::world,
                    "The world's own arrays: the obstacles' boxes and meshes, the bodies' grid, food and events\n"
                    "[bytes].")
      .def_readonly("recorders", &Memory::recorders,
                    "The recorders' samples, at the capacity reserved when each was made [bytes].")
      .def_property_readonly("total", &Memory::total, "The sum of the parts [bytes].")
      .def(
          "as_dict",
          [](const Memory& r) {
            py::dict d;
            d["state"] = r.state, d["backups"] = r.backups, d["models"] = r.models, d["lists"] = r.lists;
            d["scratch"] = r.scratch, d["world"] = r.world, d["recorders"] = r.recorders, d["total"] = r.total();
            return d;
          },
          "The parts as a dict {name: bytes}, and their 'total'.")
      .def("__repr__", [](const Memory& r) {
        auto f = [](std::int64_t v) { return std::to_string(v); };
        return "Memory(total=" + f(r.total()) + ", state=" + f(r.state) + ", backups=" + f(r.backups) +
               ", models=" + f(r.models) + ", lists=" + f(r.lists) + ", scratch=" + f(r.scratch) +
               ", world=" + f(r.world) + ", recorders=" + f(r.recorders) + ")";
      });

  py::class_<World>(m, "World",
                    "The simulated world: parameters, millipedes, time and the seeded random stream.")
      .def(py::init([](const py::object& params) { return World(params_or_default<WorldParams>(params, "params")); }),
           py::arg("params") = py::none(),
           "Makes a world from WorldParams (the defaults if None); ValueError if they are invalid.")
      .def_property_readonly("params", &World::params, "The WorldParams it was made with (a copy).")
      .def(
          "add_millipede",
          [](py::object self, const py::object& params, const py::object& position, const py::object& heading,
             const py::object& random_legs, const py::object& brain) {
            World& w = self.cast<World&>();
            Placement pl = placement_from(position, heading);
            pl.random_legs = convert::to_bool(random_legs, "random_legs");
            pl.brain = convert::to_bool(brain, "brain");
            py::object out = py::cast(&w.add_millipede(params_or_default<MillipedeParams>(params, "params"), pl),
                                      py::return_value_policy::reference_internal, self);
            out.attr("world") = self;
            return out;
          },
          py::arg("params") = py::none(), py::arg("position") = py::make_tuple(0.0, 0.0), py::arg("heading") = 0.0,
          py::arg("random_legs") = false, py::arg("brain") = true,
          "Adds a millipede and returns its handle.\n\n"
          "params: MillipedeParams (the defaults if None).\n"
          "position: head position (x, y) [m], or (x, y, height) with the height [m] of the node\n"
          "    centres above the ground; without a height the body rests on the ground.\n"
          "heading: heading of the head [rad], counter-clockwise from +x; the body trails behind.\n"
          "random_legs: False plants every leg at angle 0; True draws each leg's angle and state\n"
          "    (stance/swing) independently from the world's seeded random stream.\n"
          "brain: True (default): perception and brain modes steer it; False: it walks toward its\n"
          "    objective (set_objective_turn; 0 = straight on).\n"
          "Raises ValueError naming the field and the value on bad input.")
      .def_property_readonly(
          "millipedes",
          [](py::object self) {
            World& w = self.cast<World&>();
            py::list out;
            for (int i = 0; i < w.millipede_count(); ++i) {
              py::object h = py::cast(&w.millipede(i), py::return_value_policy::reference_internal, self);
              h.attr("world") = self;
              out.append(h);
            }
            return out;
          },
          "The millipedes, in insertion order (a new list of handles each time).")
      .def(
          "step",
          [](World& w, const py::object& n) {
            step_answering_signals(w, convert::to_int64(n, "World.step: n", 0, std::int64_t{1} << 62));
          },
          py::arg("n") = 1,
          "Advances n physics steps of dt (an integer, 0 <= n <= 2^62; default 1), releasing the GIL\n"
          "meanwhile. Raises SimulationError if the run diverges (the world keeps its last finite\n"
          "state), KeyboardInterrupt on Ctrl-C (the world stops at a step boundary: as if step(k)\n"
          "had been called with the k steps taken), WorldInUseError if another thread is stepping or\n"
          "changing this world, or if called from inside its own step (a brain mode).")
      .def(
          "run",
          [](World& w, const py::object& seconds) { step_answering_signals(w, w.steps_for(convert::to_double(seconds, "seconds"))); },
          py::arg("seconds"),
          "Advances by `seconds` of simulated time [s] (finite, >= 0): round(seconds / dt) steps,\n"
          "as step() does (GIL released, Ctrl-C answered, SimulationError on divergence).")
      .def("steps_for", [](const World& w, const py::object& seconds) { return w.steps_for(convert::to_double(seconds, "seconds")); },
           py::arg("seconds"), "The number of steps run(seconds) takes: round(seconds / dt).")
      .def_property_readonly("stepping", &World::stepping,
                             "Whether the world is being stepped now (by any thread).")
      .def(
          "set_height_field",
          [](World& w, const py::object& heights, const py::object& spacing, const py::object& origin) {
            auto a = convert::to_float_array(heights, "height_field.heights");
            if (a.ndim() != 2) {
              throw std::invalid_argument("height_field.heights must be a 2-D array (ny, nx) (got " +
                                          std::to_string(a.ndim()) + " dimensions)");
            }
            if (a.shape(0) > 100000 || a.shape(1) > 100000) {
              throw std::invalid_argument("height_field.heights must have at most 100000 points a side (got (" +
                                          std::to_string(a.shape(0)) + ", " + std::to_string(a.shape(1)) + "))");
            }
            const auto o = convert::to_reals(origin, "height_field.origin", {2}, "(x0, y0) [m]");
            const double d = convert::to_double(spacing, "height_field.spacing");
            std::vector<double> h(a.data(), a.data() + a.size());
            w.set_height_field(h, static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)), d, o[0], o[1]);
          },
          py::arg("heights"), py::arg("spacing"), py::arg("origin") = py::make_tuple(0.0, 0.0),
          "Sets a height-field terrain: heights [m] above ground_height, a 2-D array (ny, nx) with\n"
          "heights[j, i] at origin + (i, j) * spacing [m]; bilinear in between, flat beyond the edges.\n"
          "Only before any millipede is added. ValueError naming the field on a bad shape, NaN, ...")
      .def(
          "ground_height_at",
          [](const World& w, const py::object& x, const py::object& y) {
            return w.ground_height_at(convert::to_double(x, "x"), convert::to_double(y, "y"));
          },
          py::arg("x"), py::arg("y"), "Ground height at (x, y) [m] (the plane, or the terrain); x, y finite [m].")
      .def(
          "add_food",
          [](World& w, const py::object& position, const py::object& amount) {
            const auto xy = convert::to_reals(position, "position", {2}, "(x, y) [m]");
            return w.add_food(xy[0], xy[1], convert::to_double(amount, "amount"));
          },
          py::arg("position"), py::arg("amount") = 1.0,
          "Adds food at position (x, y) [m] with amount (> 0); returns its id. ValueError on NaN or amount <= 0.")
      .def_property_readonly(
          "food",
          [](const World& w) {
            w.check_idle("World.food");
            return w.food();
          },
          "The food not eaten yet (copies), in id order.")
      .def_property_readonly(
          "events",
          [](const World& w) {
            w.check_idle("World.events");
            return w.events();
          },
          "Everything that happened (copies): Event(time, kind, millipede, food).")
      .def(
          "add_obstacle",
          [](World& w, const py::object& shape) {
            for (const char* kind : {"Box", "Sphere", "Cylinder", "Mesh"}) {
              if (py::isinstance(shape, py::module_::import("millipede._core").attr(kind))) {
                return w.add_obstacle(shape.cast<Shape>());
              }
            }
            throw py::type_error("shape must be a Box, Sphere, Cylinder or Mesh (got " + convert::describe(shape) + ")");
          },
          py::arg("shape"),
           "Adds a static obstacle (Box, Sphere, Cylinder or Mesh) and returns its id (0, 1, ...). Bodies touch "
           "it through contact forces.")
      .def_property_readonly(
          "obstacles",
          [](const World& w) {
            py::list out;
            for (int i = 0; i < w.obstacle_count(); ++i) out.append(py::cast(w.obstacle(i)));
            return out;
          },
          "The obstacles, in id order (copies).")
      .def(
          "add_recorder",
          [](py::object self, const py::object& millipede, const py::object& every, const py::object& seconds) {
            World& w = self.cast<World&>();
            Recorder* r = &w.add_recorder(convert::to_int(millipede, "millipede"), convert::to_int(every, "every"),
                                          convert::to_double(seconds, "seconds"));
            py::object out = py::cast(r, py::return_value_policy::reference);
            out.attr("world") = self;  // keeps the world alive and lets save() write its spec
            return out;
          },
          py::arg("millipede") = 0, py::arg("every") = 10, py::arg("seconds") = 60.0,
          "Starts recording millipede `millipede` every `every` steps (and now), in C++, with room "
          "reserved for `seconds` of simulated time. Returns a Recorder; it lives as long as the world.")
      .def_property_readonly(
          "height_field",
          [](const World& w) -> py::object {
            HeightField h = w.height_field();
            if (h.nx == 0) return py::none();
            py::array_t<double> a({h.ny, h.nx});
            std::copy(h.heights.begin(), h.heights.end(), a.mutable_data());
            py::dict d;
            d["heights"] = a;
            d["spacing"] = h.spacing;
            d["origin"] = py::make_tuple(h.x0, h.y0);
            return d;
          },
          "The height-field terrain as set by set_height_field (a dict: heights (ny, nx) [m], spacing [m], "
          "origin (x0, y0) [m]), or None.")
      .def_property_readonly("food_added", &World::food_added,
                             "Every food source ever added, eaten or not (copies), in id order.")
      .def_property_readonly("time", &World::time, "Simulated time [s] = step_count * dt.")
      .def_property_readonly("step_count", &World::step_count, "Number of steps taken since the world was made.")
      .def_property(
          "profiling", &World::profiling,
          [](World& w, const py::object& on) { w.set_profiling(convert::to_bool(on, "profiling")); },
          "Whether the per-stage timers of World.profile run (a bool; default False: the clock reads\n"
          "cost ~7% of a step of one 20-segment creature). Turning it on resets the profile; turning\n"
          "it off keeps what it measured.")
      .def_property_readonly(
          "profile", &World::profile,
          "Where the time of the steps went since profiling was turned on or reset: a Profile\n"
          "(seconds per stage; all zero while profiling is off).")
      .def("reset_profile", &World::reset_profile, "Sets every timer of World.profile back to zero.")
      .def_property_readonly("memory", &World::memory,
                             "The bytes the world's arrays reserve, part by part: a Memory (state, backups, models,\n"
                             "lists, scratch, world, recorders, and their total).")
      .def(
          "get_state", [](const World& w) { return py::bytes(w.get_state()); },
          "Everything needed to continue, as bytes: set_state(get_state()) in a world of the same "
          "configuration, then stepping, is bitwise identical to never stopping.")
      .def(
          "set_state",
          [](World& w, const py::object& state) {
            if (!PyBytes_Check(state.ptr()) && !PyByteArray_Check(state.ptr()) && !PyMemoryView_Check(state.ptr())) {
              throw py::type_error("state must be bytes from World.get_state() (got " + convert::describe(state) + ")");
            }
            // any bytes-like object: bytes, bytearray, memoryview
            const auto bytes = py::reinterpret_steal<py::bytes>(PyBytes_FromObject(state.ptr()));
            if (!bytes) throw py::error_already_set();
            w.set_state(bytes.cast<std::string>());
          },
          py::arg("state"),
          "Restores a get_state() blob. The world must have the same configuration; otherwise "
          "ValueError naming the first difference, and nothing changes. Views stay valid.")
      .def("__repr__", [](const World& w) {
        return "<millipede.World t=" + std::to_string(w.time()) + " s, " + std::to_string(w.millipede_count()) +
               " millipedes, integrator=" + to_string(w.params().integrator) + ">";
      });
}

}  // namespace millipede::python
