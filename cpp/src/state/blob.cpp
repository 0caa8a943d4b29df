// The state blob: World::get_state and World::set_state (millipede/world.hpp).
#include "millipede/world.hpp"

#include <cmath>
#include <cstring>
#include <type_traits>

#include "util/crc32c.hpp"
#include "util/in_use.hpp"
#include "util/state_io.hpp"
#include "util/validate.hpp"
#include "world_impl.hpp"

namespace millipede {

// ---------------------------------------------------------------------------------------
// state blob

namespace {
constexpr char kMagic[4] = {'M', 'L', 'P', 'D'};
// 13: MillipedeParams.pair_lift; 12: MillipedeParams.turn_clearance, turn_gear, turn_gear_angle, gear_shift_rate; the gear set; 11: MillipedeParams.gear_rules_from, gear_rules_full, fast_sense_fraction, fast_heading_link; 10: MillipedeParams.turn_radius (and follow_walls' default); 9: MillipedeParams.foot_slip and rule_timing; 8: WorldParams.implicit_bending; bdf2's history; the gear,
// wave, pairing
constexpr std::uint32_t kFormat = 13;
constexpr std::uint32_t kByteOrder = 0x01020304;

void put_nodes(BlobWriter& w, const std::vector<Eigen::Vector3d>& v) {
  w.put_bytes(v.front().data(), v.size() * sizeof(Eigen::Vector3d));
}

template <class T>
void put_array(BlobWriter& w, const std::vector<T>& v) {
  w.put_bytes(v.data(), v.size() * sizeof(T));
}

template <class T>
void get_array(BlobReader& r, std::vector<T>& v) {
  r.get_bytes(v.data(), v.size() * sizeof(T));
}

void put_terrain(BlobWriter& w, const GroundModel& g) {
  w.put(g.nx), w.put(g.ny), w.put(g.spacing), w.put(g.x0), w.put(g.y0);
  w.put_bytes(g.field.data(), g.field.size() * sizeof(double));
}

void put_obstacles(BlobWriter& w, const ObstacleSet& obstacles) {
  w.put(static_cast<std::uint32_t>(obstacles.size()));
  for (int id = 0; id < obstacles.size(); ++id) {
    const Shape& s = obstacles.shape(id);
    w.put(static_cast<std::uint32_t>(s.index()));
    auto vec = [&](const Eigen::Vector3d& v) { w.put_bytes(v.data(), 3 * sizeof(double)); };
    if (const auto* b = std::get_if<Box>(&s)) {
      vec(b->center), vec(b->half_extents), w.put(b->yaw);
    } else if (const auto* sp = std::get_if<Sphere>(&s)) {
      vec(sp->center), w.put(sp->radius);
    } else if (const auto* c = std::get_if<Cylinder>(&s)) {
      vec(c->center), w.put(c->radius), w.put(c->height);
    } else {
      const auto& m = std::get<Mesh>(s);
      w.put(static_cast<std::uint32_t>(m.vertices.rows())), w.put(static_cast<std::uint32_t>(m.triangles.rows()));
      w.put_bytes(m.vertices.data(), static_cast<std::size_t>(m.vertices.size()) * sizeof(double));
      w.put_bytes(m.triangles.data(), static_cast<std::size_t>(m.triangles.size()) * sizeof(int));
    }
  }
}

// A value read from a blob, refused unless it passes `ok` ("state: millipede 0:
// legs.stance[3] is 2 in the blob: must be 0 or 1").
template <class T, class Ok>
void expect(const std::string& where, const char* name, std::size_t i, const T& v, Ok ok, const char* rule) {
  if (ok(v)) return;
  std::string value;
  if constexpr (std::is_same_v<T, std::uint8_t>)
    value = std::to_string(static_cast<int>(v));
  else
    value = check::show(v);
  throw std::invalid_argument("state: " + where + name + (i == std::size_t(-1) ? "" : "[" + std::to_string(i) + "]") +
                              " is " + value + " in the blob: " + rule);
}
const auto kFinite = [](double v) { return std::isfinite(v); };
const auto kBool = [](std::uint8_t v) { return v <= 1; };

// The parts of a creature's state (CreatureState::visit) in a blob: each written
// as it is, and read back checked, naming what is wrong ("millipede 0: legs.stance[3]").
void put_part(BlobWriter& w, const BodyState& s) {
  put_nodes(w, s.x);
  put_nodes(w, s.v);
  w.put_bytes(s.heading.data(), s.heading.size() * sizeof(double));
}
void put_part(BlobWriter& w, const LegState& l) {
  LegState::visit(l, [&](const auto& v) { put_array(w, v); });
  w.put(l.objective);
  w.put(l.backward);
  w.put(l.push_speed);
  w.put(l.swing_speed);
  w.put(l.gear_set);
}
void put_part(BlobWriter& w, const BrainState& b) {
  BrainState::each(b, [&](const auto& v) { w.put(v); });
}
// bdf2's history: nothing under the other integrators (their blobs are as before)
void put_part(BlobWriter& w, const BodyHistory& h) {
  if (h.dx.empty()) return;
  w.put(h.valid);
  put_nodes(w, h.dx);
  put_nodes(w, h.dv);
}
void put_part(BlobWriter& w, bool b) { w.put(static_cast<std::uint8_t>(b)); }
void put_part(BlobWriter& w, std::int64_t v) { w.put(v); }

void get_part(BlobReader& r, BodyState& s, const std::string& where) {
  r.get_bytes(s.x.front().data(), s.x.size() * sizeof(Eigen::Vector3d));
  r.get_bytes(s.v.front().data(), s.v.size() * sizeof(Eigen::Vector3d));
  r.get_bytes(s.heading.data(), s.heading.size() * sizeof(double));
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      expect(where, "positions", i, s.x[i][c], kFinite, "must be finite");
      expect(where, "velocities", i, s.v[i][c], kFinite, "must be finite");
    }
    expect(where, "headings", i, s.heading[i], kFinite, "must be finite");
  }
}
void get_part(BlobReader& r, LegState& l, const std::string& at) {
  LegState::visit(l, [&](auto& v) { get_array(r, v); });
  l.objective = r.get<double>();
  l.backward = r.get<std::uint8_t>();
  l.push_speed = r.get<double>();
  l.swing_speed = r.get<double>();
  l.gear_set = r.get<double>();
  for (std::size_t j = 0; j < l.theta.size(); ++j) {
    expect(at, "theta", j, l.theta[j], kFinite, "must be finite");
    expect(at, "stance", j, l.stance[j], kBool, "must be 0 or 1");
    for (int c = 0; c < 3; ++c) expect(at, "anchor", j, l.anchor[j][c], kFinite, "must be finite");
    expect(at, "wait", j, l.wait[j], [](double v) { return v >= 0.0 && std::isfinite(v); }, "must be finite and >= 0");
    expect(at, "slipping", j, l.slipping[j], kBool, "must be 0 or 1");
    expect(at, "contact", j, l.contact[j], kBool, "must be 0 or 1");
    expect(at, "collisions", j, l.collisions[j], [](std::int64_t v) { return v >= 0; }, "must be >= 0");
    expect(at, "lift", j, l.lift[j], [](double v) { return v >= 0.0 && v <= 1.0; }, "must be in [0, 1]");
  }
  expect(at, "objective", std::size_t(-1), l.objective, kFinite, "must be finite");
  expect(at, "backward", std::size_t(-1), l.backward, kBool, "must be 0 or 1");
  // (finite and >= 0 here; read_creatures bounds them by the creature's own gear sum)
  auto speed = [](double v) { return v >= 0.0 && std::isfinite(v); };
  expect(at, "push_speed", std::size_t(-1), l.push_speed, speed, "must be finite and >= 0 rad/s");
  expect(at, "swing_speed", std::size_t(-1), l.swing_speed, speed, "must be finite and >= 0 rad/s");
  expect(
      at, "gear_set", std::size_t(-1), l.gear_set, [](double v) { return v >= 0.0 && v <= 1.0; },
      "must be a duty factor in [0, 1]");
}
void get_part(BlobReader& r, BrainState& b, const std::string& where) {
  BrainState::each(b, [&](auto& v) { v = r.get<std::decay_t<decltype(v)>>(); });
  BrainState::each(b, [&](const auto& v) {
    if constexpr (std::is_floating_point_v<std::decay_t<decltype(v)>>) {
      expect(where, "state", std::size_t(-1), v, kFinite, "must be finite");
    }
  });
  auto sign = [](std::int32_t v) { return v >= -1 && v <= 1; };
  expect(where, "avoiding", std::size_t(-1), b.avoiding, sign, "must be -1, 0 or 1");
  expect(where, "last_side", std::size_t(-1), b.last_side, sign, "must be -1, 0 or 1");
  expect(
      where, "backing", std::size_t(-1), b.backing, [](std::int32_t v) { return v == 0 || v == 1; }, "must be 0 or 1");
}
void get_part(BlobReader& r, BodyHistory& h, const std::string& where) {
  if (h.dx.empty()) return;
  h.valid = r.get<std::uint8_t>();
  expect(where, "valid", std::size_t(-1), h.valid, kBool, "must be 0 or 1");
  r.get_bytes(h.dx.front().data(), h.dx.size() * sizeof(Eigen::Vector3d));
  r.get_bytes(h.dv.front().data(), h.dv.size() * sizeof(Eigen::Vector3d));
  for (std::size_t i = 0; i < h.dx.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      expect(where, "dx", i, h.dx[i][c], kFinite, "must be finite");
      expect(where, "dv", i, h.dv[i][c], kFinite, "must be finite");
    }
  }
}
void get_part(BlobReader& r, bool& b, const std::string& where) {
  const auto v = r.get<std::uint8_t>();
  expect(where, "", std::size_t(-1), v, kBool, "must be 0 or 1");
  b = v != 0;
}
void get_part(BlobReader& r, std::int64_t& v, const std::string& where) {
  v = r.get<std::int64_t>();
  expect(where, "", std::size_t(-1), v, [](std::int64_t x) { return x >= 0; }, "must be >= 0");
}

}  // namespace

std::string World::get_state() const {
  UseGuard guard(impl_->user, "World.get_state", UseGuard::read);
  const Impl& w = *impl_;
  BlobWriter out;
  out.put_bytes(kMagic, 4);
  out.put(kFormat);
  out.put(kByteOrder);
  write_params(out, w.params);
  put_obstacles(out, w.obstacles);
  put_terrain(out, w.ground);
  out.put(static_cast<std::uint32_t>(w.creatures.size()));
  for (const auto& m : w.creatures) {
    write_params(out, m->internal().params);
    out.put_bytes(m->internal().model.pinned.data(), m->internal().model.pinned.size());
    out.put(static_cast<std::uint8_t>(m->internal().brain.enabled));
    out.put(static_cast<std::uint32_t>(m->internal().user_modes.size()));
  }
  out.put(w.steps);
  for (std::uint64_t s : w.rng.s) out.put(s);
  out.put(static_cast<std::int32_t>(w.next_food_id));
  out.put(static_cast<std::uint32_t>(w.food.size()));
  for (const Food& f : w.food) out.put(f.id), out.put(f.x), out.put(f.y), out.put(f.amount);
  out.put(static_cast<std::uint32_t>(w.events.size()));
  for (const Event& e : w.events) {
    out.put(e.time), out.put(e.millipede), out.put(e.food);
    out.put(static_cast<std::uint32_t>(e.kind.size()));
    out.put_bytes(e.kind.data(), e.kind.size());
  }
  for (const auto& m : w.creatures) {
    CreatureState::visit(m->internal().now, [&](const char*, const auto& part) { put_part(out, part); });
  }
  std::string blob = out.take();
  const std::uint32_t crc = crc32c(blob.data(), blob.size());
  blob.append(reinterpret_cast<const char*>(&crc), sizeof crc);
  return blob;
}

namespace {

// The blob's framing checked (magic, format, checksum, byte order): the blob without its
// checksum.
std::string checked_blob(const std::string& whole) {
  if (whole.size() < 16 || std::memcmp(whole.data(), kMagic, 4) != 0) {
    throw std::invalid_argument("state: not a millipede state blob (" + std::to_string(whole.size()) +
                                " bytes; it does not start with the magic 'MLPD')");
  }
  std::uint32_t format = 0;
  std::memcpy(&format, whole.data() + 4, sizeof format);
  if (format != kFormat) {
    throw std::invalid_argument("state: blob format " + std::to_string(format) + " is not supported (expected " +
                                std::to_string(kFormat) + ")");
  }
  std::uint32_t stored_crc = 0;
  std::memcpy(&stored_crc, whole.data() + whole.size() - 4, sizeof stored_crc);
  if (crc32c(whole.data(), whole.size() - 4) != stored_crc) {
    throw std::invalid_argument("state: the blob is damaged (its CRC-32C checksum does not match its " +
                                std::to_string(whole.size()) + " bytes)");
  }
  const std::string blob = whole.substr(0, whole.size() - 4);
  return blob;
}

// The world's configuration in the blob (parameters, obstacles, terrain, millipedes and their
// pinned nodes and brains) checked against this world's: the number of millipedes.
std::size_t check_configuration(BlobReader& in, World::Impl& w) {
  expect_params(in, w.params, "WorldParams");
  {
    BlobWriter mine;
    put_obstacles(mine, w.obstacles);
    put_terrain(mine, w.ground);
    const std::string expected = mine.take();
    std::string stored(expected.size(), '\0');
    in.get_bytes(stored.data(), stored.size());
    if (stored != expected) {
      throw std::invalid_argument("state: the blob's obstacles or terrain differ from this world's");
    }
  }
  const auto count = in.get_count(0, "millipedes");
  if (count != w.creatures.size()) {
    throw std::invalid_argument("state: the blob holds " + std::to_string(count) + " millipedes but this world " +
                                std::to_string(w.creatures.size()));
  }
  for (std::size_t k = 0; k < count; ++k) {
    Millipede::Impl& c = w.body(k);
    expect_params(in, c.params, "millipede " + std::to_string(k) + ": MillipedeParams");
    std::vector<std::uint8_t> pinned(c.model.pinned.size());
    in.get_bytes(pinned.data(), pinned.size());
    if (pinned != c.model.pinned) {
      throw std::invalid_argument("state: millipede " + std::to_string(k) +
                                  " has other pinned nodes in the blob than in this world");
    }
    const bool brain = in.get<std::uint8_t>() != 0;
    const auto modes = in.get<std::uint32_t>();
    if (brain != c.brain.enabled || modes != c.user_modes.size()) {
      throw std::invalid_argument("state: millipede " + std::to_string(k) +
                                  " has another brain (or other user modes) in the blob than in this world");
    }
  }
  return count;
}

// What a blob holds of the world beyond its creatures, read and checked.
struct StagedWorld {
  std::int64_t steps = 0;
  Rng rng;
  std::int32_t next_food_id = 0;
  std::vector<Food> food;
  std::vector<Event> events;
};

StagedWorld read_world(BlobReader& in, const World::Impl& w, std::size_t count) {
  StagedWorld staged_world;
  const auto steps = in.get<std::int64_t>();
  // (at most 2^62: World::steps_for's bound, so that stepping on never wraps the count)
  if (steps < 0 || steps > (std::int64_t{1} << 62) || !std::isfinite(static_cast<double>(steps) * w.params.dt)) {
    throw std::invalid_argument("state: the blob's step count " + std::to_string(steps) + " is negative or too large");
  }
  Rng rng;
  for (auto& s : rng.s) s = in.get<std::uint64_t>();
  if ((rng.s[0] | rng.s[1] | rng.s[2] | rng.s[3]) == 0) {
    throw std::invalid_argument("state: the blob's random stream is all zeros (xoshiro256** never reaches it)");
  }
  const auto next_food_id = in.get<std::int32_t>();
  if (next_food_id < 0) {
    throw std::invalid_argument("state: the blob's next food id " + std::to_string(next_food_id) + " is negative");
  }
  constexpr std::size_t kFoodBytes = sizeof(int) + 3 * sizeof(double);
  std::vector<Food> food(in.get_count(kFoodBytes, "food"));
  int last_id = -1;
  for (Food& f : food) {
    f.id = in.get<int>(), f.x = in.get<double>(), f.y = in.get<double>(), f.amount = in.get<double>();
    if (f.id <= last_id || f.id >= next_food_id) {
      throw std::invalid_argument("state: the blob's food id " + std::to_string(f.id) +
                                  " is out of order or not below its next id " + std::to_string(next_food_id));
    }
    last_id = f.id;
    expect("", "food.position", static_cast<std::size_t>(f.id), f.x, kFinite, "must be finite");
    expect("", "food.position", static_cast<std::size_t>(f.id), f.y, kFinite, "must be finite");
    expect(
        "", "food.amount", static_cast<std::size_t>(f.id), f.amount,
        [](double v) { return v > 0.0 && std::isfinite(v); }, "must be finite and > 0");
  }
  constexpr std::size_t kEventBytes = sizeof(double) + 2 * sizeof(int) + sizeof(std::uint32_t);
  std::vector<Event> events(in.get_count(kEventBytes, "events"));
  for (std::size_t i = 0; i < events.size(); ++i) {
    Event& e = events[i];
    e.time = in.get<double>(), e.millipede = in.get<int>(), e.food = in.get<int>();
    const auto size = in.get<std::uint32_t>();
    if (size > 64) throw std::invalid_argument("state: blob has a malformed event");
    e.kind.resize(size);
    in.get_bytes(e.kind.data(), size);
    expect(
        "", "events.time", i, e.time, [](double v) { return v >= 0.0 && std::isfinite(v); }, "must be finite and >= 0");
    if (e.kind != "ate" || e.millipede < 0 || static_cast<std::size_t>(e.millipede) >= count || e.food < 0 ||
        e.food >= next_food_id) {
      throw std::invalid_argument("state: the blob's event " + std::to_string(i) +
                                  " is not an 'ate' event of one of this world's millipedes and food");
    }
  }
  staged_world.steps = steps;
  staged_world.rng = rng;
  staged_world.next_food_id = next_food_id;
  staged_world.food = std::move(food);
  staged_world.events = std::move(events);
  return staged_world;
}

// Each creature's state in the blob, read into a temporary of its shape and checked.
std::vector<CreatureState> read_creatures(BlobReader& in, World::Impl& w, std::size_t count) {
  // each creature's state parsed into a temporary of its shape (a copy of its state now)
  std::vector<CreatureState> staged;
  staged.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const Millipede::Impl& c = w.body(k);
    const std::string where = "millipede " + std::to_string(k) + ": ";
    staged.push_back(c.now);
    CreatureState::visit(staged.back(), [&](const char* name, auto& part) { get_part(in, part, where + name); });
    // the gear: what Millipede::set_gear can make of this creature's push_speed + swing_speed
    // (each part of their sum; set_gear rounds, so with a relative 1e-12)
    const double most = c.legs.gear_sum * (1.0 + 1e-12);
    const LegState& legs = staged.back().legs;
    expect(
        where + "legs.", "push_speed", std::size_t(-1), legs.push_speed, [&](double v) { return v <= most; },
        ("must be at most push_speed + swing_speed = " + check::show(c.legs.gear_sum) + " rad/s").c_str());
    expect(
        where + "legs.", "swing_speed", std::size_t(-1), legs.swing_speed, [&](double v) { return v <= most; },
        ("must be at most push_speed + swing_speed = " + check::show(c.legs.gear_sum) + " rad/s").c_str());
    const std::int32_t mode = staged.back().brain.mode;
    if (mode < -1 || mode >= 3 + static_cast<int>(c.user_modes.size())) {
      throw std::invalid_argument("state: the blob's brain mode " + std::to_string(mode) +
                                  " is not one of this world's millipede " + std::to_string(k));
    }
  }
  return staged;
}

}  // namespace

void World::set_state(const std::string& whole) {
  UseGuard guard(impl_->user, "World.set_state");
  Impl& w = *impl_;
  const std::string blob = checked_blob(whole);
  BlobReader in(blob);
  char magic[4];
  in.get_bytes(magic, 4);
  in.get<std::uint32_t>();
  if (in.get<std::uint32_t>() != kByteOrder) {
    throw std::invalid_argument("state: blob was written on a machine of another byte order");
  }
  const std::size_t count = check_configuration(in, w);
  // read everything before changing anything
  StagedWorld world = read_world(in, w, count);
  std::vector<CreatureState> staged = read_creatures(in, w, count);
  if (!in.at_end()) throw std::invalid_argument("state: blob has trailing bytes; it is not a millipede state");
  // commit: copy into the existing buffers, so that views into them stay valid
  w.steps = world.steps;
  w.rng = world.rng;
  w.next_food_id = world.next_food_id;
  w.food = std::move(world.food);
  w.events = std::move(world.events);
  // vector assignments between equal sizes copy into the existing buffers: the views
  // into them stay valid
  for (std::size_t k = 0; k < count; ++k) {
    CreatureState::visit2(w.body(k).now, staged[k], [](const char*, auto& part, const auto& from) { part = from; });
  }
}
}  // namespace millipede
