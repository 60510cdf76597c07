// The README's fit, motor and preset commands end to end (docs/fit.md): the shipped log is what
// its documented `ddmr synth` command writes, the fit of it recovers the truth and writes a
// scenario that reruns, `ddmr motor` prints the CIM's constants, `ddmr presets` lists both P3-DX.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(FitCli, TheShippedLogIsWhatItsCommandWrites) {
  testing::ScratchDir dir;
  const testing::CliRun r = testing::run_ddmr(
      "synth examples/fit_truth.toml --noise 0.01 --seed 1 --out '" + (dir / "log.csv").string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(testing::read_file(dir / "log.csv"),
            testing::read_file(fs::path(DDMR_SOURCE_DIR) / "examples/data/fit_step_test.csv"));
  // the slow ramp, with the command in examples/fit_truth.toml's header
  const testing::CliRun ramp = testing::run_ddmr(
      "synth examples/fit_truth.toml --set 'input.right={type=\"ramp\", height=12.0, "
      "duration=10.0}' --set 'input.left={type=\"ramp\", height=9.0, duration=10.0}' --noise 0.01 "
      "--seed 2 --out '" + (dir / "ramp.csv").string() + "'");
  ASSERT_EQ(ramp.code, 0) << ramp.out;
  EXPECT_EQ(testing::read_file(dir / "ramp.csv"),
            testing::read_file(fs::path(DDMR_SOURCE_DIR) / "examples/data/fit_slow_ramp.csv"));
}

TEST(FitCli, TheReadmeFitRecoversTheTruthAndItsScenarioReruns) {
  testing::ScratchDir dir;
  const std::string out = (dir / "fit").string();
  const testing::CliRun r = testing::run_ddmr(
      "fit examples/data/fit_step_test.csv --fit motor.resistance,motor.torque_constant="
      "motor.back_emf_constant,motor.viscous_friction,motor.coulomb_friction --plot --out '" + out +
      "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(contains(r.out, "warning")) << r.out;
  const auto j = nlohmann::json::parse(testing::read_file(fs::path(out) / "fit.json"));
  const double truth[] = {0.71, 0.9, 0.02, 0.25};  // examples/fit_truth.toml
  ASSERT_EQ(j["parameters"].size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& p = j["parameters"][k];
    // within 3 standard errors (a 99.7 % interval) and 2 % (the bound)
    EXPECT_LT(std::abs(p["value"].get<double>() - truth[k]), 3.0 * p["std_error"].get<double>()) << p;
    EXPECT_LT(std::abs(p["value"].get<double>() - truth[k]), 0.02 * truth[k]) << p;
  }
  EXPECT_EQ(j["correlation"].size(), 4u);
  EXPECT_TRUE(fs::exists(fs::path(out) / "fit_1.csv"));
  // --plot: measured against fitted and the residual, per column, and the report's fit section
  for (const char* f : {"fit_1_current_right_A.png", "fit_1_current_right_A_residual.svg",
                        "fit_1_wheel_speed_left_radps.png"})
    EXPECT_TRUE(fs::exists(fs::path(out) / "figures" / f)) << f;
  EXPECT_TRUE(contains(testing::read_file(fs::path(out) / "report.html"), "<section id=\"fit\">"));
  const testing::CliRun sim = testing::run_ddmr("simulate '" + out + "/scenario.toml' --quiet --out '" +
                                                (dir / "sim").string() + "'");
  EXPECT_EQ(sim.code, 0) << sim.out;
}

TEST(FitCli, MotorPrintsTheDerivedConstants) {
  const testing::CliRun r = testing::run_ddmr(
      "motor --set 'motor.datasheet={voltage=12.0, stall_torque=2.42, stall_current=133.0, "
      "free_speed_rpm=5310.0, free_current=2.7}'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "motor.resistance        R   = 0.0902256 ohm")) << r.out;
  EXPECT_TRUE(contains(r.out, "K_t / K_e = 0.8785")) << r.out;
  EXPECT_TRUE(contains(r.out, "K_t I_f, Coulomb friction")) << r.out;
  testing::ScratchDir dir;
  const testing::CliRun p = testing::run_ddmr("motor --plot --out '" + dir.path().string() + "'");
  ASSERT_EQ(p.code, 0) << p.out;
  EXPECT_TRUE(fs::exists(dir / "figures" / "motor_speed_current.png"));
  EXPECT_TRUE(fs::exists(dir / "figures" / "motor_power_efficiency.svg"));
}

TEST(FitCli, PresetsListsBothP3dx) {
  const testing::CliRun r = testing::run_ddmr("presets");
  ASSERT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "p3dx          Pioneer 3-DX, the paper's")) << r.out;
  EXPECT_TRUE(contains(r.out, "p3dx_measured Pioneer 3-DX")) << r.out;
}

}  // namespace
}  // namespace ddmr

namespace ddmr {
namespace {

namespace fs = std::filesystem;

TEST(FitCliOutputs, AnotherCommandsFolderIsRefusedUnlessForced) {
  // the one output-folder policy (io/output_dir.hpp): a fit would replace an optimize run's
  // scenario.toml and leave its profile.csv and summary.json beside fit.json
  testing::ScratchDir dir;
  const std::string out = (dir / "o").string();
  ASSERT_EQ(testing::run_ddmr("optimize examples/optimize_p3dx.toml --quiet --out '" + out + "'").code, 0);
  const std::string scenario_before = testing::read_file(fs::path(out) / "scenario.toml");
  const std::string fit = "fit examples/data/mei2006_p3dx_power.csv --fit motor.coulomb_friction --quiet --out '" + out + "'";
  const testing::CliRun refused = testing::run_ddmr(fit);
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.out.find(out + ": holds the outputs of ddmr optimize"), std::string::npos) << refused.out;
  EXPECT_EQ(testing::read_file(fs::path(out) / "scenario.toml"), scenario_before);  // untouched
  const testing::CliRun forced = testing::run_ddmr(fit + " --force");
  ASSERT_EQ(forced.code, 0) << forced.out;
  EXPECT_TRUE(fs::exists(fs::path(out) / "fit.json"));
  EXPECT_TRUE(fs::exists(fs::path(out) / "fit_1.csv"));
  EXPECT_FALSE(fs::exists(fs::path(out) / "profile.csv"));  // the optimize run's files are gone
  EXPECT_FALSE(fs::exists(fs::path(out) / "summary.json"));
  // and a simulate into the fit's folder is refused in turn
  const testing::CliRun sim = testing::run_ddmr("simulate --quiet --out '" + out + "'");
  EXPECT_EQ(sim.code, 2);
  EXPECT_NE(sim.out.find("holds the outputs of ddmr fit"), std::string::npos) << sim.out;
}

TEST(FitCliOutputs, ARefitOfFewerFilesRemovesTheStaleTables) {
  testing::ScratchDir dir;
  const std::string out = (dir / "o").string();
  const std::string keys = " --fit motor.resistance --scenario examples/fit_truth.toml --quiet --out '" + out + "'";
  ASSERT_EQ(testing::run_ddmr("fit examples/data/fit_step_test.csv examples/data/fit_slow_ramp.csv" + keys).code, 0);
  ASSERT_TRUE(fs::exists(fs::path(out) / "fit_2.csv"));
  ASSERT_EQ(testing::run_ddmr("fit examples/data/fit_step_test.csv" + keys).code, 0);
  EXPECT_TRUE(fs::exists(fs::path(out) / "fit_1.csv"));
  EXPECT_FALSE(fs::exists(fs::path(out) / "fit_2.csv"));  // of the earlier fit, not this one
}

}  // namespace
}  // namespace ddmr
