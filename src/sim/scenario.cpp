#include "ddmr/sim/scenario.hpp"

namespace ddmr {

Signal paper_trapezoid_signal() {
  TrapezoidSignal s;
  s.amplitude = 12.0;
  s.rising = 3.0;
  s.width = 4.0;
  s.falling = 3.0;
  s.period = s.rising + s.width + s.falling;
  s.nperiod = 1;
  s.offset = 0.0;
  s.start_time = 0.0;
  return s;
}

Scenario default_scenario(const Preset& preset) {
  Scenario s;
  s.preset = preset.name;
  s.robot = preset.robot;
  s.simulation = SimulationSettings{};
  s.initial = InitialPose{};
  s.input_right = paper_trapezoid_signal();
  s.input_left = paper_trapezoid_signal();
  return s;
}

}  // namespace ddmr
