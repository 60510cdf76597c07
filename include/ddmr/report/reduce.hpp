// Reduction of long series for drawing (docs/figures.md): what a figure of a given width in pixels
// can show, with every extreme kept. Never plain decimation, which loses peaks between samples.
#pragma once

#include <cstdint>
#include <unordered_set>
#include <vector>

namespace ddmr {

/// One kept sample of a reduced series: its index in the input, its time and its value.
struct ReducedPoint {
  std::uint64_t index = 0;
  double t = 0.0;
  double y = 0.0;
};

/// Streaming M4 reduction (first, minimum, maximum, last per pixel column) of one series whose
/// times run from t0 to t1 in non-decreasing order. Drawn as a polyline, the result reaches the
/// same extremes as the full series in every column, exactly and in time order.
class MinMaxReducer {
 public:
  /// `columns` pixel columns share [t0, t1] equally; times outside fall in the end columns.
  MinMaxReducer(double t0, double t1, int columns);
  /// Adds the next sample (a non-finite value is counted and skipped).
  void add(double t, double y);
  /// The kept samples in time order, at most 4 per column, the first and last sample included.
  std::vector<ReducedPoint> finish() const;

 private:
  struct Column {
    ReducedPoint first, last, min, max;
    bool used = false;
  };
  static void append(const Column& c, std::vector<ReducedPoint>& out);
  double t0_, scale_;
  int columns_;
  int current_ = -1;
  Column col_;
  std::vector<ReducedPoint> out_;
  std::uint64_t next_index_ = 0;
};

/// The M4 reduction of a whole series (t non-decreasing) to `columns` pixel columns over [t0, t1].
std::vector<ReducedPoint> reduce_min_max(const std::vector<double>& t, const std::vector<double>& y,
                                         double t0, double t1, int columns);

/// A point of a reduced path in the plane; `gap_before` breaks the line before it.
struct PathPoint {
  std::uint64_t index = 0;
  double x = 0.0;
  double y = 0.0;
  bool gap_before = false;
};

/// Streaming reduction of a path in the plane on a grid of square cells of side `cell`. A point is
/// kept when the path enters a cell it has not visited, or jumps past the neighbouring cells; a
/// stretch through visited cells only is left out (the line breaks there). The first and last
/// points are always kept. With cell <= half a pixel, every pixel the full path covers is within
/// one pixel of the drawn path, and the drawn path has no point the full path does not have.
class PathReducer {
 public:
  explicit PathReducer(double cell);
  /// Adds the next point (a non-finite point is counted and skipped).
  void add(double x, double y);
  /// The kept points in order.
  std::vector<PathPoint> finish() const;

 private:
  void emit(const PathPoint& p, bool gap);
  double inv_cell_;
  std::vector<PathPoint> out_;
  std::unordered_set<std::uint64_t> visited_;
  PathPoint prev_{};
  bool have_prev_ = false, prev_emitted_ = false, skipping_ = false;
  std::int64_t cx_ = 0, cy_ = 0;
  std::uint64_t next_index_ = 0;
};

}  // namespace ddmr
