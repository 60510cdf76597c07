// `ddmr optimize`: the example, its output files (profile.csv readable as a wheel table), the
// re-simulation, and the command's errors (docs/errors.md).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(OptimizeCli, TheExampleWritesProfileSummaryAndScenario) {
  testing::ScratchDir dir;
  const fs::path out = dir.path() / "opt";
  const testing::CliRun r =
      testing::run_ddmr("optimize examples/optimize_p3dx.toml --quiet --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, "");
  const json j = json::parse(testing::read_file(out / "summary.json"));
  for (const char* part : {"optimal", "trapezoid", "best_trapezoid", "resimulated"})
    for (const char* k : {"net_J", "drawn_J", "returned_J", "peak_current_A", "peak_voltage_V",
                          "duration_s"})
      EXPECT_TRUE(j[part].contains(k)) << part << "." << k;
  EXPECT_EQ(j["method"], "closed_form");
  EXPECT_TRUE(j["best_trapezoid"].contains("accel_fraction"));
  const double opt = j["optimal"]["net_J"], trap = j["trapezoid"]["net_J"],
               best = j["best_trapezoid"]["net_J"];
  EXPECT_LT(opt, best);
  EXPECT_LE(best, trap);
  EXPECT_NEAR(j["saving_percent"]["trapezoid"].get<double>(), 100.0 * (trap - opt) / trap, 1e-9);
  // the full model under speed control agrees with the optimizer to 0.1 % (the contract)
  EXPECT_LT(std::abs(j["resimulated"]["relative_difference"].get<double>()), 1e-3);
  EXPECT_TRUE(j["resimulated"]["agrees"].get<bool>());
  EXPECT_TRUE(fs::exists(out / "scenario.toml"));
  std::istringstream csv(testing::read_file(out / "profile.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "time_s,wheel_speed_right_radps,wheel_speed_left_radps");
}

TEST(OptimizeCli, TheWarehouseRobotOnItsPack) {
  // docs/models.md's command: the geared robot with its battery, objective source: the chemical
  // energy is the objective of every profile, the optimum beats both trapezoids on the same pack,
  // and the full model's pack re-simulates it within the contract's 0.1 %
  testing::ScratchDir dir;
  const fs::path out = dir.path() / "w";
  const testing::CliRun r = testing::run_ddmr("optimize examples/optimize_warehouse.toml --out '" +
                                              out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(testing::read_file(out / "summary.json"));
  EXPECT_EQ(j["objective"], "source");
  EXPECT_EQ(j["method"], "collocation");
  for (const char* part : {"optimal", "trapezoid", "best_trapezoid", "resimulated"})
    EXPECT_EQ(j[part]["objective_J"].get<double>(), j[part]["chemical_J"].get<double>()) << part;
  EXPECT_LT(j["optimal"]["objective_J"].get<double>(), j["best_trapezoid"]["objective_J"].get<double>());
  EXPECT_GT(j["saving_percent"]["trapezoid"].get<double>(), 0.0);
  EXPECT_TRUE(j["resimulated"]["agrees"].get<bool>());
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"].dump();
}

TEST(OptimizeCli, TheSequenceExampleMoveByMove) {
  // docs/guide.md's command: three moves with their rests, each in summary.json's moves
  testing::ScratchDir dir;
  const fs::path out = dir.path() / "q";
  const testing::CliRun r = testing::run_ddmr("optimize examples/optimize_sequence.toml --quiet --out '" +
                                              out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(testing::read_file(out / "summary.json"));
  ASSERT_EQ(j["moves"].size(), 3u);
  double sum = 0.0;
  for (const json& m : j["moves"]) sum += m["objective_J"].get<double>();
  // the total adds the rests' electronics (the pack's chemical energy of P_e over 1.5 s)
  EXPECT_GT(j["optimal"]["objective_J"].get<double>(), sum);
  EXPECT_EQ(j["moves"][1]["rest_s"].get<double>(), 1.0);
  EXPECT_NE(r.out.find("during the rests"), std::string::npos) << r.out;  // the warning, on stderr
}

TEST(OptimizeCli, ASequenceMoveWithoutADurationIsLocated) {
  // examples/motion_sequence.toml's last move gives max_speed and max_accel only
  testing::ScratchDir dir;
  const testing::CliRun r = testing::run_ddmr("optimize examples/motion_sequence.toml --out '" +
                                              (dir.path() / "s").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out.rfind("examples/motion_sequence.toml:", 0), 0u) << r.out;
  EXPECT_NE(r.out.find(": motion.moves[3].duration: ddmr optimize needs the move's duration"),
            std::string::npos)
      << r.out;
}

TEST(OptimizeCli, TheProfileRunsAsAWheelTableAnywhere) {
  // profile.csv as [motion] type = "wheel_table": ddmr simulate gives the re-simulated energy
  testing::ScratchDir dir;
  const fs::path out = dir.path() / "opt";
  ASSERT_EQ(testing::run_ddmr("optimize examples/optimize_p3dx.toml --quiet --out '" +
                              out.string() + "'")
                .code,
            0);
  const fs::path scen = dir.path() / "table.toml";
  std::ofstream(scen) << "preset = \"p3dx\"\n[motion]\ntype = \"wheel_table\"\nfile = \""
                      << (out / "profile.csv").string() << "\"\n";
  const fs::path sim = dir.path() / "sim";
  const testing::CliRun r = testing::run_ddmr("simulate '" + scen.string() +
                                              "' --summary-only --quiet --out '" + sim.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const json s = json::parse(testing::read_file(sim / "summary.json"));
  const json j = json::parse(testing::read_file(out / "summary.json"));
  const double e = s["energy"]["net_J"], resim = j["resimulated"]["net_J"];
  EXPECT_NEAR(e, resim, 1e-6 * resim);  // the same run (the same table, the same solver)
}

TEST(OptimizeCli, AnInfeasibleDurationIsLocatedWithTheShortestOne) {
  testing::ScratchDir dir;
  const fs::path scen = dir.path() / "fast.toml";
  std::ofstream(scen) << "preset = \"p3dx\"\n[motion]\ntype = \"trapezoid\"\ndistance = 2.0\n"
                         "duration = 1.0\naccel_fraction = 0.25\n";
  const fs::path out = dir.path() / "o";
  const testing::CliRun r = testing::run_ddmr("optimize '" + scen.string() + "' --out '" +
                                              out.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(scen.string() + ":5:12: motion.duration: the move is infeasible within "
                       "the limits; expected >= 1.73675 s (the shortest feasible duration), got 1 s"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  const testing::CliRun s = testing::run_ddmr(
      "optimize examples/optimize_p3dx.toml --set motion.duration=1.5 --out '" + out.string() + "'");
  EXPECT_EQ(s.code, 2);
  EXPECT_EQ(s.out.rfind("--set #1: motion.duration: the move is infeasible", 0), 0u) << s.out;
}

TEST(OptimizeCli, RefusesWhatItDoesNotModel) {
  testing::ScratchDir dir;
  const fs::path out = dir.path() / "o";
  // a refusal is located at the key: the --set that gave it
  const testing::CliRun str = testing::run_ddmr(
      "optimize examples/optimize_warehouse.toml --set motor.stribeck_speed=5 --out '" +
      out.string() + "'");
  EXPECT_EQ(str.code, 2);
  EXPECT_EQ(str.out.rfind("--set #1: motor.stribeck_speed: Stribeck friction", 0), 0u) << str.out;
  const testing::CliRun volt = testing::run_ddmr("optimize --out '" + out.string() + "'");
  EXPECT_EQ(volt.code, 2);  // the preset's default run has voltage inputs, no move
  EXPECT_NE(volt.out.find("motion.type: ddmr optimize needs trapezoid moves"), std::string::npos)
      << volt.out;
  const testing::CliRun ind = testing::run_ddmr(
      "optimize examples/optimize_p3dx.toml --set motor.inductance=0.001 --out '" + out.string() +
      "'");
  EXPECT_EQ(ind.code, 2);
  EXPECT_NE(ind.out.find("motor.inductance: ddmr optimize takes L = 0"), std::string::npos) << ind.out;
  const testing::CliRun key = testing::run_ddmr(
      "optimize examples/optimize_p3dx.toml --set optimize.objective=\\\"least\\\" --out '" +
      out.string() + "'");
  EXPECT_EQ(key.code, 2);
  EXPECT_NE(key.out.find("optimize.objective"), std::string::npos) << key.out;
}

TEST(OptimizeCli, DrawnObjectiveIsNumericalAndStillAgreesWithTheFullModel) {
  testing::ScratchDir dir;
  const fs::path out = dir.path() / "o";
  const testing::CliRun r = testing::run_ddmr(
      "optimize examples/optimize_p3dx.toml --quiet --set optimize.objective=\\\"drawn\\\" --out '" +
      out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(testing::read_file(out / "summary.json"));
  EXPECT_EQ(j["method"], "collocation");
  EXPECT_LT(std::abs(j["resimulated"]["relative_difference"].get<double>()), 1e-3);
  EXPECT_LT(j["optimal"]["drawn_J"].get<double>(), j["best_trapezoid"]["drawn_J"].get<double>());
}

TEST(OptimizeCli, AFreeDurationIsTheMostEconomicalSpeed) {
  testing::ScratchDir dir;
  const fs::path out = dir.path() / "o";
  const testing::CliRun r = testing::run_ddmr(
      "optimize examples/optimize_p3dx.toml --quiet --set optimize.duration=\\\"free\\\" "
      "--set electronics.power=5 --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(testing::read_file(out / "summary.json"));
  EXPECT_EQ(j["duration"], "free");
  const double T = j["optimal"]["duration_s"];
  EXPECT_GT(T, j["shortest_duration_s"].get<double>());
  EXPECT_NEAR(j["optimal"]["electronics_J"].get<double>(), 5.0 * T, 1e-9 * T);
  // the objective counts P_e T: the optimum beats the given trapezoid (4 s) on it too
  EXPECT_LT(j["optimal"]["objective_J"].get<double>(), j["trapezoid"]["objective_J"].get<double>());
  const testing::CliRun none = testing::run_ddmr(
      "optimize examples/optimize_p3dx.toml --set optimize.duration=\\\"free\\\" --out '" +
      out.string() + "'");
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.out.find("optimize.duration: a free duration needs a cost of time"),
            std::string::npos)
      << none.out;
}

}  // namespace
}  // namespace ddmr
