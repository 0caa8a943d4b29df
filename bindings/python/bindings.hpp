#pragma once
// Shared declarations of the binding units, a file per exposed class or group. module.cpp
// calls the expose_* functions in the order below: a class is registered before any
// signature or default that names it.
#include <pybind11/pybind11.h>

#include <memory>

namespace millipede {
class BrainMode;
}

namespace millipede::python {
void expose_params(pybind11::module_& m);     // expose_params.cpp: the parameter structs and enums
void expose_shapes(pybind11::module_& m);     // expose_shapes.cpp: Box, Sphere, Cylinder, Mesh
void expose_brain(pybind11::module_& m);      // expose_brain.cpp: Perception, BrainControl
void expose_food(pybind11::module_& m);       // expose_world.cpp: Food, Event
void expose_millipede(pybind11::module_& m);  // expose_millipede.cpp: Energy, Millipede
void expose_recorder(pybind11::module_& m);   // expose_recorder.cpp: Recorder
void expose_profile(pybind11::module_& m);    // expose_profile.cpp: Profile, Memory
void expose_world(pybind11::module_& m);      // expose_world.cpp: World
void expose_batch(pybind11::module_& m);      // expose_batch.cpp: step_all, BatchError
void expose_geometry(pybind11::module_& m);   // expose_geometry.cpp: leg_geometry, headings_from_positions
void expose_rollout(pybind11::module_& m);    // expose_rollout.cpp: rollout's per-tick sample, observe, apply

// A brain mode written in Python (any object with name, priority, wants_control(p) and
// control(p, brain)) as the C++ BrainMode Millipede::add_brain_mode takes; TypeError naming
// what the object lacks (expose_brain.cpp).
std::shared_ptr<BrainMode> python_mode(pybind11::object mode);
// Whether `mode` is a brain mode written in Python (one python_mode made).
bool is_python_mode(const BrainMode& mode);
}  // namespace millipede::python
