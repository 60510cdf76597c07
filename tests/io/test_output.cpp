// Outputs: atomic files, the CSV and JSON contracts, nothing half-written.
#include "ddmr/io/output.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "ddmr/base/error.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, sep)) out.push_back(cell);
  return out;
}

TEST(AtomicFile, AppearsOnlyOnCommit) {
  ScratchDir dir;
  const fs::path target = dir / "a.txt";
  {
    AtomicFile f(target);
    f.write("hello");
    EXPECT_FALSE(fs::exists(target));
    f.commit();
  }
  EXPECT_EQ(testing::read_file(target), "hello");
  {
    AtomicFile f(target);
    f.write("half-written");
  }  // destroyed uncommitted: the old content stays, no temporary is left
  EXPECT_EQ(testing::read_file(target), "hello");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(AtomicFile, UnwritablePlaceIsInputError) {
  ScratchDir dir;
  testing::write_text(dir / "file", "x");
  EXPECT_THROW(AtomicFile(dir / "file" / "a.txt"), InputError);
  try {
    prepare_output_dir(dir / "file" / "sub");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create output folder"), std::string::npos) << e.what();
  }
}

// A full disk: the temporary file is made a link to /dev/full, where every write fails with
// ENOSPC. The failure names the file, keeps the earlier output and leaves no temporary behind.
TEST(AtomicFile, FullDiskIsReportedAndLeavesTheEarlierFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  ScratchDir dir;
  const fs::path target = dir / "t.csv";
  write_file_atomic(target, "earlier");
  fs::create_symlink("/dev/full", dir / (".t.csv.tmp-" + std::to_string(::getpid())));
  try {
    AtomicFile f(target);
    f.write(std::string(1 << 16, 'x'));
    f.commit();
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("t.csv"), std::string::npos) << msg;
    EXPECT_NE(msg.find("No space left on device"), std::string::npos) << msg;
  }
  EXPECT_EQ(testing::read_file(target), "earlier");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

/// A sink that asks for the wheel motion of every row and records what it gets.
struct MotionSink : SampleSink {
  bool wants_motion() const override { return true; }
  void on_sample(const Sample& s) override { plain.push_back(s.time_s); }
  void on_sample_with_motion(const Sample& s, const WheelMotion& w) override {
    times.push_back(s.time_s);
    motions.push_back(w);
  }
  std::vector<double> plain, times;
  std::vector<WheelMotion> motions;
};

TEST(Outputs, ASinkGivenToSimulateToDirGetsTheWheelMotionItAsksFor) {
  ScratchDir dir;
  Scenario s = testing::make_scenario(testing::paper_trapezoid(), ConstantSignal{6.0}, 1.0);
  s.simulation.output_interval = 0.01;
  MotionSink direct, teed;
  ASSERT_TRUE(simulate(s, &direct).ok());
  ASSERT_TRUE(simulate_to_dir(s, dir.path(), &teed).ok());
  ASSERT_GT(direct.motions.size(), 10u);
  EXPECT_TRUE(teed.plain.empty()) << teed.plain.size() << " rows came without their motion";
  ASSERT_EQ(teed.times, direct.times);
  bool accelerating = false;
  for (std::size_t k = 0; k < direct.motions.size(); ++k) {
    const WheelMotion& a = teed.motions[k];
    const WheelMotion& b = direct.motions[k];
    // the same run, so the very same numbers
    EXPECT_EQ(a.w_right, b.w_right) << k;
    EXPECT_EQ(a.w_left, b.w_left) << k;
    EXPECT_EQ(a.a_right, b.a_right) << k;
    EXPECT_EQ(a.a_left, b.a_left) << k;
    EXPECT_EQ(a.j_right, b.j_right) << k;
    EXPECT_EQ(a.j_left, b.j_left) << k;
    accelerating = accelerating || a.a_right > 0.0;
  }
  EXPECT_TRUE(accelerating);  // a start from rest: the motion is not all zeros
  // the CSV still gets every row
  const std::string csv = testing::read_file(dir / "timeseries.csv");
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), direct.times.size() + 1);
}

TEST(Outputs, TimeseriesAndSummaryFollowTheContract) {
  ScratchDir dir;
  Scenario s = testing::make_scenario(testing::paper_trapezoid(), ConstantSignal{6.0}, 2.0);
  s.simulation.output_interval = 0.01;
  testing::CollectSink rows;
  const SimulationResult r = simulate_to_dir(s, dir.path(), &rows);
  ASSERT_TRUE(r.ok());
  std::istringstream csv(testing::read_file(dir / "timeseries.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line + "\n", timeseries_header());
  const std::vector<std::string> cols = split(line, ',');
  ASSERT_EQ(cols.size(), 16u);
  EXPECT_EQ(cols.front(), "time_s");
  EXPECT_EQ(cols.back(), "energy_J");
  std::size_t n = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> cells = split(line, ',');
    ASSERT_EQ(cells.size(), 16u);
    // the shortest representation reads back to the very same double
    EXPECT_EQ(std::strtod(cells[0].c_str(), nullptr), rows.rows[n].time_s);
    EXPECT_EQ(std::strtod(cells[15].c_str(), nullptr), rows.rows[n].energy_J);
    ++n;
  }
  EXPECT_EQ(n, 201u);
  const nlohmann::json j = nlohmann::json::parse(testing::read_file(dir / "summary.json"));
  for (const char* key : {"net_J", "drawn_J", "returned_J", "right_J", "left_J", "copper_loss_J",
                          "friction_loss_J", "kinetic_final_J", "balance_residual_J"}) {
    EXPECT_TRUE(j["energy"].contains(key)) << key;
  }
  for (const char* key : {"time_s", "x_m", "y_m", "heading_rad", "wheel_speed_right_radps",
                          "wheel_speed_left_radps"}) {
    EXPECT_TRUE(j["final"].contains(key)) << key;
  }
  EXPECT_EQ(j["energy"]["net_J"].get<double>(), r.energy.net_J);
  EXPECT_EQ(j["final"]["x_m"].get<double>(), rows.rows.back().x_m);
  EXPECT_EQ(j["peak"]["current_A"].get<double>(), r.peak.current_A);
  EXPECT_EQ(j["solver"]["steps"].get<std::uint64_t>(), r.solver.stats.steps);
  EXPECT_EQ(j["solver"]["rhs_evaluations"].get<std::uint64_t>(), r.solver.stats.rhs_evaluations);
  EXPECT_EQ(j["parameters"]["motor"]["resistance"].get<double>(), 0.7);
  EXPECT_EQ(j["parameters"]["input"]["left"]["type"].get<std::string>(), "constant");
  // scenario.toml reads back to the same run
  const Scenario again = load_scenario(dir / "scenario.toml", std::nullopt, {});
  EXPECT_EQ(simulate(again).energy.net_J, r.energy.net_J);
}

TEST(Outputs, FailedRunWritesNothingAndKeepsEarlierOutputs) {
  ScratchDir dir;
  Scenario good = testing::make_scenario(ConstantSignal{12.0}, ConstantSignal{12.0}, 1.0);
  ASSERT_TRUE(simulate_to_dir(good, dir.path()).ok());
  const std::string before = testing::read_file(dir / "timeseries.csv");
  Scenario bad = good;
  bad.robot.motor.rotor_inertia = 0.0;
  bad.robot.wheel_mass = 0.0;
  bad.robot.chassis_mass = 0.0;
  const SimulationResult r = simulate_to_dir(bad, dir.path());
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(testing::read_file(dir / "timeseries.csv"), before);
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_NE(entry.path().filename().string().front(), '.') << "temporary left: " << entry.path();
  }
}

TEST(Outputs, HumanSummaryNamesTheEnergies) {
  const SimulationResult r = simulate(testing::make_scenario(ConstantSignal{12.0}, ConstantSignal{12.0}, 1.0));
  const std::string s = human_summary(r, 1.0);
  EXPECT_NE(s.find("net"), std::string::npos);
  EXPECT_NE(s.find("drawn"), std::string::npos);
  EXPECT_NE(s.find("exact (closed form"), std::string::npos) << s;  // linear: the exact path
  Scenario turning = testing::make_scenario(ConstantSignal{12.0}, ConstantSignal{6.0}, 1.0);
  turning.robot.chassis_com_offset = 0.05;  // Coriolis: integrated
  const std::string t = human_summary(simulate(turning), 1.0);
  EXPECT_NE(t.find("dopri5 rtol 1e-08"), std::string::npos) << t;
  EXPECT_EQ(t.find("exact"), std::string::npos) << t;
}

}  // namespace
}  // namespace ddmr
