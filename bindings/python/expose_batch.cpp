// step_all: many worlds on a pool of C++ threads, the GIL released. The calling thread
// polls for Ctrl-C (PyErr_CheckSignals) while it waits; single worlds' failures come back
// as one BatchError listing them, each with its own Python exception.
#include <pybind11/stl.h>

#include <millipede/millipede.hpp>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

namespace millipede::python {

namespace {

// The Python error set now, taken out of the interpreter as an object with its traceback
// (the error indicator is cleared). The GIL must be held.
py::object fetch_error() {
  PyObject *type = nullptr, *value = nullptr, *trace = nullptr;
  PyErr_Fetch(&type, &value, &trace);
  PyErr_NormalizeException(&type, &value, &trace);
  if (trace) PyException_SetTraceback(value, trace);
  Py_XDECREF(type);
  Py_XDECREF(trace);
  return py::reinterpret_steal<py::object>(value);
}

// The Python exception a C++ exception_ptr stands for, through pybind11's translators
// (SimulationError, ValueError, a brain mode's own exception, ...). GIL held.
py::object to_python(const std::exception_ptr& p) {
  try {
    std::rethrow_exception(p);
  } catch (py::error_already_set& e) {
    return e.value();
  } catch (...) {
    py::detail::try_translate_exceptions();
  }
  return fetch_error();
}

}  // namespace

void expose_batch(py::module_& m) {
  // kept for the process's lifetime, as SimulationError
  static PyObject* batch_error =
      PyErr_NewExceptionWithDoc("millipede._core.BatchError",
                                "Some worlds of a step_all batch failed; every other world ran its time. Attributes: "
                                "errors, a list of (index, exception) in batch order (the exception is what the world "
                                "alone would have raised: SimulationError, ...); __cause__ is the first of them.",
                                PyExc_RuntimeError, nullptr);
  m.add_object("BatchError", py::handle(batch_error).inc_ref());

  m.def(
      "step_all",
      [](const py::object& sequence, const py::object& seconds_arg, const py::object& threads) {
        // the worlds, each held by a reference of our own while the GIL is released (another
        // thread may drop the caller's)
        if (!py::isinstance<py::sequence>(sequence) || py::isinstance<py::str>(sequence)) {
          throw py::type_error("step_all: worlds must be a sequence of World (got " +
                               std::string(py::str(py::type::of(sequence).attr("__name__"))) + ")");
        }
        const py::tuple keep(sequence);
        std::vector<World*> worlds;
        worlds.reserve(keep.size());
        for (std::size_t i = 0; i < keep.size(); ++i) {
          if (!py::isinstance<World>(keep[i])) {
            throw py::type_error("step_all: worlds[" + std::to_string(i) + "] must be a World (got " +
                                 convert::describe(keep[i]) + ")");
          }
          worlds.push_back(keep[i].cast<World*>());
        }
        const double seconds = convert::to_double(seconds_arg, "step_all: seconds");
        BatchOptions options;
        options.threads = threads.is_none() ? 0 : convert::to_int(threads, "step_all: threads");
        py::object interrupt;  // a KeyboardInterrupt (or a signal handler's error) caught while polling
        options.cancel = [&interrupt]() {
          py::gil_scoped_acquire gil;
          if (PyErr_CheckSignals() == 0) return false;
          interrupt = fetch_error();
          return true;
        };
        BatchResult r;
        {
          py::gil_scoped_release release;
          r = run_batch(worlds, seconds, options);
        }
        options.cancel = nullptr;
        if (interrupt) {
          PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(interrupt.ptr())), interrupt.ptr());
          throw py::error_already_set();
        }
        if (r.failures.empty()) return;
        py::list errors;
        for (const auto& f : r.failures) errors.append(py::make_tuple(f.index, to_python(f.error)));
        const std::string message = BatchError(r.failures, worlds.size()).what();
        py::object err = py::reinterpret_steal<py::object>(PyObject_CallFunction(batch_error, "s", message.c_str()));
        if (!err) throw py::error_already_set();
        err.attr("errors") = errors;
        PyException_SetCause(err.ptr(), py::object(errors[0].cast<py::tuple>()[1]).release().ptr());
        PyErr_SetObject(batch_error, err.ptr());
        throw py::error_already_set();
      },
      py::arg("worlds"), py::arg("seconds"), py::arg("threads") = py::none(),
      "Advances every world of `worlds` (a sequence of World) by `seconds` [s] of simulated\n"
      "time on a pool of `threads` C++ worker threads (None, the default: one per core; never\n"
      "more than there are worlds), the GIL released. Each world is run by one thread for the\n"
      "whole time, so each ends bitwise where World.run(seconds) alone would leave it, whatever\n"
      "the thread count.\n\n"
      "A world that fails does not stop the others: every world runs its time, then BatchError\n"
      "lists the failed ones (.errors: [(index, exception)]; a world another thread is stepping\n"
      "fails with WorldInUseError, untouched). Ctrl-C: no further world is started, the ones\n"
      "being stepped stop within 1000 steps at a step boundary, then KeyboardInterrupt.\n"
      "ValueError (nothing stepped) if seconds < 0 or not finite, threads < 0, or a world\n"
      "appears twice.");
}

}  // namespace millipede::python
