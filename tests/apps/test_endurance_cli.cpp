// `ddmr endurance`: the output folder, its files and the command's errors (docs/endurance.md).
#include <gtest/gtest.h>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(EnduranceCli, WritesEnduranceJsonCyclesCsvAndScenario) {
  testing::ScratchDir dir;
  const fs::path out = dir.path() / "end";
  const testing::CliRun r =
      testing::run_ddmr("endurance examples/endurance_p3dx.toml --quiet --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, "");  // --quiet: no bar, no summary
  const json j = json::parse(testing::read_file(out / "endurance.json"));
  for (const char* k : {"time_to_cutoff_s", "distance_m", "cycles", "energy_per_cycle_J",
                        "chemical_energy_J", "cutoff_reason", "soc_final", "stepped_cycles",
                        "simulated_cycles", "battery"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["cutoff_reason"], "cutoff_voltage");
  EXPECT_GT(j["time_to_cutoff_s"].get<double>(), 3.0 * 3600.0 * 0.95);
  EXPECT_GT(j["stepped_cycles"].get<double>(), j["simulated_cycles"].get<double>());
  for (const char* k : {"first", "last", "mean"}) EXPECT_GT(j["energy_per_cycle_J"][k].get<double>(), 0.0);
  EXPECT_EQ(j["battery"]["capacity"], 0.39);
  // cycles.csv: a header and one row per cycle, whole and the last one
  std::istringstream csv(testing::read_file(out / "cycles.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "cycle,start_time_s,soc_start,soc_end,min_voltage_V,chemical_J,bus_J,distance_m,"
            "mean_current_A,simulated");
  std::size_t rows = 0;
  std::string last;
  while (std::getline(csv, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, static_cast<std::size_t>(std::ceil(j["cycles"].get<double>())));
  EXPECT_EQ(last.back(), '1');  // the last cycle is simulated
  EXPECT_TRUE(fs::exists(out / "scenario.toml"));
}

TEST(EnduranceCli, AScenarioWithoutABatteryIsBadInput) {
  testing::ScratchDir dir;
  const testing::CliRun r =
      testing::run_ddmr("endurance --out '" + (dir.path() / "x").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out,
            "command line: battery: an endurance run needs a battery; expected a [battery] "
            "section, got an ideal supply [hint: add a [battery] (docs/scenario.md; "
            "examples/battery_p3dx.toml)]\n");
  EXPECT_FALSE(fs::exists(dir.path() / "x" / "endurance.json"));
}

TEST(EnduranceCli, RefusesAnotherCommandsFolderWithoutForce) {
  testing::ScratchDir dir;
  const fs::path out = dir.path() / "o";
  ASSERT_EQ(testing::run_ddmr("simulate --summary-only --quiet --out '" + out.string() + "'").code, 0);
  testing::CliRun r =
      testing::run_ddmr("endurance examples/endurance_p3dx.toml --quiet --out '" + out.string() + "'");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("holds the outputs of ddmr simulate"), std::string::npos) << r.out;
  r = testing::run_ddmr("endurance examples/endurance_p3dx.toml --quiet --force --out '" +
                        out.string() + "'");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(out / "endurance.json"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));  // the stale outputs are removed
}

TEST(EnduranceCli, ProgressBarOnlyWhenAsked) {
  testing::ScratchDir dir;
  const std::string run = "cd '" DDMR_SOURCE_DIR "' && '" DDMR_EXE
                          "' endurance examples/endurance_p3dx.toml --out '" +
                          (dir.path() / "p").string() + "'";
  // stderr only
  testing::CliRun r = testing::run_shell(run + " --progress 2>&1 >/dev/null");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("of the charge used"), std::string::npos) << r.out;
  r = testing::run_shell(run + " 2>&1 >/dev/null");  // not a terminal: no bar
  EXPECT_EQ(r.out.find("of the charge used"), std::string::npos) << r.out;
}

TEST(EnduranceCli, PlotDrawsTheSocVoltageAndCurrentFiguresAndTheReport) {
  testing::ScratchDir dir;
  const fs::path out = dir.path() / "pl";
  const testing::CliRun r = testing::run_ddmr("endurance examples/endurance_p3dx.toml --quiet --plot --out '" +
                                              out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"endurance_soc", "endurance_voltage", "endurance_current"}) {
    const std::string svg = testing::read_file(out / "figures" / (std::string(f) + ".svg"));
    EXPECT_NE(svg.find("<svg"), std::string::npos) << f;
    EXPECT_TRUE(fs::exists(out / "figures" / (std::string(f) + ".png"))) << f;
  }
  EXPECT_NE(testing::read_file(out / "figures" / "endurance_soc.svg").find("state of charge"),
            std::string::npos);
  EXPECT_NE(testing::read_file(out / "figures" / "endurance_voltage.svg").find("voltage (V)"),
            std::string::npos);
  EXPECT_NE(testing::read_file(out / "figures" / "endurance_current.svg").find("current (A)"),
            std::string::npos);
  const std::string html = testing::read_file(out / "report.html");
  EXPECT_NE(html.find("endurance.time_to_cutoff_s"), std::string::npos);
  EXPECT_NE(html.find("endurance_soc"), std::string::npos);
  // `ddmr plot` redraws the same folder
  EXPECT_EQ(testing::run_ddmr("plot --quiet '" + out.string() + "'").code, 0);
}

}  // namespace
}  // namespace ddmr
