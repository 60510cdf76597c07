// One cross-key validation (sim/validate.hpp) for every entry: a sweep row that breaks a rule
// joining several keys gets a non-ok status naming the cause, on the fast path (plain numeric
// axes) as on the re-parsing path, and `ddmr simulate` refuses the same values with exit 2.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/sweep/sweep.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

SweepOptions quiet(bool reparse) {
  SweepOptions o;
  o.threads = 2;
  o.handle_signals = false;
  o.reparse = reparse;
  return o;
}

/// The case: each value alone is accepted, the second pair has L/R = 0.5 ns.
const char* kZip =
    "mode = \"zip\"\n[axes]\n\"motor.inductance\" = [0, 1e-6]\n\"motor.resistance\" = [0.7, "
    "2000]\n";

const char* kCause =
    "invalid: motor.inductance: the electrical time constant L/R = 5e-10 s is below 1 ns";

TEST(SweepValidation, ARowWithTooSmallAnElectricalTimeConstantIsRefusedOnBothPaths) {
  testing::ScratchDir dir;
  testing::write_text(dir / "sweep.toml", kZip);
  const SweepSpec spec = load_sweep(dir / "sweep.toml");
  ASSERT_EQ(spec.runs(), 2u);
  for (const bool reparse : {false, true}) {
    const fs::path out = dir / (reparse ? "slow" : "fast");
    const SweepReport rep = run_sweep(spec, out, quiet(reparse));
    EXPECT_EQ(rep.failed, 1u) << (reparse ? "reparse" : "fast path");
    const auto lines = lines_of(testing::read_file(out / "sweep.csv"));
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_EQ(lines[1].substr(lines[1].size() - 3), ",ok") << lines[1];
    EXPECT_EQ(lines[2].rfind("1e-06,2000,", 0), 0u) << lines[2];
    EXPECT_NE(lines[2].find(kCause), std::string::npos) << lines[2];
    EXPECT_EQ(lines[2].find(",ok"), std::string::npos) << lines[2];
  }
  EXPECT_EQ(testing::read_file(dir / "fast" / "sweep.csv"),
            testing::read_file(dir / "slow" / "sweep.csv"));
}

/// Runs `ddmr ARGS` and returns its exit code, with stdout and stderr in `out`.
int ddmr(const std::string& args, std::string& out) {
  const testing::CliRun r = testing::run_shell("'" DDMR_EXE "' " + args + " 2>&1");
  out += r.out;
  return r.code;
}

TEST(SweepValidation, SimulateRefusesTheSameValuesWithExitTwo) {
  testing::ScratchDir dir;
  std::string out;
  const int code = ddmr("simulate --set motor.inductance=1e-6 --set motor.resistance=2000 --out '" +
                            (dir / "run").string() + "' --quiet",
                        out);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("--set #1:1:18: motor.inductance: the electrical time constant L/R = 5e-10 "
                     "s is below 1 ns"),
            std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(dir / "run" / "summary.json"));
}

TEST(SweepValidation, TheSweepCommandWritesTheRefusedRow) {
  testing::ScratchDir dir;
  testing::write_text(dir / "sweep.toml", kZip);
  std::string out;
  const int code = ddmr("sweep '" + (dir / "sweep.toml").string() + "' --out '" +
                            (dir / "out").string() + "' --quiet",
                        out);
  EXPECT_EQ(code, 0) << out;  // a failed row is a row, and the sweep goes on (docs/sweep.md)
  const std::string csv = testing::read_file(dir / "out" / "sweep.csv");
  EXPECT_NE(csv.find(kCause), std::string::npos) << csv;
}

TEST(SweepValidation, AnAxisThatIsNoKeyGetsTheClosestKeyOfTheRegistry) {
  testing::ScratchDir dir;
  // the section is misspelled: the hint names the whole key, not a section
  testing::write_text(dir / "sweep.toml", "[axes]\n\"moter.resistance\" = [0.7]\n");
  try {
    (void)load_sweep(dir / "sweep.toml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(
        std::string(e.what()).substr(std::string(e.what()).find(":2:1:")),
        ":2:1: axes.\"moter.resistance\": unknown key [hint: did you mean motor.resistance?]");
  }
}

}  // namespace
}  // namespace ddmr
