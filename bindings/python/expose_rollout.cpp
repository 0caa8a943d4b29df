// The per-tick work of millipede.rollout over many worlds in one call each: reading the
// driven millipedes into a sample's slots, gathering a policy's observation, applying a
// tick's controls. Done in Python, world by world, it was ~10% of a 64-world rollout on one
// thread, and that share does not shrink with more threads (benchmarks/rollout_throughput.py).
// Internal (underscored): millipede/rollout.py checks every argument before calling these.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <millipede/millipede.hpp>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;

namespace millipede::python {

namespace {

// The Millipede (or World) objects of a list, borrowed from it (the caller keeps the list).
template <class T>
std::vector<T*> pointers(const py::list& list, const char* what) {
  std::vector<T*> out;
  out.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!py::isinstance<T>(list[i])) {
      throw py::type_error(std::string(what) + "[" + std::to_string(i) + "] must be a " + what + " (got " +
                           convert::describe(list[i]) + ")");
    }
    out.push_back(list[i].cast<T*>());
  }
  return out;
}

// A writable C-contiguous array of T whose shape is `shape`; TypeError/ValueError naming it.
template <class T>
T* slots(const py::object& object, const std::vector<py::ssize_t>& shape, const char* name) {
  if (!py::isinstance<py::array>(object)) throw py::type_error(std::string(name) + " must be a numpy array");
  auto a = py::reinterpret_borrow<py::array>(object);
  if (!a.dtype().is(py::dtype::of<T>()) || !(a.flags() & py::array::c_style) || !a.writeable()) {
    throw py::type_error(std::string(name) + " must be a writable C-contiguous array of " +
                         std::string(py::str(py::dtype::of<T>())));
  }
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t d = 0; ok && d < shape.size(); ++d) ok = shape[d] < 0 || a.shape(d) == shape[d];
  if (!ok) throw std::invalid_argument(std::string(name) + " has the wrong shape");
  return static_cast<T*>(a.mutable_data());
}

// Writes sample `s` of every world w: time[w, s], positions[w, s, :n], ... (n the millipede's
// segments; the rest of the row is left as it is). Returns the brain modes' names.
py::list sample(const py::list& world_list, const py::list& handle_list, py::ssize_t s, const py::dict& out) {
  const auto worlds = pointers<World>(world_list, "World");
  const auto handles = pointers<Millipede>(handle_list, "Millipede");
  const auto W = static_cast<py::ssize_t>(handles.size());
  if (static_cast<py::ssize_t>(worlds.size()) != W)
    throw std::invalid_argument("worlds and millipedes differ in count");
  auto time = py::reinterpret_borrow<py::array>(out["time"]);
  if (time.ndim() != 2 || time.shape(0) != W || s < 0 || s >= time.shape(1)) {
    throw std::invalid_argument("sample index out of range");
  }
  const py::ssize_t S = time.shape(1);
  auto positions = py::reinterpret_borrow<py::array>(out["positions"]);
  if (positions.ndim() != 4) throw std::invalid_argument("positions must be (W, S, N, 3)");
  const py::ssize_t N = positions.shape(2);
  double* t = slots<double>(out["time"], {W, S}, "time");
  double* x = slots<double>(out["positions"], {W, S, N, 3}, "positions");
  double* v = slots<double>(out["velocities"], {W, S, N, 3}, "velocities");
  double* h = slots<double>(out["headings"], {W, S, N}, "headings");
  double* a = slots<double>(out["leg_angles"], {W, S, N, 2}, "leg_angles");
  bool* st = slots<bool>(out["leg_stance"], {W, S, N, 2}, "leg_stance");
  double* e = slots<double>(out["energies"], {W, S, 5}, "energies");
  double* g = slots<double>(out["gear"], {W, S}, "gear");
  py::list modes;
  for (py::ssize_t w = 0; w < W; ++w) {
    const Millipede& m = *handles[w];
    const py::ssize_t n = m.segments();
    if (n > N) throw std::invalid_argument("a millipede has more nodes than the sample's rows");
    const py::ssize_t row = w * S + s;
    t[row] = worlds[w]->time();
    std::copy_n(m.positions_data(), 3 * n, x + row * N * 3);
    std::copy_n(m.velocities_data(), 3 * n, v + row * N * 3);
    std::copy_n(m.headings_data(), n, h + row * N);
    if (m.has_legs()) {
      std::copy_n(m.leg_angles_data(), 2 * n, a + row * N * 2);
      const std::uint8_t* stance = m.leg_stance_data();
      for (py::ssize_t k = 0; k < 2 * n; ++k) st[row * N * 2 + k] = stance[k] != 0;
    }
    const Energy en = m.energy();
    const double parts[5] = {en.kinetic, en.spring, en.gravity, en.ground, en.legs};
    std::copy_n(parts, 5, e + row * 5);
    g[row] = m.gear();
    modes.append(m.brain_mode());
  }
  return modes;
}

// What a policy sees at a tick, every field an array over the worlds (rollout.Observation's,
// but brain_mode, which it reads only when asked: a string per world).
py::dict observe(const py::list& world_list, const py::list& handle_list) {
  const auto worlds = pointers<World>(world_list, "World");
  const auto handles = pointers<Millipede>(handle_list, "Millipede");
  const auto W = static_cast<py::ssize_t>(handles.size());
  if (static_cast<py::ssize_t>(worlds.size()) != W)
    throw std::invalid_argument("worlds and millipedes differ in count");
  py::array_t<double> time(W), heading(W), gear(W), objective(W), food_bearing(W), food_distance(W), lmr(W),
      home_bearing(W), home_distance(W), position({W, py::ssize_t{3}}), touch_distance({W, py::ssize_t{2}});
  py::array_t<bool> backward(W), smells(W), touch({W, py::ssize_t{2}});
  for (py::ssize_t w = 0; w < W; ++w) {
    const Millipede& m = *handles[w];
    time.mutable_at(w) = worlds[w]->time();
    for (int k = 0; k < 3; ++k) position.mutable_at(w, k) = m.positions_data()[k];
    heading.mutable_at(w) = m.headings_data()[0];
    gear.mutable_at(w) = m.gear();
    objective.mutable_at(w) = m.objective_turn();
    backward.mutable_at(w) = m.walking_backward();
    const Perception none{};  // all zero: what a creature without a brain reports
    const Perception& p = m.has_brain() ? m.perception() : none;
    smells.mutable_at(w) = p.smells_food;
    food_bearing.mutable_at(w) = p.food_bearing;
    food_distance.mutable_at(w) = p.food_distance;
    lmr.mutable_at(w) = p.left_minus_right;
    home_bearing.mutable_at(w) = p.home_bearing;
    home_distance.mutable_at(w) = p.home_distance;
    for (int k = 0; k < 2; ++k) {
      touch.mutable_at(w, k) = p.touch[k];
      touch_distance.mutable_at(w, k) = p.touch_distance[k];
    }
  }
  py::dict d;
  d["time"] = time, d["position"] = position, d["heading"] = heading, d["gear"] = gear;
  d["objective_turn"] = objective, d["walking_backward"] = backward;
  d["smells_food"] = smells, d["food_bearing"] = food_bearing, d["food_distance"] = food_distance;
  d["left_minus_right"] = lmr, d["touch"] = touch, d["touch_distance"] = touch_distance;
  d["home_bearing"] = home_bearing, d["home_distance"] = home_distance;
  return d;
}

// A (W,) float64 or bool array of a control, or none.
template <class T>
const T* control(const py::object& object, py::ssize_t W, const char* name) {
  if (object.is_none()) return nullptr;
  return slots<T>(object, {W}, name);
}

// Applies one tick's controls to each millipede: a NaN turn or gear leaves it as it is.
void apply(const py::list& handle_list, const py::object& turn_arg, const py::object& gear_arg,
           const py::object& backward_arg) {
  const auto handles = pointers<Millipede>(handle_list, "Millipede");
  const auto W = static_cast<py::ssize_t>(handles.size());
  const double* turn = control<double>(turn_arg, W, "turn");
  const double* gear = control<double>(gear_arg, W, "gear");
  const bool* backward = control<bool>(backward_arg, W, "backward");
  for (py::ssize_t w = 0; w < W; ++w) {
    if (turn && !std::isnan(turn[w])) handles[w]->set_objective_turn(turn[w]);
  }
  for (py::ssize_t w = 0; w < W; ++w) {
    if (gear && !std::isnan(gear[w])) handles[w]->set_gear(gear[w]);
  }
  for (py::ssize_t w = 0; w < W; ++w) {
    if (backward) handles[w]->set_walking_backward(backward[w]);
  }
}

// The Forage env's observation of each world's millipede (millipede/envs.py's module
// docstring, OBSERVATION_PARTS' order) into out[w, :], clipped to [low, high]; its shaping
// potential into potential[w]; the count of the world's "ate" events so far into events[w]. One function
// for Forage (one world) and ForageVector (all at once), so the two give the same bits.
void forage_observe(const py::list& world_list, const py::list& handle_list, const py::object& low_arg,
                    const py::object& high_arg, const py::object& out_arg, const py::object& potential_arg,
                    const py::object& events_arg) {
  constexpr py::ssize_t kSize = 15;
  const auto worlds = pointers<World>(world_list, "World");
  const auto handles = pointers<Millipede>(handle_list, "Millipede");
  const auto W = static_cast<py::ssize_t>(handles.size());
  if (static_cast<py::ssize_t>(worlds.size()) != W)
    throw std::invalid_argument("worlds and millipedes differ in count");
  const double* low = slots<double>(low_arg, {kSize}, "low");
  const double* high = slots<double>(high_arg, {kSize}, "high");
  double* out = slots<double>(out_arg, {W, kSize}, "out");
  double* potential = slots<double>(potential_arg, {W}, "potential");
  std::int64_t* events = slots<std::int64_t>(events_arg, {W}, "events");
  for (py::ssize_t w = 0; w < W; ++w) {
    const Millipede& m = *handles[w];
    const MillipedeParams& q = m.params();
    const Perception none{};
    const Perception& p = m.has_brain() ? m.perception() : none;
    const bool smelled = p.smells_food;
    const double heading = m.headings_data()[0];
    const double* v = m.velocities_data();
    const double along =
        (v[0] * std::cos(heading) + v[1] * std::sin(heading)) / (static_cast<double>(q.segments) * q.segment_length);
    double stance = 1.0;
    if (m.has_legs()) {
      const std::uint8_t* st = m.leg_stance_data();
      std::int64_t planted = 0;
      for (int k = 0; k < 2 * m.segments(); ++k) planted += st[k] != 0;
      stance = static_cast<double>(planted) / static_cast<double>(2 * q.segments);
    }
    const double values[kSize] = {
        p.touch[0] ? 1.0 : 0.0,
        p.touch[1] ? 1.0 : 0.0,
        p.touch_distance[0] / q.antenna_length,
        p.touch_distance[1] / q.antenna_length,
        smelled ? 1.0 : 0.0,
        smelled ? p.food_bearing / M_PI : 0.0,
        smelled && q.smell_range > 0 ? p.food_distance / q.smell_range : 1.0,
        std::tanh(p.left_minus_right),
        p.objective_turn / M_PI,
        along,
        stance,
        m.walking_backward() ? 1.0 : 0.0,
        m.gear(),
        p.home_bearing / M_PI,
        p.home_distance,
    };
    for (py::ssize_t k = 0; k < kSize; ++k) {
      // as numpy's clip: NaN stays NaN
      const double x = values[k];
      out[w * kSize + k] = std::isnan(x) ? x : std::min(std::max(x, low[k]), high[k]);
    }
    const double r = q.smell_range;
    potential[w] = smelled && r > 0 ? -std::min(p.food_distance / r, 1.0) : -1.0;
    std::int64_t ate = 0;
    for (const Event& e : worlds[w]->events()) ate += e.kind == "ate";
    events[w] = ate;
  }
}

}  // namespace

void expose_rollout(py::module_& m) {
  m.def("_forage_observe", &forage_observe, py::arg("worlds"), py::arg("millipedes"), py::arg("low"), py::arg("high"),
        py::arg("out"), py::arg("potential"), py::arg("events"),
        "Internal (millipede.envs): the Forage observation of each world's millipede into out (W, 15)\n"
        "float64, clipped to low and high (15,); the shaping potential into potential (W,) float64;\n"
        "the count of each world's \"ate\" events so far into events (W,) int64.");
  m.def("_rollout_sample", &sample, py::arg("worlds"), py::arg("millipedes"), py::arg("sample"), py::arg("out"),
        "Internal (millipede.rollout): writes sample `sample` of each world's millipede into the\n"
        "Trajectory arrays of `out` (a dict: time, positions, velocities, headings, leg_angles,\n"
        "leg_stance, energies, gear); returns the brain modes' names.");
  m.def("_rollout_observe", &observe, py::arg("worlds"), py::arg("millipedes"),
        "Internal (millipede.rollout): a policy's observation of each world's millipede, a dict\n"
        "of arrays over the worlds (rollout.Observation's fields).");
  m.def("_rollout_apply", &apply, py::arg("millipedes"), py::arg("turn"), py::arg("gear"), py::arg("backward"),
        "Internal (millipede.rollout): applies one tick's controls, (W,) arrays or None each\n"
        "(turn [rad] and gear [duty] float64, NaN: unchanged; backward bool).");
}

}  // namespace millipede::python
