// Tests of src/reduce.cpp: the M4 reduction keeps every extreme a pixel column can show, and the
// path reduction keeps the path within a cell of every point it had.
#include "ddmr/report/reduce.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <set>
#include <vector>

namespace {

using ddmr::MinMaxReducer;
using ddmr::PathReducer;
using ddmr::ReducedPoint;

/// A signal whose local extremes are all several pixel columns apart: a slow sine (100 extremes),
/// each extreme sharpened into a one-sample spike (up at maxima, down at minima), the kind of
/// peak plain decimation loses.
struct TestSignal {
  std::vector<double> t, y;
  std::vector<std::size_t> spikes;
};

TestSignal make_signal(std::size_t n) {
  TestSignal s;
  s.t.resize(n);
  s.y.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.t[i] = static_cast<double>(i) / static_cast<double>(n - 1);
    s.y[i] = std::sin(2.0 * std::numbers::pi * 50.0 * s.t[i]);
  }
  // The sine's extremes are at t = (2k + 1) / 200; the sample nearest each gets the spike.
  for (int k = 0; k < 100; ++k) {
    const double t = (2.0 * k + 1.0) / 200.0;
    const std::size_t i = static_cast<std::size_t>(std::llround(t * static_cast<double>(n - 1)));
    s.y[i] += (k % 2 == 0 ? 3.0 : -3.0);
    s.spikes.push_back(i);
  }
  return s;
}

/// Indices of the strict local extremes of y (either neighbour differs in the same direction).
std::vector<std::size_t> local_extremes(const std::vector<double>& y) {
  std::vector<std::size_t> out;
  for (std::size_t i = 1; i + 1 < y.size(); ++i) {
    if ((y[i] > y[i - 1] && y[i] > y[i + 1]) || (y[i] < y[i - 1] && y[i] < y[i + 1])) {
      out.push_back(i);
    }
  }
  return out;
}

TEST(MinMaxReducer, KeepsEveryLocalExtremeOfATestSignal) {
  const TestSignal s = make_signal(999'984);
  const int columns = 1000;
  const std::vector<ReducedPoint> r = ddmr::reduce_min_max(s.t, s.y, 0.0, 1.0, columns);
  std::set<std::uint64_t> kept;
  for (const ReducedPoint& p : r) kept.insert(p.index);

  const std::vector<std::size_t> extremes = local_extremes(s.y);
  // Exactly the 100 spikes (the test signal has no other extreme), each a few columns apart.
  ASSERT_EQ(extremes, s.spikes);
  for (std::size_t i : extremes) {
    EXPECT_TRUE(kept.count(i)) << "local extreme at index " << i << " (t = " << s.t[i]
                               << ", y = " << s.y[i] << ") was dropped";
  }
  // The kept values are the input's, exactly, at the input's times.
  for (const ReducedPoint& p : r) {
    EXPECT_EQ(p.t, s.t[p.index]);
    EXPECT_EQ(p.y, s.y[p.index]);
  }
  // At most 4 points per column, the first and the last sample kept, in time order.
  EXPECT_LE(r.size(), 4u * columns);
  EXPECT_EQ(r.front().index, 0u);
  EXPECT_EQ(r.back().index, s.t.size() - 1);
  for (std::size_t k = 1; k < r.size(); ++k) EXPECT_LT(r[k - 1].index, r[k].index);

  // The same budget spent on plain decimation loses the spikes: the test can fail.
  const std::size_t stride = s.t.size() / (4 * columns);
  int spikes_hit = 0;
  for (std::size_t i : s.spikes) spikes_hit += (i % stride == 0) ? 1 : 0;
  EXPECT_LT(spikes_hit, static_cast<int>(s.spikes.size()) / 2);
}

TEST(MinMaxReducer, EveryColumnKeepsItsExactMinimumAndMaximum) {
  // A deterministic pseudo-random walk (a fixed LCG: no unseeded randomness).
  const std::size_t n = 200'000;
  std::vector<double> t(n), y(n);
  std::uint64_t state = 12345;
  double v = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    v += (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5);
    t[i] = 0.01 * static_cast<double>(i);
    y[i] = v;
  }
  const double t0 = t.front(), t1 = t.back();
  const int columns = 333;
  const std::vector<ReducedPoint> r = ddmr::reduce_min_max(t, y, t0, t1, columns);
  auto column_of = [&](double tt) {
    const int c = static_cast<int>((tt - t0) * columns / (t1 - t0));
    return std::clamp(c, 0, columns - 1);
  };
  std::vector<double> lo(columns, std::numeric_limits<double>::infinity()), hi(columns, -lo[0]);
  std::vector<double> rlo = lo, rhi = hi;
  for (std::size_t i = 0; i < n; ++i) {
    const int c = column_of(t[i]);
    lo[c] = std::min(lo[c], y[i]);
    hi[c] = std::max(hi[c], y[i]);
  }
  for (const ReducedPoint& p : r) {
    const int c = column_of(p.t);
    rlo[c] = std::min(rlo[c], p.y);
    rhi[c] = std::max(rhi[c], p.y);
  }
  for (int c = 0; c < columns; ++c) {
    EXPECT_EQ(rlo[c], lo[c]) << "column " << c;
    EXPECT_EQ(rhi[c], hi[c]) << "column " << c;
  }
}

TEST(MinMaxReducer, ShortSeriesAreKeptWholeAndNonFiniteValuesSkipped) {
  MinMaxReducer r(0.0, 1.0, 100);
  r.add(0.0, 1.0);
  r.add(0.5, std::numeric_limits<double>::quiet_NaN());
  r.add(1.0, 2.0);
  const std::vector<ReducedPoint> out = r.finish();
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].index, 0u);
  EXPECT_EQ(out[1].index, 2u);
  EXPECT_EQ(out[1].y, 2.0);
}

TEST(PathReducer, KeepsTheEndsAndStaysWithinACellOfEveryPoint) {
  // 100 laps of a circle of radius 0.165 m, 10^6 points: the laps lie on top of each other.
  const std::size_t n = 1'000'000;
  const double radius = 0.165, cell = 0.0005;
  PathReducer reducer(cell);
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * 100.0 * static_cast<double>(i) / static_cast<double>(n - 1);
    x[i] = radius * std::sin(a);
    y[i] = radius * (1.0 - std::cos(a));
    reducer.add(x[i], y[i]);
  }
  const std::vector<ddmr::PathPoint> kept = reducer.finish();
  ASSERT_GE(kept.size(), 2u);
  EXPECT_EQ(kept.front().index, 0u);
  EXPECT_EQ(kept.back().index, n - 1);
  EXPECT_EQ(kept.back().x, x.back());
  EXPECT_EQ(kept.back().y, y.back());
  // One lap at this resolution has about 2 pi r / cell = 2,073 cells; later laps add (almost) none.
  EXPECT_LT(kept.size(), 3u * 2073u);
  for (std::size_t k = 1; k < kept.size(); ++k) EXPECT_LT(kept[k - 1].index, kept[k].index);
  // Every input point is within two cells of a kept point (cells are half a pixel when drawn).
  for (std::size_t i = 0; i < n; i += 97) {
    double best = std::numeric_limits<double>::infinity();
    for (const ddmr::PathPoint& p : kept) best = std::min(best, std::hypot(p.x - x[i], p.y - y[i]));
    ASSERT_LE(best, 2.0 * cell * std::numbers::sqrt2) << "point " << i;
  }
}

}  // namespace
