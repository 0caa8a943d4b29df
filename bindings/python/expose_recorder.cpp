// Recorder: a millipede's history, kept in C++; its arrays reach Python as copies.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <millipede/millipede.hpp>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

namespace millipede::python {

void expose_recorder(py::module_& m) {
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
          "times",
          [copy](const Recorder& r) {
            r.check_idle("Recorder");
            return copy(r.times(), {static_cast<py::ssize_t>(r.samples())});
          },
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
            r.check_idle("Recorder");
            return copy(r.headings(), {static_cast<py::ssize_t>(r.samples()), r.segments()});
          },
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
            return copy(r.leg_stance(), {static_cast<py::ssize_t>(r.samples()), r.segments(), 2})
                .attr("astype")("bool");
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
}

}  // namespace millipede::python
