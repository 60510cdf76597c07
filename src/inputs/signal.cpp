#include "ddmr/base/overloaded.hpp"
#include "ddmr/inputs/signal.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace ddmr {
namespace {

// Each *_piece function returns the affine piece holding at time t, with t0 = t; at a corner it
// returns the piece that starts there (right-continuous), matching Modelica's `time >= T`.

AffinePiece constant_piece(double t, double y) { return {t, y, 0.0}; }

AffinePiece step_piece(const StepSignal& s, double t) {
  // y = offset + (t < start_time ? 0 : height)
  return constant_piece(t, s.offset + (t < s.start_time ? 0.0 : s.height));
}

AffinePiece ramp_piece(const RampSignal& s, double t) {
  // y = offset + height * clamp((t - start_time) / duration, 0, 1)
  if (t < s.start_time) return constant_piece(t, s.offset);
  if (t < s.start_time + s.duration) {
    const double slope = s.height / s.duration;
    return {t, s.offset + slope * (t - s.start_time), slope};
  }
  return constant_piece(t, s.offset + s.height);
}

AffinePiece trapezoid_piece(const TrapezoidSignal& s, double t) {
  if (t < s.start_time) return constant_piece(t, s.offset);
  const double k = std::floor((t - s.start_time) / s.period);
  if (s.nperiod > 0 && k >= static_cast<double>(s.nperiod)) return constant_piece(t, s.offset);
  const double tau = t - s.start_time - k * s.period;  // time within the period, [0, period)
  const double t_top = s.rising, t_fall = s.rising + s.width, t_end = t_fall + s.falling;
  if (tau < t_top) {
    const double slope = s.amplitude / s.rising;
    return {t, s.offset + slope * tau, slope};
  }
  if (tau < t_fall) return constant_piece(t, s.offset + s.amplitude);
  if (tau < t_end) {
    const double slope = -s.amplitude / s.falling;
    return {t, s.offset + s.amplitude + slope * (tau - t_fall), slope};
  }
  return constant_piece(t, s.offset);
}

AffinePiece table_piece(const TableSignal& s, double t) {
  assert(!s.points.empty());
  if (t < s.start_time) return constant_piece(t, s.offset);
  const double tau = t - s.start_time;
  const auto& p = s.points;
  if (tau < p.front().time) return constant_piece(t, s.offset + p.front().value);
  if (tau >= p.back().time) return constant_piece(t, s.offset + p.back().value);
  // first point with time > tau; tau lies in [hi-1, hi)
  const auto hi = std::upper_bound(p.begin(), p.end(), tau,
                                   [](double v, const TablePoint& q) { return v < q.time; });
  const auto lo = hi - 1;
  const double slope = (hi->value - lo->value) / (hi->time - lo->time);
  return {t, s.offset + lo->value + slope * (tau - lo->time), slope};
}

AffinePiece piece_at(const Signal& s, double t) {
  return std::visit(Overloaded{
                        [&](const ConstantSignal& c) { return constant_piece(t, c.value); },
                        [&](const StepSignal& c) { return step_piece(c, t); },
                        [&](const RampSignal& c) { return ramp_piece(c, t); },
                        [&](const TrapezoidSignal& c) { return trapezoid_piece(c, t); },
                        [&](const TableSignal& c) { return table_piece(c, t); },
                    },
                    s);
}

void push_if_inside(double t, double t_end, std::vector<double>& out) {
  if (t > 0.0 && t < t_end) out.push_back(t);
}

}  // namespace

double signal_value(const Signal& s, double t) { return piece_at(s, t).value; }

AffinePiece signal_piece(const Signal& s, double t_begin, double t_end) {
  // The piece holding at the midpoint holds on the whole open interval (no corner inside).
  const AffinePiece mid = piece_at(s, 0.5 * (t_begin + t_end));
  return {t_begin, mid.at(t_begin), mid.slope};
}

void append_breakpoints(const Signal& s, double t_end, std::vector<double>& out) {
  std::visit(Overloaded{
                 [&](const ConstantSignal&) {},
                 [&](const StepSignal& c) { push_if_inside(c.start_time, t_end, out); },
                 [&](const RampSignal& c) {
                   push_if_inside(c.start_time, t_end, out);
                   push_if_inside(c.start_time + c.duration, t_end, out);
                 },
                 [&](const TrapezoidSignal& c) {
                   for (long k = 0; c.nperiod < 0 || k < c.nperiod; ++k) {
                     const double t0 = c.start_time + static_cast<double>(k) * c.period;
                     if (t0 >= t_end) break;
                     push_if_inside(t0, t_end, out);
                     push_if_inside(t0 + c.rising, t_end, out);
                     push_if_inside(t0 + c.rising + c.width, t_end, out);
                     push_if_inside(t0 + c.rising + c.width + c.falling, t_end, out);
                   }
                 },
                 [&](const TableSignal& c) {
                   push_if_inside(c.start_time, t_end, out);
                   for (const auto& p : c.points) push_if_inside(c.start_time + p.time, t_end, out);
                 },
             },
             s);
}

std::string signal_type_name(const Signal& s) {
  return std::visit(Overloaded{
                        [](const ConstantSignal&) { return std::string("constant"); },
                        [](const StepSignal&) { return std::string("step"); },
                        [](const RampSignal&) { return std::string("ramp"); },
                        [](const TrapezoidSignal&) { return std::string("trapezoid"); },
                        [](const TableSignal&) { return std::string("table"); },
                    },
                    s);
}

}  // namespace ddmr
