// The paper's tests as `ddmr reproduce` runs them, and the examples that hold the same runs.
#include "ddmr/paper/reproduce.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;

TEST(Reproduce, EveryCheckPassesAndEveryRunIsWritten) {
  testing::ScratchDir dir;
  const ReproduceReport rep = reproduce(dir.path());
  EXPECT_TRUE(rep.all_passed()) << format_report(rep);
  EXPECT_GE(rep.checks.size(), 20u);
  for (const Check& c : rep.checks) EXPECT_TRUE(c.pass) << c.test << ": " << c.name;
  ASSERT_EQ(rep.runs.size(), 5u);  // the paper's three tests (circle twice) and Fig. 11/12
  EXPECT_EQ(rep.runs.back().name, "compare");
  ASSERT_TRUE(rep.runs.back().comparison.has_value());
  EXPECT_LT(rep.runs.back().comparison->max_mixed_power_error_relative, 1e-6);
  for (const ReproduceRun& run : rep.runs) {
    for (const char* f : {"timeseries.csv", "summary.json", "scenario.toml"}) {
      EXPECT_TRUE(fs::exists(dir / run.name / f)) << run.name << "/" << f;
    }
  }
  const nlohmann::json j = nlohmann::json::parse(testing::read_file(dir / "checks.json"));
  EXPECT_TRUE(j["all_passed"].get<bool>());
  EXPECT_EQ(j["checks"].size(), rep.checks.size());
  const std::string text = format_report(rep);
  EXPECT_NE(text.find("PASS"), std::string::npos);
  EXPECT_NE(text.find("paper says:"), std::string::npos);
  EXPECT_EQ(text.find("FAIL"), std::string::npos);
}

// A check that fails is reported as failed: the report is not a constant.
TEST(Reproduce, ChecksAreRealComparisons) {
  testing::ScratchDir dir;
  ReproduceReport rep = reproduce(dir.path());
  rep.checks.front().pass = false;
  EXPECT_FALSE(rep.all_passed());
  EXPECT_NE(format_report(rep).find("FAIL"), std::string::npos);
}

// examples/paper_*.toml are the same runs as reproduce's scenarios: same results, bit for bit.
TEST(Reproduce, ExamplesHoldThePapersRuns) {
  const Preset& p3dx = *find_preset("p3dx");
  const fs::path ex = fs::path(DDMR_SOURCE_DIR) / "examples";
  const std::pair<const char*, const char*> pairs[] = {
      {"paper_straight.toml", "straight"},
      {"paper_circle.toml", "circle"},
      {"paper_trapezoid.toml", "trapezoid"},
  };
  for (const auto& [file, name] : pairs) {
    const Scenario from_file = load_scenario(ex / file, std::nullopt, {});
    const SimulationResult a = simulate(from_file), b = simulate(paper_scenario(name, p3dx));
    ASSERT_TRUE(a.ok()) << file;
    EXPECT_EQ(a.energy.net_J, b.energy.net_J) << file;
    EXPECT_EQ(a.final.x_m, b.final.x_m) << file;
  }
}

// Every example runs and closes its energy balance (1e-8 of the energy drawn).
TEST(Reproduce, EveryExampleRunsWithBalancedEnergy) {
  const fs::path ex = fs::path(DDMR_SOURCE_DIR) / "examples";
  std::size_t n = 0;
  for (const auto& entry : fs::directory_iterator(ex)) {
    if (entry.path().extension() != ".toml") continue;
    // a mission file is not a scenario (tests/apps/test_mission_cli.cpp runs it)
    if (entry.path().filename().string().rfind("mission_", 0) == 0) continue;
    ++n;
    const Scenario s = load_scenario(entry.path(), std::nullopt, {});
    for (double L : {0.0, 0.66e-3}) {  // and the stiff variant of each
      Scenario v = s;
      v.robot.motor.inductance = L;
      const SimulationResult r = simulate(v);
      ASSERT_TRUE(r.ok()) << entry.path();
      EXPECT_LT(std::abs(r.energy.balance_residual_J), 1e-8 * r.energy.drawn_J)
          << entry.path() << " L = " << L;
      if (r.tracking) {
        EXPECT_FALSE(r.tracking->saturated()) << entry.path();
      }
    }
    // and the three models agree where they must: mixed = full for the same motion, but for the
    // rows' quadrature (the mixed model's energy is the trapezoid rule over the rows, whose error
    // on the full model's own power is full_quadrature_error_J), to 1e-5 of the energy drawn;
    // with stiction, the stuck phases' current that no motion shows (1e-3: 1.3e-4 measured on
    // p3dx_power_train), and the full model's energy where the reference is at rest: its
    // controller settling after a stop and holding a current against static friction
    // (full_at_rest_J: 0.36 J in optimize_sequence's two rests, 4.2e-3 of its drawn energy; the
    // rest of the gap is 1.2e-4)
    const CompareResult c = compare_models(s);
    ASSERT_TRUE(c.ok()) << entry.path();
    const double tol = make_drive_model(s.robot).has_stiction() ? 1e-3 : 1e-5;
    EXPECT_NEAR(c.mixed_model.net_J - c.full_model.net_J + c.full_at_rest_J,
                c.protocol == CompareProtocol::voltage_driven ? c.full_quadrature_error_J : 0.0,
                tol * c.full_model.drawn_J)
        << entry.path();
    if (!make_drive_model(s.robot).has_stiction()) {
      // nothing holds a current at rest: the exact feedforward leaves the controller idle
      // (motion_sequence's rests, measured 0)
      EXPECT_EQ(c.full_at_rest_J, 0.0) << entry.path();
    }
    EXPECT_LT(c.motor_model.acceleration_J, c.mixed_model.acceleration_J) << entry.path();
    if (s.battery) {
      // the same pack behind each model's bus power: its chemical energy follows the bus energy
      ASSERT_TRUE(c.full_model.pack && c.mixed_model.pack) << entry.path();
      EXPECT_NEAR(c.mixed_model.pack->chemical_J + c.full_at_rest_J, c.full_model.pack->chemical_J,
                  tol * c.full_model.pack->chemical_J)
          << entry.path();
    }
  }
  EXPECT_GE(n, 3u);
}

TEST(Reproduce, CircleFitRecoversRadius) {
  std::vector<double> x, y;
  for (int i = 0; i < 50; ++i) {
    const double a = 0.3 + 0.02 * i;  // a one-radian arc only
    x.push_back(1.0 + 2.0 * std::cos(a));
    y.push_back(-3.0 + 2.0 * std::sin(a));
  }
  EXPECT_NEAR(fit_circle_radius(x, y), 2.0, 1e-10);
}

}  // namespace
}  // namespace ddmr

namespace ddmr {
namespace {

TEST(ReproduceVerdicts, EveryPaperStatementHasItsVerdictApartFromThePass) {
  // a PASS is against the check's reference (a closed form, a balance); the paper's statement is
  // judged on its own: agrees, differs (with the reason) or not comparable
  testing::ScratchDir dir;
  const ReproduceReport rep = reproduce(dir.path());
  std::size_t with_statement = 0;
  for (const Check& c : rep.checks) {
    if (c.paper.empty()) {
      EXPECT_TRUE(c.paper_verdict.empty()) << c.name;
      continue;
    }
    ++with_statement;
    EXPECT_TRUE(c.paper_verdict == "agrees" || c.paper_verdict == "differs" ||
                c.paper_verdict == "not comparable")
        << "no verdict for the paper's \"" << c.paper << "\"";
    EXPECT_EQ(c.paper_reason.empty(), c.paper_verdict == "agrees") << c.paper;
  }
  EXPECT_GE(with_statement, 8u);
  // the two statements ddmr contradicts, and the one it cannot compare
  EXPECT_EQ(paper_verdict("maximum speeds reached 'in about 0.03 s'").first, "differs");
  EXPECT_EQ(paper_verdict("0.55 m/s").first, "differs");
  EXPECT_EQ(paper_verdict("5 rad/s (the voltage is not given)").first, "not comparable");
  EXPECT_EQ(paper_verdict("the centre moves on a line with the initial orientation").first, "agrees");
  const std::string text = format_report(rep);
  EXPECT_NE(text.find("paper says: maximum speeds reached 'in about 0.03 s'  [differs: "),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("         paper: "), std::string::npos);  // the old line, next to PASS
}

}  // namespace
}  // namespace ddmr
