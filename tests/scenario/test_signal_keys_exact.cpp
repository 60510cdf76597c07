// Every number key of every signal type (the registry's signal_types(), sim/keys.hpp), moved away
// from a base signal of that type through the loader: the exact path either declines or agrees
// with the ODE path to 1e-8 of the energy drawn (the signal-key half of tests/sim/
// test_exact_vs_ode.cpp, whose keys need no loader). A key without a case here fails.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/exact.hpp"
#include "ddmr/sim/keys.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {
namespace {

/// A base signal of each type, every optional number key given, as KEY=VALUE without the side.
const std::map<std::string, std::vector<std::string>>& base_signals() {
  static const std::map<std::string, std::vector<std::string>> m = {
      {"constant", {"type=\"constant\"", "value=12"}},
      {"step", {"type=\"step\"", "height=12", "offset=1", "start_time=1"}},
      {"ramp", {"type=\"ramp\"", "height=12", "duration=2", "offset=1", "start_time=1"}},
      {"trapezoid",
       {"type=\"trapezoid\"", "amplitude=12", "rising=1", "width=1", "falling=1", "period=4",
        "nperiod=2", "offset=0.5", "start_time=0.5"}},
      {"table",
       {"type=\"table\"", "points=[[0, 0], [2, 12], [5, 6]]", "offset=1", "start_time=0.5"}},
  };
  return m;
}

/// The moved value of each number key, per type (kept valid: a trapezoid's pulse stays within
/// its period).
const std::map<std::string, std::map<std::string, std::string>>& moved() {
  static const std::map<std::string, std::map<std::string, std::string>> m = {
      {"constant", {{"value", "15.6"}}},
      {"step", {{"height", "15.6"}, {"offset", "1.5"}, {"start_time", "1.3"}}},
      {"ramp", {{"height", "15.6"}, {"duration", "2.6"}, {"offset", "1.5"}, {"start_time", "1.3"}}},
      {"trapezoid",
       {{"amplitude", "15.6"},
        {"rising", "1.3"},
        {"width", "1.3"},
        {"falling", "1.3"},
        {"period", "5.2"},
        {"nperiod", "3"},
        {"offset", "1"},
        {"start_time", "0.55"}}},
      {"table", {{"offset", "1.5"}, {"start_time", "0.65"}}},
  };
  return m;
}

bool is_number_key(const TypedKey& k) {
  return k.name != "type" && k.name != "points" && k.name != "file";
}

Scenario load(const std::string& side, const std::string& type, const std::string& key,
              const std::string& value, bool ode) {
  std::vector<std::string> sets;
  for (const std::string& kv : base_signals().at(type)) {
    const std::string name = kv.substr(0, kv.find('='));
    sets.push_back("input." + side + "." + (name == key ? name + "=" + value : kv));
  }
  if (ode) {
    // tight enough that the ODE error (~1e-11 of the energy) is far below the 1e-8 compared
    for (const char* s :
         {"simulation.method=dopri5", "simulation.rtol=1e-12", "simulation.atol=1e-12"})
      sets.emplace_back(s);
  }
  return load_scenario(std::nullopt, std::nullopt, sets);
}

TEST(SignalKeysExactVsOde, EveryNumberKeyOfEverySignalTypeDeclinesOrAgrees) {
  ASSERT_EQ(base_signals().size(), signal_types().size());
  std::size_t runs = 0, compared = 0;
  for (const TypedKeys& t : signal_types()) {
    const std::string type(t.type);
    ASSERT_TRUE(moved().count(type)) << type << " has no case here";
    std::size_t covered = 0;
    for (const TypedKey& k : t.keys) {
      if (!is_number_key(k)) continue;
      const std::string key(k.name);
      ASSERT_TRUE(moved().at(type).count(key)) << type << "." << key << " has no case here";
      ++covered;
      for (const std::string side : {"right", "left"}) {
        const std::string what = "input." + side + "." + key + " (" + type + ")";
        const Scenario s = load(side, type, key, moved().at(type).at(key), false);
        EXPECT_NE(scenario_to_toml(s), scenario_to_toml(load(side, type, "", "", false)))
            << what << ": the move must change the scenario";
        const auto exact = simulate_exact(s, nullptr, RunOptions{.output_clock = false});
        ++runs;
        if (!exact) continue;  // the exact path declines: simulate takes the ODE path
        ++compared;
        ASSERT_TRUE(exact->ok()) << what << ": " << exact->failure_cause;
        const SimulationResult r = simulate(load(side, type, key, moved().at(type).at(key), true),
                                            nullptr, RunOptions{.output_clock = false});
        ASSERT_TRUE(r.ok()) << what << ": " << r.failure_cause;
        EXPECT_FALSE(r.solver.exact) << what;
        const double tol = 1e-8 * r.energy.drawn_J;
        EXPECT_NEAR(exact->energy.drawn_J, r.energy.drawn_J, tol) << what;
        EXPECT_NEAR(exact->energy.returned_J, r.energy.returned_J, tol) << what;
        EXPECT_NEAR(exact->energy.net_J, r.energy.net_J, tol) << what;
      }
    }
    EXPECT_EQ(covered, moved().at(type).size()) << type << ": a case here names no registry key";
  }
  // voltage inputs on the planar p3dx (k = 0) are linear: every signal type is solved in closed
  // form today, so every case above was compared
  EXPECT_EQ(compared, runs);
}

}  // namespace
}  // namespace ddmr
