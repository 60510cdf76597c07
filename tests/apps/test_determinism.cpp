// Determinism: the same inputs give bit-identical outputs, run after run, in the process and
// through the command line (timeseries.csv and summary.json compared byte for byte).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "ddmr/sim/simulate.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;

int ddmr_cli(const std::string& args) {
  const std::string cmd =
      "cd '" DDMR_SOURCE_DIR "' && '" DDMR_EXE "' " + args + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool same_bits(const Sample& a, const Sample& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(Determinism, RepeatedRunsInOneProcessGiveTheSameBits) {
  Scenario s = testing::make_scenario(testing::paper_trapezoid(), ConstantSignal{6.0}, 10.0);
  for (IntegratorMethod m : {IntegratorMethod::dopri5, IntegratorMethod::rosenbrock4}) {
    s.simulation.method = m;
    s.robot.motor.inductance = m == IntegratorMethod::rosenbrock4 ? 1e-4 : 0.0;
    testing::CollectSink first;
    const SimulationResult r1 = simulate(s, &first);
    ASSERT_TRUE(r1.ok());
    for (int k = 0; k < 2; ++k) {
      testing::CollectSink again;
      const SimulationResult r2 = simulate(s, &again);
      ASSERT_EQ(again.rows.size(), first.rows.size());
      for (std::size_t i = 0; i < first.rows.size(); ++i) {
        ASSERT_TRUE(same_bits(again.rows[i], first.rows[i])) << "row " << i;
      }
      EXPECT_EQ(std::memcmp(&r2.energy, &r1.energy, sizeof r1.energy), 0);
      EXPECT_EQ(r2.solver.stats.steps, r1.solver.stats.steps);
    }
  }
}

TEST(Determinism, RepeatedCommandsWriteTheSameBytes) {
  const std::string stiff_table = "simulate examples/table_from_csv.toml --set "
                                  "motor.inductance=0.00066 --set simulation.method=rosenbrock4";
  for (const std::string& args : {std::string("simulate"), stiff_table,
                                  std::string("simulate examples/motion_straight.toml"),
                                  std::string("compare")}) {
    SCOPED_TRACE(args);
    testing::ScratchDir a, b;
    ASSERT_EQ(ddmr_cli(args + " --quiet --out '" + a.path().string() + "'"), 0);
    ASSERT_EQ(ddmr_cli(args + " --quiet --out '" + b.path().string() + "'"), 0);
    for (const char* f : {"timeseries.csv", "summary.json", "scenario.toml"}) {
      const std::string x = testing::read_file(a / f), y = testing::read_file(b / f);
      EXPECT_FALSE(x.empty()) << f;
      EXPECT_TRUE(x == y) << f << " differs between two runs";
    }
  }
}

}  // namespace
}  // namespace ddmr
