// World (and the Food and Events it holds). step(n) and run(seconds) release the GIL.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <millipede/millipede.hpp>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

namespace millipede::python {

namespace {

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
    throw py::type_error(std::string(field) + " must be a " +
                         py::str(py::type::of<P>().attr("__name__")).cast<std::string>() + " or None (got " +
                         convert::describe(v) + ")");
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

using WorldClass = py::class_<World>;

// Making a world, adding millipedes, stepping.
void world_stepping(WorldClass& cls) {
  cls.def(py::init([](const py::object& params) { return World(params_or_default<WorldParams>(params, "params")); }),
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
          [](World& w, const py::object& seconds) {
            step_answering_signals(w, w.steps_for(convert::to_double(seconds, "seconds")));
          },
          py::arg("seconds"),
          "Advances by `seconds` of simulated time [s] (finite, >= 0): round(seconds / dt) steps,\n"
          "as step() does (GIL released, Ctrl-C answered, SimulationError on divergence).")
      .def(
          "steps_for",
          [](const World& w, const py::object& seconds) { return w.steps_for(convert::to_double(seconds, "seconds")); },
          py::arg("seconds"), "The number of steps run(seconds) takes: round(seconds / dt).")
      .def_property_readonly("stepping", &World::stepping, "Whether the world is being stepped now (by any thread).");
}

// The terrain, food, obstacles and recorders.
void world_contents(WorldClass& cls) {
  cls.def(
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
            throw py::type_error("shape must be a Box, Sphere, Cylinder or Mesh (got " + convert::describe(shape) +
                                 ")");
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
          "origin (x0, y0) [m]), or None.");
}

// Time, profiling, memory and the state blob.
void world_state(WorldClass& cls) {
  cls.def_property_readonly("food_added", &World::food_added,
                            "Every food source ever added, eaten or not (copies), in id order.")
      .def_property_readonly("time", &World::time, "Simulated time [s] = step_count * dt.")
      .def_property_readonly("step_count", &World::step_count, "Number of steps taken since the world was made.")
      .def_property(
          "profiling", &World::profiling,
          [](World& w, const py::object& on) { w.set_profiling(convert::to_bool(on, "profiling")); },
          "Whether the per-stage timers of World.profile run (a bool; default False: the clock reads\n"
          "cost ~7% of a step of one 20-segment creature). Turning it on resets the profile; turning\n"
          "it off keeps what it measured.")
      .def_property_readonly("profile", &World::profile,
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

}  // namespace

void expose_food(py::module_& m) {
  py::class_<Food>(m, "Food", "A food source: id, position (x, y) [m], amount.")
      .def_readonly("id", &Food::id, "Id given by World.add_food.")
      .def_property_readonly(
          "position", [](const Food& f) { return py::make_tuple(f.x, f.y); }, "(x, y) [m].")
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
        return "Event(time=" + std::to_string(e.time) + ", kind='" + e.kind +
               "', millipede=" + std::to_string(e.millipede) + ", food=" + std::to_string(e.food) + ")";
      });
}

void expose_world(py::module_& m) {
  WorldClass cls(m, "World", "The simulated world: parameters, millipedes, time and the seeded random stream.");
  world_stepping(cls);
  world_contents(cls);
  world_state(cls);
}

}  // namespace millipede::python
