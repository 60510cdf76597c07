// Parameter sweeps: the rows a grid or a zip produces, the values of ranges and seeded samples,
// bad sweep files, failed runs as rows, identical output for any thread count and under MPI, an
// interrupted sweep resumed without repeating or losing rows, and flat memory.
#include "ddmr/sweep/sweep.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "ddmr/io/output.hpp"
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

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

/// A short, cheap base run (the sweeps below need many rows, not long ones).
const char* kShortBase = "[simulation]\nduration = 0.2\n";

SweepOptions quiet_options(unsigned threads, std::uint64_t block = 0) {
  SweepOptions o;
  o.threads = threads;
  o.block = block;
  o.handle_signals = false;
  return o;
}

TEST(SweepFile, GridRowsAreEveryCombinationFirstAxisSlowest) {
  ScratchDir dir;
  write(dir / "sweep.toml",
        "[axes]\n\"payload.mass\" = [0, 5]\n\"motor.resistance\" = { from = 0.6, to = 0.8, count = 3 }\n");
  const SweepSpec s = load_sweep(dir / "sweep.toml");
  ASSERT_EQ(s.runs(), 6u);
  const std::vector<std::string> expected = {"0,0.6", "0,0.7", "0,0.8", "5,0.6", "5,0.7", "5,0.8"};
  for (std::uint64_t i = 0; i < 6; ++i) EXPECT_EQ(s.run_cells(i), expected[i]) << i;
  std::vector<std::string> sets;
  s.run_sets(4, sets);
  EXPECT_EQ(sets, (std::vector<std::string>{"payload.mass=5", "motor.resistance=0.7"}));
  EXPECT_EQ(sweep_header(s),
            "payload.mass,motor.resistance,net_J,drawn_J,returned_J,peak_current_A,final_x_m,"
            "final_y_m,final_heading_rad,saturated_s,max_tracking_error_radps,source_J,bus_J,"
            "current_limited_s,charge_Ah,chemical_J,cutoff_time_s,status");
}

TEST(SweepFile, ZipRowsTakeTheIthValuesTogether) {
  ScratchDir dir;
  write(dir / "sweep.toml",
        "mode = \"zip\"\n[axes]\n\"payload.mass\" = [0, 5, 10]\n"
        "\"dynamics.model\" = [\"planar\", \"per_wheel\", \"planar\"]\n");
  const SweepSpec s = load_sweep(dir / "sweep.toml");
  ASSERT_EQ(s.runs(), 3u);
  EXPECT_EQ(s.run_cells(1), "5,per_wheel");
  std::vector<std::string> sets;
  s.run_sets(1, sets);
  EXPECT_EQ(sets, (std::vector<std::string>{"payload.mass=5", "dynamics.model=\"per_wheel\""}));
}

TEST(SweepFile, NestedKeysAndBaseRelativeToTheSweepFile) {
  ScratchDir dir;
  fs::create_directories(dir / "runs");
  write(dir / "base.toml", "[payload]\nmass = 3.0\n");
  write(dir / "runs" / "sweep.toml", "base = \"../base.toml\"\n[axes.motor]\nresistance = [0.5, 0.9]\n");
  const SweepSpec s = load_sweep(dir / "runs" / "sweep.toml");
  ASSERT_EQ(s.axes.size(), 1u);
  EXPECT_EQ(s.axes[0].key, "motor.resistance");
  ASSERT_TRUE(s.base.has_value());
  EXPECT_TRUE(fs::equivalent(*s.base, dir / "base.toml"));
}

TEST(SweepFile, StepRangesIncludeTheEndWithinRounding) {
  ScratchDir dir;
  write(dir / "sweep.toml", "[axes]\n\"initial.x\" = { from = 0.0, to = 0.3, step = 0.1 }\n"
                            "\"initial.y\" = { from = 1.0, to = 0.0, step = -0.25 }\n");
  const SweepSpec s = load_sweep(dir / "sweep.toml");
  ASSERT_EQ(s.axes[0].size(), 4u);  // 0, 0.1, 0.2, 0.30000000000000004: 0.3 / 0.1 = 2.9999...
  ASSERT_EQ(s.axes[1].size(), 5u);
  EXPECT_EQ(s.axes[1].number(4), 0.0);
  EXPECT_EQ(s.axes[0].number(3), 3 * 0.1);
}

TEST(SweepFile, LinspaceEndsAreExact) {
  SweepAxis a;
  a.kind = SweepAxis::Kind::linspace;
  a.from = 0.1;
  a.to = 0.7;
  a.count = 7;
  EXPECT_EQ(a.number(0), 0.1);
  EXPECT_EQ(a.number(6), 0.7);
  EXPECT_NEAR(a.number(3), 0.4, 1e-16);
}

TEST(SweepFile, UniformSamplesAreSeededInRangeAndSpread) {
  SweepAxis a;
  a.kind = SweepAxis::Kind::uniform;
  a.from = 0.6;
  a.to = 0.8;
  a.count = 20000;
  a.seed = 7;
  SweepAxis b = a;
  b.seed = 8;
  double sum = 0.0, lo = 1.0, hi = 0.0;
  int differ = 0;
  for (std::uint64_t i = 0; i < a.count; ++i) {
    const double v = a.number(i);
    ASSERT_GE(v, 0.6);
    ASSERT_LT(v, 0.8);
    EXPECT_EQ(v, a.number(i));  // a pure function of (seed, i)
    sum += v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    differ += v != b.number(i) ? 1 : 0;
  }
  // mean of U(0.6, 0.8) is 0.7 with standard error 0.2 / sqrt(12 n) = 4e-4; 5 sigma
  EXPECT_NEAR(sum / static_cast<double>(a.count), 0.7, 5 * 0.2 / std::sqrt(12.0 * 20000));
  EXPECT_LT(lo, 0.6 + 0.001);
  EXPECT_GT(hi, 0.8 - 0.001);
  EXPECT_EQ(differ, 20000);  // another seed, other samples
}

struct BadSweep {
  std::string name;
  std::string toml;
  std::string fragment;  // expected in what(), position included
};

class SweepFileErrors : public ::testing::TestWithParam<BadSweep> {};

TEST_P(SweepFileErrors, AreLocatedOneLineMessages) {
  ScratchDir dir;
  write(dir / "s.toml", GetParam().toml);
  std::string what = "(no error)";
  try {
    (void)load_sweep(dir / "s.toml");
  } catch (const InputError& e) {
    what = e.what();
  }
  const std::string expected = (dir / "s.toml").string() + GetParam().fragment;
  EXPECT_NE(what.find(expected), std::string::npos) << "expected: " << expected << "\n     got: " << what;
  EXPECT_EQ(what.find('\n'), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SweepFileErrors,
    ::testing::Values(
        BadSweep{"invalid_toml", "[axes\n", ":1:6: invalid TOML"},
        BadSweep{"unknown_top_key", "modes = \"grid\"\n[axes]\n\"payload.mass\" = [1]\n",
                 ":1:1: modes: unknown key; expected one of base, mission, mode, axes [hint: did you mean mode?]"},
        BadSweep{"unknown_top_key_axis", "axis = 1\n[axes]\n\"payload.mass\" = [1]\n",
                 ":1:1: axis: unknown key; expected one of base, mission, mode, axes [hint: did you mean axes?]"},
        BadSweep{"unknown_scenario_section", "[axes]\n\"simulaton.duration\" = [1, 2]\n",
                 ":2:1: axes.\"simulaton.duration\": unknown key [hint: did you mean simulation.duration?]"},
        BadSweep{"unknown_nested_key", "[axes.motor]\nresistanc = [0.6, 0.7]\n",
                 ":2:1: axes.\"motor.resistanc\": unknown key [hint: did you mean motor.resistance?]"},
        BadSweep{"range_key_typo", "[axes]\n\"payload.mass\" = { from = 0.0, to = 1.0, cont = 3 }\n",
                 ":2:42: axes.\"payload.mass\".cont: unknown key; expected one of from, to, count, step "
                 "[hint: did you mean count?]"},
        // control characters in what the file says are escaped, so the message stays one line
        BadSweep{"control_char_in_axis_key", "[axes]\n\"payload\\nmass\\u0001\" = [1]\n",
                 ":2:1: axes.\"payload\\nmass\\x01\": unknown key"},
        BadSweep{"control_char_in_mode", "mode = \"gr\\tid\\r\"\n[axes]\n\"payload.mass\" = [1]\n",
                 ":1:8: mode: unknown value; expected one of \"grid\", \"zip\", got \"gr\\tid\\r\""},
        BadSweep{"control_char_in_top_key", "\"mo\\u0007de\" = 1\n[axes]\n\"payload.mass\" = [1]\n",
                 ":1:1: mo\\x07de: unknown key"},
        BadSweep{"missing_axes", "mode = \"grid\"\n", ": axes: missing required key"},
        BadSweep{"axes_not_a_table", "axes = 3\n", ":1:8: axes: must be a table"},
        BadSweep{"no_axes", "[axes]\n", ":1:1: axes: no axes"},
        BadSweep{"bad_mode", "mode = \"cross\"\n[axes]\n\"payload.mass\" = [1]\n",
                 ":1:8: mode: unknown value; expected one of \"grid\", \"zip\", got \"cross\""},
        BadSweep{"unknown_scenario_key", "[axes]\n\"payload.mas\" = [1, 2]\n",
                 ":2:1: axes.\"payload.mas\": unknown key [hint: did you mean payload.mass?]"},
        BadSweep{"empty_axis", "[axes]\n\"payload.mass\" = []\n",
                 ":2:1: axes.\"payload.mass\": empty axis; expected at least one value"},
        BadSweep{"zip_lengths",
                 "mode = \"zip\"\n[axes]\n\"payload.mass\" = [1, 2, 3]\n\"motor.resistance\" = [0.5, 0.6]\n",
                 ":4:1: axes.\"motor.resistance\": zipped axes must have the same length; expected 3 "
                 "values, as \"payload.mass\", got 2 values"},
        BadSweep{"string_for_number", "[axes]\n\"payload.mass\" = [1, \"heavy\"]\n",
                 ":2:1: axes.\"payload.mass\": must be a number; expected a number, got a string \"heavy\""},
        BadSweep{"bool_value", "[axes]\n\"payload.mass\" = [true]\n",
                 ":2:19: axes.\"payload.mass\"[0]: must be a number or a string"},
        BadSweep{"out_of_domain", "[axes]\n\"payload.mass\" = [1, -2]\n",
                 ":2:1: axes.\"payload.mass\": must be >= 0; expected >= 0, got -2"},
        BadSweep{"range_end_out_of_domain", "[axes]\n\"motor.resistance\" = { from = 0.0, to = 1.0, count = 3 }\n",
                 ":2:1: axes.\"motor.resistance\": must be > 0; expected > 0, got 0"},
        BadSweep{"count_zero", "[axes]\n\"payload.mass\" = { from = 0.0, to = 1.0, count = 0 }\n",
                 ":2:50: axes.\"payload.mass\".count: must be >= 1"},
        BadSweep{"count_and_step", "[axes]\n\"payload.mass\" = { from = 0.0, to = 1.0, count = 3, step = 0.5 }\n",
                 ":2:1: axes.\"payload.mass\": give count or step, not both or neither"},
        BadSweep{"step_wrong_sign", "[axes]\n\"payload.mass\" = { from = 0.0, to = 1.0, step = -0.5 }\n",
                 ":2:49: axes.\"payload.mass\".step: must be non-zero and lead from `from` to `to`"},
        BadSweep{"missing_to", "[axes]\n\"payload.mass\" = { from = 0.0, count = 3 }\n",
                 ":2:1: axes.\"payload.mass\": missing to; expected a number"},
        BadSweep{"range_unknown_key", "[axes]\n\"payload.mass\" = { from = 0.0, to = 1.0, num = 3 }\n",
                 ":2:42: axes.\"payload.mass\".num: unknown key; expected one of from, to, count, step"},
        BadSweep{"uniform_reversed", "[axes]\n\"payload.mass\" = { uniform = [2.0, 1.0], count = 3, seed = 1 }\n",
                 ":2:30: axes.\"payload.mass\".uniform: must be finite with low < high"},
        BadSweep{"uniform_without_seed", "[axes]\n\"payload.mass\" = { uniform = [1.0, 2.0], count = 3 }\n",
                 ":2:1: axes.\"payload.mass\": missing seed"},
        BadSweep{"non_numeric_range", "[axes]\n\"payload.mass\" = { from = \"a\", to = 1.0, count = 3 }\n",
                 ":2:27: axes.\"payload.mass\".from: must be a number"},
        BadSweep{"base_missing", "base = \"nope.toml\"\n[axes]\n\"payload.mass\" = [1]\n",
                 ":1:8: base: cannot open base scenario (no such file); expected a readable scenario file"},
        BadSweep{"base_not_string", "base = 3\n[axes]\n\"payload.mass\" = [1]\n",
                 ":1:8: base: must be a string"},
        BadSweep{"too_many_runs",
                 "[axes]\n\"initial.x\" = { from = 0.0, to = 1.0, count = 1000000 }\n"
                 "\"initial.y\" = { from = 0.0, to = 1.0, count = 1000000 }\n"
                 "\"initial.heading\" = { from = 0.0, to = 1.0, count = 1000000 }\n",
                 ":1:1: axes: too many runs"}),
    [](const auto& param_info) { return param_info.param.name; });

TEST(SweepFile, ExamplesLoad) {
  const fs::path ex = fs::path(DDMR_SOURCE_DIR) / "examples" / "sweeps";
  EXPECT_EQ(load_sweep(ex / "payload_speed.toml").runs(), 21u * 3u * 3u * 100u);
  const SweepSpec zip = load_sweep(ex / "turning_zip.toml");
  EXPECT_EQ(zip.runs(), 5u);
  EXPECT_EQ(zip.run_cells(2), "6,0.04,planar");
}

TEST(SweepFile, AStringValueWithControlCharactersIsQuotedForTheScenarioAndEscapedInTheMessage) {
  ScratchDir dir;
  write(dir / "s.toml", "[axes]\n\"dynamics.model\" = [\"pla\\nnar\\u0001\"]\n");
  std::string what = "(no error)";
  try {
    (void)load_sweep(dir / "s.toml");
  } catch (const InputError& e) {
    what = e.what();
  }
  // the value reaches the scenario whole (as a TOML string) and the message shows it escaped
  EXPECT_NE(what.find(":2:1: axes.\"dynamics.model\": unknown value"), std::string::npos) << what;
  EXPECT_NE(what.find("\"pla\\nnar\\x01\""), std::string::npos) << what;
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  EXPECT_EQ(what.find('\x01'), std::string::npos) << what;
}

TEST(SweepFile, IsReadThroughTheOneBoundedFileReader) {
  ScratchDir dir;
  fs::create_directory(dir / "folder.toml");
  for (const auto& [path, why] : {std::pair{dir / "folder.toml", "is a directory"},
                                  std::pair{dir / "nope.toml", "no such file"},
                                  std::pair{fs::path("/dev/zero"), "not a regular file"}}) {
    try {
      (void)load_sweep(path);
      ADD_FAILURE() << path << " was read";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), path.string() + ": cannot open sweep file (" + why + ")");
    }
  }
}

TEST(SweepColumns, EachResultColumnIsDeclaredOnceWithItsUnit) {
  const auto cols = sweep_result_columns();
  ASSERT_EQ(cols.size(), 15u);
  std::string listed;  // as docs/sweep.md lists them
  for (const SweepColumn& c : cols) {
    std::string name = c.name, unit = c.unit;
    if (unit == "rad/s") unit = "radps";  // a column name spells the unit without the slash
    ASSERT_GT(name.size(), unit.size() + 1) << name;
    EXPECT_EQ(name.substr(name.size() - unit.size() - 1), "_" + unit) << name;
    EXPECT_NE(std::string(c.meaning), "") << name;
    listed += name + ", ";
  }
  listed += kSweepStatusColumn;
  EXPECT_EQ(sweep_result_header(),
            "net_J,drawn_J,returned_J,peak_current_A,final_x_m,final_y_m,final_heading_rad,"
            "saturated_s,max_tracking_error_radps,source_J,bus_J,current_limited_s,charge_Ah,"
            "chemical_J,cutoff_time_s,status");
  const std::string docs = read_file(fs::path(DDMR_SOURCE_DIR) / "docs" / "sweep.md");
  EXPECT_NE(docs.find("`" + listed + "`"), std::string::npos) << "docs/sweep.md should list `" << listed << "`";
}

TEST(SweepColumns, RowsComeFromTheAccessorsAndNeverHoldANonFiniteNumber) {
  SimulationResult r;
  r.energy.net_J = 1.5;
  r.energy.drawn_J = 2.0;
  r.energy.returned_J = 0.5;
  r.peak.current_A = 3.0;
  r.final.x_m = 0.25;
  r.final.y_m = -1.0;
  r.final.heading_rad = 0.1;
  ASSERT_TRUE(r.ok());
  // a voltage-driven run has no speed controller: its tracking cells are empty
  EXPECT_EQ(sweep_result_cells(r), "1.5,2,0.5,3,0.25,-1,0.1,,,0,0,,,,,ok");
  // a motion run: its tracking numbers; saturated when its motors sat at the supply voltage
  r.tracking = TrackingReport{};
  r.tracking->max_wheel_speed_error_radps = 0.125;
  EXPECT_EQ(sweep_result_cells(r), "1.5,2,0.5,3,0.25,-1,0.1,0,0.125,0,0,,,,,ok");
  r.tracking->saturated_time_s = 0.75;
  EXPECT_EQ(sweep_result_cells(r), "1.5,2,0.5,3,0.25,-1,0.1,0.75,0.125,0,0,,,,,saturated");
  r.tracking->max_wheel_speed_error_radps = std::numeric_limits<double>::infinity();
  EXPECT_EQ(sweep_result_cells(r), ",,,,,,,,,,,,,,,non-finite result: max_tracking_error_radps = inf");
  r.tracking.reset();
  r.final.y_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(sweep_result_cells(r), ",,,,,,,,,,,,,,,non-finite result: final_y_m = nan");
  r.status = IntegrationStatus::step_underflow;
  r.failure_cause = "step size underflow at t = 0 s, again";
  EXPECT_EQ(sweep_result_cells(r), ",,,,,,,,,,,,,,,\"step size underflow at t = 0 s, again\"");
}

// ------------------------------------------------------------------------------------------------
// Running

/// A sweep folder with a short base and the given axes.
fs::path make_sweep(const ScratchDir& dir, const std::string& axes, const std::string& mode = "grid") {
  write(dir / "base.toml", kShortBase);
  write(dir / "sweep.toml", "base = \"base.toml\"\nmode = \"" + mode + "\"\n[axes]\n" + axes);
  return dir / "sweep.toml";
}

TEST(SweepRun, RowsEqualSingleRunsOfTheSameScenarios) {
  ScratchDir dir;
  const fs::path file = make_sweep(dir, "\"payload.mass\" = [0, 7.5]\n\"input.right.amplitude\" = [6.0, 12.0]\n");
  const SweepSpec s = load_sweep(file);
  const SweepReport rep = run_sweep(s, dir / "out", quiet_options(2));
  EXPECT_EQ(rep.runs, 4u);
  EXPECT_EQ(rep.failed, 0u);
  const auto lines = lines_of(read_file(dir / "out" / "sweep.csv"));
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0], sweep_header(s));
  std::vector<std::string> sets;
  for (std::uint64_t i = 0; i < 4; ++i) {
    s.run_sets(i, sets);
    const Scenario sc = load_scenario(dir / "base.toml", std::nullopt, sets);
    const SimulationResult r = simulate(sc, nullptr, RunOptions{.output_clock = false});
    EXPECT_EQ(lines[i + 1], s.run_cells(i) + "," + sweep_result_cells(r)) << i;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "sweep.csv.part"));
  EXPECT_TRUE(fs::exists(dir / "out" / "sweep.json"));
}

/// The column of `name` in a CSV header line.
std::size_t column_of(const std::string& header, const std::string& name) {
  std::size_t col = 0, at = 0;
  for (std::size_t next; (next = header.find(',', at)) != std::string::npos; at = next + 1, ++col) {
    if (header.substr(at, next - at) == name) return col;
  }
  return header.substr(at) == name ? col : std::string::npos;
}

/// The cell in column `col` of a CSV row without quoted cells.
std::string cell_of(const std::string& row, std::size_t col) {
  std::size_t at = 0;
  for (std::size_t i = 0; i < col; ++i) at = row.find(',', at) + 1;
  return row.substr(at, row.find(',', at) - at);
}

TEST(SweepRun, MovesTheSupplyCannotDriveAreMarkedSaturatedAndCounted) {
  // 5 m moves under speed control at 12 V: in 2 s and 3 s the profile asks more than the supply
  // gives (the motors sit at 12 V and the robot stops short); in 6 s and 10 s it is followed
  ScratchDir dir;
  write(dir / "base.toml", "[motion]\ntype = \"trapezoid\"\ndistance = 5.0\nduration = 6.0\n"
                           "accel_fraction = 0.25\n[supply]\nvoltage = 12.0\n");
  write(dir / "sweep.toml", "base = \"base.toml\"\n[axes]\n\"motion.duration\" = [2.0, 3.0, 6.0, 10.0]\n");
  const SweepSpec s = load_sweep(dir / "sweep.toml");
  const SweepReport rep = run_sweep(s, dir / "out", quiet_options(2));
  EXPECT_EQ(rep.runs, 4u);
  EXPECT_EQ(rep.failed, 0u);
  EXPECT_EQ(rep.saturated, 2u);
  const auto lines = lines_of(read_file(dir / "out" / "sweep.csv"));
  ASSERT_EQ(lines.size(), 5u);
  const std::size_t sat = column_of(lines[0], "saturated_s");
  const std::size_t err = column_of(lines[0], "max_tracking_error_radps");
  const std::size_t status = column_of(lines[0], "status");
  const std::size_t x = column_of(lines[0], "final_x_m");
  ASSERT_NE(sat, std::string::npos);
  ASSERT_NE(err, std::string::npos);
  std::vector<std::string> sets;
  for (std::uint64_t i = 0; i < 4; ++i) {
    s.run_sets(i, sets);
    // with the output clock, as `ddmr simulate` runs it: the tracking error is measured at its
    // samples (the sweep keeps the clock for motion runs)
    const SimulationResult r = simulate(load_scenario(dir / "base.toml", std::nullopt, sets), nullptr);
    ASSERT_TRUE(r.ok() && r.tracking) << i;
    // the cells are the run's own tracking report, shortest round-trip decimals
    EXPECT_EQ(cell_of(lines[i + 1], sat), fmt::format("{}", r.tracking->saturated_time_s)) << i;
    EXPECT_EQ(cell_of(lines[i + 1], err), fmt::format("{}", r.tracking->max_wheel_speed_error_radps)) << i;
    EXPECT_EQ(cell_of(lines[i + 1], status), i < 2 ? "saturated" : "ok") << lines[i + 1];
    EXPECT_EQ(r.tracking->saturated(), i < 2) << i;
  }
  // a saturated row keeps its numbers: the 2 s move stops well short of 5 m
  EXPECT_LT(std::stod(cell_of(lines[1], x)), 4.9) << lines[1];
  EXPECT_NEAR(std::stod(cell_of(lines[4], x)), 5.0, 1e-3) << lines[4];
}

TEST(SweepRun, OutputIsIdenticalForOneAndTwoThreadsAndAnyBlockSize) {
  ScratchDir dir;
  const fs::path file = make_sweep(
      dir, "\"payload.mass\" = { from = 0.0, to = 20.0, count = 11 }\n"
           "\"motor.resistance\" = { uniform = [0.6, 0.8], count = 9, seed = 7 }\n");
  const SweepSpec s = load_sweep(file);
  (void)run_sweep(s, dir / "one", quiet_options(1));
  (void)run_sweep(s, dir / "two", quiet_options(2, 7));
  (void)run_sweep(s, dir / "three", quiet_options(3, 1));
  const std::string a = read_file(dir / "one" / "sweep.csv");
  EXPECT_EQ(lines_of(a).size(), 1u + 99u);
  EXPECT_EQ(a, read_file(dir / "two" / "sweep.csv"));
  EXPECT_EQ(a, read_file(dir / "three" / "sweep.csv"));
}

TEST(SweepRun, SettingNumericKeysDirectlyGivesTheRowsOfReparsingTheScenario) {
  ScratchDir dir;
  // plain numeric keys of every kind (robot, derived inertia follows wheel.mass, solver, pose,
  // supply), with a combination the limits refuse (0 inertia when every mass and rotor is 0)
  const fs::path file = make_sweep(dir,
                                   "\"wheel.mass\" = [0, 1.48]\n"
                                   "\"chassis.mass\" = [0, 6.04]\n"
                                   "\"motor.rotor_inertia\" = [0, 0.0713]\n"
                                   "\"initial.heading\" = { from = 0.0, to = 1.0, count = 2 }\n"
                                   "\"supply.regen_efficiency\" = [0.5]\n"
                                   "\"input.left.amplitude\" = [9.0, 12.0]\n");
  const SweepSpec s = load_sweep(file);
  SweepOptions slow = quiet_options(2);
  slow.reparse = true;
  (void)run_sweep(s, dir / "fast", quiet_options(2));
  (void)run_sweep(s, dir / "slow", slow);
  const std::string fast_csv = read_file(dir / "fast" / "sweep.csv");
  EXPECT_EQ(fast_csv, read_file(dir / "slow" / "sweep.csv"));
  EXPECT_EQ(lines_of(fast_csv).size(), 1u + 32u);
  EXPECT_NE(fast_csv.find("invalid: robot: the drive has no inertia"), std::string::npos) << fast_csv;
}

TEST(SweepRun, AFailedRunIsARowAndTheOthersComplete) {
  ScratchDir dir;
  // an integration that underflows (rtol 1e-300), and a combination the scenario refuses
  const fs::path file = make_sweep(dir,
                                   "\"simulation.rtol\" = [1e-8, 1e-300, 1e-6]\n"
                                   "\"simulation.atol\" = [1e-9, 1e-300, 1e-7]\n",
                                   "zip");
  // the stepper, not the exact solution (which needs no tolerance)
  write(dir / "base.toml", std::string(kShortBase) + "method = \"dopri5\"\n");
  const SweepReport rep = run_sweep(load_sweep(file), dir / "out", quiet_options(2));
  EXPECT_EQ(rep.runs, 3u);
  EXPECT_EQ(rep.failed, 1u);
  const auto lines = lines_of(read_file(dir / "out" / "sweep.csv"));
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_NE(lines[1].find(",ok"), std::string::npos);
  EXPECT_EQ(lines[2], "1e-300,1e-300,,,,,,,,,,,,,,,,step size underflow at t = 0 s");
  EXPECT_NE(lines[3].find(",ok"), std::string::npos);

  ScratchDir dir2;
  // each value alone is valid on the base (3 + 4 + 3 = 10 s pulse); period 10 or 20 with a 30 s
  // width is not
  const fs::path file2 = make_sweep(dir2, "\"input.right.period\" = [10, 20]\n\"input.right.width\" = [4, 30]\n");
  const SweepReport rep2 = run_sweep(load_sweep(file2), dir2 / "out", quiet_options(1));
  EXPECT_EQ(rep2.failed, 2u);
  const auto l2 = lines_of(read_file(dir2 / "out" / "sweep.csv"));
  EXPECT_EQ(l2[4], "20,30,,,,,,,,,,,,,,,,\"invalid: input.right.period: must be >= rising + width + falling; "
                   "expected >= 36, got 20\"");
  EXPECT_NE(l2[3].find(",ok"), std::string::npos);  // 20, 4
}

TEST(SweepRun, RefusesAnExistingOutputUnlessForcedAndResumesOnlyTheSameSweep) {
  ScratchDir dir;
  const fs::path file = make_sweep(dir, "\"payload.mass\" = [1, 2]\n");
  const SweepSpec s = load_sweep(file);
  (void)run_sweep(s, dir / "out", quiet_options(1));
  const std::string first = read_file(dir / "out" / "sweep.csv");
  try {
    (void)run_sweep(s, dir / "out", quiet_options(1));
    FAIL() << "overwrote";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep.csv: a sweep output already exists [hint: use --force"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(read_file(dir / "out" / "sweep.csv"), first);
  SweepOptions resume = quiet_options(1);
  resume.resume = true;
  EXPECT_EQ(run_sweep(s, dir / "out", resume).runs, 2u);  // complete already: nothing to do
  SweepOptions force = quiet_options(1);
  force.force = true;
  EXPECT_EQ(run_sweep(s, dir / "out", force).runs, 2u);
  EXPECT_EQ(read_file(dir / "out" / "sweep.csv"), first);

  // a torn partial output of the same sweep is continued; of another sweep, refused
  fs::remove(dir / "out" / "sweep.csv");
  const auto lines = lines_of(first);
  write(dir / "out" / "sweep.csv.part", lines[0] + "\n" + lines[1] + "\n" + lines[2].substr(0, 5));
  try {
    (void)run_sweep(s, dir / "out", quiet_options(1));
    FAIL() << "continued without --resume";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("an interrupted sweep is in the folder [hint: use --resume"),
              std::string::npos)
        << e.what();
  }
  const SweepReport rep = run_sweep(s, dir / "out", resume);
  EXPECT_EQ(rep.resumed_from, 1u);
  EXPECT_EQ(read_file(dir / "out" / "sweep.csv"), first);
  fs::remove(dir / "out" / "sweep.csv");
  write(dir / "out" / "sweep.csv.part", lines[0] + "\n");
  write(file, "base = \"base.toml\"\n[axes]\n\"payload.mass\" = [1, 3]\n");
  try {
    (void)run_sweep(load_sweep(file), dir / "out", resume);
    FAIL() << "resumed another sweep";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("holds a different sweep"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------------------------------------------
// The command: interrupts, MPI, memory

struct Child {
  pid_t pid = -1;
  int status = 0;
  long max_rss_kb = 0;
};

/// Starts `ddmr ARGS...` with stdout and stderr to `log`.
Child spawn(const std::vector<std::string>& args, const fs::path& log) {
  Child c;
  c.pid = ::fork();
  if (c.pid == 0) {
    std::FILE* f = std::fopen(log.c_str(), "w");
    if (f != nullptr) {
      ::dup2(::fileno(f), 1);
      ::dup2(::fileno(f), 2);
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return c;
}

void wait_for(Child& c) {
  struct rusage ru {};
  ::wait4(c.pid, &c.status, 0, &ru);
  c.max_rss_kb = ru.ru_maxrss;
}

TEST(SweepCommand, InterruptKeepsTheRowsAndResumeCompletesTheSameFile) {
  ScratchDir dir;
  // 40,000 short runs: several seconds, long enough to be interrupted in the middle
  write(dir / "base.toml", "[simulation]\nduration = 0.5\n");
  write(dir / "sweep.toml", "base = \"base.toml\"\n[axes]\n"
                            "\"payload.mass\" = { from = 0.0, to = 20.0, count = 200 }\n"
                            "\"motor.resistance\" = { from = 0.6, to = 0.8, count = 200 }\n");
  const std::string exe = DDMR_EXE, sweep = (dir / "sweep.toml").string();
  Child c = spawn({exe, "sweep", sweep, "--out", (dir / "a").string(), "--threads", "2"}, dir / "a.log");
  // wait until some rows are on disk, then interrupt
  const fs::path part = dir / "a" / "sweep.csv.part";
  for (int i = 0; i < 400; ++i) {
    std::error_code ec;
    if (fs::exists(part, ec) && fs::file_size(part, ec) > 20000) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(c.pid, SIGINT);
  wait_for(c);
  ASSERT_TRUE(WIFEXITED(c.status)) << read_file(dir / "a.log");
  const int code = WEXITSTATUS(c.status);
  if (code == 0) GTEST_SKIP() << "the sweep finished before the interrupt; machine too fast";
  EXPECT_EQ(code, 130) << read_file(dir / "a.log");
  EXPECT_NE(read_file(dir / "a.log").find("sweep interrupted after"), std::string::npos) << read_file(dir / "a.log");
  EXPECT_FALSE(fs::exists(dir / "a" / "sweep.csv"));
  const std::string partial = read_file(part);
  ASSERT_FALSE(partial.empty());
  EXPECT_EQ(partial.back(), '\n');  // whole rows only
  const std::size_t kept = lines_of(partial).size() - 1;
  EXPECT_GT(kept, 0u);
  EXPECT_LT(kept, 40000u);

  Child r = spawn({exe, "sweep", sweep, "--out", (dir / "a").string(), "--resume", "--quiet"}, dir / "r.log");
  wait_for(r);
  ASSERT_TRUE(WIFEXITED(r.status));
  ASSERT_EQ(WEXITSTATUS(r.status), 0) << read_file(dir / "r.log");
  // the same file as one uninterrupted run: no row repeated, none lost
  Child f = spawn({exe, "sweep", sweep, "--out", (dir / "b").string(), "--quiet"}, dir / "b.log");
  wait_for(f);
  ASSERT_EQ(WEXITSTATUS(f.status), 0) << read_file(dir / "b.log");
  EXPECT_EQ(read_file(dir / "a" / "sweep.csv"), read_file(dir / "b" / "sweep.csv"));
}

TEST(SweepRun, ASweepEstimatedOverTheLimitIsRefusedBeforeAnythingIsWritten) {
  ScratchDir dir;
  const fs::path file = make_sweep(dir, "\"payload.mass\" = [1, 2, 3, 4]\n");
  const SweepSpec s = load_sweep(file);
  SweepOptions limited = quiet_options(1);
  limited.max_estimated_s = 1e-9;  // far below any run's time
  try {
    (void)run_sweep(s, dir / "out", limited);
    FAIL() << "ran a sweep over its time limit";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("sweep.toml: the sweep is estimated at "), std::string::npos) << m;
    EXPECT_NE(m.find("(4 runs on 1 worker, from timed sample runs); expected at most "), std::string::npos) << m;
    EXPECT_NE(m.find("without --force, got "), std::string::npos) << m;
    EXPECT_NE(m.find("[hint: use --force to run it anyway"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "sweep.csv.part"));
  EXPECT_FALSE(fs::exists(dir / "out" / "sweep.json"));
  // a limit above the estimate runs it, and reports the estimate: 4 runs of a 0.2 s base on one
  // thread take well under a minute
  limited.max_estimated_s = 60.0;
  const SweepReport rep = run_sweep(s, dir / "out", limited);
  EXPECT_EQ(rep.runs, 4u);
  EXPECT_GT(rep.estimated_s, 0.0);
  EXPECT_LT(rep.estimated_s, 60.0);
  // no limit: no estimate
  SweepOptions forced = quiet_options(1);
  forced.force = true;
  EXPECT_EQ(run_sweep(s, dir / "out", forced).estimated_s, 0.0);
}

/// A sweep of `runs` runs of a 60 s motion (a few ms each: slow enough to be interrupted and to
/// need seconds, with every run in one block on two threads).
void write_slow_sweep(const ScratchDir& dir, int runs) {
  write(dir / "slow.toml", "[motion]\ntype = \"trapezoid\"\ndistance = 2.0\nduration = 60.0\naccel_fraction = 0.25\n"
                           "[simulation]\noutput_interval = 1.0\n");
  write(dir / "sweep.toml", "base = \"slow.toml\"\n[axes]\n\"payload.mass\" = { from = 0.0, to = 20.0, count = " +
                                std::to_string(runs) + " }\n");
}

TEST(SweepCommand, AnInterruptInsideABlockKeepsItsFinishedRunsAndResumeGivesTheSameFile) {
  ScratchDir dir;
  constexpr int kRuns = 3000;  // below one block (2,048 runs per thread): all in the first block
  write_slow_sweep(dir, kRuns);
  const std::string exe = DDMR_EXE, sweep = (dir / "sweep.toml").string();
  const auto t0 = std::chrono::steady_clock::now();
  Child c = spawn({exe, "sweep", sweep, "--out", (dir / "a").string(), "--threads", "2"}, dir / "a.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(c.pid, SIGINT);
  wait_for(c);
  const double ran_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(WIFEXITED(c.status)) << read_file(dir / "a.log");
  const int code = WEXITSTATUS(c.status);
  if (code == 0) GTEST_SKIP() << "the sweep finished before the interrupt; machine too fast";
  ASSERT_EQ(code, 130) << read_file(dir / "a.log");
  const std::string partial = read_file(dir / "a" / "sweep.csv.part");
  ASSERT_FALSE(partial.empty());
  EXPECT_EQ(partial.back(), '\n');  // whole rows only
  const std::size_t kept = lines_of(partial).size() - 1;
  // the runs finished before the signal are on disk (before: none, the partial block was dropped)
  EXPECT_GT(kept, 0u) << "after " << ran_s << " s";
  EXPECT_LT(kept, static_cast<std::size_t>(kRuns));
  EXPECT_NE(read_file(dir / "a.log").find(fmt::format("sweep interrupted after {} of {} runs", kept, kRuns)),
            std::string::npos)
      << read_file(dir / "a.log");
  std::printf("[ info     ] interrupted after %.2f s: %zu of %d rows kept\n", ran_s, kept, kRuns);

  Child r = spawn({exe, "sweep", sweep, "--out", (dir / "a").string(), "--resume", "--quiet"}, dir / "r.log");
  wait_for(r);
  ASSERT_TRUE(WIFEXITED(r.status));
  ASSERT_EQ(WEXITSTATUS(r.status), 0) << read_file(dir / "r.log");
  Child f = spawn({exe, "sweep", sweep, "--out", (dir / "b").string(), "--quiet"}, dir / "b.log");
  wait_for(f);
  ASSERT_EQ(WEXITSTATUS(f.status), 0) << read_file(dir / "b.log");
  EXPECT_EQ(read_file(dir / "a" / "sweep.csv"), read_file(dir / "b" / "sweep.csv"));
}

TEST(SweepCommand, ProgressIsRedrawnEverySecondWithRateAndTimeLeftWithinOneBlock) {
  ScratchDir dir;
  write_slow_sweep(dir, 2000);  // one block on two threads
  const std::string exe = DDMR_EXE;
  const auto t0 = std::chrono::steady_clock::now();
  Child c = spawn({exe, "sweep", (dir / "sweep.toml").string(), "--out", (dir / "a").string(), "--threads", "2",
                   "--progress"},
                  dir / "a.log");
  wait_for(c);
  const double ran_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(WIFEXITED(c.status));
  const std::string log = read_file(dir / "a.log");
  ASSERT_EQ(WEXITSTATUS(c.status), 0) << log;
  std::vector<std::string> draws;
  for (std::size_t at = log.find("\r["); at != std::string::npos; at = log.find("\r[", at + 1)) {
    draws.push_back(log.substr(at + 1, log.find_first_of("\r\n", at + 1) - at - 1));
  }
  ASSERT_FALSE(draws.empty()) << log;
  // at least one draw per whole second of the run (the ticker draws twice a second), each with
  // its rate and time left; the last one is the whole sweep
  EXPECT_GE(draws.size(), static_cast<std::size_t>(ran_s)) << ran_s << " s:\n" << log;
  for (const std::string& d : draws) {
    EXPECT_NE(d.find(" runs/s "), std::string::npos) << d;
    EXPECT_NE(d.find(" left"), std::string::npos) << d;
  }
  EXPECT_NE(draws.back().find("100.0% 2000/2000 runs"), std::string::npos) << draws.back();
  std::printf("[ info     ] %.2f s, %zu progress draws\n", ran_s, draws.size());
}

#if defined(__SANITIZE_ADDRESS__)
#define DDMR_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DDMR_TEST_ASAN 1
#endif
#endif

TEST(SweepCommand, MemoryStaysFlatAsRunsGrow) {
#ifdef DDMR_TEST_ASAN
  GTEST_SKIP() << "AddressSanitizer keeps freed memory in quarantine; the release build measures this";
#endif
  ScratchDir dir;
  write(dir / "base.toml", "[simulation]\nduration = 0.01\n");
  const std::string exe = DDMR_EXE;
  long rss[2] = {0, 0};
  int k = 0;
  // both counts past the warm-up of the writer's buffers (at 2,000 runs they are not yet at their
  // working size: 9.3 MB there, 13.3 MB at 40,000 and 200,000 alike)
  for (int count : {10000, 200000}) {
    const std::string name = "s" + std::to_string(count) + ".toml";
    write(dir / name, "base = \"base.toml\"\n[axes]\n\"initial.x\" = { from = 0.0, to = 1.0, count = " +
                          std::to_string(count) + " }\n");
    Child c = spawn({exe, "sweep", (dir / name).string(), "--out", (dir / ("o" + std::to_string(count))).string(),
                     "--quiet", "--threads", "2"},
                    dir / "log");
    wait_for(c);
    ASSERT_EQ(WEXITSTATUS(c.status), 0) << read_file(dir / "log");
    rss[k++] = c.max_rss_kb;
  }
  // 20 times the runs: the peak resident size may not grow by more than 4 MiB (one block of rows
  // is about 0.5 MB; allocator noise is well below that)
  EXPECT_LT(rss[1], rss[0] + 4096) << rss[0] << " kB -> " << rss[1] << " kB";
}

#ifdef DDMR_MPIEXEC
TEST(SweepCommand, TwoMpiRanksWriteTheSameFileAsOneProcess) {
  ScratchDir dir;
  const fs::path file = make_sweep(
      dir, "\"payload.mass\" = { from = 0.0, to = 20.0, count = 7 }\n"
           "\"motor.resistance\" = { uniform = [0.6, 0.8], count = 13, seed = 3 }\n");
  const std::string exe = DDMR_EXE;
#ifdef DDMR_TEST_ASAN
  // OpenMPI leaks at exit, much of it in MCA components it has already unloaded (so no module name
  // to suppress): LeakSanitizer would abort the ranks for memory that is not ddmr's. Leak checks
  // stay on for everything else, and the single-process sweep tests cover ddmr's own code; memory
  // errors are still reported here.
  ::setenv("ASAN_OPTIONS", "detect_leaks=0:abort_on_error=1", 1);
#endif
  Child one = spawn({exe, "sweep", file.string(), "--out", (dir / "one").string(), "--quiet"}, dir / "one.log");
  wait_for(one);
  ASSERT_EQ(WEXITSTATUS(one.status), 0) << read_file(dir / "one.log");
  Child mpi = spawn({DDMR_MPIEXEC, "--allow-run-as-root", "--oversubscribe", "-n", "2", exe, "sweep",
                     file.string(), "--out", (dir / "mpi").string(), "--threads", "1"},
                    dir / "mpi.log");
  wait_for(mpi);
  ASSERT_TRUE(WIFEXITED(mpi.status));
  ASSERT_EQ(WEXITSTATUS(mpi.status), 0) << read_file(dir / "mpi.log");
  EXPECT_NE(read_file(dir / "mpi.log").find("on 2 processes"), std::string::npos) << read_file(dir / "mpi.log");
  const std::string a = read_file(dir / "one" / "sweep.csv");
  EXPECT_EQ(lines_of(a).size(), 1u + 91u);
  EXPECT_EQ(a, read_file(dir / "mpi" / "sweep.csv"));
}
#endif

}  // namespace
}  // namespace ddmr
