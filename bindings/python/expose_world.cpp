// World and Millipede. Arrays reach Python as read-only zero-copy numpy views whose base
// is the Millipede handle (which keeps its World alive); step(n) releases the GIL.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <millipede/millipede.hpp>

#include "bindings.hpp"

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
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!a) throw py::type_error(std::string(field) + " must be an array of floats");
  if (a.ndim() != 2 || a.shape(0) != m.segments() || a.shape(1) != 3) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
    shape += a.ndim() == 1 ? ",)" : ")";
    throw std::invalid_argument(std::string(field) + " must have shape (" + std::to_string(m.segments()) +
                                ", 3) (got shape " + shape + ")");
  }
  return a;
}

Placement placement_from(const py::sequence& position, double heading) {
  if (position.size() != 2 && position.size() != 3) {
    throw std::invalid_argument("position must be (x, y) or (x, y, height) (got " + std::to_string(position.size()) +
                                " values)");
  }
  Placement p;
  p.x = position[0].cast<double>();
  p.y = position[1].cast<double>();
  if (position.size() == 3) p.height = position[2].cast<double>();
  p.heading = heading;
  return p;
}

}  // namespace

// A brain mode written in Python: any object with `name`, `priority`, `wants_control(p)`
// and `control(p, brain)` (millipede.BrainMode documents them). The step runs without the
// GIL; calls into the mode take it.
class PythonMode : public BrainMode {
 public:
  explicit PythonMode(py::object mode) : mode_(std::move(mode)) {
    name_ = py::str(mode_.attr("name"));
    priority_ = mode_.attr("priority").cast<int>();
  }
  ~PythonMode() override {
    py::gil_scoped_acquire gil;
    mode_ = py::object();
  }
  std::string name() const override { return name_; }
  int priority() const override { return priority_; }
  bool wants_control(const Perception& p) override {
    py::gil_scoped_acquire gil;
    return mode_.attr("wants_control")(p).cast<bool>();
  }
  void control(const Perception& p, BrainControl& brain) override {
    py::gil_scoped_acquire gil;
    mode_.attr("control")(p, py::cast(&brain, py::return_value_policy::reference));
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
  py::class_<BrainControl>(m, "BrainControl", "The door through which a brain mode steers.")
      .def("set_objective_turn", &BrainControl::set_objective_turn, py::arg("angle"),
           "Sets the objective turn [rad], + = left, relative to the head's heading now.")
      .def("uniform", &BrainControl::uniform, "A uniform number in [0, 1) from the world's seeded stream.")
      .def("set_backward", &BrainControl::set_backward, py::arg("backward"),
           "Walks backward (True: the legs push forward and swing back, the coordination rules "
           "mirrored) or forward (False). It stays so until changed.");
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
                        "read-only views into the simulation that change in place on every step.")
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
      .def("set_pinned", &Millipede::set_pinned, py::arg("node"), py::arg("pinned") = true,
           "Pins node `node` (0..N-1) where it is (it no longer moves), or frees it with pinned=False.")
      .def("is_pinned", &Millipede::pinned, py::arg("node"), "Whether node `node` is pinned.")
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
      .def("set_objective_turn", &Millipede::set_objective_turn, py::arg("angle"),
           "Sets the objective turn [rad], + = left, relative to the head's current heading: the head "
           "turns toward it at turn_speed while its legs swing; the body follows.")
      .def_property_readonly("objective_turn", &Millipede::objective_turn,
                             "What is left of the objective turn [rad], + = left.")
      .def_property("walking_backward", &Millipede::walking_backward, &Millipede::set_walking_backward,
                    "Whether it walks backward: every leg pushes forward and swings back, the "
                    "coordination rules mirrored; the head still steers. Default False (a brain "
                    "sets it through BrainControl.set_backward).")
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
                       "copies (the history grows), shaped (T, ...) with T samples.")
      .def_property_readonly("millipede", &Recorder::millipede, "Index of the recorded millipede.")
      .def_property_readonly("every", &Recorder::every, "Sampling interval [steps].")
      .def_property_readonly("samples", &Recorder::samples, "Number of samples T.")
      .def_property_readonly(
          "times", [copy](const Recorder& r) { return copy(r.times(), {static_cast<py::ssize_t>(r.samples())}); },
          "Sample times [s], (T,).")
      .def_property_readonly(
          "positions",
          [copy](const Recorder& r) {
            return copy(r.positions(), {static_cast<py::ssize_t>(r.samples()), r.segments(), 3});
          },
          "Node positions [m], (T, N, 3).")
      .def_property_readonly(
          "velocities",
          [copy](const Recorder& r) {
            return copy(r.velocities(), {static_cast<py::ssize_t>(r.samples()), r.segments(), 3});
          },
          "Node velocities [m/s], (T, N, 3).")
      .def_property_readonly(
          "headings",
          [copy](const Recorder& r) { return copy(r.headings(), {static_cast<py::ssize_t>(r.samples()), r.segments()}); },
          "Section headings [rad], (T, N).")
      .def_property_readonly(
          "leg_angles",
          [copy](const Recorder& r) {
            return copy(r.leg_angles(), {static_cast<py::ssize_t>(r.samples()), r.segments(), 2});
          },
          "Leg angles [rad], (T, N, 2).")
      .def_property_readonly(
          "leg_stance",
          [copy](const Recorder& r) {
            return copy(r.leg_stance(), {static_cast<py::ssize_t>(r.samples()), r.segments(), 2}).attr("astype")("bool");
          },
          "Leg states, (T, N, 2) bool, True = stance.")
      .def_property_readonly(
          "collisions",
          [copy](const Recorder& r) {
            return copy(r.leg_collisions(), {static_cast<py::ssize_t>(r.samples()), r.segments(), 2});
          },
          "Cumulative leg-leg contact onsets of each leg, (T, N, 2) int64.")
      .def("clear", &Recorder::clear, "Drops the samples taken so far.");

  py::class_<World>(m, "World",
                    "The simulated world: parameters, millipedes, time and the seeded random stream.")
      .def(py::init([](const std::optional<WorldParams>& params) { return World(params.value_or(WorldParams{})); }),
           py::arg("params") = py::none(),
           "Makes a world from WorldParams (the defaults if None); ValueError if they are invalid.")
      .def_property_readonly("params", &World::params, "The WorldParams it was made with (a copy).")
      .def(
          "add_millipede",
          [](World& w, const std::optional<MillipedeParams>& params, const py::sequence& position, double heading,
             bool random_legs, bool brain) {
            Placement pl = placement_from(position, heading);
            pl.random_legs = random_legs;
            pl.brain = brain;
            return &w.add_millipede(params.value_or(MillipedeParams{}), pl);
          },
          py::arg("params") = py::none(), py::arg("position") = py::make_tuple(0.0, 0.0), py::arg("heading") = 0.0,
          py::arg("random_legs") = false, py::arg("brain") = true,
          py::return_value_policy::reference_internal,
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
              out.append(py::cast(&w.millipede(i), py::return_value_policy::reference_internal, self));
            }
            return out;
          },
          "The millipedes, in insertion order (a new list of handles each time).")
      .def("step", &World::step, py::arg("n") = 1, py::call_guard<py::gil_scoped_release>(),
           "Advances n physics steps of dt (n >= 0), releasing the GIL meanwhile. Raises "
           "SimulationError if the run diverges; the world then keeps its last finite state. Do "
           "not use the world from another thread while it steps.")
      .def(
          "set_height_field",
          [](World& w, const py::object& heights, double spacing, const py::sequence& origin) {
            auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(heights);
            if (!a || a.ndim() != 2) throw std::invalid_argument("height_field.heights must be a 2-D array (ny, nx)");
            if (origin.size() != 2) throw std::invalid_argument("height_field.origin must be (x0, y0)");
            std::vector<double> h(a.data(), a.data() + a.size());
            w.set_height_field(h, static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)), spacing,
                               origin[0].cast<double>(), origin[1].cast<double>());
          },
          py::arg("heights"), py::arg("spacing"), py::arg("origin") = py::make_tuple(0.0, 0.0),
          "Sets a height-field terrain: heights [m] above ground_height, a 2-D array (ny, nx) with\n"
          "heights[j, i] at origin + (i, j) * spacing [m]; bilinear in between, flat beyond the edges.\n"
          "Only before any millipede is added. ValueError naming the field on a bad shape, NaN, ...")
      .def("ground_height_at", &World::ground_height_at, py::arg("x"), py::arg("y"),
           "Ground height at (x, y) [m] (the plane, or the terrain).")
      .def(
          "add_food",
          [](World& w, const py::sequence& position, double amount) {
            if (position.size() != 2) {
              throw std::invalid_argument("position must be (x, y) (got " + std::to_string(position.size()) + " values)");
            }
            return w.add_food(position[0].cast<double>(), position[1].cast<double>(), amount);
          },
          py::arg("position"), py::arg("amount") = 1.0,
          "Adds food at position (x, y) [m] with amount (> 0); returns its id. ValueError on NaN or amount <= 0.")
      .def_property_readonly("food", &World::food, "The food not eaten yet (copies), in id order.")
      .def_property_readonly("events", &World::events, "Everything that happened (copies): Event(time, kind, millipede, food).")
      .def("add_obstacle", &World::add_obstacle, py::arg("shape"),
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
          [](World& w, int millipede, int every, double seconds) { return &w.add_recorder(millipede, every, seconds); },
          py::arg("millipede") = 0, py::arg("every") = 10, py::arg("seconds") = 60.0,
          py::return_value_policy::reference_internal,
          "Starts recording millipede `millipede` every `every` steps (and now), in C++, with room "
          "reserved for `seconds` of simulated time. Returns a Recorder; it lives as long as the world.")
      .def_property_readonly("time", &World::time, "Simulated time [s] = step_count * dt.")
      .def_property_readonly("step_count", &World::step_count, "Number of steps taken since the world was made.")
      .def(
          "get_state", [](const World& w) { return py::bytes(w.get_state()); },
          "Everything needed to continue, as bytes: set_state(get_state()) in a world of the same "
          "configuration, then stepping, is bitwise identical to never stopping.")
      .def(
          "set_state", [](World& w, const py::bytes& blob) { w.set_state(std::string(blob)); }, py::arg("state"),
          "Restores a get_state() blob. The world must have the same configuration; otherwise "
          "ValueError naming the first difference, and nothing changes. Views stay valid.")
      .def("__repr__", [](const World& w) {
        return "<millipede.World t=" + std::to_string(w.time()) + " s, " + std::to_string(w.millipede_count()) +
               " millipedes, integrator=" + to_string(w.params().integrator) + ">";
      });
}

}  // namespace millipede::python
