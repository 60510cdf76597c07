// Tests of load_scenario_text (src/scenario/load.cpp): a scenario file's text read without the
// file gives the file's scenario, and its messages name the text as `display` says.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "ddmr/base/error.hpp"
#include "ddmr/scenario/load.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

const std::filesystem::path kSourceDir = DDMR_SOURCE_DIR;

std::string read(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(LoadScenarioText, EveryExampleIsItsFilesScenario) {
  for (const char* name : {"paper_trapezoid.toml", "paper_circle.toml", "motion_sequence.toml",
                           "battery_p3dx.toml", "p3dx_power_train.toml"}) {
    const auto path = kSourceDir / "examples" / name;
    const Scenario from_file = load_scenario(path, std::nullopt, {"payload.mass=3"});
    // named as the file, the text resolves to the same scenario, byte for byte in TOML
    const Scenario from_text = load_scenario_text(read(path), path.string(), std::nullopt,
                                                  {"payload.mass=3"});
    EXPECT_EQ(scenario_to_toml(from_text), scenario_to_toml(from_file)) << name;
    EXPECT_EQ(from_text.source, path.string());
  }
}

TEST(LoadScenarioText, MessagesNameTheText) {
  try {
    (void)load_scenario_text("[motor]\nresistance = -0.7\n", "<string>", std::nullopt, {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "<string>:2:14: motor.resistance: must be > 0; expected > 0, got -0.7");
  }
  try {
    (void)load_scenario_text("", "<string>", std::nullopt, {"motor.resistance=abc"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "--set #1");
  }
}

TEST(LoadScenarioText, ATableFileIsReadBesideTheDisplayName) {
  testing::ScratchDir dir;
  std::ofstream(dir / "v.csv") << "time_s,value\n0,0\n1,6\n";
  const std::string text = "[input]\nright = { type = \"table\", file = \"v.csv\" }\n"
                           "left = { type = \"constant\", value = 0 }\n";
  const Scenario s = load_scenario_text(text, (dir / "s.toml").string(), std::nullopt, {});
  EXPECT_EQ(s.source, (dir / "s.toml").string());
  EXPECT_THROW((void)load_scenario_text(text, "<string>", std::nullopt, {}), InputError);
}

}  // namespace
}  // namespace ddmr
