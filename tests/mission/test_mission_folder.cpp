// A mission folder read back: what the run wrote reads as written, and every broken file is
// refused with its position and what was expected (docs/errors.md's format).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/mission/mission.hpp"
#include "ddmr/mission/mission_folder.hpp"
#include "ddmr/mission/mission_output.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;

const char* kMission =
    "[[leg]]\nname = \"out\"\nwaypoints = [[1.0, 0.0]]\n"
    "[[leg]]\nname = \"back\"\nsegments = [{type = \"turn\", angle = 3.14159}, {type = \"line\", length = 1.0}]\n";

/// Writes the mission's outputs into DIR.
void run_into(const fs::path& dir, bool timeseries = true) {
  const MissionSpec m = load_mission_text(kMission, "m.toml");
  const MissionResult r = run_mission_to_dir(m, dir, timeseries);
  ASSERT_TRUE(r.ok()) << r.failure;
}

/// The message read_mission_folder throws for DIR ("" if it reads).
std::string refusal(const fs::path& dir) {
  try {
    read_mission_folder(dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// Replaces the first `from` in FILE by `to`.
void edit(const fs::path& file, const std::string& from, const std::string& to) {
  std::string text = testing::read_file(file);
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  testing::write_text(file, text);
}

TEST(MissionFolder, ReadsWhatTheRunWrote) {
  testing::ScratchDir dir;
  run_into(dir.path());
  const MissionFolder f = read_mission_folder(dir.path());
  EXPECT_TRUE(f.has_timeseries);
  ASSERT_EQ(f.leg_rows.size(), 2u);
  EXPECT_EQ(f.leg_columns.front(), "leg");
  EXPECT_EQ(f.leg_columns.back(), "saturated_s");  // no battery: no soc_end
  // the cells as written: legs.csv's second line, cell by cell
  const std::string legs = testing::read_file(dir / "legs.csv");
  const std::string row1 = legs.substr(legs.find('\n') + 1, legs.find('\n', legs.find('\n') + 1) - legs.find('\n') - 1);
  EXPECT_EQ(text::join(f.leg_rows[0], ","), row1);
  // the planned paths: leg 0 ends at (1, 0); leg 1 turns there, then drives back to the origin
  ASSERT_EQ(f.planned.size(), 2u);
  EXPECT_NEAR(f.planned[0].back().first, 1.0, 1e-12);
  EXPECT_NEAR(f.planned[1].back().first, 0.0, 1e-4);  // the turn is 3.14159, not pi: 1e-6 rad
  EXPECT_EQ(f.summary["legs"][1]["name"], "back");
}

TEST(MissionFolder, ATurnInPlaceHasNoEnergyPerMetre) {
  testing::ScratchDir dir;
  const MissionSpec m = load_mission_text(
      "[[leg]]\nsegments = [{type = \"turn\", angle = 1.5708}]\n[[leg]]\nwaypoints = [[1.0, 1.0]]\n",
      "m.toml");
  ASSERT_TRUE(run_mission_to_dir(m, dir.path()).ok());
  const MissionFolder f = read_mission_folder(dir.path());
  ASSERT_EQ(f.leg_rows.size(), 2u);
  EXPECT_EQ(f.leg_rows[0][6], "");  // energy_per_m_J: the turn drove less than 1 mm
  EXPECT_NE(f.leg_rows[1][6], "");
  // the turn's planned path is its start point, twice
  ASSERT_EQ(f.planned[0].size(), 2u);
  EXPECT_EQ(f.planned[0][0], f.planned[0][1]);
}

TEST(MissionFolder, RefusesBrokenFilesWithTheirPosition) {
  testing::ScratchDir scratch;
  const fs::path dir = scratch / "out";
  run_into(dir);
  const std::string d = dir.string();
  {  // a column renamed in legs.csv's header
    edit(dir / "legs.csv", "duration_s", "duration_x");
    EXPECT_EQ(refusal(dir),
              d + "/legs.csv:1:16: unexpected column; expected leg,distance_m,duration_s,net_J,drawn_J,"
                  "returned_J,energy_per_m_J,cross_track_rms_m,cross_track_max_m,peak_current_A,"
                  "saturated_s, got \"duration_x\"");
    edit(dir / "legs.csv", "duration_x", "duration_s");
  }
  {  // a row too few: legs.csv and summary.json disagree
    const std::string legs = testing::read_file(dir / "legs.csv");
    testing::write_text(dir / "legs.csv", legs.substr(0, legs.rfind('\n', legs.size() - 2) + 1));
    EXPECT_EQ(refusal(dir), d + "/legs.csv: does not match summary.json; expected one row per leg run "
                                "of summary.json (2), got 1 rows");
    testing::write_text(dir / "legs.csv", legs);
  }
  {  // a cell that is not a number
    const std::string path = testing::read_file(dir / "path.csv");
    edit(dir / "path.csv", "\n0,0,0\n", "\n0,abc,0\n");
    EXPECT_EQ(refusal(dir), d + "/path.csv:2:3: x_m: not a finite number; expected a number, got \"abc\"");
    // a leg out of order
    testing::write_text(dir / "path.csv", path + "0,1,1\n");
    EXPECT_NE(refusal(dir).find("path.csv:" + std::to_string(std::count(path.begin(), path.end(), '\n') + 1) +
                                ":1: leg: not a leg of the mission; expected a leg index from 1 to 1, in order, got \"0\""),
              std::string::npos)
        << refusal(dir);
    // path.csv missing: a folder of an earlier ddmr
    fs::remove(dir / "path.csv");
    EXPECT_EQ(refusal(dir), d + "/path.csv: cannot open file; got no such file [hint: ddmr mission m.toml "
                                "--out " + d + " writes it]");
    testing::write_text(dir / "path.csv", path);
  }
  {  // summary.json without its legs
    const std::string summary = testing::read_file(dir / "summary.json");
    edit(dir / "summary.json", "\"legs\": [", "\"legz\": [");
    EXPECT_EQ(refusal(dir), d + "/summary.json: legs: missing; expected an array (summary.json of ddmr mission)");
    testing::write_text(dir / "summary.json", summary);
  }
  EXPECT_EQ(refusal(dir), "");
  EXPECT_EQ(refusal(scratch / "none"), (scratch / "none").string() +
                                           ": not an output folder; expected a folder written by ddmr, got does not exist");
}

}  // namespace
}  // namespace ddmr
