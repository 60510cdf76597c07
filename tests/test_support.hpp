// Helpers shared by the tests: building scenarios without files, and collecting output rows.
#pragma once

#include <vector>

#include "ddmr/params.hpp"
#include "ddmr/scenario.hpp"
#include "ddmr/simulate.hpp"

namespace ddmr::testing {

/// The P3-DX robot of the paper's tables.
inline RobotParams p3dx() { return find_preset("p3dx")->robot; }

/// A scenario on the P3-DX with both inputs given; default solver settings.
inline Scenario make_scenario(const Signal& right, const Signal& left, double duration = 10.0) {
  Scenario s;
  s.robot = p3dx();
  s.input_right = right;
  s.input_left = left;
  s.simulation.duration = duration;
  return s;
}

/// The paper trapezoid: 12 V, 3 s rising, 4 s width, 3 s falling, one pulse.
inline Signal paper_trapezoid() {
  TrapezoidSignal t;
  t.amplitude = 12.0;
  t.rising = 3.0;
  t.width = 4.0;
  t.falling = 3.0;
  t.period = 10.0;
  t.nperiod = 1;
  return t;
}

/// Keeps every output row.
class CollectSink : public SampleSink {
 public:
  void on_sample(const Sample& s) override { rows.push_back(s); }
  std::vector<Sample> rows;
};

}  // namespace ddmr::testing
