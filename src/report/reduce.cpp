#include "ddmr/report/reduce.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace ddmr {


MinMaxReducer::MinMaxReducer(double t0, double t1, int columns)
    : t0_(t0),
      scale_(t1 > t0 && columns > 0 ? columns / (t1 - t0) : 0.0),
      columns_(std::max(columns, 1)) {}

void MinMaxReducer::add(double t, double y) {
  const std::uint64_t i = next_index_++;
  if (!std::isfinite(t) || !std::isfinite(y)) return;
  const double c = (t - t0_) * scale_;
  const int k = c <= 0.0 ? 0 : c >= columns_ ? columns_ - 1 : static_cast<int>(c);
  const ReducedPoint p{i, t, y};
  if (k != current_ || !col_.used) {
    append(col_, out_);
    current_ = k;
    col_.first = col_.last = col_.min = col_.max = p;
    col_.used = true;
    return;
  }
  col_.last = p;
  if (y < col_.min.y) col_.min = p;
  if (y > col_.max.y) col_.max = p;
}

void MinMaxReducer::append(const Column& c, std::vector<ReducedPoint>& out) {
  if (!c.used) return;
  ReducedPoint pts[4] = {c.first, c.min, c.max, c.last};
  std::sort(std::begin(pts), std::end(pts),
            [](const ReducedPoint& a, const ReducedPoint& b) { return a.index < b.index; });
  for (int i = 0; i < 4; ++i) {
    if (i == 0 || pts[i].index != pts[i - 1].index) out.push_back(pts[i]);
  }
}

std::vector<ReducedPoint> MinMaxReducer::finish() const {
  std::vector<ReducedPoint> out = out_;
  append(col_, out);
  return out;
}

std::vector<ReducedPoint> reduce_min_max(const std::vector<double>& t, const std::vector<double>& y,
                                         double t0, double t1, int columns) {
  MinMaxReducer r(t0, t1, columns);
  const std::size_t n = std::min(t.size(), y.size());
  for (std::size_t i = 0; i < n; ++i) r.add(t[i], y[i]);
  return r.finish();
}

PathReducer::PathReducer(double cell) : inv_cell_(cell > 0.0 ? 1.0 / cell : 0.0) {}

namespace {

std::uint64_t cell_key(std::int64_t cx, std::int64_t cy) {
  return (static_cast<std::uint64_t>(cx) << 32) ^ (static_cast<std::uint64_t>(cy) & 0xffffffffu);
}

std::int64_t cell_of(double v, double inv_cell) {
  const double c = std::floor(v * inv_cell);
  constexpr double lim = 9.0e15;
  return static_cast<std::int64_t>(std::clamp(c, -lim, lim));
}

}  // namespace

void PathReducer::emit(const PathPoint& p, bool gap) {
  PathPoint q = p;
  q.gap_before = gap && !out_.empty();
  out_.push_back(q);
}

void PathReducer::add(double x, double y) {
  const std::uint64_t i = next_index_++;
  if (!std::isfinite(x) || !std::isfinite(y)) return;
  const PathPoint p{i, x, y, false};
  const std::int64_t cx = cell_of(x, inv_cell_), cy = cell_of(y, inv_cell_);
  if (!have_prev_) {
    emit(p, false);
    visited_.insert(cell_key(cx, cy));
    cx_ = cx;
    cy_ = cy;
    prev_ = p;
    have_prev_ = prev_emitted_ = true;
    return;
  }
  if (cx == cx_ && cy == cy_) {  // still in the same cell: nothing new on the screen
    prev_ = p;
    prev_emitted_ = false;
    return;
  }
  const bool neighbour = std::abs(cx - cx_) <= 1 && std::abs(cy - cy_) <= 1;
  const bool fresh = visited_.insert(cell_key(cx, cy)).second;
  if (fresh || !neighbour) {
    // A new cell, or a long segment whose cells are not all known: draw prev -> p.
    if (skipping_) {
      emit(prev_, true);
    } else if (!prev_emitted_ && !neighbour) {
      emit(prev_, false);
    }
    emit(p, false);
    skipping_ = false;
    prev_emitted_ = true;
  } else {
    skipping_ = true;
    prev_emitted_ = false;
  }
  cx_ = cx;
  cy_ = cy;
  prev_ = p;
}

std::vector<PathPoint> PathReducer::finish() const {
  std::vector<PathPoint> out = out_;
  if (have_prev_ && !prev_emitted_) {
    PathPoint q = prev_;
    q.gap_before = skipping_;
    out.push_back(q);
  }
  return out;
}

}  // namespace ddmr
