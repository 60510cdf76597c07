// `ddmr mission`: exit codes, the files it writes and their columns exactly as the issue names
// them, the output-folder policy, and the example (docs/mission.md).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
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

/// A battery section for kTwoLegs (three 7.2 Ah packs in parallel, linear OCV).
const char* kBattery =
    "[battery]\ncapacity = 7.2\nocv_full = 12.7\nocv_empty = 11.8\ncells_parallel = 3\n";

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
                      std::string(kTwoLegs) + kBattery);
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
  // each leg says how its motion was solved, and what declined the closed form: a path and its
  // declining keys agree (integrator with keys and a reason, exact with none)
  for (const json& l : j["legs"]) {
    const std::string path = l["solver"]["path"].get<std::string>();
    ASSERT_TRUE(path == "exact" || path == "integrator") << l.dump();
    EXPECT_EQ(path == "integrator", !l["solver"]["declined_by"].empty()) << l.dump();
    EXPECT_EQ(path == "integrator", !l["solver"]["declined_reason"].get<std::string>().empty())
        << l.dump();
  }
}

// ---- the mission report (docs/mission.md, "Outputs"; docs/figures.md)

/// Every file under DIR/figures and DIR/report.html, by name, with its bytes.
std::map<std::string, std::string> drawn_files(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir / "figures"))
    files["figures/" + e.path().filename().string()] = testing::read_file(e.path());
  files["report.html"] = testing::read_file(dir / "report.html");
  return files;
}

TEST(MissionCli, PlotWritesTheReportWithTheTotalsAndLegsAsWritten) {
  testing::ScratchDir dir;
  testing::write_text(dir / "m.toml",
                      std::string(kTwoLegs) + kBattery);
  const fs::path out = dir / "out";
  const testing::CliRun r = testing::run_ddmr("mission '" + (dir / "m.toml").string() +
                                              "' --plot --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("wrote " + (out / "report.html").string() + " and the figures"), std::string::npos) << r.out;
  const std::string html = testing::read_file(out / "report.html");
  ASSERT_FALSE(html.empty());
  const json j = json::parse(testing::read_file(out / "summary.json"));
  // the leg names, and every total as summary.json writes it (the state of charge too)
  for (const char* name : {"out", "back"})
    EXPECT_NE(html.find("<td data-column=\"name\">" + std::string(name) + "</td>"), std::string::npos) << name;
  ASSERT_FALSE(j["totals"]["soc_end"].is_null());
  for (const auto& [key, value] : j["totals"].items())
    EXPECT_NE(html.find("data-key=\"totals." + key + "\" data-value=\"" + value.dump() + "\""),
              std::string::npos)
        << key;
  // the legs table: legs.csv's cells in order, as written
  const std::string legs = testing::read_file(out / "legs.csv");
  std::vector<std::string> csv_cells;
  {
    std::istringstream in(legs);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string cell;
      while (std::getline(ls, cell, ',')) csv_cells.push_back(cell);
    }
  }
  std::vector<std::string> html_cells;
  const std::regex cell_re(R"re(data-column="(\w+)" data-value="([^"]*)")re");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), cell_re); it != std::sregex_iterator(); ++it)
    html_cells.push_back((*it)[2]);
  EXPECT_EQ(html_cells, csv_cells);
  EXPECT_EQ(csv_cells.size(), 2u * 12u);  // two legs, with soc_end
  // the path notes at the top, before the summary; no warning for a mission that followed its plans
  ASSERT_EQ(j["totals"]["saturated_s"].get<double>(), 0.0);
  const std::size_t summary_at = html.find("<h2>Summary</h2>");
  for (const json& note : j["path_notes"]) {
    const std::size_t at = html.find("<li data-note>" + note.get<std::string>() + "</li>");
    EXPECT_LT(at, summary_at) << note;
  }
  EXPECT_EQ(html.find("data-warning="), std::string::npos);
  // the four figures inline, the SoC with them
  for (const char* fig : {"mission_map", "mission_speed_power", "mission_energy", "mission_soc"})
    EXPECT_NE(html.find("data-figure=\"out/" + std::string(fig) + "\" "), std::string::npos) << fig;
}

TEST(MissionCli, ASaturatedMissionShowsTheSaturationWarning) {
  // 40 kg at 5 m/s^2 on 6 V: the plan's acceleration needs more voltage than there is
  testing::ScratchDir dir;
  testing::write_text(dir / "m.toml", "[[leg]]\nname = \"dash\"\nwaypoints = [[3.0, 0.0]]\npayload_mass = 40.0\n");
  const fs::path out = dir / "out";
  const testing::CliRun r = testing::run_ddmr(
      "mission '" + (dir / "m.toml").string() + "' --plot --quiet --set supply.voltage=6 "
      "--set limits.max_accel=5 --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(testing::read_file(out / "summary.json"));
  const double saturated = j["totals"]["saturated_s"].get<double>();
  ASSERT_GT(saturated, 0.0);
  const std::string html = testing::read_file(out / "report.html");
  const std::size_t warn = html.find("<li data-warning=\"saturation\">The motors sat at the voltage "
                                     "available for " + fmt::format("{:.4g}", saturated) +
                                     " s of the mission, in leg[0] round 1");
  ASSERT_NE(warn, std::string::npos) << html.substr(0, 4000);
  EXPECT_LT(warn, html.find("<h2>Summary</h2>"));
  // and summary.json's own warning beside it, as written (its text needs no escaping)
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_NE(html.find("<li data-warning=\"mission\">" + j["warnings"][0].get<std::string>() + "</li>"),
            std::string::npos);
}

TEST(MissionCli, PlotRedrawsAMissionFolderAsTheRunDrewIt) {
  testing::ScratchDir dir;
  testing::write_text(dir / "m.toml", kTwoLegs);
  const fs::path out = dir / "out";
  ASSERT_EQ(testing::run_ddmr("mission '" + (dir / "m.toml").string() + "' --plot --quiet --out '" +
                              out.string() + "'").code, 0);
  const std::map<std::string, std::string> first = drawn_files(out);
  EXPECT_TRUE(first.count("figures/mission_map.svg"));
  EXPECT_FALSE(first.count("figures/trajectory.svg"));  // not drawn as a simulate run
  fs::remove_all(out / "figures");
  fs::remove(out / "report.html");
  const testing::CliRun r = testing::run_ddmr("plot '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::map<std::string, std::string> second = drawn_files(out);
  ASSERT_EQ(second.size(), first.size());
  for (const auto& [name, bytes] : first) EXPECT_TRUE(second.at(name) == bytes) << name;
}

TEST(MissionCli, PlotRefusesABrokenOrSummaryOnlyMissionFolder) {
  testing::ScratchDir dir;
  testing::write_text(dir / "m.toml", kTwoLegs);
  const fs::path out = dir / "out";
  const std::string mission = "mission '" + (dir / "m.toml").string() + "' --quiet --out '" + out.string() + "'";
  ASSERT_EQ(testing::run_ddmr(mission + " --summary-only").code, 0);
  testing::CliRun r = testing::run_ddmr("plot '" + out.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, out.string() + ": no timeseries.csv to draw; expected a mission folder written "
                                  "without --summary-only, got a folder written with --summary-only "
                                  "[hint: ddmr mission " + (dir / "m.toml").string() + " --out " +
                       out.string() + " --plot writes the time series, the figures and report.html]\n");
  EXPECT_FALSE(fs::exists(out / "figures"));
  EXPECT_FALSE(fs::exists(out / "report.html"));
  // the planned paths gone: refused at the file
  ASSERT_EQ(testing::run_ddmr(mission).code, 0);
  fs::remove(out / "path.csv");
  r = testing::run_ddmr("plot '" + out.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out.rfind((out / "path.csv").string() + ": cannot open file; got no such file [hint: ", 0), 0u)
      << r.out;
  EXPECT_FALSE(fs::exists(out / "report.html"));
}
// ---- end the mission report

}  // namespace
}  // namespace ddmr
