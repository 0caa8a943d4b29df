#include "geometry/body_grid.hpp"

#include <algorithm>
#include <cmath>

namespace millipede {

namespace {
// The most cells a query walks along x before it looks at every body instead.
constexpr std::int64_t kMaxColumns = 64;
}  // namespace

void BodyGrid::reserve(std::size_t bodies) {
  entries_.reserve(bodies);
  lo_.reserve(bodies);
  hi_.reserve(bodies);
}

std::int64_t BodyGrid::cell_of(double v) const {
  // coordinates are finite and near the world's 1e6 m (World checks them), the cell >= 1
  // mm: the index fits easily; clamped all the same (far beyond, every body is a candidate
  // of its neighbouring cells: still a superset)
  return static_cast<std::int64_t>(std::floor(std::clamp(v / cell_, -1e15, 1e15)));
}

void BodyGrid::build(const Eigen::Vector3d* lo, const Eigen::Vector3d* hi, int count) {
  count_ = count;
  entries_.clear();
  lo_.clear();
  hi_.clear();
  double side = 1e-3;
  for (int b = 0; b < count; ++b) {
    lo_.emplace_back(lo[b].x(), lo[b].y());
    hi_.emplace_back(hi[b].x(), hi[b].y());
    side = std::max({side, hi[b].x() - lo[b].x(), hi[b].y() - lo[b].y()});
  }
  cell_ = side;
  for (int b = 0; b < count; ++b) entries_.push_back({cell_of(lo[b].x()), cell_of(lo[b].y()), b});
  std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) {
    if (a.ix != b.ix) return a.ix < b.ix;
    if (a.iy != b.iy) return a.iy < b.iy;
    return a.body < b.body;
  });
}

void BodyGrid::query(const Eigen::Vector3d& qlo, const Eigen::Vector3d& qhi, std::vector<int>& out) const {
  out.clear();
  auto overlaps = [&](int b) {
    const auto u = static_cast<std::size_t>(b);
    return !(lo_[u].x() > qhi.x() || lo_[u].y() > qhi.y() || hi_[u].x() < qlo.x() || hi_[u].y() < qlo.y());
  };
  // a box overlapping the query has its low corner in [qlo - cell, qhi]: its cell is one
  // of those from cell_of(qlo) - 1 to cell_of(qhi)
  const std::int64_t x0 = cell_of(qlo.x()) - 1, x1 = cell_of(qhi.x());
  const std::int64_t y0 = cell_of(qlo.y()) - 1, y1 = cell_of(qhi.y());
  if (x1 - x0 > kMaxColumns) {  // a query far larger than a body: every body
    for (int b = 0; b < count_; ++b) {
      if (overlaps(b)) out.push_back(b);
    }
    return;
  }
  for (std::int64_t ix = x0; ix <= x1; ++ix) {
    auto it = std::lower_bound(entries_.begin(), entries_.end(), Entry{ix, y0, -1}, [](const Entry& a, const Entry& b) {
      return a.ix != b.ix ? a.ix < b.ix : a.iy != b.iy ? a.iy < b.iy : a.body < b.body;
    });
    for (; it != entries_.end() && it->ix == ix && it->iy <= y1; ++it) {
      if (overlaps(it->body)) out.push_back(it->body);
    }
  }
  std::sort(out.begin(), out.end());
}

}  // namespace millipede
