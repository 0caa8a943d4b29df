// A pose's geometry from its arrays (millipede/geometry.hpp): the legs' hips and feet by the
// leg model's own leg_segment, the headings by the bodies' own update_headings, on a body
// and leg state rebuilt from the arrays, so that the numbers are the library's, bit for bit.
#include "millipede/geometry.hpp"

#include <cmath>
#include <cstddef>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "geometry/ground.hpp"
#include "geometry/legs.hpp"
#include "millipede/world.hpp"
#include "state/body.hpp"
#include "state/legs.hpp"
#include "util/validate.hpp"

namespace millipede {

namespace {

void check_pointer(const char* field, const void* p) {
  if (!p) throw std::invalid_argument(std::string(field) + " must not be null");
}

// Every value of a (frames x rows x cols) array finite; the first that is not is named by
// its index ([frame, ]row[, col]: the frame only if there are several).
void check_finite(const char* field, const double* v, int frames, int rows, int cols) {
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(frames) * rows * cols;
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    if (std::isfinite(v[i])) continue;
    std::string at = std::string(field) + "[";
    if (frames > 1) at += std::to_string(i / (rows * cols)) + ", ";
    at += std::to_string(i / cols % rows);
    if (cols > 1) at += ", " + std::to_string(i % cols);
    check::fail(at + "]", "must be finite", check::show(v[i]));
  }
}

// The ground the feet stand on: the world's plane and height field, or the plane z = 0.
GroundModel ground_of(const World* world) {
  if (!world) return GroundModel{};
  GroundModel g = GroundModel::from_params(world->params());
  const HeightField h = world->height_field();
  if (h.nx > 0) {
    g.nx = h.nx, g.ny = h.ny, g.spacing = h.spacing, g.x0 = h.x0, g.y0 = h.y0;
    g.field = h.heights;
  }
  return g;
}

}  // namespace

void leg_geometry(const MillipedeParams& params, int n, const double* positions, const double* headings,
                  const double* angles, const std::uint8_t* stance, const World* ground, double* hips, double* feet,
                  int frames) {
  params.validate();
  if (!params.legs) {
    throw std::invalid_argument(
        "leg_geometry: params.legs must be True (a millipede without legs has no leg geometry)");
  }
  if (n != params.segments) {
    check::fail("leg_geometry: the pose's number of sections N",
                "must equal params.segments = " + std::to_string(params.segments), std::to_string(n));
  }
  check::at_least("leg_geometry: frames", frames, 0);
  for (const auto& [field, p] : {std::pair<const char*, const void*>{"positions", positions},
                                 {"headings", headings},
                                 {"angles", angles},
                                 {"stance", stance},
                                 {"hips", hips},
                                 {"feet", feet}}) {
    check_pointer(field, p);
  }
  check_finite("positions", positions, frames, n, 3);
  check_finite("headings", headings, frames, n, 1);
  check_finite("angles", angles, frames, n, 2);

  const LegModel legs = LegModel::from_params(params);
  const GroundModel g = ground_of(ground);
  BodyState body;
  body.resize(n);
  LegState state;
  state.resize(n);
  for (int t = 0; t < frames; ++t) {
    const std::ptrdiff_t frame = static_cast<std::ptrdiff_t>(t) * n;
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      body.x[i] = Eigen::Vector3d(positions + 3 * (frame + k));
      body.heading[i] = headings[frame + k];
    }
    const std::uint8_t* planted = stance + 2 * frame;
    for (std::size_t j = 0; j < static_cast<std::size_t>(2 * n); ++j) {
      // every leg as a swinging one: a planted leg's foot is its swing foot without the
      // lift, put on the ground as a touch-down puts it (the same x, y)
      state.theta[j] = angles[2 * frame + static_cast<std::ptrdiff_t>(j)];
      state.stance[j] = 0;
      state.lift[j] = planted[j] ? 0.0 : 1.0;
    }
    for (int k = 0; k < n; ++k) {
      for (int s = 0; s < 2; ++s) {
        Eigen::Vector3d hip, foot;
        leg_segment(legs, body, state, g, k, s, hip, foot);
        if (planted[2 * k + s]) foot.z() = g.height_at(foot.x(), foot.y());
        Eigen::Map<Eigen::Vector3d>(hips + 6 * (frame + k) + 3 * s) = hip;
        Eigen::Map<Eigen::Vector3d>(feet + 6 * (frame + k) + 3 * s) = foot;
      }
    }
  }
}

void headings_from_positions(int n, const double* positions, const double* previous, double* headings, int frames) {
  check::at_least("headings_from_positions: the number of nodes N", n, 1);
  check::at_least("headings_from_positions: frames", frames, 0);
  check_pointer("positions", positions);
  check_pointer("headings", headings);
  check_finite("positions", positions, frames, n, 3);
  if (previous) check_finite("previous", previous, frames, n, 1);

  BodyModel model;
  model.n = n;
  BodyState body;
  body.resize(n);
  const double unset = std::nan("");
  for (int t = 0; t < frames; ++t) {
    const std::ptrdiff_t frame = static_cast<std::ptrdiff_t>(t) * n;
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      body.x[i] = Eigen::Vector3d(positions + 3 * (frame + k));
      body.heading[i] = previous ? previous[frame + k] : unset;
    }
    update_headings(model, body);
    if (!previous) {
      // the head from the first section behind it that has a heading, the others that have
      // none from their front neighbour
      double head = 0.0;
      for (std::size_t i = 1; i < static_cast<std::size_t>(n); ++i) {
        if (!std::isnan(body.heading[i])) {
          head = body.heading[i];
          break;
        }
      }
      body.heading[0] = head;
      for (std::size_t i = 1; i < static_cast<std::size_t>(n); ++i) {
        if (std::isnan(body.heading[i])) body.heading[i] = body.heading[i - 1];
      }
    }
    for (int k = 0; k < n; ++k) headings[frame + k] = body.heading[static_cast<std::size_t>(k)];
  }
}

}  // namespace millipede
