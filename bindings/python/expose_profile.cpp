// Profile and Memory: where a world's time went (World.profile) and what it holds in memory
// (World.memory).
#include <pybind11/stl.h>

#include <millipede/millipede.hpp>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

namespace millipede::python {

namespace {

void expose_profile_timers(py::module_& m) {
  py::class_<Profile>(m, "Profile",
                      "Where World.step's time went (like Box2D's b2Profile): seconds of the steady clock\n"
                      "(wall time of the stepping thread) in each stage of a step (in the order they run: checkpoint,\n"
                      "index, control, near, legs, mechanics, headings, check, other; legless once per call),\n"
                      "summed over the steps taken\n"
                      "while World.profiling is on, since it was turned on or World.reset_profile() was called.")
      .def_readonly("checkpoint", &Profile::checkpoint,
                    "Stage checkpoint: the rollback's checkpoint, the copies of the state it keeps [s].")
      .def_readonly("index", &Profile::index,
                    "Stage index: the bodies' bounding boxes and the grid over them (two or more bodies) [s].")
      .def_readonly("control", &Profile::control, "Stage control: perception and the brains, on control ticks [s].")
      .def_readonly("near", &Profile::near, "Stage near: the obstacles near each body [s].")
      .def_readonly("legs", &Profile::legs,
                    "Stage legs: the coordination rules, swing motion, touch-downs and lift-offs [s].")
      .def_readonly("mechanics", &Profile::mechanics,
                    "Stage mechanics: the backend's step, whole (loads + solve + update, and the contacts between\n"
                    "bodies) [s].")
      .def_readonly("loads", &Profile::loads,
                    "Mechanics: loads and their Jacobians (native backend; 0 under Bullet) [s].")
      .def_readonly("solve", &Profile::solve, "Mechanics: the integrator (native backend; 0 under Bullet) [s].")
      .def_readonly("update", &Profile::update,
                    "Mechanics: planted legs after the integration (native backend; 0 under Bullet) [s].")
      .def_readonly("headings", &Profile::headings, "Stage headings: headings and obstacle hits [s].")
      .def_readonly("check", &Profile::check, "Stage check: the divergence check [s].")
      .def_readonly("other", &Profile::other, "Stage other: eating and the recorders [s].")
      .def_readonly("legless", &Profile::legless,
                    "Stage legless: the headings of legless bodies, once per step(n) call [s].")
      .def_readonly("step", &Profile::step, "All of World.step (the stages above and the rest) [s].")
      .def_readonly("steps", &Profile::steps, "Steps taken while profiling.")
      .def_readonly(
          "resolves", &Profile::resolves,
          "Mechanics: solves of a body's step repeated while profiling (native backend): a speculative obstacle\n"
          "contact that the node did not reach, or whose force would pull, taken out, or one the prediction\n"
          "withheld that the node did not leave put in, and the step solved again (MODEL.md 5).")
      .def_readonly("motor_capped", &Profile::motor_capped,
                    "Mechanics: leg-steps whose motor was at its torque limit while profiling (Bullet backend: the\n"
                    "hinge motor's impulse at motor_torque_limit dt, off the joint limits; 0 under native), out of\n"
                    "steps x legs (MODEL.md 9).")
      .def(
          "as_dict",
          [](const Profile& p) {
            py::dict d;
            d["checkpoint"] = p.checkpoint, d["index"] = p.index;
            d["control"] = p.control, d["near"] = p.near, d["legs"] = p.legs, d["mechanics"] = p.mechanics;
            d["loads"] = p.loads, d["solve"] = p.solve, d["update"] = p.update, d["headings"] = p.headings;
            d["check"] = p.check, d["other"] = p.other, d["legless"] = p.legless, d["step"] = p.step;
            d["steps"] = p.steps, d["resolves"] = p.resolves, d["motor_capped"] = p.motor_capped;
            return d;
          },
          "The timers as a dict {name: seconds} (and the counts 'steps', 'resolves' and 'motor_capped').")
      .def("__repr__", [](const Profile& p) {
        auto f = [](double v) { return std::to_string(v); };
        return "Profile(steps=" + std::to_string(p.steps) + ", resolves=" + std::to_string(p.resolves) +
               ", step=" + f(p.step) + ", checkpoint=" + f(p.checkpoint) + ", index=" + f(p.index) +
               ", control=" + f(p.control) + ", near=" + f(p.near) + ", legs=" + f(p.legs) +
               ", mechanics=" + f(p.mechanics) + " (loads=" + f(p.loads) + ", solve=" + f(p.solve) +
               ", update=" + f(p.update) + "), headings=" + f(p.headings) + ", check=" + f(p.check) +
               ", legless=" + f(p.legless) + ", other=" + f(p.other) + ")";
      });
}

void expose_memory(py::module_& m) {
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
}

}  // namespace

void expose_profile(py::module_& m) {
  expose_profile_timers(m);
  expose_memory(m);
}

}  // namespace millipede::python
