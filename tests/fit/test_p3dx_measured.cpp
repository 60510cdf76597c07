// The p3dx_measured preset (src/model/params.cpp; docs/fit.md, "The p3dx_measured preset"):
// rerunning its fit on the Mei et al. (2006) relation reproduces the preset's values, and the
// preset is within 5 % of the relation over the assumed range 0.1 to 1.0 m/s.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "ddmr/fit/fit.hpp"
#include "ddmr/model/steady_state.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {
namespace {

TEST(P3dxMeasured, RerunningTheFitReproducesThePreset) {
  // the command of docs/fit.md: ddmr fit examples/data/mei2006_p3dx_power.csv
  //   --fit motor.coulomb_friction,motor.viscous_friction,electronics.power
  const MeasuredData d =
      read_measured_data(std::string(DDMR_SOURCE_DIR) + "/examples/data/mei2006_p3dx_power.csv");
  FitSpec spec;
  spec.parameters =
      parse_fit_keys("motor.coulomb_friction,motor.viscous_friction,electronics.power", "--fit");
  const FitResult r = fit_scenario(load_scenario(std::nullopt, std::nullopt, {}), {d}, spec);
  ASSERT_TRUE(r.converged) << r.solver_message;
  const RobotParams& preset = find_preset("p3dx_measured")->robot;
  // 1e-7 relative: the preset keeps 8 digits of P_e; the solver converges to 1e-12
  EXPECT_NEAR(r.parameters[0].value, preset.motor.coulomb_friction, 1e-7 * 0.3515);
  EXPECT_NEAR(r.parameters[1].value, preset.motor.viscous_friction, 1e-9);
  EXPECT_NEAR(r.parameters[2].value, preset.electronics_power, 1e-7);
  // the relation is linear in v, so the viscous friction is not supported: it ends at its bound
  EXPECT_TRUE(r.parameters[1].at_bound);
  // everything else is the paper's p3dx
  const RobotParams& paper = find_preset("p3dx")->robot;
  EXPECT_EQ(preset.motor.resistance, paper.motor.resistance);
  EXPECT_EQ(preset.motor.torque_constant, paper.motor.torque_constant);
  EXPECT_EQ(preset.chassis_mass, paper.chassis_mass);
}

TEST(P3dxMeasured, WithinFivePercentOfTheMeiRelation) {
  const DriveModel m = make_drive_model(find_preset("p3dx_measured")->robot);
  for (double v = 0.1; v <= 1.0 + 1e-9; v += 0.05) {
    const double mei = 0.29 + 7.4 * v;
    EXPECT_NEAR(steady_straight(m, v).power_W, mei, 0.05 * mei) << v;
    // in fact to rounding: the model with B_m = 0 is linear in v as well
    EXPECT_NEAR(steady_straight(m, v).power_W, mei, 1e-6) << v;
  }
}

TEST(P3dxMeasured, TheSteadyStateIsTheSimulationsSettledState) {
  // the steady state the fit uses, against the one simulation kernel: both motors held at the
  // steady voltage of 0.5 m/s settle at that speed, current and power (independent methods)
  Scenario s = default_scenario(*find_preset("p3dx_measured"));
  const DriveModel m = make_drive_model(s.robot);
  const SteadyStraight st = steady_straight(m, 0.5);
  s.input_right = ConstantSignal{st.voltage_V};
  s.input_left = ConstantSignal{st.voltage_V};
  s.simulation.duration = 10.0;  // ~90 mechanical time constants (J_eq R / (K_t K_e) = 0.11 s)
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  // 1e-9 relative: the transient has decayed by e^-90; the rest is the solver's tolerance
  EXPECT_NEAR(r.final.speed_mps, 0.5, 1e-9);
  EXPECT_NEAR(r.final.current_right_A, st.current_A, 1e-9);
  EXPECT_NEAR(r.final.wheel_speed_left_radps, st.wheel_speed_radps, 1e-8);
  const double bus = 2.0 * st.voltage_V * r.final.current_right_A + s.robot.electronics_power;
  EXPECT_NEAR(bus, st.power_W, 1e-8);
}

}  // namespace
}  // namespace ddmr
