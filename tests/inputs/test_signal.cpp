// Input signals: Modelica semantics, affine pieces, breakpoints.
#include "ddmr/inputs/signal.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ddmr {
namespace {

TEST(Signal, ConstantAndStep) {
  EXPECT_EQ(signal_value(ConstantSignal{3.5}, 7.0), 3.5);
  const StepSignal s{2.0, 1.0, 0.5};
  EXPECT_EQ(signal_value(s, 0.49), 1.0);
  EXPECT_EQ(signal_value(s, 0.5), 3.0);  // right-continuous, as Modelica's time >= startTime
  EXPECT_EQ(signal_value(s, 9.0), 3.0);
}

TEST(Signal, RampHoldsAfterItsDuration) {
  const RampSignal r{6.0, 3.0, 1.0, 2.0};  // height, duration, offset, start_time
  EXPECT_EQ(signal_value(r, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(signal_value(r, 3.5), 1.0 + 6.0 * 1.5 / 3.0);
  EXPECT_EQ(signal_value(r, 5.0), 7.0);
  EXPECT_EQ(signal_value(r, 50.0), 7.0);
  const RampSignal jump{6.0, 0.0, 0.0, 1.0};  // duration 0 is a step
  EXPECT_EQ(signal_value(jump, 0.999), 0.0);
  EXPECT_EQ(signal_value(jump, 1.0), 6.0);
}

TrapezoidSignal paper() { return TrapezoidSignal{12.0, 3.0, 4.0, 3.0, 10.0, 1, 0.0, 0.0}; }

TEST(Signal, TrapezoidSinglePulse) {
  const TrapezoidSignal t = paper();
  EXPECT_EQ(signal_value(t, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(signal_value(t, 1.5), 6.0);
  EXPECT_EQ(signal_value(t, 3.0), 12.0);
  EXPECT_EQ(signal_value(t, 6.9), 12.0);
  EXPECT_DOUBLE_EQ(signal_value(t, 8.5), 6.0);
  EXPECT_EQ(signal_value(t, 10.0), 0.0);
  EXPECT_EQ(signal_value(t, 25.0), 0.0);  // after nperiod periods: offset
}

TEST(Signal, TrapezoidPeriodicWithOffsetAndStart) {
  // Modelica.Blocks.Sources.Trapezoid: offset before startTime, nperiod < 0 repeats forever
  TrapezoidSignal t{2.0, 1.0, 1.0, 1.0, 4.0, -1, 0.5, 1.0};
  EXPECT_EQ(signal_value(t, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(signal_value(t, 1.5), 1.5);
  EXPECT_EQ(signal_value(t, 2.5), 2.5);
  EXPECT_DOUBLE_EQ(signal_value(t, 3.5), 1.5);
  EXPECT_EQ(signal_value(t, 4.5), 0.5);  // rest of the period
  EXPECT_DOUBLE_EQ(signal_value(t, 401.5), 1.5);  // period 100
  t.nperiod = 2;
  EXPECT_DOUBLE_EQ(signal_value(t, 5.5), 1.5);
  EXPECT_EQ(signal_value(t, 9.5), 0.5);  // third period: off
}

TEST(Signal, TableInterpolatesAndHolds) {
  const TableSignal tab{{{1.0, 0.0}, {2.0, 10.0}, {4.0, 6.0}}, 0.0, 0.0};
  EXPECT_EQ(signal_value(tab, 0.0), 0.0);   // held at the first value before the first point
  EXPECT_EQ(signal_value(tab, 1.5), 5.0);
  EXPECT_EQ(signal_value(tab, 3.0), 8.0);
  EXPECT_EQ(signal_value(tab, 9.0), 6.0);   // held after the last point
  const TableSignal shifted{{{0.0, 1.0}, {1.0, 3.0}}, 10.0, 2.0};
  EXPECT_EQ(signal_value(shifted, 1.0), 10.0);  // offset before start_time
  EXPECT_EQ(signal_value(shifted, 2.5), 12.0);
}

TEST(Signal, PieceIsTheAffineFunctionBetweenCorners) {
  const TrapezoidSignal t = paper();
  const AffinePiece rise = signal_piece(t, 0.0, 3.0);
  EXPECT_EQ(rise.t0, 0.0);
  EXPECT_DOUBLE_EQ(rise.slope, 4.0);
  EXPECT_DOUBLE_EQ(rise.at(3.0), 12.0);  // the left limit at the corner
  const AffinePiece fall = signal_piece(t, 7.0, 10.0);
  EXPECT_DOUBLE_EQ(fall.value, 12.0);
  EXPECT_DOUBLE_EQ(fall.slope, -4.0);
  // a step's piece before its corner keeps the old value up to the corner
  const StepSignal s{5.0, 0.0, 1.0};
  EXPECT_EQ(signal_piece(s, 0.0, 1.0).at(1.0), 0.0);
  EXPECT_EQ(signal_piece(s, 1.0, 2.0).at(1.0), 5.0);
}

TEST(Signal, BreakpointsAreTheCornersInsideTheRun) {
  std::vector<double> bp;
  append_breakpoints(paper(), 10.0, bp);
  std::sort(bp.begin(), bp.end());
  EXPECT_EQ(bp, (std::vector<double>{3.0, 7.0}));  // 0 and 10 are the run's ends
  bp.clear();
  append_breakpoints(TrapezoidSignal{1.0, 1.0, 1.0, 1.0, 4.0, -1, 0.0, 0.0}, 9.0, bp);
  std::sort(bp.begin(), bp.end());
  EXPECT_EQ(bp, (std::vector<double>{1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0}));
  bp.clear();
  append_breakpoints(TableSignal{{{0.0, 0.0}, {1.0, 1.0}, {3.0, 0.0}}, 0.0, 0.5}, 10.0, bp);
  std::sort(bp.begin(), bp.end());
  bp.erase(std::unique(bp.begin(), bp.end()), bp.end());  // start_time and the first point coincide
  EXPECT_EQ(bp, (std::vector<double>{0.5, 1.5, 3.5}));
  bp.clear();
  append_breakpoints(ConstantSignal{1.0}, 10.0, bp);
  EXPECT_TRUE(bp.empty());
  EXPECT_EQ(signal_type_name(RampSignal{}), "ramp");
}

}  // namespace
}  // namespace ddmr
