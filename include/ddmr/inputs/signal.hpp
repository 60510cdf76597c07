// Input signals of time (motor voltages), with Modelica.Blocks.Sources semantics.
//
//   constant:  y = value
//   step:      y = offset + (t < start_time ? 0 : height)
//   ramp:      y = offset + height * clamp((t - start_time) / duration, 0, 1)   (duration 0: a step)
//   trapezoid: y = offset before start_time; in each period from start_time: rise linearly over
//              `rising` to offset + amplitude, hold for `width`, fall over `falling`, then offset
//              for the rest of the period; nperiod < 0 repeats forever; after nperiod periods y =
//              offset. An omitted period means one pulse (nperiod = 1).
//   table:     y = offset before start_time; then linear interpolation of (time, value) points at
//              t - start_time, held at the first value before the first point and at the last value
//              after the last one.
//
// Every signal is piecewise affine in time. The corners are breakpoints: the integrator steps onto
// them and, inside each interval between breakpoints, evaluates the one affine piece that holds
// there (so a step of the integrator never sees a corner, not even in a trial stage).
#pragma once

#include <string>
#include <variant>
#include <vector>

namespace ddmr {

/// One (time, value) point of a table signal; time in s.
struct TablePoint {
  double time = 0.0;
  double value = 0.0;
};

struct ConstantSignal {
  double value = 0.0;
};
struct StepSignal {
  double height = 0.0;
  double offset = 0.0;
  double start_time = 0.0;
};
struct RampSignal {
  double height = 0.0;
  double duration = 0.0;  ///< s; domain [0, inf)
  double offset = 0.0;
  double start_time = 0.0;
};
struct TrapezoidSignal {
  double amplitude = 0.0;
  double rising = 0.0;    ///< s; domain [0, inf)
  double width = 0.0;     ///< s; domain [0, inf)
  double falling = 0.0;   ///< s; domain [0, inf)
  double period = 0.0;    ///< s; >= rising + width + falling, > 0
  int nperiod = 1;        ///< number of periods; < 0 repeats forever; never 0
  double offset = 0.0;
  double start_time = 0.0;
};
struct TableSignal {
  std::vector<TablePoint> points;  ///< strictly increasing times, at least one point
  double offset = 0.0;
  double start_time = 0.0;
};

/// A signal of time; the unit is that of the quantity it drives (V for motor voltages).
using Signal = std::variant<ConstantSignal, StepSignal, RampSignal, TrapezoidSignal, TableSignal>;

/// y = value + slope * (t - t0): the piece of a signal that holds on an interval.
struct AffinePiece {
  double t0 = 0.0;
  double value = 0.0;  ///< y(t0)
  double slope = 0.0;  ///< dy/dt
  double at(double t) const { return value + slope * (t - t0); }
};

/// The signal's value at t (right-continuous at a step, as Modelica's `time >= startTime`).
double signal_value(const Signal& s, double t);

/// The affine piece that holds on the open interval (t_begin, t_end), which must contain no
/// breakpoint of the signal. The piece is expressed about t0 = t_begin.
AffinePiece signal_piece(const Signal& s, double t_begin, double t_end);

/// Appends every corner of the signal in the open interval (0, t_end) to `out` (unsorted, and a
/// corner may appear twice; segment_bounds sorts and merges them).
void append_breakpoints(const Signal& s, double t_end, std::vector<double>& out);

/// The Modelica name of the signal's type: "constant", "step", "ramp", "trapezoid" or "table".
std::string signal_type_name(const Signal& s);

}  // namespace ddmr
