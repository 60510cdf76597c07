// The endurance engine: stepping over cycles against simulating every cycle (docs/endurance.md).
#include <gtest/gtest.h>
#include <chrono>
#include <cmath>
#include "ddmr/sim/endurance.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

using testing::make_scenario;

/// A 10-s cycle that ends at rest: a 12 V trapezoid over 6 s, then 4 s standing; the P3-DX pack
/// of examples/battery_p3dx.toml with a capacity of `capacity_Ah` per battery.
Scenario cycle_scenario(double capacity_Ah, double cutoff_V) {
  TrapezoidSignal t;
  t.amplitude = 12.0;
  t.rising = 0.5;
  t.width = 1.5;
  t.falling = 0.5;
  t.period = 10.0;
  t.nperiod = 1;
  Scenario s = make_scenario(t, t, 10.0);
  BatteryParams b;
  b.capacity_Ah = capacity_Ah;
  b.ocv = {{0.0, 11.8}, {0.25, 12.0}, {0.5, 12.2}, {0.75, 12.4}, {1.0, 12.7}};
  b.resistance = 0.023;
  b.rc = {{0.015, 2000.0}};
  b.cutoff_voltage = cutoff_V;
  b.cells_parallel = 3;
  b.charge_efficiency = 0.9;
  b.max_charge_current = 2.1;
  s.battery = b;
  s.robot.electronics_power = 5.0;
  return s;
}

void expect_stepped_matches_every_cycle(const Scenario& s, EnduranceEnd end) {
  EnduranceOptions every;
  every.stepping = false;
  const EnduranceResult ref = run_endurance(s, every);
  ASSERT_TRUE(ref.ok()) << ref.failure;
  const EnduranceResult st = run_endurance(s);
  ASSERT_TRUE(st.ok()) << st.failure;
  EXPECT_EQ(ref.end, end);
  EXPECT_EQ(st.end, end);
  EXPECT_EQ(ref.stepped_cycles, 0u);
  EXPECT_GT(st.stepped_cycles, st.simulated_cycles) << "stepping barely stepped";
  EXPECT_EQ(st.whole_cycles, ref.whole_cycles);
  EXPECT_NEAR(st.time_to_cutoff_s, ref.time_to_cutoff_s, 1e-6 * ref.time_to_cutoff_s);
  EXPECT_NEAR(st.cycles, ref.cycles, 1e-6 * ref.cycles);
  EXPECT_NEAR(st.distance_m, ref.distance_m, 1e-6 * ref.distance_m);
  EXPECT_NEAR(st.chemical_energy_J, ref.chemical_energy_J, 1e-6 * ref.chemical_energy_J);
  EXPECT_NEAR(st.mean_bus_J, ref.mean_bus_J, 1e-6 * ref.mean_bus_J);
  EXPECT_NEAR(st.soc_final, ref.soc_final, 1e-6);
  EXPECT_EQ(st.rows.size(), ref.rows.size());
  ASSERT_FALSE(st.rows.empty());
  EXPECT_TRUE(st.rows.back().simulated);
  std::printf("cycles %.9g (ref %.9g), time %.9g s (ref %.9g), rel err %.3g, simulated %llu "
              "stepped %llu runs %llu\n",
              st.cycles, ref.cycles, st.time_to_cutoff_s, ref.time_to_cutoff_s,
              std::abs(st.time_to_cutoff_s - ref.time_to_cutoff_s) / ref.time_to_cutoff_s,
              static_cast<unsigned long long>(st.simulated_cycles),
              static_cast<unsigned long long>(st.stepped_cycles),
              static_cast<unsigned long long>(st.cycle_runs));
}

TEST(Endurance, SteppedMatchesEveryCycleToTheCutoffVoltage) {
  expect_stepped_matches_every_cycle(cycle_scenario(0.3, 11.9), EnduranceEnd::cutoff_voltage);
}

TEST(Endurance, SteppedMatchesEveryCycleToEmpty) {
  expect_stepped_matches_every_cycle(cycle_scenario(0.2, 0.0), EnduranceEnd::empty);
}

TEST(Endurance, NeedsABattery) {
  Scenario s = cycle_scenario(0.3, 11.9);
  s.battery.reset();
  const EnduranceResult r = run_endurance(s);
  EXPECT_EQ(r.status, IntegrationStatus::invalid_input);
  EXPECT_NE(r.failure.find("[battery]"), std::string::npos);
}

TEST(Endurance, ADriveNotAtRestWarns) {
  Scenario s = cycle_scenario(0.05, 11.9);
  s.input_right = testing::paper_trapezoid();  // ends at 10 s still moving
  s.input_left = testing::paper_trapezoid();
  const EnduranceResult r = run_endurance(s);
  ASSERT_TRUE(r.ok()) << r.failure;
  EXPECT_NE(r.warning.find("not at rest"), std::string::npos);
}

}  // namespace
}  // namespace ddmr
