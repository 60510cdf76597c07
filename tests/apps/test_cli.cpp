// The ddmr command end to end: files written, exit codes, messages.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;

using testing::CliRun;

/// `ddmr ARGS`, run in the source folder (testing::run_ddmr).
CliRun ddmr(const std::string& args, bool with_stderr = true) {
  return testing::run_ddmr(args, with_stderr);
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(Cli, VersionHelpAndPresets) {
  CliRun r = ddmr("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "ddmr 0.")) << r.out;
  r = ddmr("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "Exit codes")) << r.out;
  r = ddmr("simulate --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "--set")) << r.out;
  r = ddmr("reproduce --version");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "ddmr 0.")) << r.out;
  r = ddmr("presets");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "p3dx")) << r.out;
}

TEST(Cli, CommandLineErrorsExitTwo) {
  EXPECT_EQ(ddmr("").code, 2);
  EXPECT_EQ(ddmr("simulate --bogus").code, 2);
  EXPECT_EQ(ddmr("frobnicate").code, 2);
}

TEST(Cli, CommandLineErrorsAreOneLineWithADidYouMean) {
  // the one format of bad input (base/error.hpp), exit 2, for every kind of command-line mistake
  CliRun r = ddmr("simulat");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out,
            "command line: simulat: unknown command; expected one of simulate, compare, reproduce, "
            "plot, params, sweep, endurance, optimize, fit, motor, synth, mission, presets, help "
            "[hint: did you mean simulate?]\n");
  r = ddmr("simulate --outt x");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.out, "command line: --outt: unknown option for ddmr simulate;")) << r.out;
  EXPECT_TRUE(contains(r.out, "[hint: did you mean --out?]\n")) << r.out;
  r = ddmr("compare --plto");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.out, "[hint: did you mean --plot?]")) << r.out;
  // a --set without '=': CLI11 alone took 0.3 as the scenario file ("0.3: cannot open ...")
  r = ddmr("simulate --set motor.resistance 0.3");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out,
            "--set #1: must be KEY=VALUE; expected KEY=VALUE such as motor.inductance=0.00066, got "
            "\"motor.resistance\" [hint: write --set motor.resistance=0.3 (with '=' and no "
            "spaces)]\n");
  r = ddmr("simulate --set payload.mass=2 --set motor.resistance");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.out, "--set #2: must be KEY=VALUE")) << r.out;
  r = ddmr("sweep examples/sweeps/payload_speed.toml --threads abc");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out,
            "command line: --threads: not a valid value; expected a whole number >= 0, got "
            "\"abc\" [hint: ddmr sweep --help lists the arguments]\n");
  r = ddmr("");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.out, "command line: a command is required")) << r.out;
  r = ddmr("plot");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.out, "command line: dir: missing argument")) << r.out;
  r = ddmr("simulate a.toml b.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.out, "command line: unexpected argument; got \"b.toml\"")) << r.out;
}

TEST(Cli, EachCommandsHelpListsItsOwnExitCodes) {
  CliRun r = ddmr("plot --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "gnuplot is missing")) << r.out;
  EXPECT_FALSE(contains(r.out, "130")) << r.out;  // plot cannot be interrupted mid-run
  EXPECT_FALSE(contains(r.out, "--set")) << r.out;
  r = ddmr("simulate --help");
  EXPECT_TRUE(contains(r.out, "the integration failed")) << r.out;
  EXPECT_TRUE(contains(r.out, "docs/scenario.md")) << r.out;
  EXPECT_FALSE(contains(r.out, "reproduce check")) << r.out;
  r = ddmr("reproduce --help");
  EXPECT_TRUE(contains(r.out, "a check failed")) << r.out;
  EXPECT_TRUE(contains(r.out, "--quiet")) << r.out;
  r = ddmr("sweep --help");
  EXPECT_TRUE(contains(r.out, "sweep.csv.part")) << r.out;
  EXPECT_TRUE(contains(r.out, "docs/sweep.md")) << r.out;
}

TEST(Cli, ReproduceQuietPrintsNothingWhenEveryCheckPasses) {
  testing::ScratchDir dir;
  const CliRun r = ddmr("reproduce --quiet --out '" + dir.path().string() + "'");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(fs::exists(dir / "checks.json"));
}

TEST(Cli, SimulateDefaultRunWritesTheOutputs) {
  testing::ScratchDir dir;
  const CliRun r = ddmr("simulate --out '" + dir.path().string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "net 78.47")) << r.out;  // the paper trapezoid, see README
  for (const char* f : {"timeseries.csv", "summary.json", "scenario.toml"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  const nlohmann::json j = nlohmann::json::parse(testing::read_file(dir / "summary.json"));
  // the duration was not given: scenario.toml shows it as a comment (it follows the motion, issue
  // 10), while summary.json records the value the run used
  EXPECT_EQ(j["parameters"]["simulation"]["duration"].get<double>(), 10.0);
  EXPECT_EQ(j["final"]["time_s"].get<double>(), 10.0);
  EXPECT_NE(testing::read_file(dir / "scenario.toml").find("# duration = 10.0"), std::string::npos);
}

TEST(Cli, TheSolverLineAndSummaryNameWhatDeclinedTheClosedForm) {
  testing::ScratchDir dir;
  const std::string move =
      " --set motion.type=trapezoid --set motion.distance=2 --set motion.duration=4"
      " --set motion.accel_fraction=0.25 --quiet --out '" + dir.path().string() + "' --force";
  // exact: no decline
  CliRun r = ddmr("simulate" + move);
  ASSERT_EQ(r.code, 0) << r.out;
  nlohmann::json j = nlohmann::json::parse(testing::read_file(dir / "summary.json"));
  EXPECT_EQ(j["solver"]["path"], "exact");
  EXPECT_TRUE(j["solver"]["declined_by"].empty());
  EXPECT_EQ(j["solver"]["declined_reason"], "");
  // a Stribeck curve under speed control: the ODE, and the key that sent it there
  const std::string stribeck = " --set motor.coulomb_friction=0.01 --set motor.stribeck_speed=1";
  r = ddmr("simulate" + move + stribeck);
  ASSERT_EQ(r.code, 0) << r.out;
  j = nlohmann::json::parse(testing::read_file(dir / "summary.json"));
  EXPECT_EQ(j["solver"]["path"], "integrator");
  EXPECT_EQ(j["solver"]["declined_by"], nlohmann::json::array({"motor.stribeck_speed"}));
  EXPECT_TRUE(contains(j["solver"]["declined_reason"].get<std::string>(),
                       "a Stribeck friction curve"));
  // the terminal's solver line says it too (without --quiet)
  r = ddmr("simulate" + move.substr(0, move.find(" --quiet")) + " --out '" + dir.path().string() +
           "' --force" + stribeck);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "        closed form declined: a Stribeck friction curve "
                              "(motor.stribeck_speed): no affine form inside a mode\n"))
      << r.out;
  // Coulomb friction alone (affine inside each mode): the closed form
  r = ddmr("simulate" + move + " --set motor.coulomb_friction=0.01");
  ASSERT_EQ(r.code, 0) << r.out;
  j = nlohmann::json::parse(testing::read_file(dir / "summary.json"));
  EXPECT_EQ(j["solver"]["path"], "exact");
  EXPECT_TRUE(j["solver"]["declined_by"].empty());
}

TEST(Cli, SetOverridesTheFile) {
  testing::ScratchDir dir;
  const CliRun r = ddmr("simulate examples/paper_trapezoid.toml --set motor.inductance=1e-5 "
                     "--set input.left.type=constant --set input.left.value=0 --quiet --out '" +
                     dir.path().string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.out.empty()) << r.out;  // --quiet
  const nlohmann::json j = nlohmann::json::parse(testing::read_file(dir / "summary.json"));
  EXPECT_EQ(j["parameters"]["motor"]["inductance"].get<double>(), 1e-5);
  EXPECT_EQ(j["parameters"]["input"]["left"]["type"].get<std::string>(), "constant");
  // linear dynamics (k = 0): the closed form ran; its stiff motor would have taken rosenbrock4
  EXPECT_EQ(j["solver"]["method"].get<std::string>(), "exact");
  EXPECT_EQ(j["solver"]["stepper"].get<std::string>(), "rosenbrock4");
  EXPECT_GT(j["final"]["heading_rad"].get<double>(), 0.0);  // only the right motor: turns left
}

TEST(Cli, BadInputExitsTwoWithOneLocatedLine) {
  testing::ScratchDir dir;
  CliRun r = ddmr("simulate --set motor.resistance=-1 --out '" + dir.path().string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "--set #1:1:18: motor.resistance: must be > 0; expected > 0, got -1\n");
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  const fs::path bad = dir / "bad.toml";
  testing::write_text(bad, "[motor]\nresistence = 0.5\n");
  r = ddmr("simulate '" + bad.string() + "' --out '" + dir.path().string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.out, "bad.toml:2:1: motor.resistence: unknown key")) << r.out;
  EXPECT_TRUE(contains(r.out, "did you mean motor.resistance")) << r.out;
  r = ddmr("simulate no/such/file.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.out, "no/such/file.toml")) << r.out;
}

TEST(Cli, UnwritableOutputFolderExitsTwo) {
  testing::ScratchDir dir;
  testing::write_text(dir / "file", "x");
  const CliRun r = ddmr("simulate --out '" + (dir / "file" / "sub").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.out, "cannot create output folder")) << r.out;
}

TEST(Cli, IntegrationFailureExitsOneAndWritesNothing) {
  testing::ScratchDir dir;
  const CliRun r = ddmr("simulate --set input.right.type=constant --set input.right.value=1e300 "
                     "--out '" + dir.path().string() + "'");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "integration failed")) << r.out;
  EXPECT_TRUE(contains(r.out, "at t = ")) << r.out;
  EXPECT_FALSE(fs::exists(dir / "timeseries.csv"));
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
}

TEST(Cli, ParamsPrintsAScenarioThatRunsTheSame) {
  testing::ScratchDir dir;
  const CliRun p = ddmr("params --set payload.mass=5");
  ASSERT_EQ(p.code, 0) << p.out;
  EXPECT_TRUE(contains(p.out, "resistance = 0.7")) << p.out;
  testing::write_text(dir / "p.toml", p.out);
  ASSERT_EQ(ddmr("simulate '" + (dir / "p.toml").string() + "' --quiet --out '" + (dir / "a").string() + "'").code, 0);
  ASSERT_EQ(ddmr("simulate --set payload.mass=5 --quiet --out '" + (dir / "b").string() + "'").code, 0);
  const auto a = nlohmann::json::parse(testing::read_file(dir / "a" / "summary.json"));
  const auto b = nlohmann::json::parse(testing::read_file(dir / "b" / "summary.json"));
  EXPECT_EQ(a["energy"], b["energy"]);
}

TEST(Cli, CompareDefaultRunsThePaperTrapezoidVoltageDriven) {
  testing::ScratchDir dir;
  const CliRun r = ddmr("compare --out '" + dir.path().string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "voltage-driven")) << r.out;
  const nlohmann::json j = nlohmann::json::parse(testing::read_file(dir / "summary.json"));
  for (const char* m : {"full", "mixed", "motor"}) {
    for (const char* k : {"net_J", "drawn_J", "returned_J", "peak_power_W", "source_J"}) {
      EXPECT_TRUE(j["models"][m].contains(k)) << m << "." << k;
    }
  }
  const double full = j["models"]["full"]["net_J"].get<double>();
  EXPECT_NEAR(full, 78.47538, 1e-4);
  EXPECT_NEAR(j["models"]["mixed"]["net_J"].get<double>(), full, 1e-5 * full);
  EXPECT_LT(j["models"]["motor"]["net_J"].get<double>(), full);
  const double motor = j["models"]["motor"]["net_J"].get<double>();
  EXPECT_NEAR(j["differences"]["motor_minus_full"]["net_J"].get<double>(), motor - full, 1e-12);
  EXPECT_NEAR(j["differences"]["motor_minus_full"]["net_percent"].get<double>(),
              100.0 * (motor - full) / full, 1e-9);
  // the time series: the contract's columns, one row per ms, energies ending at the summary
  const std::string csv = testing::read_file(dir / "timeseries.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* c : {"time_s", "wheel_speed_right_radps", "wheel_speed_left_radps",
                        "power_full_W", "power_mixed_W", "power_motor_W", "energy_full_J",
                        "energy_mixed_J", "energy_motor_J"}) {
    EXPECT_TRUE(contains(header, c)) << c << " in " << header;
  }
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 10001);
}

TEST(Cli, CompareAndSimulateAcceptAMotionProfile) {
  testing::ScratchDir dir;
  const std::string motion =
      " --set motion.type=trapezoid --set motion.distance=2 --set motion.duration=4"
      " --set motion.accel_fraction=0.25";
  const CliRun r = ddmr("compare" + motion + " --out '" + dir.path().string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "profile-driven")) << r.out;
  const nlohmann::json j = nlohmann::json::parse(testing::read_file(dir / "summary.json"));
  EXPECT_EQ(j["protocol"].get<std::string>(), "profile-driven");
  EXPECT_LT(j["full_run"]["tracking"]["max_wheel_speed_error_radps"].get<double>(), 1e-4);
  testing::ScratchDir dir2;
  const CliRun s = ddmr("simulate" + motion + " --out '" + dir2.path().string() + "'");
  ASSERT_EQ(s.code, 0) << s.out;
  const nlohmann::json k = nlohmann::json::parse(testing::read_file(dir2 / "summary.json"));
  EXPECT_NEAR(k["final"]["x_m"].get<double>(), 2.0, 1e-6);
  EXPECT_EQ(k["final"]["time_s"].get<double>(), 4.0);  // duration defaults to the profile's end
  EXPECT_FALSE(k["tracking"]["saturated"].get<bool>());
}

TEST(Cli, UnreachableProfileIsReportedAsSaturated) {
  testing::ScratchDir dir;
  const CliRun r = ddmr(
      "simulate --set motion.type=trapezoid --set motion.distance=20 --set motion.duration=4"
      " --set motion.accel_fraction=0.25 --quiet --out '" + dir.path().string() + "'");
  EXPECT_EQ(r.code, 0) << r.out;
  // on stderr, even with --quiet
  EXPECT_TRUE(contains(r.out, "warning: the motors sat at the supply voltage (12 V)")) << r.out;
  const nlohmann::json j = nlohmann::json::parse(testing::read_file(dir / "summary.json"));
  EXPECT_TRUE(j["tracking"]["saturated"].get<bool>());
}

TEST(Cli, OnABatteryTheSaturationWarningQuotesThePack) {
  // the limit on a pack is its terminal voltage (about 26 V here), not supply.voltage (12 V, the
  // default the example leaves): the warning says which, with the pack's lowest voltage
  testing::ScratchDir dir;
  const CliRun r = ddmr("simulate examples/optimize_warehouse.toml --set motion.duration=1.2 --quiet"
                        " --out '" + dir.path().string() + "'");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "warning: the motors sat at the pack's terminal voltage (lowest "))
      << r.out;
  EXPECT_FALSE(contains(r.out, "supply voltage")) << r.out;
  const nlohmann::json j = nlohmann::json::parse(testing::read_file(dir / "summary.json"));
  EXPECT_TRUE(j["tracking"]["saturated"].get<bool>());
  EXPECT_GT(j["battery"]["min_voltage_V"].get<double>(), 20.0);
}

TEST(Cli, ImpossibleProfileExitsTwo) {
  testing::ScratchDir dir;
  const CliRun r = ddmr(
      "compare --set motion.type=trapezoid --set motion.distance=2 --set motion.duration=4"
      " --set motion.accel_fraction=0.7 --out '" + dir.path().string() + "'");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "accel_fraction")) << r.out;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
}

TEST(Cli, SweepSetAndPresetChangeTheBaseAsSimulatesDo) {
  testing::ScratchDir dir;
  const auto write = [](const fs::path& p, const std::string& text) {
    std::FILE* f = std::fopen(p.c_str(), "wb");
    ASSERT_NE(f, nullptr) << p;
    std::fputs(text.c_str(), f);
    std::fclose(f);
  };
  // the same runs twice: the changes written into a base file, and given as --preset and --set
  write(dir / "base.toml", "[simulation]\nduration = 0.2\n[motor]\nresistance = 0.9\n");
  write(dir / "file.toml", "base = \"base.toml\"\n[axes]\n\"payload.mass\" = [0.0, 5.0]\n");
  write(dir / "flags.toml", "[axes]\n\"payload.mass\" = [0.0, 5.0]\n");
  const std::string a = (dir / "a").string(), b = (dir / "b").string(), flags = (dir / "flags.toml").string();
  CliRun r = ddmr("sweep '" + (dir / "file.toml").string() + "' --out '" + a + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "2 runs (0 failed, 0 saturated)")) << r.out;
  r = ddmr("sweep '" + flags + "' --preset p3dx --set simulation.duration=0.2 --set motor.resistance=0.9 --out '" +
           b + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string rows = testing::read_file(dir / "a" / "sweep.csv");
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 3) << rows;
  EXPECT_EQ(rows, testing::read_file(dir / "b" / "sweep.csv"));
  // without the resistance --set the runs differ (the preset's own resistance)
  r = ddmr("sweep '" + flags + "' --set simulation.duration=0.2 --out '" + (dir / "c").string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(rows, testing::read_file(dir / "c" / "sweep.csv"));
  // another --set is another sweep: --resume refuses it
  r = ddmr("sweep '" + flags + "' --set simulation.duration=0.3 --set motor.resistance=0.9 --out '" + b +
           "' --resume");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "it is a different sweep")) << r.out;

  // a bad --set or --preset: simulate's message, word for word, and exit 2
  for (const std::string bad : {"--set motor.resistance=-1", "--set motor.resistanse=1", "--preset p3dy",
                                "--set motor.resistance"}) {
    const CliRun sim = ddmr("simulate " + bad + " --out '" + (dir / "sim").string() + "'");
    const CliRun swp = ddmr("sweep '" + flags + "' " + bad + " --out '" + (dir / "bad").string() + "'");
    EXPECT_EQ(sim.code, 2) << bad << ": " << sim.out;
    EXPECT_EQ(swp.code, 2) << bad << ": " << swp.out;
    EXPECT_EQ(swp.out, sim.out) << bad;
    EXPECT_FALSE(fs::exists(dir / "bad" / "sweep.csv.part")) << bad;
  }
}

TEST(Cli, ASweepEstimatedOverAnHourIsRefusedWithItsEstimateUnlessForced) {
  testing::ScratchDir dir;
  std::FILE* f = std::fopen((dir / "base.toml").c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::fputs("[simulation]\nduration = 0.2\n", f);
  std::fclose(f);
  f = std::fopen((dir / "big.toml").c_str(), "wb");
  ASSERT_NE(f, nullptr);
  // 10^11 runs of a 0.2 s run: days on any machine (10^9 take about an hour on 2 threads)
  std::fputs("base = \"base.toml\"\n[axes]\n\"payload.mass\" = { from = 0.0, to = 20.0, count = 1000000 }\n"
             "\"motor.resistance\" = { from = 0.6, to = 0.8, count = 100000 }\n",
             f);
  std::fclose(f);
  // under `timeout` (exit 124): before the refusal existed this ran for hours
  const std::string cmd = "timeout 30 '" DDMR_EXE "' sweep '" + (dir / "big.toml").string() + "' --threads 2 --out '" +
                          (dir / "out").string() + "' 2>&1";
  CliRun r;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[4096];
  for (std::size_t n = 0; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "big.toml: the sweep is estimated at ")) << r.out;
  EXPECT_TRUE(contains(r.out, " h (100000000000 runs on 2 workers, from timed sample runs); expected at most 1 h "
                              "without --force, got ")) << r.out;
  EXPECT_TRUE(contains(r.out, "[hint: use --force to run it anyway, or fewer or shorter runs]")) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;  // one line
  EXPECT_FALSE(fs::exists(dir / "out" / "sweep.csv.part"));
  EXPECT_FALSE(fs::exists(dir / "out" / "sweep.json"));
}

TEST(Cli, ReproducePassesAndReportsEachCheck) {
  testing::ScratchDir dir;
  const CliRun r = ddmr("reproduce --out '" + dir.path().string() + "'");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "[PASS]")) << r.out;
  EXPECT_FALSE(contains(r.out, "[FAIL]")) << r.out;
  // the paper's statement stands apart from the PASS, with its own verdict
  EXPECT_TRUE(contains(r.out, "paper says:")) << r.out;
  EXPECT_TRUE(contains(r.out, "[differs: ")) << r.out;
  EXPECT_TRUE(contains(r.out, "[agrees]")) << r.out;
  EXPECT_TRUE(fs::exists(dir / "checks.json"));
  EXPECT_TRUE(fs::exists(dir / "trapezoid" / "timeseries.csv"));
}

}  // namespace
}  // namespace ddmr

namespace ddmr {
namespace {

/// The names in a folder, sorted.
std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

TEST(CliOutputFolders, AnotherCommandsFolderIsRefusedUnlessForcedAndNothingIsMixed) {
  // simulate --plot, then compare --plot into the same folder: before, the second run left the
  // first run's figures beside its own
  testing::ScratchDir dir;
  const std::string out = " --quiet --set simulation.duration=0.5 --out '" + dir.path().string() + "'";
  ASSERT_EQ(ddmr("simulate --plot" + out).code, 0);
  const std::vector<std::string> sim_figures = names_in(dir / "figures");
  CliRun r = ddmr("compare --plot" + out);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("holds the outputs of ddmr simulate"), std::string::npos) << r.out;
  EXPECT_EQ(names_in(dir / "figures"), sim_figures);  // refused: nothing touched
  r = ddmr("compare --plot --force" + out);
  ASSERT_EQ(r.code, 0) << r.out;
  // every figure is the comparison's: the figures folder was replaced whole
  testing::ScratchDir ref;
  ASSERT_EQ(ddmr("compare --plot --quiet --set simulation.duration=0.5 --out '" + ref.path().string() + "'").code, 0);
  EXPECT_EQ(names_in(dir / "figures"), names_in(ref / "figures"));
  EXPECT_NE(names_in(dir / "figures"), sim_figures);
}

TEST(CliOutputFolders, ARerunReplacesTheEarlierRunsFiguresAndTimeSeries) {
  testing::ScratchDir dir;
  const std::string out = " --quiet --set simulation.duration=0.5 --out '" + dir.path().string() + "'";
  ASSERT_EQ(ddmr("simulate --plot" + out).code, 0);
  ASSERT_TRUE(fs::exists(dir / "figures"));
  // the same command again, summary only: no figures and no time series of the earlier run stay
  ASSERT_EQ(ddmr("simulate --summary-only" + out).code, 0);
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"scenario.toml", "summary.json"}));
  // a file of the user's is left alone
  testing::write_text(dir / "robot.toml", "preset = \"p3dx\"\n");
  ASSERT_EQ(ddmr("simulate" + out).code, 0);
  EXPECT_TRUE(fs::exists(dir / "robot.toml"));
  EXPECT_TRUE(fs::exists(dir / "timeseries.csv"));
}

TEST(CliOutputFolders, SummaryOnlyGivesTheSameEnergiesWithoutATimeSeries) {
  testing::ScratchDir a, b;
  ASSERT_EQ(ddmr("simulate --quiet --out '" + a.path().string() + "'").code, 0);
  ASSERT_EQ(ddmr("simulate --quiet --summary-only --out '" + b.path().string() + "'").code, 0);
  EXPECT_FALSE(fs::exists(b / "timeseries.csv"));
  const auto ja = nlohmann::json::parse(testing::read_file(a / "summary.json"));
  const auto jb = nlohmann::json::parse(testing::read_file(b / "summary.json"));
  EXPECT_EQ(ja["energy"], jb["energy"]);  // the closed form's energies do not depend on the rows
  // the position is a quadrature between the rows (Gauss-Kronrod, docs/exact.md): other nodes,
  // the same value to its tolerance
  EXPECT_NEAR(jb["final"]["x_m"].get<double>(), ja["final"]["x_m"].get<double>(), 1e-12 * 8.8);
  EXPECT_EQ(ja["final"]["wheel_speed_right_radps"], jb["final"]["wheel_speed_right_radps"]);
  EXPECT_EQ(ja["final"]["current_left_A"], jb["final"]["current_left_A"]);
  ASSERT_EQ(ddmr("compare --quiet --summary-only --out '" + b.path().string() + "/c'").code, 0);
  EXPECT_FALSE(fs::exists(b / "c" / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(b / "c" / "summary.json"));
}

TEST(CliOutputFolders, ATimeSeriesOverOneGigabyteNeedsForce) {
  testing::ScratchDir dir;
  const CliRun r = ddmr("simulate --set simulation.duration=4000 --out '" + dir.path().string() + "/big'");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("about 1.15 GB"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "big"));
  // summary only is small whatever the duration
  EXPECT_EQ(ddmr("simulate --quiet --summary-only --set simulation.duration=4000 --out '" +
                 dir.path().string() + "/big'").code,
            0);
}

}  // namespace
}  // namespace ddmr
