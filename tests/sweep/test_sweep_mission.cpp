// A mission as a sweep's base: the header (axes, the result columns, the mission columns, status),
// each row equal to the mission run alone with that value, the legs summed into the row, and the
// refusals (base and mission together, an axis the mission does not know, --preset).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ddmr/mission/mission.hpp"
#include "ddmr/sweep/sweep.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::ScratchDir;

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << p;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

/// Two short legs with a stop, the ideal follower (cheap), a payload picked up on the second.
const char* kMission = R"(robot = "robot.toml"
[limits]
max_speed = 0.4
max_accel = 0.5
max_decel = 0.5
[follower]
type = "ideal"
[[leg]]
segments = [{type = "line", length = 0.6}]
dwell = 0.5
[[leg]]
segments = [{type = "turn", angle = 1.5707963267948966}, {type = "line", length = 0.4}]
payload_mass = 3.0
)";

const char* kRobot = "preset = \"p3dx_measured\"\n";

SweepOptions quiet(unsigned threads) {
  SweepOptions o;
  o.threads = threads;
  o.handle_signals = false;
  return o;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

TEST(SweepMission, HeaderHasTheMissionColumnsBeforeStatus) {
  ScratchDir dir;
  write(dir / "robot.toml", kRobot);
  write(dir / "m.toml", kMission);
  write(dir / "sweep.toml", "mission = \"m.toml\"\n[axes]\n\"limits.max_speed\" = [0.3, 0.4]\n");
  const SweepSpec s = load_sweep(dir / "sweep.toml");
  ASSERT_TRUE(s.mission.has_value());
  EXPECT_EQ(sweep_header(s),
            "limits.max_speed,net_J,drawn_J,returned_J,peak_current_A,final_x_m,final_y_m,"
            "final_heading_rad,saturated_s,max_tracking_error_radps,source_J,bus_J,"
            "current_limited_s,charge_Ah,chemical_J,cutoff_time_s,distance_m,duration_s,"
            "energy_per_m_J,cross_track_rms_m,cross_track_max_m,rounds,soc_end,status");
}

TEST(SweepMission, EachRowIsTheMissionRunAloneWithItsValues) {
  ScratchDir dir;
  write(dir / "robot.toml", kRobot);
  write(dir / "m.toml", kMission);
  write(dir / "sweep.toml",
        "mission = \"m.toml\"\n[axes]\n\"limits.max_speed\" = [0.3, 0.4]\n"
        "\"leg[1].payload_mass\" = [0.0, 6.0]\n");
  const SweepSpec s = load_sweep(dir / "sweep.toml");
  ASSERT_EQ(s.runs(), 4u);
  for (unsigned threads : {1u, 2u}) {
    const fs::path out = dir / ("out" + std::to_string(threads));
    const SweepReport rep = run_sweep(s, out, quiet(threads));
    ASSERT_EQ(rep.runs, 4u);
    EXPECT_EQ(rep.failed, 0u);
    const std::vector<std::string> rows = lines_of(read_file(out / "sweep.csv"));
    ASSERT_EQ(rows.size(), 5u);
    const std::vector<std::string> header = split(rows[0]);
    const double speeds[] = {0.3, 0.3, 0.4, 0.4};
    const double payloads[] = {0.0, 6.0, 0.0, 6.0};
    for (std::size_t i = 0; i < 4; ++i) {
      const std::vector<std::string> cells = split(rows[i + 1]);
      ASSERT_EQ(cells.size(), header.size()) << rows[i + 1];
      EXPECT_EQ(cells.back(), "ok");
      const MissionSpec m = load_mission(
          dir / "m.toml", {"limits.max_speed=" + std::to_string(speeds[i]),
                           "leg[1].payload_mass=" + std::to_string(payloads[i])});
      const MissionResult r = run_mission(m);
      ASSERT_TRUE(r.ok()) << r.failure;
      // the same runs: the same doubles (sweep.csv writes shortest round-trip decimals)
      EXPECT_EQ(std::stod(cells[column(header, "net_J")]), r.energy().net_J) << i;
      EXPECT_EQ(std::stod(cells[column(header, "drawn_J")]), r.energy().drawn_J) << i;
      EXPECT_EQ(std::stod(cells[column(header, "distance_m")]), r.distance_m()) << i;
      EXPECT_EQ(std::stod(cells[column(header, "duration_s")]), r.duration_s()) << i;
      EXPECT_EQ(std::stod(cells[column(header, "peak_current_A")]), r.peak_current_A()) << i;
      EXPECT_EQ(std::stod(cells[column(header, "rounds")]), 1.0);
      // the final pose is the last leg's
      EXPECT_EQ(std::stod(cells[column(header, "final_x_m")]), r.legs.back().end_pose.x) << i;
      // no battery: its columns are empty
      EXPECT_EQ(cells[column(header, "soc_end")], "");
      EXPECT_EQ(cells[column(header, "charge_Ah")], "");
    }
    // a heavier payload on leg 1 costs more; a faster plan is shorter
    const auto net = [&](std::size_t i) { return std::stod(split(rows[i + 1])[column(header, "net_J")]); };
    const auto dur = [&](std::size_t i) { return std::stod(split(rows[i + 1])[column(header, "duration_s")]); };
    EXPECT_GT(net(1), net(0));
    EXPECT_LT(dur(2), dur(0));
  }
  // any thread count writes the same file
  EXPECT_EQ(read_file(dir / "out1" / "sweep.csv"), read_file(dir / "out2" / "sweep.csv"));
}

TEST(SweepMission, BaseAndMissionTogetherAreRefusedAtTheMissionKey) {
  ScratchDir dir;
  write(dir / "robot.toml", kRobot);
  write(dir / "m.toml", kMission);
  write(dir / "sweep.toml",
        "base = \"robot.toml\"\nmission = \"m.toml\"\n[axes]\n\"limits.max_speed\" = [0.3]\n");
  try {
    (void)load_sweep(dir / "sweep.toml");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep.toml:2:11: mission"), std::string::npos) << e.what();
  }
}

TEST(SweepMission, AnAxisTheMissionRefusesIsLocatedAtTheAxis) {
  ScratchDir dir;
  write(dir / "robot.toml", kRobot);
  write(dir / "m.toml", kMission);
  write(dir / "sweep.toml", "mission = \"m.toml\"\n[axes]\n\"limits.max_speed\" = [0.3, -1.0]\n");
  try {
    (void)load_sweep(dir / "sweep.toml");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("sweep.toml:3:"), std::string::npos) << what;
    EXPECT_NE(what.find("limits.max_speed"), std::string::npos) << what;
  }
}

TEST(SweepMission, PresetIsRefused) {
  ScratchDir dir;
  write(dir / "robot.toml", kRobot);
  write(dir / "m.toml", kMission);
  write(dir / "sweep.toml", "mission = \"m.toml\"\n[axes]\n\"limits.max_speed\" = [0.3]\n");
  EXPECT_THROW((void)load_sweep(dir / "sweep.toml", std::string("p3dx")), InputError);
}

}  // namespace
}  // namespace ddmr
