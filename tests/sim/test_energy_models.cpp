// The velocity-driven energy models: the mixed model fed a forward simulation's exact wheel motion
// gives back that simulation's currents and power (the same physics solved for the input), and the
// motor model is the mixed model without the robot.
#include "ddmr/sim/energy_models.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "ddmr/sim/simulate.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

using testing::make_scenario;
using testing::p3dx;
using testing::paper_trapezoid;

/// Feeds each row's exact wheel motion to the mixed model and keeps the largest differences.
class MixedVersusForward : public SampleSink {
 public:
  explicit MixedVersusForward(const DriveModel& c) : c_(c) {}
  bool wants_motion() const override { return true; }
  void on_sample(const Sample&) override { ADD_FAILURE() << "asked for the motion"; }
  void on_sample_with_motion(const Sample& s, const WheelMotion& w) override {
    const ModelElectrical m = evaluate_energy_model(EnergyModel::mixed, c_, w);
    const double p = m.e.power_right() + m.e.power_left();
    max_power_diff = std::max(max_power_diff, std::abs(p - s.power_W));
    max_power = std::max(max_power, std::abs(s.power_W));
    max_current_diff = std::max({max_current_diff, std::abs(m.e.current_right - s.current_right_A),
                                 std::abs(m.e.current_left - s.current_left_A)});
    max_current = std::max({max_current, std::abs(s.current_right_A), std::abs(s.current_left_A)});
    max_voltage_diff = std::max({max_voltage_diff, std::abs(m.e.voltage_right - s.voltage_right_V),
                                 std::abs(m.e.voltage_left - s.voltage_left_V)});
    ++rows;
  }
  DriveModel c_;
  double max_power_diff = 0, max_power = 0, max_current_diff = 0, max_current = 0;
  double max_voltage_diff = 0;
  int rows = 0;
};

/// Unequal trapezoids, 12 V right and 9 V left (2/3/4 s), 10 s at 10 ms rows: the robot turns, so
/// the Coriolis coupling of d != 0 and a slope's turning gravity are exercised.
Scenario turning_trapezoid_scenario() {
  TrapezoidSignal left;
  left.amplitude = 9.0;
  left.rising = 2.0;
  left.width = 3.0;
  left.falling = 4.0;
  left.period = 10.0;
  left.nperiod = 1;
  Scenario s = make_scenario(paper_trapezoid(), left, 10.0);
  s.simulation.output_interval = 0.01;
  return s;
}

struct Variant {
  std::string name;
  DynamicsModel dynamics;
  double inductance;  ///< H
  double com_offset;  ///< m
};

class MixedModelOnForwardRun : public ::testing::TestWithParam<Variant> {};

TEST_P(MixedModelOnForwardRun, ReproducesTheForwardPower) {
  const Variant& v = GetParam();
  Scenario s = turning_trapezoid_scenario();
  s.robot.dynamics = v.dynamics;
  s.robot.motor.inductance = v.inductance;
  s.robot.chassis_com_offset = v.com_offset;
  MixedVersusForward probe(make_drive_model(s.robot));
  const SimulationResult r = simulate(s, &probe);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  ASSERT_GT(probe.rows, 900);
  ASSERT_GT(probe.max_power, 10.0);
  // The bound: 1e-6 relative. Both sides are the same equations at the same state; the
  // difference is rounding in solving them for the current (observed ~1e-13).
  EXPECT_LT(probe.max_power_diff / probe.max_power, 1e-6);
  EXPECT_LT(probe.max_current_diff / probe.max_current, 1e-6);
  EXPECT_LT(probe.max_voltage_diff / 12.0, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MixedModelOnForwardRun,
    ::testing::Values(Variant{"planar_L0_d0", DynamicsModel::planar, 0.0, 0.0},
                      Variant{"planar_L0_d", DynamicsModel::planar, 0.0, 0.05},
                      Variant{"planar_L_d0", DynamicsModel::planar, 0.66e-3, 0.0},
                      Variant{"planar_L_d", DynamicsModel::planar, 0.66e-3, -0.08},
                      Variant{"per_wheel_L0_d0", DynamicsModel::per_wheel, 0.0, 0.0},
                      Variant{"per_wheel_L0_d", DynamicsModel::per_wheel, 0.0, 0.05},
                      Variant{"per_wheel_L_d0", DynamicsModel::per_wheel, 0.66e-3, 0.0},
                      Variant{"per_wheel_L_d", DynamicsModel::per_wheel, 0.66e-3, 0.05}),
    [](const auto& param_info) { return param_info.param.name; });

/// The power-train inverse fed a forward run's exact wheel motion, compared where both wheels slip
/// (a wheel held by static friction has a holding torque its motion does not show).
class PowerTrainVersusForward : public SampleSink {
 public:
  explicit PowerTrainVersusForward(const DriveModel& c) : c_(c) {}
  bool wants_motion() const override { return true; }
  void on_sample(const Sample&) override { ADD_FAILURE() << "asked for the motion"; }
  void on_sample_with_motion(const Sample& s, const WheelMotion& w) override {
    max_power = std::max(max_power, std::abs(s.power_W));
    if (w.w_right == 0.0 || w.w_left == 0.0) {
      ++stuck_rows;
      return;
    }
    const ModelElectrical m =
        evaluate_energy_model(EnergyModel::mixed, c_, w, InverseTerms::power_train, s.heading_rad);
    const double p = m.e.power_right() + m.e.power_left();
    max_power_diff = std::max(max_power_diff, std::abs(p - s.power_W));
    max_current_diff = std::max({max_current_diff, std::abs(m.e.current_right - s.current_right_A),
                                 std::abs(m.e.current_left - s.current_left_A)});
    // the paper's inverse leaves the power train out: it is off wherever a term is on
    const ModelElectrical paper = evaluate_energy_model(EnergyModel::mixed, c_, w);
    max_paper_diff = std::max(
        max_paper_diff, std::abs(paper.e.power_right() + paper.e.power_left() - s.power_W));
    ++rows;
  }
  DriveModel c_;
  double max_power_diff = 0, max_power = 0, max_current_diff = 0, max_paper_diff = 0;
  int rows = 0, stuck_rows = 0;
};

struct PowerTrainVariant {
  std::string name;
  void (*set)(RobotParams&);
  bool in_paper_inverse = false;  ///< the paper's motor law has it already (R_d is in R)
};

class MixedModelWithPowerTrain
    : public ::testing::TestWithParam<std::tuple<PowerTrainVariant, DynamicsModel, double>> {};

TEST_P(MixedModelWithPowerTrain, ReproducesTheForwardPowerWhereTheWheelsSlip) {
  const auto& [v, dynamics, inductance] = GetParam();
  Scenario s = turning_trapezoid_scenario();
  s.robot.dynamics = dynamics;
  s.robot.motor.inductance = inductance;
  v.set(s.robot);
  s.simulation.rtol = 1e-10;
  PowerTrainVersusForward probe(make_drive_model(s.robot));
  const SimulationResult r = simulate(s, &probe);
  ASSERT_TRUE(r.ok()) << r.failure_cause;
  ASSERT_GT(probe.rows, 700) << "too few rows with both wheels slipping";
  ASSERT_GT(probe.max_power, 10.0);
  // Both sides are the same laws at the same state, the inverse solved for the current: the
  // difference is rounding (the forward run's state is exact to rtol, but the probe reads the
  // state itself, not an estimate of it), bounded as for the paper's model.
  EXPECT_LT(probe.max_power_diff / probe.max_power, 1e-6);
  EXPECT_LT(probe.max_current_diff, 1e-6 * 20.0);
  // and the term matters: the paper's inverse misses it by far more (or has it, as R_d)
  if (v.in_paper_inverse) {
    EXPECT_LT(probe.max_paper_diff / probe.max_power, 1e-6);
  } else {
    EXPECT_GT(probe.max_paper_diff / probe.max_power, 1e-3);
  }
}

const PowerTrainVariant kPowerTrainVariants[] = {
    {"coulomb", [](RobotParams& p) { p.motor.coulomb_friction = 0.2; }},
    {"stribeck",
     [](RobotParams& p) {
       p.motor.coulomb_friction = 0.2;
       p.motor.static_friction = 0.3;
       p.motor.stribeck_speed = 2.0;
     }},
    {"gear", [](RobotParams& p) {
       p.gear_efficiency = 0.8;
       p.gear_backdrive_efficiency = 0.6;
     }},
    {"rolling", [](RobotParams& p) { p.rolling_resistance = 0.03; }},
    {"slope", [](RobotParams& p) { p.terrain.slope = 0.08; p.terrain.slope_heading = 0.3; }},
    {"driver", [](RobotParams& p) { p.driver.resistance = 0.2; }, true},
    {"all", [](RobotParams& p) {
       p.motor.coulomb_friction = 0.2;
       p.motor.static_friction = 0.25;
       p.gear_efficiency = 0.85;
       p.gear_backdrive_efficiency = 0.7;
       p.rolling_resistance = 0.02;
       p.terrain.slope = 0.05;
       p.driver.resistance = 0.1;
       p.chassis_com_offset = 0.04;
     }},
};

INSTANTIATE_TEST_SUITE_P(
    Terms, MixedModelWithPowerTrain,
    ::testing::Combine(::testing::ValuesIn(kPowerTrainVariants),
                       ::testing::Values(DynamicsModel::planar, DynamicsModel::per_wheel),
                       ::testing::Values(0.0, 0.66e-3)),
    [](const auto& param_info) {
      const auto& p = param_info.param;
      return std::get<0>(p).name +
             (std::get<1>(p) == DynamicsModel::planar ? "_planar" : "_per_wheel") +
             (std::get<2>(p) > 0.0 ? "_L" : "_L0");
    });

TEST(MotorModel, IsTheMixedModelOfARobotWithoutMassOrWheelInertia) {
  RobotParams p = p3dx();
  p.chassis_mass = 0.0;
  p.wheel_mass = 0.0;
  p.payload_mass = 0.0;
  p.chassis_inertia = 0.0;
  p.wheel_inertia = 0.0;
  p.wheel_inertia_diameter = 0.0;
  const DriveModel massless = make_drive_model(p);
  const WheelMotion w{3.0, -1.0, 2.0, 0.5, -4.0, 7.0};
  const ModelElectrical mixed = evaluate_energy_model(EnergyModel::mixed, massless, w);
  const ModelElectrical motor = evaluate_energy_model(EnergyModel::motor, massless, w);
  EXPECT_DOUBLE_EQ(mixed.e.current_right, motor.e.current_right);
  EXPECT_DOUBLE_EQ(mixed.e.current_left, motor.e.current_left);
  EXPECT_DOUBLE_EQ(mixed.e.voltage_right, motor.e.voltage_right);
  EXPECT_DOUBLE_EQ(mixed.didt_left, motor.didt_left);
  // and on the real robot the load makes the mixed model's current larger while accelerating
  const DriveModel c = make_drive_model(p3dx());
  const WheelMotion accel{2.0, 2.0, 5.0, 5.0, 0.0, 0.0};
  EXPECT_GT(evaluate_energy_model(EnergyModel::mixed, c, accel).e.current_right,
            evaluate_energy_model(EnergyModel::motor, c, accel).e.current_right);
}

TEST(MotorModel, SteadySpeedNeedsOnlyFriction) {
  // at constant wheel speed both models need i = B_m' w / K_t' and V = R i + K_e' w
  const RobotParams p = p3dx();
  const double n = p.gear_ratio, Bm = n * n * p.motor.viscous_friction;
  const double Kt = n * p.motor.torque_constant, Ke = n * p.motor.back_emf_constant;
  const double w = 4.0;
  const DriveModel c = make_drive_model(p);
  for (EnergyModel m : {EnergyModel::motor, EnergyModel::mixed}) {
    const ModelElectrical e = evaluate_energy_model(m, c, WheelMotion{w, w, 0, 0, 0, 0});
    EXPECT_NEAR(e.e.current_right, Bm * w / Kt, 1e-15);
    EXPECT_NEAR(e.e.voltage_left, p.motor.resistance * Bm * w / Kt + Ke * w, 1e-13);
  }
}

TEST(MixedModel, InductanceAddsLTimesTheCurrentRate) {
  RobotParams p = p3dx();
  const WheelMotion w{1.0, 2.0, 3.0, -1.0, 20.0, -10.0};
  const ModelElectrical e0 = evaluate_energy_model(EnergyModel::mixed, make_drive_model(p), w);
  p.motor.inductance = 0.01;
  const ModelElectrical e1 = evaluate_energy_model(EnergyModel::mixed, make_drive_model(p), w);
  EXPECT_DOUBLE_EQ(e0.e.current_right, e1.e.current_right);
  EXPECT_NEAR(e1.e.voltage_right - e0.e.voltage_right, 0.01 * e1.didt_right, 1e-13);
  EXPECT_NEAR(e1.e.voltage_left - e0.e.voltage_left, 0.01 * e1.didt_left, 1e-13);
  // the rate is the derivative of the current along the motion: check by a finite difference in
  // the motion (w, a) -> (w + a h, a + j h)
  const double h = 1e-6;
  const WheelMotion wh{w.w_right + w.a_right * h, w.w_left + w.a_left * h,
                       w.a_right + w.j_right * h,  w.a_left + w.j_left * h, w.j_right, w.j_left};
  const ModelElectrical eh = evaluate_energy_model(EnergyModel::mixed, make_drive_model(p), wh);
  EXPECT_NEAR((eh.e.current_right - e1.e.current_right) / h, e1.didt_right,
              1e-4 * std::abs(e1.didt_right));
  EXPECT_NEAR((eh.e.current_left - e1.e.current_left) / h, e1.didt_left,
              1e-4 * std::abs(e1.didt_left));
}

}  // namespace
}  // namespace ddmr
