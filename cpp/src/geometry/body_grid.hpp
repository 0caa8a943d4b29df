#pragma once
// The broadphase between creatures: a uniform grid over their bounding boxes in the ground
// plane, rebuilt at the start of every step from the state at t (design.md, "Creatures
// among creatures").
//
// Why a grid. Creatures are few (1 to ~10^4), alike in size and move little in a step, so
// a grid whose cell is as large as the largest body's box holds each body in the one cell
// of its box's low corner, and two boxes that overlap have their low corners in the same
// or neighbouring cells: a query looks at 3 x 3 cells (or, for a box larger than a cell,
// those it covers and one more below), not at every body. Building it is a sort of K
// entries (O(K log K)); nothing is kept from step to step, so set_state and rollback have
// nothing to restore, and nothing allocates once the buffers have their K entries.
//
// Exactness. The grid only proposes candidates, a superset of the bodies whose boxes
// (grown by `margin` more than the tests that follow need) overlap the query's; it returns
// them in increasing body order. The callers then run the very tests, in the very order,
// that the loop over every pair ran: the same neighbours, the same sums, the same bits.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "util/reserved.hpp"
namespace millipede {

class BodyGrid {
 public:
  // Room for `bodies` bodies without allocating in build().
  void reserve(std::size_t bodies);
  // Builds the grid over boxes [lo[b], hi[b]] (b = 0 .. count - 1; x and y are read; the
  // boxes already grown as the queries need) [m].
  void build(const Eigen::Vector3d* lo, const Eigen::Vector3d* hi, int count);
  // The bodies whose boxes may overlap [qlo, qhi] (x, y) [m], in increasing order, into
  // `out` (cleared first; capacity reserved by reserve()). A superset: the caller tests.
  void query(const Eigen::Vector3d& qlo, const Eigen::Vector3d& qhi, std::vector<int>& out) const;
  int size() const { return count_; }
  // The bytes its arrays reserve (World::memory).
  std::size_t bytes() const { return reserved_bytes(entries_) + reserved_bytes(lo_) + reserved_bytes(hi_); }

 private:
  struct Entry {
    std::int64_t ix, iy;
    int body;
  };
  std::int64_t cell_of(double v) const;
  std::vector<Entry> entries_;                 // sorted by (ix, iy, body) (K)
  std::vector<Eigen::Vector2d> lo_, hi_;       // the boxes, for the final overlap test (K)
  double cell_ = 1.0;                          // cell side [m]
  int count_ = 0;
};

}  // namespace millipede
