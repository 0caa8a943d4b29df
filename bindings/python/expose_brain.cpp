// The brains' side: Perception (what a millipede sensed at a control tick), BrainControl (the
// door a Python brain mode steers through) and PythonMode, the C++ BrainMode that stands for
// a brain mode written in Python (Millipede.add_brain_mode).
#include <pybind11/stl.h>

#include <cmath>
#include <memory>

#include <millipede/millipede.hpp>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

namespace millipede::python {

namespace {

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
                           (py::hasattr(mode_, "name") ? convert::describe(mode_.attr("name")) : std::string("none")) +
                           ")");
    }
    name_ = convert::to_str(mode_.attr("name"), "add_brain_mode: mode.name");
    if (!py::hasattr(mode_, "priority"))
      throw py::type_error("add_brain_mode: mode.priority must be an int (got none)");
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

std::shared_ptr<BrainMode> python_mode(py::object mode) {
  if (py::isinstance<CommandMode>(mode)) return mode.cast<std::shared_ptr<CommandMode>>();
  return std::make_shared<PythonMode>(std::move(mode));
}

bool is_python_mode(const BrainMode& mode) { return dynamic_cast<const PythonMode*>(&mode) != nullptr; }

void expose_brain(py::module_& m) {
  py::class_<Perception>(m, "Perception",
                         "What a millipede sensed at a control tick. Angles rad (+ = left), distances m.")
      .def_readonly("time", &Perception::time, "Simulated time [s].")
      .def_property_readonly(
          "touch", [](const Perception& p) { return py::make_tuple(p.touch[0], p.touch[1]); },
          "Whether each antenna touches something: (left, right).")
      .def_property_readonly(
          "touch_distance",
          [](const Perception& p) { return py::make_tuple(p.touch_distance[0], p.touch_distance[1]); },
          "Distance along each antenna to its first contact [m] (its length if none): (left, right).")
      .def_readonly("smells_food", &Perception::smells_food, "Whether food is within smell_range.")
      .def_readonly("food_distance", &Perception::food_distance, "Distance to the nearest food smelled [m].")
      .def_readonly("food_bearing", &Perception::food_bearing,
                    "Direction of the nearest food, relative to the heading [rad].")
      .def_readonly("left_minus_right", &Perception::left_minus_right,
                    "Smell concentration at the left antenna tip minus the right one.")
      .def_readonly("objective_turn", &Perception::objective_turn, "What is left of the objective turn [rad].")
      .def_readonly("home_distance", &Perception::home_distance,
                    "Distance from the head to home (where the millipede was placed, then where it last ate), "
                    "in the ground plane [m]: the path integrator's vector.")
      .def_readonly("home_bearing", &Perception::home_bearing,
                    "Direction of home relative to the head's heading [rad], + = left.")
      .def_property_readonly(
          "position", [](const Perception& p) { return py::make_tuple(p.position[0], p.position[1]); },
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
          },
          py::arg("backward"),
          "Walks backward (True: the legs push forward and swing back, the coordination rules "
          "mirrored) or forward (False). It stays so until changed.")
      .def(
          "set_gear",
          [](ControlHandle& h, const py::object& duty) {
            h.get().set_gear(convert::to_double(duty, "BrainControl.set_gear: duty"));
          },
          py::arg("duty"),
          "Shifts gear while walking: sets the legs' nominal duty factor (the fraction of a cycle a leg is planted) to "
          "duty, in [0.2, 0.85], through the leg speeds: swing_speed = S duty, push_speed = S (1 - duty) [rad/s], S = "
          "the MillipedeParams' push_speed + swing_speed (4 rad/s by default), held constant. A slower gear acts from "
          "the next step; a faster one is shifted into at MillipedeParams.gear_shift_rate (Millipede.set_gear). It "
          "stays until changed; the measured duty runs above the nominal one in the faster gears (docs/gait.md). "
          "ValueError naming the value outside the range, TypeError if not a number.");
  py::class_<CommandMode, std::shared_ptr<CommandMode>>(
      m, "CommandMode",
      "A brain mode that steers by commands handed to it between steps (an agent's actions, a\n"
      "script), written in C++: a world whose only user modes are CommandModes steps on the C++\n"
      "thread pool (millipede.step_all, millipede.rollout) without taking the GIL. It wants control\n"
      "at every control tick (below its priority nothing steers: give it a priority under 20 to let\n"
      "avoid_obstacle interrupt it) and applies its last command once, at the first control tick\n"
      "after command(). Add it to one millipede (Millipede.add_brain_mode). Its pending command is\n"
      "not part of World.get_state. The Forage env's agent is one.")
      .def(py::init([](const py::object& name, const py::object& priority) {
             const std::string n = convert::to_str(name, "CommandMode: name");
             if (n.empty()) throw std::invalid_argument("CommandMode: name must not be empty");
             return std::make_shared<CommandMode>(n, convert::to_int(priority, "CommandMode: priority"));
           }),
           py::arg("name") = "agent", py::arg("priority") = 1000,
           "name: what Millipede.brain_mode reports while it steers (default 'agent'); priority: an int,\n"
           "higher wins (default 1000, above every built-in mode).")
      .def_property_readonly("name", &CommandMode::name, "What Millipede.brain_mode reports while it steers.")
      .def_property_readonly("priority", &CommandMode::priority, "Its priority (higher wins).")
      .def_property_readonly("pending", &CommandMode::pending, "Whether a command waits for the next control tick.")
      .def(
          "command",
          [](CommandMode& c, const py::object& turn, const py::object& backward) {
            const double t = convert::to_double(turn, "CommandMode.command: turn [rad]");
            if (!std::isfinite(t)) {
              throw std::invalid_argument("CommandMode.command: turn [rad] must be finite (got " + std::to_string(t) +
                                          ")");
            }
            c.command(t, convert::to_bool(backward, "CommandMode.command: backward"));
          },
          py::arg("turn"), py::arg("backward") = false,
          "Hands it a command, applied at the next control tick: turn, the objective turn [rad, + = left]\n"
          "relative to the heading then (finite); backward: walk backward (default False).")
      .def(
          "wants_control", [](CommandMode& c, const Perception& p) { return c.wants_control(p); },
          py::arg("perception"), "Always True.")
      .def("__repr__", [](const CommandMode& c) {
        return "<millipede.CommandMode name='" + c.name() + "' priority=" + std::to_string(c.priority()) +
               (c.pending() ? " pending>" : ">");
      });
}

}  // namespace millipede::python
