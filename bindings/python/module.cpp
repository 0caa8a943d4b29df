// millipede._core: the compiled core. The package millipede re-exports its names.
#include <millipede/millipede.hpp>

#include "bindings.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "The compiled core of millipede (use the package `millipede`, which re-exports it).";
  m.attr("__version__") = millipede::version;

  // SimulationError: a RuntimeError that says when and where the run diverged. The type
  // object is kept for the process's lifetime (never released), so the translator can
  // use it at any time without touching a Python object during finalisation.
  static PyObject* simulation_error =
      PyErr_NewExceptionWithDoc("millipede._core.SimulationError",
                                "A step produced a non-finite or runaway state. The world is left "
                                "at its last finite state (the failing step is rolled back). "
                                "Attributes: time [s] of that state, millipede (index), node "
                                "(index, -1 if none in particular).",
                                PyExc_RuntimeError, nullptr);
  m.add_object("SimulationError", py::handle(simulation_error).inc_ref());
  static PyObject* in_use_error =
      PyErr_NewExceptionWithDoc("millipede._core.WorldInUseError",
                                "A world was used while it is being stepped: from a second thread, or "
                                "from inside its own step (a brain mode that steps or changes its "
                                "world). The refused call changed nothing.",
                                PyExc_RuntimeError, nullptr);
  m.add_object("WorldInUseError", py::handle(in_use_error).inc_ref());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const millipede::SimulationError& e) {
      py::object err = py::reinterpret_steal<py::object>(PyObject_CallFunction(simulation_error, "s", e.what()));
      if (!err) return;  // the call set its own error
      err.attr("time") = e.time();
      err.attr("millipede") = e.millipede();
      err.attr("node") = e.node();
      PyErr_SetObject(simulation_error, err.ptr());
    } catch (const millipede::WorldInUseError& e) {
      PyErr_SetString(in_use_error, e.what());
    }
  });

  m.def(
      "backends",
      [] {
        py::list names;
        for (const auto& b : millipede::available_backends()) names.append(b);
        return names;
      },
      "Names of the mechanics backends this build has (WorldParams.backend), 'native' first; "
      "'bullet' only where Bullet was found at build time.");
  millipede::python::expose_params(m);
  millipede::python::expose_shapes(m);
  millipede::python::expose_brain(m);
  millipede::python::expose_food(m);
  millipede::python::expose_millipede(m);
  millipede::python::expose_recorder(m);
  millipede::python::expose_profile(m);
  millipede::python::expose_world(m);
  millipede::python::expose_batch(m);
  millipede::python::expose_geometry(m);
  millipede::python::expose_rollout(m);
}
