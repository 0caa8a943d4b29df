#pragma once
/// \file geometry.hpp
/// A pose's geometry from its arrays, computed by the library's own leg and heading model:
/// for recorded frames (a Recorder's positions, headings, leg angles and states), viewers
/// and analyses, which would otherwise re-implement it.
///
///   millipede::leg_geometry(params, n, x, psi, theta, stance, &world, hips, feet);
///
/// Arrays are row-major doubles: positions (n x 3) [m], headings (n) [rad], leg angles and
/// states (n x 2: column 0 = left, 1 = right), hips and feet (n x 2 x 3) [m], leg (k, s) at
/// 6 k + 3 s. Bad input throws std::invalid_argument naming the argument and the value.

#include <cstdint>

#include "millipede/params.hpp"

namespace millipede {

class World;

/// The hips and feet [m] of the legs of a millipede made with `params` in the pose given by
/// its node positions (n x 3) [m], section headings (n) [rad], leg angles (n x 2) [rad, + =
/// forward] and leg states (n x 2, nonzero = stance), written to hips and feet (n x 2 x 3).
///
/// As Millipede::leg_geometry places them (the same code, bit for bit): hip k at body_width
/// / 2 to each side of node k, square to heading k; a swinging foot at the leg's horizontal
/// reach sqrt(leg_length^2 - standing_height^2) along its angle, swing_lift above the higher
/// of the ground and standing_height below the hip (the full lift: a live foot under an
/// overhanging obstacle may be lifted less). A planted foot stands at its anchor, which the
/// pose does not hold: here it is where the leg would plant it now, at reach along its
/// angle, on the ground. The live anchor lies on that same ray from the hip (the angle of
/// a planted leg is measured to it), within the leg's rigidity compliance of reach.
///
/// ground: the World whose ground the feet stand on (WorldParams.ground_height and the
/// height field); nullptr: the plane z = 0.
/// frames: that many poses one after the other in each array (a recording's T samples);
/// default 1.
/// Requires params valid (MillipedeParams::validate) with legs = true, n = params.segments,
/// frames >= 0, every value finite.
void leg_geometry(const MillipedeParams& params, int n, const double* positions, const double* headings,
                  const double* angles, const std::uint8_t* stance, const World* ground, double* hips, double* feet,
                  int frames = 1);

/// The section headings [rad] that node positions (n x 3) [m] alone give, written to
/// headings (n), as the library turns a legless body's sections (and as
/// Millipede::set_positions sets them): section k >= 1 along its front link, atan2 of
/// x_{k-1} - x_k in the ground plane. The head and any section whose front link is vertical
/// (no horizontal extent) are not set by the positions: they keep previous[k] when
/// `previous` (n headings [rad]) is given, bit for bit what the library computes; without
/// it (nullptr), the head takes the heading of the first section behind it that has one
/// (section 1's unless its link is vertical) and such a section its front neighbour's (a
/// lone node, or a body all of whose links are vertical: 0).
/// frames: that many poses one after the other in each array; default 1.
/// Requires n >= 1, frames >= 0 and every value finite.
void headings_from_positions(int n, const double* positions, const double* previous, double* headings, int frames = 1);

}  // namespace millipede
