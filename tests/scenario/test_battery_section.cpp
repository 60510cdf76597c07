// Tests of src/scenario/battery.cpp (named apart from tests/model/test_battery.cpp: one target
// each): value refused with its position and key, and the scenario_to_toml round trip.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/validate.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;

/// The error loading `text` as a file gives, with the file's folder cut off ("s.toml:L:C: ...");
/// "no error" when it loads.
std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  testing::ScratchDir dir;
  const fs::path file = dir / "s.toml";
  testing::write_text(file, text);
  try {
    (void)load_scenario(file, std::nullopt, sets);
  } catch (const InputError& e) {
    std::string m = e.what();
    const std::string prefix = dir.path().string() + "/";
    if (m.rfind(prefix, 0) == 0) m = m.substr(prefix.size());
    return m;
  }
  return "no error";
}

Scenario load_text(const std::string& text, const std::vector<std::string>& sets = {}) {
  testing::ScratchDir dir;
  const fs::path file = dir / "s.toml";
  testing::write_text(file, text);
  return load_scenario(file, std::nullopt, sets);
}

const std::string kLinear =
    "[battery]\n"
    "capacity = 2.0\n"
    "ocv_full = 4.2\n"
    "ocv_empty = 3.0\n";

TEST(BatteryScenario, WithoutASectionTheSupplyIsIdeal) {
  const Scenario s = load_scenario(std::nullopt, std::nullopt, {});
  EXPECT_FALSE(s.battery.has_value());
  EXPECT_EQ(scenario_to_toml(s).find("[battery]"), std::string::npos);
}

TEST(BatteryScenario, ReadsEveryKeyWithItsDefaults) {
  const Scenario a = load_text(kLinear);
  ASSERT_TRUE(a.battery.has_value());
  EXPECT_EQ(a.battery->capacity_Ah, 2.0);
  EXPECT_EQ(a.battery->initial_soc, 1.0);
  EXPECT_EQ(a.battery->ocv_full, 4.2);
  EXPECT_EQ(a.battery->ocv_empty, 3.0);
  EXPECT_TRUE(a.battery->ocv.empty());
  EXPECT_EQ(a.battery->resistance, 0.0);
  EXPECT_TRUE(a.battery->rc.empty());
  EXPECT_EQ(a.battery->cutoff_voltage, 0.0);
  EXPECT_EQ(a.battery->cells_series, 1);
  EXPECT_EQ(a.battery->cells_parallel, 1);
  EXPECT_EQ(a.battery->charge_efficiency, 1.0);
  EXPECT_FALSE(a.battery->max_charge_current.has_value());

  const Scenario b = load_text(
      "[battery]\n"
      "capacity = 2.5\n"
      "initial_soc = 0.8\n"
      "ocv = [{ soc = 0, voltage = 3.0 }, { soc = 0.5, voltage = 3.7 }, { soc = 1, voltage = 4.2 "
      "}]\n"
      "resistance = 0.05\n"
      "rc = [{ resistance = 0.02, capacitance = 1500 }, { resistance = 0.01, capacitance = 40.0 "
      "}]\n"
      "cutoff_voltage = 3.2\n"
      "cells_series = 3\n"
      "cells_parallel = 2\n"
      "charge_efficiency = 0.97\n"
      "max_charge_current = 1.5\n");
  ASSERT_TRUE(b.battery.has_value());
  const BatteryParams& p = *b.battery;
  EXPECT_EQ(p.ocv, (std::vector<OcvPoint>{{0.0, 3.0}, {0.5, 3.7}, {1.0, 4.2}}));
  EXPECT_EQ(p.rc, (std::vector<RcPair>{{0.02, 1500.0}, {0.01, 40.0}}));
  EXPECT_EQ(p.cells_series, 3);
  EXPECT_EQ(p.cells_parallel, 2);
  EXPECT_EQ(p.max_charge_current, 1.5);
  EXPECT_EQ(p.charge_efficiency, 0.97);
  EXPECT_FALSE(p.ocv_full.has_value());
  // a --set changes one value of the file's battery
  const Scenario c = load_text(kLinear, {"battery.cells_series=4", "battery.resistance=0.1"});
  EXPECT_EQ(c.battery->cells_series, 4);
  EXPECT_EQ(c.battery->resistance, 0.1);
  EXPECT_EQ(c.battery->ocv_full, 4.2);
}

TEST(BatteryScenario, BadValuesAreLocated) {
  struct Case {
    std::string extra;    // appended to kLinear (line 5 onwards)
    std::string message;  // the whole message
  };
  const std::vector<Case> cases = {
      {"charge_efficiency = 1.5\n",
       "s.toml:5:21: battery.charge_efficiency: must be in (0, 1]; expected 0 < value <= 1, got "
       "1.5"},
      {"charge_efficiency = 0\n",
       "s.toml:5:21: battery.charge_efficiency: must be in (0, 1]; expected 0 < value <= 1, got 0"},
      {"initial_soc = 1.01\n",
       "s.toml:5:15: battery.initial_soc: must be in [0, 1]; expected 0 <= value <= 1, got 1.01"},
      {"initial_soc = -0.1\n",
       "s.toml:5:15: battery.initial_soc: must be in [0, 1]; expected 0 <= value <= 1, got -0.1"},
      {"resistance = inf\n",
       "s.toml:5:14: battery.resistance: must be finite; expected a finite number, got inf"},
      {"max_charge_current = nan\n",
       "s.toml:5:22: battery.max_charge_current: must be finite; expected a finite number, got "
       "nan"},
      {"resistance = \"low\"\n",
       "s.toml:5:14: battery.resistance: must be a number; expected a number, got a string "
       "\"low\""},
      {"cells_series = 2.5\n",
       "s.toml:5:16: battery.cells_series: must be an integer; expected an integer in [1, 10000], "
       "got 2.5"},
      {"cells_parallel = 0\n",
       "s.toml:5:18: battery.cells_parallel: must be an integer in [1, 10000]; expected an integer "
       "in [1, 10000], got 0"},
      {"cutoff_voltage = 4.2\n",
       "s.toml:5:18: battery.cutoff_voltage: at or above the open-circuit voltage at the initial "
       "state of charge; expected < 4.2 V, the OCV per cell at initial_soc = 1, got 4.2 [hint: the "
       "battery would be cut off before it supplies anything: lower battery.cutoff_voltage or "
       "raise "
       "battery.initial_soc]"},
      {"initial_soc = 0.5\ncutoff_voltage = 3.7\n",
       "s.toml:6:18: battery.cutoff_voltage: at or above the open-circuit voltage at the initial "
       "state of charge; expected < 3.6 V, the OCV per cell at initial_soc = 0.5, got 3.7 [hint: "
       "the "
       "battery would be cut off before it supplies anything: lower battery.cutoff_voltage or "
       "raise "
       "battery.initial_soc]"},
      {"ocv = [{ soc = 0, voltage = 3.0 }, { soc = 1, voltage = 4.2 }]\n",
       "s.toml:5:7: battery.ocv: given together with a linear OCV; expected either battery.ocv (a "
       "table) or battery.ocv_full with battery.ocv_empty (linear), got both battery.ocv and "
       "battery.ocv_full"},
      {"rc = [{ resistance = 0.1, capacitance = 10 }, { resistance = 0.1, capacitance = 10 }, "
       "{ resistance = 0.1, capacitance = 10 }, { resistance = 0.1, capacitance = 10 }]\n",
       "s.toml:5:127: battery.rc[3]: too many RC pairs; expected at most 3 RC pairs, got 4 pairs "
       "[hint: three pairs fit time constants from seconds to hours]"},
      {"rc = [{ resistance = 0.1, capacitance = 0 }]\n",
       "s.toml:5:41: battery.rc[0].capacitance: must be > 0; expected > 0, got 0"},
      {"rc = [{ resistance = 0.1, capacitance = 10, inductance = 1 }]\n",
       "s.toml:5:45: battery.rc[0].inductance: unknown key; expected one of resistance, "
       "capacitance"},
      {"rc = [0.1, 10]\n",
       "s.toml:5:7: battery.rc[0]: must be a table; expected { resistance = ..., capacitance = ... "
       "}, "
       "got 0.1"},
      {"rc = { resistance = 0.1, capacitance = 10 }\n",
       "s.toml:5:6: battery.rc: must be an array of tables; expected an array such as "
       "[{ resistance = 0.01, capacitance = 2000.0 }], got a table"},
      {"rc = [{ resistance = 0.1 }]\n",
       "s.toml:5:7: battery.rc[0].capacitance: missing key; expected { resistance = ..., "
       "capacitance = ... }"},
      {"voltage = 12\n",
       "s.toml:5:1: battery.voltage: unknown key; expected one of capacity, initial_soc, ocv, "
       "ocv_full, ocv_empty, resistance, rc, cutoff_voltage, cells_series, cells_parallel, "
       "charge_efficiency, max_charge_current"},
      {"cutof_voltage = 3\n",
       "s.toml:5:1: battery.cutof_voltage: unknown key [hint: did you mean "
       "battery.cutoff_voltage?]"},
  };
  for (const Case& c : cases) EXPECT_EQ(error_of(kLinear + c.extra), c.message) << c.extra;
}

TEST(BatteryScenario, OcvTablesAreLocated) {
  const std::string head = "[battery]\ncapacity = 2.0\n";
  struct Case {
    std::string ocv;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"ocv = [{ soc = 0.0, voltage = 3.0 }, { soc = 0.5, voltage = 3.7 }, "
       "{ soc = 0.3, voltage = 3.8 }, { soc = 1.0, voltage = 4.2 }]\n",
       "s.toml:3:76: battery.ocv[2].soc: soc not increasing; expected a soc > 0.5 (soc strictly "
       "increasing), got 0.3"},
      {"ocv = [{ soc = 0.0, voltage = 3.0 }, { soc = 0.9, voltage = 4.2 }]\n",
       "s.toml:3:46: battery.ocv[1].soc: the table must end at soc = 1; expected 1 (the table "
       "covers [0, 1]), got 0.9"},
      {"ocv = [{ soc = 0.1, voltage = 3.0 }, { soc = 1.0, voltage = 4.2 }]\n",
       "s.toml:3:16: battery.ocv[0].soc: the table must start at soc = 0; expected 0 (the table "
       "covers [0, 1]), got 0.1"},
      {"ocv = [{ soc = 0.0, voltage = 3.0 }, { soc = 1.0, voltage = 2.9 }]\n",
       "s.toml:3:61: battery.ocv[1].voltage: voltage decreasing; expected a voltage >= 3 (OCV "
       "non-decreasing in soc), got 2.9"},
      {"ocv = [{ soc = 0.0, voltage = 0.0 }, { soc = 1.0, voltage = 2.9 }]\n",
       "s.toml:3:31: battery.ocv[0].voltage: must be > 0; expected > 0, got 0"},
      {"ocv = [{ soc = 0.0, voltage = 3.0 }, { soc = 1.0, voltage = inf }]\n",
       "s.toml:3:61: battery.ocv[1].voltage: must be finite; expected a finite number, got inf"},
      {"ocv = [{ soc = 0.0, voltage = 3.0 }]\n",
       "s.toml:3:7: battery.ocv: needs at least two points (soc = 0 and soc = 1); expected a table "
       "covering soc from 0 to 1, got 1 point"},
      {"ocv = [{ soc = 0.0, volts = 3.0 }, { soc = 1.0, voltage = 4.2 }]\n",
       "s.toml:3:21: battery.ocv[0].volts: unknown key; expected one of soc, voltage"},
      {"ocv = [{ soc = 0.0, voltag = 3.0 }, { soc = 1.0, voltage = 4.2 }]\n",
       "s.toml:3:21: battery.ocv[0].voltag: unknown key [hint: did you mean "
       "battery.ocv[0].voltage?]"},
      {"ocv = [[0.0, 3.0], [1.0, 4.2]]\n",
       "s.toml:3:8: battery.ocv[0]: must be a table; expected { soc = ..., voltage = ... }, got an "
       "array"},
      {"ocv = 3.7\n",
       "s.toml:3:7: battery.ocv: must be an array of tables; expected an array such as "
       "[{ soc = 0.0, voltage = 11.5 }, { soc = 1.0, voltage = 12.7 }], got 3.7"},
      {"",  // neither form: at the section
       "s.toml:1:2: battery.ocv: missing: the battery has no open-circuit voltage; expected either "
       "battery.ocv (a table) or battery.ocv_full with battery.ocv_empty (linear), got neither "
       "[hint: a linear OCV is ocv_full = 12.7, ocv_empty = 11.5 (V per cell)]"},
      {"ocv_full = 4.2\n",
       "s.toml:1:2: battery.ocv_empty: missing: a linear OCV needs both ends; expected "
       "battery.ocv_empty with battery.ocv_full, got only battery.ocv_full"},
      {"ocv_full = 3.0\nocv_empty = 3.1\n",
       "s.toml:3:12: battery.ocv_full: below battery.ocv_empty; expected >= battery.ocv_empty = "
       "3.1 V, got 3"},
  };
  for (const Case& c : cases) EXPECT_EQ(error_of(head + c.ocv), c.message) << c.ocv;
  // a capacity out of its domain, a section without a capacity, and a --set of a bad value
  EXPECT_EQ(error_of("[battery]\ncapacity = -1\nocv_full = 4.2\nocv_empty = 3.0\n"),
            "s.toml:2:12: battery.capacity: must be > 0; expected > 0, got -1");
  EXPECT_EQ(error_of("[battery]\nocv_full = 4.2\nocv_empty = 3.0\n"),
            "s.toml:1:2: battery.capacity: missing key; expected a capacity in Ah per cell, > 0 "
            "[hint: every [battery] needs its capacity]");
  EXPECT_EQ(error_of(kLinear, {"battery.charge_efficiency=2"}),
            "--set #1:1:27: battery.charge_efficiency: must be in (0, 1]; expected 0 < value <= 1, "
            "got 2");
}

TEST(BatteryScenario, ValidateBatteryRefusesABatteryBuiltInCode) {
  // the same rules reach a scenario built in code (simulate refuses it as invalid input)
  Scenario s = default_scenario(presets().front());
  BatteryParams b;
  b.capacity_Ah = 1.0;
  b.ocv_full = 4.2;
  b.ocv_empty = 3.0;
  b.rc.assign(4, RcPair{0.1, 10.0});
  s.battery = b;
  const auto issue = validate_scenario(s);
  ASSERT_TRUE(issue.has_value());
  EXPECT_EQ(issue->rule, ValidationRule::battery);
  EXPECT_EQ(
      validation_message(*issue),
      "battery.rc[3]: too many RC pairs; expected at most 3 RC pairs, got 4 pairs [hint: three "
      "pairs fit time constants from seconds to hours]");
  s.battery->rc.clear();
  s.battery->charge_efficiency = 0.0;
  ASSERT_TRUE(validate_scenario(s).has_value());
  EXPECT_EQ(validate_scenario(s)->key, "battery.charge_efficiency");
  s.battery->charge_efficiency = 1.0;
  EXPECT_FALSE(validate_scenario(s).has_value());
}

TEST(BatteryScenario, RoundTripsThroughParams) {
  Scenario s = default_scenario(presets().front());
  BatteryParams b;
  b.capacity_Ah = 7.2;
  b.initial_soc = 0.85;
  b.ocv = {{0.0, 11.0}, {0.1, 11.9}, {0.55, 12.3}, {1.0 / 3.0 + 0.5, 12.6}, {1.0, 12.9}};
  b.resistance = 0.0123456789;
  b.rc = {{0.01, 2000.0}, {0.003, 55.5}, {1e-3, 0.125}};
  b.cutoff_voltage = 10.5;
  b.cells_series = 2;
  b.cells_parallel = 3;
  b.charge_efficiency = 0.93;
  b.max_charge_current = 4.4;
  s.battery = b;
  ASSERT_FALSE(validate_scenario(s).has_value());
  const std::string toml = scenario_to_toml(s);
  EXPECT_NE(toml.find("\n[battery]  # per cell"), std::string::npos) << toml;
  EXPECT_NE(toml.find("\ncells_series = 2 "), std::string::npos) << toml;
  const Scenario back = load_text(toml);
  ASSERT_TRUE(back.battery.has_value());
  EXPECT_EQ(*back.battery, b) << toml;
  // and the linear form, without the optional values
  BatteryParams lin;
  lin.capacity_Ah = 0.1;
  lin.ocv_full = 3.3;
  lin.ocv_empty = 3.3;
  s.battery = lin;
  const std::string t2 = scenario_to_toml(s);
  EXPECT_EQ(t2.find("max_charge_current"), std::string::npos) << t2;
  EXPECT_EQ(t2.find("ocv = ["), std::string::npos) << t2;
  EXPECT_EQ(*load_text(t2).battery, lin) << t2;
}

TEST(BatteryScenario, TheExampleLoads) {
  const Scenario s =
      load_scenario(fs::path(DDMR_SOURCE_DIR) / "examples" / "battery_p3dx.toml", std::nullopt, {});
  ASSERT_TRUE(s.battery.has_value());
  EXPECT_FALSE(validate_scenario(s).has_value());
  EXPECT_EQ(s.battery->cells_parallel, 3);
  const BatteryModel m = make_battery_model(*s.battery);
  EXPECT_EQ(ocv(m, 1.0), 12.7);  // 12 V lead-acid batteries in parallel
  EXPECT_EQ(*load_text(scenario_to_toml(s)).battery, *s.battery);
}

}  // namespace
}  // namespace ddmr
