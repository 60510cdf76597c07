// The drive model's equations: its Jacobian against finite differences, work and energy identities.
#include "ddmr/sim/drive_system.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_support.hpp"

namespace ddmr {
namespace {

using Matrix = std::array<std::array<double, kStateSize>, kStateSize>;

/// J(i, j) access for a plain array matrix, as the Jacobian signature expects.
struct MatrixRef {
  Matrix& a;
  double& operator()(std::size_t i, std::size_t j) { return a[i][j]; }
};

StateArray random_state(std::mt19937& g) {
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  StateArray x;
  for (double& v : x) v = u(g);
  return x;
}

struct JacobianCase {
  const char* name;
  DynamicsModel dynamics;
  double inductance, com_offset, gear;
};

class ModelJacobian : public ::testing::TestWithParam<JacobianCase> {};

// Cross-check of two methods: the analytic Jacobian and time derivative against central
// differences of f. Tolerance: central differences with h = 1e-6 err by ~h^2 |f'''| + eps/h ~ 1e-9.
TEST_P(ModelJacobian, MatchesCentralDifferences) {
  const JacobianCase& jc = GetParam();
  RobotParams p = testing::p3dx();
  p.dynamics = jc.dynamics;
  p.motor.inductance = jc.inductance;
  p.chassis_com_offset = jc.com_offset;
  p.gear_ratio = jc.gear;
  DriveSystem sys(make_drive_model(p), RampSignal{8.0, 2.0, 1.0, 0.5},
                  TrapezoidSignal{12.0, 1.0, 1.0, 1.0, 3.0, 1, 0.0, 0.0});
  sys.set_segment(0.5, 1.0);  // both inputs ramp up here
  std::mt19937 g(42);
  for (int trial = 0; trial < 20; ++trial) {
    const StateArray x = random_state(g);
    const double t = 0.75;
    Matrix J{};
    StateArray dfdt{};
    MatrixRef ref{J};
    sys.jacobian(x, ref, t, dfdt);
    for (std::size_t j = 0; j < kStateSize; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
      StateArray xp = x, xm = x, fp{}, fm{};
      xp[j] += h;
      xm[j] -= h;
      sys(xp, fp, t);
      sys(xm, fm, t);
      for (std::size_t i = 0; i < kStateSize; ++i) {
        const double fd = (fp[i] - fm[i]) / (2.0 * h);
        EXPECT_NEAR(J[i][j], fd, 1e-6 * std::max(1.0, std::abs(fd))) << jc.name << " J(" << i << "," << j << ")";
      }
    }
    StateArray fp{}, fm{};
    sys(x, fp, t + 1e-6);
    sys(x, fm, t - 1e-6);
    for (std::size_t i = 0; i < kStateSize; ++i) {
      const double fd = (fp[i] - fm[i]) / 2e-6;
      EXPECT_NEAR(dfdt[i], fd, 1e-6 * std::max(1.0, std::abs(fd))) << jc.name << " dfdt(" << i << ")";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ModelJacobian,
    ::testing::Values(JacobianCase{"planar_L0", DynamicsModel::planar, 0.0, 0.0, 1.0},
                      JacobianCase{"planar_L_offset", DynamicsModel::planar, 1e-3, 0.07, 1.0},
                      JacobianCase{"planar_L0_offset_gear", DynamicsModel::planar, 0.0, -0.05, 3.0},
                      JacobianCase{"per_wheel_L", DynamicsModel::per_wheel, 1e-3, 0.0, 1.0}),
    [](const ::testing::TestParamInfo<JacobianCase>& i) { return std::string(i.param.name); });

// The Coriolis term does no work: the rate of change of kinetic energy equals the power of the net
// wheel torques, sum_j (K_t' i_j - B_m' w_j) w_j, whatever d is.
TEST(Model, KineticEnergyRateEqualsTorquePower) {
  for (double d : {0.0, 0.08, -0.12}) {
    RobotParams p = testing::p3dx();
    p.chassis_com_offset = d;
    p.motor.inductance = 2e-3;
    const DriveModel c = make_drive_model(p);
    DriveSystem sys(c, ConstantSignal{7.0}, ConstantSignal{-3.0});
    std::mt19937 g(7);
    for (int trial = 0; trial < 20; ++trial) {
      const StateArray x = random_state(g);
      StateArray dx{};
      sys(x, dx, 0.0);
      // d/dt KE = sum over the state of dKE/dx * x', by central differences along the flow
      const double h = 1e-7;
      StateArray xp = x, xm = x;
      for (std::size_t i = 0; i < kStateSize; ++i) {
        xp[i] += h * dx[i];
        xm[i] -= h * dx[i];
      }
      const double ke_rate = (sys.kinetic_energy(xp) - sys.kinetic_energy(xm)) / (2.0 * h);
      const double wR = x[slot::omega_right], wL = x[slot::omega_left];
      const double iR = x[slot::current_right], iL = x[slot::current_left];
      const double power = (c.Kt * iR - c.Bm * wR) * wR + (c.Kt * iL - c.Bm * wL) * wL;
      EXPECT_NEAR(ke_rate, power, 1e-6 * std::max(1.0, std::abs(power))) << "d = " << d;
    }
  }
}

// For straight motion the planar model reduces to the per-wheel one with m_s = m/2 (models.md 3b).
TEST(Model, PlanarEqualsPerWheelForStraightMotion) {
  RobotParams planar = testing::p3dx(), per_wheel = planar;
  per_wheel.dynamics = DynamicsModel::per_wheel;
  DriveSystem a(make_drive_model(planar), ConstantSignal{12.0}, ConstantSignal{12.0});
  DriveSystem b(make_drive_model(per_wheel), ConstantSignal{12.0}, ConstantSignal{12.0});
  StateArray x{};
  x[slot::omega_right] = x[slot::omega_left] = 4.0;
  StateArray da{}, db{};
  a(x, da, 0.0);
  b(x, db, 0.0);
  EXPECT_NEAR(da[slot::omega_right], db[slot::omega_right], 1e-12);
  EXPECT_NEAR(a.kinetic_energy(x), b.kinetic_energy(x), 1e-12);
}

TEST(Model, AlgebraicCurrentWithoutInductance) {
  const DriveModel c = make_drive_model(testing::p3dx());
  DriveSystem sys(c, ConstantSignal{12.0}, ConstantSignal{6.0});
  StateArray x{};
  x[slot::omega_right] = 5.0;
  x[slot::omega_left] = -1.0;
  const Electrical e = sys.electrical(x, 0.0);
  // i = (V - K_e w) / R, paper Eq. 2
  EXPECT_DOUBLE_EQ(e.current_right, (12.0 - 0.88 * 5.0) / 0.7);
  EXPECT_DOUBLE_EQ(e.current_left, (6.0 + 0.88) / 0.7);
  EXPECT_DOUBLE_EQ(e.power_right(), 12.0 * e.current_right);
}

}  // namespace
}  // namespace ddmr
