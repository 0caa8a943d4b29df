#include "geometry/ground.hpp"

#include <algorithm>
#include <cmath>

namespace millipede {

GroundModel GroundModel::from_params(const WorldParams& p) {
  GroundModel g;
  g.enabled = p.ground;
  g.height = p.ground_height;
  g.stiffness = p.ground_stiffness;
  g.damping = p.ground_damping;
  g.friction = p.ground_friction;
  g.slip_speed = p.friction_slip_speed;
  return g;
}

namespace {
// Bilinear interpolation of the field at (x, y), with its gradient.
double field_at(const GroundModel& g, double x, double y, double& dhdx, double& dhdy) {
  dhdx = dhdy = 0.0;
  if (g.nx == 0) return 0.0;
  // a NaN place has no height (and no cell: a NaN index would read anywhere)
  if (std::isnan(x) || std::isnan(y)) return std::numeric_limits<double>::quiet_NaN();
  const double u = std::clamp((x - g.x0) / g.spacing, 0.0, static_cast<double>(g.nx - 1));
  const double w = std::clamp((y - g.y0) / g.spacing, 0.0, static_cast<double>(g.ny - 1));
  const int i = std::min(static_cast<int>(u), std::max(g.nx - 2, 0));
  const int j = std::min(static_cast<int>(w), std::max(g.ny - 2, 0));
  const double fu = u - i, fw = w - j;
  auto h = [&](int a, int b) {
    return g.field[static_cast<std::size_t>(std::min(b, g.ny - 1) * g.nx + std::min(a, g.nx - 1))];
  };
  const double h00 = h(i, j), h10 = h(i + 1, j), h01 = h(i, j + 1), h11 = h(i + 1, j + 1);
  const bool inside_x = x > g.x0 && x < g.x0 + (g.nx - 1) * g.spacing;
  const bool inside_y = y > g.y0 && y < g.y0 + (g.ny - 1) * g.spacing;
  if (inside_x) dhdx = ((h10 - h00) * (1 - fw) + (h11 - h01) * fw) / g.spacing;
  if (inside_y) dhdy = ((h01 - h00) * (1 - fu) + (h11 - h10) * fu) / g.spacing;
  return h00 * (1 - fu) * (1 - fw) + h10 * fu * (1 - fw) + h01 * (1 - fu) * fw + h11 * fu * fw;
}
}  // namespace

double GroundModel::height_at(double x, double y) const {
  double gx, gy;
  return height + field_at(*this, x, y, gx, gy);
}

Eigen::Vector3d GroundModel::normal_at(double x, double y) const {
  double gx, gy;
  field_at(*this, x, y, gx, gy);
  return Eigen::Vector3d(-gx, -gy, 1.0).normalized();
}

bool GroundModel::covers(double x, double y) const {
  if (nx == 0) return true;
  return x >= x0 && x <= x0 + (nx - 1) * spacing && y >= y0 && y <= y0 + (ny - 1) * spacing;
}

}  // namespace millipede
