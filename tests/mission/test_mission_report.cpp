// report.html of a mission folder: its warnings from summary.json (a saturated mission is a
// "saturation" warning, as a saturated simulate run is), the page itself, and the folders it
// refuses without writing anything.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ddmr/base/error.hpp"
#include "ddmr/mission/mission.hpp"
#include "ddmr/mission/mission_output.hpp"
#include "ddmr/mission/mission_report.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<std::string> kinds(const std::vector<RunWarning>& w) {
  std::vector<std::string> k;
  for (const RunWarning& x : w) k.push_back(x.kind);
  return k;
}

TEST(MissionWarnings, ASaturatedMissionIsASaturationWarning) {
  const json summary = json::parse(R"({
    "totals": {"saturated_s": 0.75},
    "legs": [{"leg": 0, "round": 1, "saturated_s": 0, "end_position_error_m": 0.01},
             {"leg": 1, "round": 2, "saturated_s": 0.75, "end_position_error_m": 0.0527,
              "current_limited_s": 0.25}],
    "warnings": ["leg[1] (round 2): the motors sat at the voltage available for 0.75 s"]})");
  const std::vector<RunWarning> w = mission_warnings(summary);
  ASSERT_EQ(kinds(w), (std::vector<std::string>{"saturation", "current_limit", "mission"}));
  EXPECT_EQ(w[0].text,
            "The motors sat at the voltage available for 0.75 s of the mission, in leg[1] round 2 "
            "(0.75 s): the plans ask more than the motors give, so the robot did not follow them "
            "there (largest end position error of those legs 0.0527 m). The energies are those of "
            "the motion it made, not of the one planned.");
  EXPECT_NE(w[1].text.find("in leg[1] round 2 (0.25 s)"), std::string::npos) << w[1].text;
  EXPECT_EQ(w[2].text, "leg[1] (round 2): the motors sat at the voltage available for 0.75 s");
}

TEST(MissionWarnings, NoneForAMissionThatFollowedItsPlans) {
  const json summary = json::parse(R"({"totals": {"saturated_s": 0},
    "legs": [{"leg": 0, "round": 1, "saturated_s": 0, "current_limited_s": 0}], "warnings": []})");
  EXPECT_TRUE(mission_warnings(summary).empty());
}

/// A small mission run into DIR.
void run_into(const fs::path& dir, bool timeseries = true) {
  const MissionSpec m = load_mission_text(
      "[[leg]]\nname = \"to <the> shelf & back\"\nwaypoints = [[1.0, 0.0], [1.0, 1.0]]\n", "m.toml");
  ASSERT_TRUE(run_mission_to_dir(m, dir, timeseries).ok());
}

TEST(MissionReport, IsOnePageWithTheTotalsLegsAndFigures) {
  testing::ScratchDir scratch;
  const fs::path dir = scratch / "run";
  run_into(dir);
  const fs::path out = write_mission_report(dir);
  EXPECT_EQ(out, dir / "report.html");
  const std::string html = testing::read_file(out);
  const json summary = json::parse(testing::read_file(dir / "summary.json"));
  // the leg's name escaped, every total as summary.json has it
  EXPECT_NE(html.find("to &lt;the&gt; shelf &amp; back"), std::string::npos);
  for (const char* k : {"distance_m", "duration_s", "net_J", "drawn_J", "returned_J", "energy_per_m_J",
                        "peak_current_A", "saturated_s", "cross_track_rms_m", "cross_track_max_m"})
    EXPECT_NE(html.find(fmt::format("data-key=\"totals.{}\" data-value=\"{}\"", k, summary["totals"][k].dump())),
              std::string::npos)
        << k;
  // no battery: no state of charge
  EXPECT_EQ(html.find("totals.soc_start"), std::string::npos);
  // the mission's figures only, inline
  std::size_t images = 0;
  for (std::size_t at = html.find("src=\"data:image/png;base64,"); at != std::string::npos;
       at = html.find("src=\"data:image/png;base64,", at + 1))
    ++images;
  EXPECT_EQ(images, 3u);  // map, speed and power, energy (no battery: no SoC)
  EXPECT_NE(html.find("data-figure=\"run/mission_map\""), std::string::npos);
  EXPECT_EQ(html.find("data-figure=\"run/trajectory\""), std::string::npos);
  EXPECT_NE(html.find("Content-Security-Policy"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

TEST(MissionReport, RefusedFoldersGetNothingWritten) {
  testing::ScratchDir scratch;
  // --summary-only: no time series to draw
  const fs::path so = scratch / "so";
  run_into(so, false);
  try {
    write_mission_report(so);
    ADD_FAILURE() << "a summary-only folder was drawn";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              so.string() + ": no timeseries.csv to draw; expected a mission folder written without "
                            "--summary-only, got a folder written with --summary-only [hint: ddmr "
                            "mission m.toml --out " + so.string() +
                  " --plot writes the time series, the figures and report.html]");
  }
  EXPECT_FALSE(fs::exists(so / "figures"));
  EXPECT_FALSE(fs::exists(so / "report.html"));
  // the run report's drawing refuses a mission folder instead of drawing it as a simulate run
  const fs::path dir = scratch / "run";
  run_into(dir);
  try {
    write_report(dir);
    ADD_FAILURE() << "write_report drew a mission folder";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(": holds the outputs of ddmr mission; expected a folder of "
                                         "ddmr simulate, compare, reproduce or endurance"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "figures"));
  // gnuplot missing: PlotError, and neither figures nor the page appear
  PlotOptions missing;
  missing.gnuplot = (scratch / "no-such-gnuplot").string();
  EXPECT_THROW(write_mission_report(dir, missing), PlotError);
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  EXPECT_FALSE(fs::exists(dir / "figures" / "mission_map.svg"));
}

}  // namespace
}  // namespace ddmr
