// motor.datasheet (src/scenario/datasheet.cpp): read whole, checked with positions, the constants
// derived, refused beside the constants it derives, written back by `ddmr params`; and a free run
// through the simulation kernel gives the datasheet's free speed and current.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/model/datasheet.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/simulate.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;

constexpr const char* kCim =
    "[motor]\n"
    "datasheet = { voltage = 12.0, stall_torque = 2.42, stall_current = 133.0, "
    "free_speed_rpm = 5310.0, free_current = 2.7 }\n";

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

TEST(MotorDatasheet, DerivesTheConstants) {
  const Scenario s = load_text(kCim);
  ASSERT_TRUE(s.robot.motor_datasheet.has_value());
  const DerivedMotor m = derive_motor(*s.robot.motor_datasheet);
  EXPECT_EQ(s.robot.motor.resistance, m.resistance);
  EXPECT_EQ(s.robot.motor.torque_constant, m.torque_constant);
  EXPECT_EQ(s.robot.motor.back_emf_constant, m.back_emf_constant);
  EXPECT_EQ(s.robot.motor.coulomb_friction, m.coulomb_friction);
  // the free current holds the no-load friction: the preset's viscous friction is dropped
  EXPECT_EQ(s.robot.motor.viscous_friction, 0.0);
  EXPECT_NEAR(s.robot.motor_datasheet->free_speed, 5310.0 * M_PI / 30.0, 1e-12);
  // free_speed in rad/s is the same motor
  const Scenario r = load_text(
      "[motor]\ndatasheet = { voltage = 12.0, stall_torque = 2.42, stall_current = 133.0, "
      "free_speed = " + text::num_text(5310.0 * M_PI / 30.0) + ", free_current = 2.7 }\n");
  EXPECT_NEAR(r.robot.motor.back_emf_constant, s.robot.motor.back_emf_constant, 1e-15);
}

TEST(MotorDatasheet, ParamsWritesTheDatasheetAndReadsBackTheSameMotor) {
  const Scenario s = load_text(kCim);
  const std::string toml = scenario_to_toml(s);
  EXPECT_NE(toml.find("datasheet = { voltage = 12.0"), std::string::npos) << toml;
  // derived from it: not written as inputs
  EXPECT_EQ(toml.find("\ntorque_constant = "), std::string::npos) << toml;
  EXPECT_EQ(toml.find("\nback_emf_constant = "), std::string::npos) << toml;
  EXPECT_EQ(toml.find("\ncoulomb_friction = "), std::string::npos) << toml;
  const Scenario back = load_text(toml);
  EXPECT_EQ(back.robot.motor.resistance, s.robot.motor.resistance);
  EXPECT_EQ(back.robot.motor.torque_constant, s.robot.motor.torque_constant);
  EXPECT_NEAR(back.robot.motor.back_emf_constant, s.robot.motor.back_emf_constant, 1e-15);
}

TEST(MotorDatasheet, RefusedBesideTheConstantsItDerives) {
  EXPECT_EQ(error_of(std::string(kCim) + "resistance = 0.1\n"),
            "s.toml:3:1: motor.resistance: cannot be given together with motor.datasheet; expected "
            "either the datasheet or the motor constants, got both [hint: the datasheet at line 2 "
            "derives motor.resistance; remove one of them (`ddmr motor` prints what the datasheet "
            "gives)]");
  EXPECT_NE(error_of(kCim, {"motor.coulomb_friction=0.1"}).find("--set #1:1:7: motor.coulomb_friction: cannot be given together"),
            std::string::npos);
}

TEST(MotorDatasheet, BadFieldsPointAtTheirValue) {
  EXPECT_EQ(error_of("[motor]\ndatasheet = { voltage = 12.0, stall_torque = -2.0, stall_current = "
                     "133.0, free_speed = 500.0, free_current = 2.7 }\n"),
            "s.toml:2:46: motor.datasheet.stall_torque: must be > 0; expected > 0, got -2");
  EXPECT_NE(error_of("[motor]\ndatasheet = { voltage = 12.0, stall_torque = 2.0, stall_current = "
                     "133.0, free_current = 2.7 }\n")
                .find("motor.datasheet.free_speed: missing key"),
            std::string::npos);
  EXPECT_NE(error_of("[motor]\ndatasheet = { voltage = 12.0, stall_torque = 2.0, stall_current = "
                     "133.0, free_speed = 500.0, free_speed_rpm = 5000.0, free_current = 2.7 }\n")
                .find("free_speed_rpm: cannot be given together with free_speed"),
            std::string::npos);
  EXPECT_NE(error_of("[motor]\ndatasheet = { voltage = 12.0, stall_torque = 2.0, stall_current = "
                     "133.0, free_sped = 500.0, free_current = 2.7 }\n")
                .find("unknown key"),
            std::string::npos);
  // the NEO: the numbers that show it in the message
  const std::string neo = error_of(
      "[motor]\ndatasheet = { voltage = 12.0, stall_torque = 2.6, stall_current = 105.0, "
      "free_speed_rpm = 5676.0, free_current = 1.8 }\n");
  EXPECT_EQ(neo.rfind("s.toml:2:46: motor.datasheet.stall_torque: implies creating energy;", 0), 0u)
      << neo;
  EXPECT_NE(neo.find("K_t / K_e = 1.27"), std::string::npos) << neo;
}

TEST(MotorDatasheet, SettingADerivedKeyLaterDropsTheDatasheet) {
  Scenario s = load_text(kCim);
  NumericOverride::find("motor.resistance")->apply(s, 0.2);
  EXPECT_FALSE(s.robot.motor_datasheet.has_value());
  EXPECT_NE(scenario_to_toml(s).find("\nresistance = 0.2"), std::string::npos);
}

TEST(MotorDatasheet, FreeRunThroughTheSimulationGivesTheFreeSpeedAndCurrent) {
  // a CIM behind a 10:1 gear on the P3-DX, both motors at the datasheet's 12 V, level ground and
  // no rolling resistance: at steady state each motor carries no load torque, so it turns at
  // w_f / n and draws I_f
  Scenario s = load_text(std::string(kCim) +
                         "rotor_inertia = 7.75e-5\n[gear]\nratio = 10.0\n"
                         "[simulation]\nduration = 20.0\noutput_interval = 0.1\n"
                         "[input.right]\ntype = \"constant\"\nvalue = 12.0\n"
                         "[input.left]\ntype = \"constant\"\nvalue = 12.0\n");
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  const MotorDatasheet& d = *s.robot.motor_datasheet;
  // 20 s is hundreds of mechanical time constants: the transient is below 1e-9 relative
  EXPECT_NEAR(r.final.wheel_speed_right_radps * 10.0, d.free_speed, 1e-7 * d.free_speed);
  EXPECT_NEAR(r.final.current_right_A, d.free_current, 1e-7 * d.stall_current);
  EXPECT_NEAR(r.final.current_left_A, d.free_current, 1e-7 * d.stall_current);
}

}  // namespace
}  // namespace ddmr
