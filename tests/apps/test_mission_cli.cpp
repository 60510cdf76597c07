// `ddmr mission`: exit codes, the files it writes and their columns exactly as the issue names
// them, the output-folder policy, and the example (docs/mission.md).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

std::vector<std::vector<double>> csv_rows(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) r.push_back(cell.empty() ? NAN : std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}

const char* kTwoLegs =
    "preset = \"p3dx_measured\"\n"
    "[electronics]\npower = 4.0\n"
    "[[leg]]\nname = \"out\"\nwaypoints = [[1.5, 0.0], [1.5, 1.0]]\ndwell = 2.0\n"
    "[[leg]]\nname = \"back\"\nwaypoints = [[0.0, 1.0]]\npayload_mass = 5.0\n";

TEST(MissionCli, WritesTheFilesWithTheIssuesColumns) {
  testing::ScratchDir dir;
  testing::write_text(dir / "m.toml", kTwoLegs);
  const fs::path out = dir / "out";
  const testing::CliRun r = testing::run_ddmr("mission '" + (dir / "m.toml").string() +
                                              "' --quiet --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, "");
  const std::string ts = testing::read_file(out / "timeseries.csv");
  EXPECT_EQ(first_line(ts),
            "time_s,x_m,y_m,heading_rad,speed_mps,yaw_rate_radps,wheel_speed_right_radps,"
            "wheel_speed_left_radps,voltage_right_V,voltage_left_V,current_right_A,current_left_A,"
            "power_right_W,power_left_W,power_W,energy_J,leg,s_m,cross_track_m,heading_error_rad");
  const std::string legs = testing::read_file(out / "legs.csv");
  EXPECT_EQ(first_line(legs),
            "leg,distance_m,duration_s,net_J,drawn_J,returned_J,energy_per_m_J,cross_track_rms_m,"
            "cross_track_max_m,peak_current_A,saturated_s");
  const auto rows = csv_rows(legs);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][0], 0.0);
  EXPECT_EQ(rows[1][0], 1.0);
  const json j = json::parse(testing::read_file(out / "summary.json"));
  for (const char* k : {"ddmr_version", "mission", "totals", "legs", "warnings", "path_notes", "robot"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"distance_m", "duration_s", "net_J", "drawn_J", "returned_J",
                        "electronics_J", "energy_per_m_J", "peak_current_A", "saturated_s", "rounds",
                        "soc_end", "cutoff_reached"})
    EXPECT_TRUE(j["totals"].contains(k)) << k;
  // legs.csv sums to the totals (the CSV's shortest round-trip text: exact to rounding)
  double dist = 0.0, dur = 0.0, net = 0.0;
  for (const auto& row : rows) {
    dist += row[1];
    dur += row[2];
    net += row[3];
  }
  EXPECT_NEAR(dist, j["totals"]["distance_m"].get<double>(), 1e-12);
  EXPECT_NEAR(dur, j["totals"]["duration_s"].get<double>(), 1e-12);
  EXPECT_NEAR(net, j["totals"]["net_J"].get<double>(), 1e-12);
  // the time series runs on across the legs: its last row is the mission's end
  const auto ts_rows = csv_rows(ts);
  ASSERT_FALSE(ts_rows.empty());
  EXPECT_NEAR(ts_rows.back()[0], dur, 1e-9);
  EXPECT_NEAR(ts_rows.back()[15], net, 1e-9 * std::abs(net));
  EXPECT_EQ(ts_rows.back()[16], 1.0);
  EXPECT_TRUE(fs::exists(out / "scenario.toml"));
  // the waypoint corner of leg 0 is rounded; leg 1 starts off its heading: a turn in place
  EXPECT_FALSE(j["path_notes"].empty());
}

TEST(MissionCli, WithABatteryTheSocColumns) {
  testing::ScratchDir dir;
  testing::write_text(dir / "m.toml",
                      std::string(kTwoLegs) +
                          "[battery]\ncapacity = 7.2\nocv_full = 12.7\nocv_empty = 11.8\n"
                          "cells_parallel = 3\n");
  const fs::path out = dir / "out";
  const testing::CliRun r = testing::run_ddmr("mission '" + (dir / "m.toml").string() +
                                              "' --quiet --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string ts = first_line(testing::read_file(out / "timeseries.csv"));
  EXPECT_EQ(ts.substr(ts.size() - std::string(",soc").size()), ",soc");
  EXPECT_NE(ts.find(",leg,s_m,cross_track_m,heading_error_rad,battery_voltage_V,battery_current_A,soc"),
            std::string::npos);
  const std::string legs = testing::read_file(out / "legs.csv");
  EXPECT_EQ(first_line(legs),
            "leg,distance_m,duration_s,net_J,drawn_J,returned_J,energy_per_m_J,cross_track_rms_m,"
            "cross_track_max_m,peak_current_A,saturated_s,soc_end");
  const auto rows = csv_rows(legs);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_LT(rows[1][11], rows[0][11]);  // the battery drains
  EXPECT_LT(rows[0][11], 1.0);
}

TEST(MissionCli, SummaryOnlyWritesNoTimeSeries) {
  testing::ScratchDir dir;
  testing::write_text(dir / "m.toml", kTwoLegs);
  const fs::path out = dir / "out";
  const testing::CliRun r = testing::run_ddmr("mission '" + (dir / "m.toml").string() +
                                              "' --summary-only --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(fs::exists(out / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(out / "legs.csv"));
  EXPECT_NE(r.out.find("wrote "), std::string::npos);
}

TEST(MissionCli, BadInputExitsTwoWithThePosition) {
  testing::ScratchDir dir;
  testing::write_text(dir / "m.toml", "[limits]\nmax_speed = -1\n[[leg]]\nwaypoints = [[1.0, 0.0]]\n");
  const fs::path out = dir / "out";
  const testing::CliRun r = testing::run_ddmr("mission '" + (dir / "m.toml").string() +
                                              "' --out '" + out.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, (dir / "m.toml").string() +
                       ":2:13: limits.max_speed: must be > 0; expected > 0, got -1\n");
  EXPECT_FALSE(fs::exists(out / "legs.csv"));
  // a --set of a mission key, and of a robot key
  testing::write_text(dir / "ok.toml", "[[leg]]\nwaypoints = [[1.0, 0.0]]\n");
  const testing::CliRun s = testing::run_ddmr("mission '" + (dir / "ok.toml").string() +
                                              "' --set 'leg[0].dwell=-2' --out '" + out.string() + "'");
  EXPECT_EQ(s.code, 2);
  EXPECT_EQ(s.out, "--set #1:1:14: leg[0].dwell: must be >= 0; expected >= 0, got -2\n");
  const testing::CliRun t = testing::run_ddmr("mission '" + (dir / "ok.toml").string() +
                                              "' --set motor.resistance=0 --out '" + out.string() + "'");
  EXPECT_EQ(t.code, 2);
  EXPECT_EQ(t.out, "--set #1:1:18: motor.resistance: must be > 0; expected > 0, got 0\n");
  // a missing file
  const testing::CliRun u = testing::run_ddmr("mission '" + (dir / "none.toml").string() + "'");
  EXPECT_EQ(u.code, 2);
}

TEST(MissionCli, AnotherCommandsFolderIsRefusedUnlessForced) {
  testing::ScratchDir dir;
  testing::write_text(dir / "m.toml", "[[leg]]\nwaypoints = [[1.0, 0.0]]\n");
  const fs::path out = dir / "out";
  ASSERT_EQ(testing::run_ddmr("simulate --quiet --summary-only --out '" + out.string() + "'").code, 0);
  const std::string cmd = "mission '" + (dir / "m.toml").string() + "' --quiet --out '" + out.string() + "'";
  const testing::CliRun r = testing::run_ddmr(cmd);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("holds the outputs of ddmr simulate"), std::string::npos) << r.out;
  EXPECT_EQ(testing::run_ddmr(cmd + " --force").code, 0);
  EXPECT_TRUE(fs::exists(out / "legs.csv"));
  // and a mission folder is refused by simulate
  const testing::CliRun s = testing::run_ddmr("simulate --quiet --out '" + out.string() + "'");
  EXPECT_EQ(s.code, 2);
  EXPECT_NE(s.out.find("holds the outputs of ddmr mission"), std::string::npos) << s.out;
}

TEST(MissionCli, TheDeliveryExampleRuns) {
  testing::ScratchDir dir;
  const fs::path out = dir / "out";
  const testing::CliRun r = testing::run_ddmr("mission examples/missions/delivery.toml --quiet "
                                              "--summary-only --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(testing::read_file(out / "summary.json"));
  EXPECT_EQ(j["legs"].size(), 6u);
  EXPECT_LT(j["totals"]["soc_end"].get<double>(), 0.9);
  EXPECT_GT(j["totals"]["distance_m"].get<double>(), 20.0);
}

}  // namespace
}  // namespace ddmr
