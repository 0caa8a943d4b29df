#pragma once
// Shared declarations of the binding units; the tree mirrors cpp/include/millipede/.
#include <pybind11/pybind11.h>

namespace millipede::python {
void expose_params(pybind11::module_& m);
void expose_shapes(pybind11::module_& m);
void expose_world(pybind11::module_& m);
void expose_batch(pybind11::module_& m);
}  // namespace millipede::python
