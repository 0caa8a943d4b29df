#pragma once
// The ground: a plane, optionally with a height field over it, and its contact parameters.

#include <vector>

#include <Eigen/Core>

#include "millipede/params.hpp"

namespace millipede {

struct GroundModel {
  bool enabled = true;
  double height = 0.0;          // plane z = height [m], the base of the height field
  // height field (optional): heights above `height` on a regular grid, nx (along x) by ny,
  // `spacing` apart, the first at (x0, y0); bilinear between nodes, flat beyond the edges
  int nx = 0, ny = 0;
  double spacing = 0.0, x0 = 0.0, y0 = 0.0;
  std::vector<double> field;  // (ny x nx), row-major: field[j * nx + i] at (x0 + i s, y0 + j s)
  double stiffness = 0.0;       // k_g [N/m]
  double damping = 0.0;         // c_g [N s/m]
  double friction = 0.0;        // mu
  double slip_speed = 1e-3;     // v_slip [m/s]

  static GroundModel from_params(const WorldParams& p);
  // Ground height at (x, y) [m], and its upward unit normal.
  double height_at(double x, double y) const;
  Eigen::Vector3d normal_at(double x, double y) const;
  bool has_field() const { return nx > 0; }
  // Whether (x, y) lies over the height field (always true without one).
  bool covers(double x, double y) const;
};

}  // namespace millipede
