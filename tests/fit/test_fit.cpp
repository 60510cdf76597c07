// `ddmr fit` (src/fit/fit.cpp) on synthetic data from ddmr itself: the truth is known, the noise
// 1 % of each column's RMS (seeded). The recovered parameters lie within 3 standard errors and
// 2 % of the truth; a fit the data cannot separate is warned about.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/fit/fit.hpp"
#include "ddmr/fit/synth.hpp"
#include "ddmr/scenario/load.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

/// examples/fit_truth.toml: R = 0.71, K_t = K_e = 0.9, B_m = 0.02, tau_c = 0.25 (the README's
/// example); P_e = 4 W added for the steady table.
Scenario truth() {
  Scenario s = load_scenario(std::string(DDMR_SOURCE_DIR) + "/examples/fit_truth.toml",
                             std::nullopt, {"electronics.power=4.0"});
  return s;
}

TEST(Fit, RecoversFiveParametersFromAStepTestAndASteadyTable) {
  const Scenario t = truth();
  const MeasuredData log = parse_measured_data(
      synthesize_timeseries(t, {"current_right_A", "current_left_A", "wheel_speed_right_radps",
                                "wheel_speed_left_radps"},
                            0.01, 7),
      "step.csv");
  const MeasuredData steady = parse_measured_data(
      synthesize_steady_power(t, {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0}, 0.01, 8),
      "steady.csv");
  // start from the p3dx preset (R 0.7, K 0.88, B_m 0.035, tau_c 0, P_e 0), the inputs the log's
  FitSpec spec;
  spec.parameters = parse_fit_keys(
      "motor.resistance,motor.torque_constant=motor.back_emf_constant,motor.viscous_friction,"
      "motor.coulomb_friction,electronics.power",
      "--fit");
  const Scenario start = load_scenario(std::nullopt, std::nullopt, {});
  const FitResult r = fit_scenario(start, {log, steady}, spec);
  ASSERT_TRUE(r.converged) << r.solver_message;
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  const double want[] = {0.71, 0.9, 0.02, 0.25, 4.0};
  ASSERT_EQ(r.parameters.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    const FitParameter& p = r.parameters[k];
    // 3 standard errors: a 99.7 % interval if the errors are right; 2 %: the bound
    EXPECT_LT(std::abs(p.value - want[k]), 3.0 * p.std_error) << p.name() << " " << p.value;
    EXPECT_LT(std::abs(p.value - want[k]), 0.02 * want[k]) << p.name() << " " << p.value;
    EXPECT_GT(p.std_error, 0.0) << p.name();
  }
  // both tied keys hold the one value
  EXPECT_EQ(r.fitted.robot.motor.torque_constant, r.fitted.robot.motor.back_emf_constant);
  // the residual is the noise: 1 % of each column's RMS (within 10 %: 1000 points a column)
  for (const ColumnFit& c : r.columns) {
    EXPECT_NEAR(c.rms / c.scale, 0.01, 0.001) << c.file << " " << c.column;
    EXPECT_LT(c.rms, c.rms_initial) << c.column;
  }
  // the correlation matrix is symmetric with a unit diagonal
  for (std::size_t a = 0; a < 5; ++a) {
    EXPECT_NEAR(r.correlation[a][a], 1.0, 1e-9);
    for (std::size_t b = 0; b < 5; ++b) EXPECT_NEAR(r.correlation[a][b], r.correlation[b][a], 1e-9);
  }
}

TEST(Fit, WarnsWhenSteadyDataCannotSeparateRAndKt) {
  // the p3dx has no Coulomb friction: steady power 2 (R B^2 / K_t^2 + K_e B / K_t) w^2 depends on
  // R and K_t only through one combination
  const Scenario t = load_scenario(std::nullopt, std::nullopt, {});
  const MeasuredData steady = parse_measured_data(
      synthesize_steady_power(t, {0.1, 0.2, 0.3, 0.4, 0.5, 0.6}, 0.01, 3), "steady.csv");
  FitSpec spec;
  spec.parameters = parse_fit_keys("motor.resistance,motor.torque_constant", "--fit");
  const FitResult r = fit_scenario(t, {steady}, spec);
  ASSERT_FALSE(r.warnings.empty());
  bool identifiability = false;
  for (const std::string& w : r.warnings)
    identifiability = identifiability || w.find("cannot separate") != std::string::npos ||
                      w.find("hardly separates") != std::string::npos ||
                      w.find("correlated") != std::string::npos;
  EXPECT_TRUE(identifiability) << r.warnings.front();
}

TEST(Fit, WarnsOnACurrentTableWithoutTheResistance) {
  // steady current i = (B w + tau_c) / K_t: R does not enter at all (rank 1 of 2)
  const Scenario t = load_scenario(std::nullopt, std::nullopt, {});
  const MeasuredData c = parse_measured_data(
      "wheel_speed_radps,current_A\n1,0.04\n2,0.08\n4,0.16\n8,0.32\n", "current.csv");
  FitSpec spec;
  spec.parameters = parse_fit_keys("motor.resistance,motor.torque_constant", "--fit");
  const FitResult r = fit_scenario(t, {c}, spec);
  EXPECT_EQ(r.rank, 1);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("rank 1 of 2"), std::string::npos) << r.warnings.front();
  EXPECT_TRUE(std::isnan(r.parameters[0].std_error));
}

TEST(Fit, KeysAreCheckedAgainstTheRegistry) {
  auto error_of = [](const std::string& arg) {
    try {
      (void)parse_fit_keys(arg, "--fit");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("motor.resistence").find("unknown key"), std::string::npos);
  EXPECT_NE(error_of("motor.resistence").find("did you mean \"motor.resistance\"?"),
            std::string::npos);
  EXPECT_NE(error_of("dynamics.model").find("not a number key"), std::string::npos);
  EXPECT_NE(error_of("simulation.duration").find("cannot be fitted"), std::string::npos);
  EXPECT_NE(error_of("motor.resistance,motor.resistance").find("named twice"), std::string::npos);
  const auto p = parse_fit_keys("motor.resistance, motor.torque_constant=motor.back_emf_constant", "--fit");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[1].name(), "motor.torque_constant=motor.back_emf_constant");
}

TEST(Fit, TheFittedScenarioRereadsToTheSameValues) {
  const Scenario t = truth();
  const MeasuredData steady = parse_measured_data(
      synthesize_steady_power(t, {0.2, 0.4, 0.6, 0.8}, 0.0, 1), "steady.csv");
  FitSpec spec;
  spec.parameters = parse_fit_keys("motor.coulomb_friction,electronics.power", "--fit");
  const FitResult r = fit_scenario(t, {steady}, spec);
  testing::ScratchDir dir;
  testing::write_text(dir / "scenario.toml", scenario_to_toml(r.fitted));
  const Scenario back = load_scenario(dir / "scenario.toml", std::nullopt, {});
  EXPECT_EQ(back.robot.motor.coulomb_friction, r.fitted.robot.motor.coulomb_friction);
  EXPECT_EQ(back.robot.electronics_power, r.fitted.robot.electronics_power);
}

}  // namespace
}  // namespace ddmr

namespace ddmr {
namespace {

TEST(FitSteadyLimits, PointsBeyondTheSupplyAreWarnedAbout) {
  // P3-DX steady points up to 0.6 m/s need about 6 V per motor; at supply.voltage = 3 V the
  // faster ones cannot be held, which the closed-form steady state does not know by itself
  const Scenario t = load_scenario(std::nullopt, std::nullopt, {});
  const MeasuredData steady = parse_measured_data(
      synthesize_steady_power(t, {0.1, 0.2, 0.3, 0.4, 0.5, 0.6}, 0.0, 3), "steady.csv");
  FitSpec spec;
  spec.parameters = parse_fit_keys("motor.viscous_friction", "--fit");
  auto beyond_warning = [](const FitResult& r) {
    for (const std::string& w : r.warnings)
      if (w.find("beyond what the supply and driver can hold") != std::string::npos) return w;
    return std::string();
  };
  EXPECT_EQ(beyond_warning(fit_scenario(t, {steady}, spec)), "");  // 12 V holds them all
  Scenario low = t;
  low.supply.voltage = 3.0;
  const std::string w = beyond_warning(fit_scenario(low, {steady}, spec));
  EXPECT_NE(w.find("steady.csv: "), std::string::npos) << w;
  EXPECT_NE(w.find("> supply.voltage 3 V"), std::string::npos) << w;
  Scenario limited = t;
  limited.robot.driver.current_limit = 1e-3;
  const std::string a = beyond_warning(fit_scenario(limited, {steady}, spec));
  EXPECT_NE(a.find("> driver.current_limit 0.001 A"), std::string::npos) << a;
}

}  // namespace
}  // namespace ddmr
