// The closed-form solver (src/exact.cpp) against independent closed forms and against the ODE
// path at tight tolerance, field by field; which scenarios it refuses; its output rows.
#include "ddmr/sim/exact.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "ddmr/sim/drive_system.hpp"
#include "ddmr/inputs/profile.hpp"
#include "test_support.hpp"

// Every allocation of this test program is counted, so that a test can check that the summary-only
// path allocates nothing once its reused buffers have grown.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
// GCC 12 flags free() on memory from the replaced operator new (which is malloc): not a mismatch.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace ddmr {
namespace {

using testing::CollectSink;
using testing::make_scenario;
using testing::paper_trapezoid;

constexpr double kPaperL = 0.66e-3;  // H, the paper motor's inductance (docs/integrators.md)

TrapezoidSignal trapezoid(double amplitude, double rising, double width, double falling,
                          double offset = 0.0, double start = 0.0) {
  TrapezoidSignal t;
  t.amplitude = amplitude;
  t.rising = rising;
  t.width = width;
  t.falling = falling;
  t.period = rising + width + falling;
  t.nperiod = 1;
  t.offset = offset;
  t.start_time = start;
  return t;
}

/// The ODE reference: dopri5 at rtol 1e-12, atol 1e-13 (errors about 1e-13 of the energy,
/// docs/integrators.md), with a 0.1 ms output clock so that its sampled peaks are close to the
/// true ones.
SimulationResult reference(Scenario s, SampleSink* sink = nullptr) {
  s.simulation.method = IntegratorMethod::dopri5;
  s.simulation.rtol = 1e-12;
  s.simulation.atol = 1e-13;
  if (sink == nullptr) s.simulation.output_interval = 1e-4;
  return simulate(s, sink);
}

struct ExactCase {
  std::string name;
  Scenario scenario;
};

std::ostream& operator<<(std::ostream& os, const ExactCase& c) { return os << c.name; }

std::vector<ExactCase> exact_cases() {
  std::vector<ExactCase> out;
  auto add = [&out](std::string name, Scenario s) { out.push_back({std::move(name), std::move(s)}); };

  add("trapezoid_L0", make_scenario(paper_trapezoid(), paper_trapezoid()));
  {
    Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid());
    s.robot.motor.inductance = kPaperL;
    add("trapezoid_L066mH", s);
  }
  for (bool per_wheel : {false, true}) {
    for (double L : {0.0, kPaperL}) {
      Scenario s = make_scenario(ConstantSignal{12.0}, ConstantSignal{0.0});
      s.robot.motor.inductance = L;
      if (per_wheel) s.robot.dynamics = DynamicsModel::per_wheel;
      add(std::string("circle_") + (per_wheel ? "per_wheel" : "planar") + (L > 0 ? "_L066mH" : "_L0"),
          s);
    }
  }
  add("unequal_trapezoids_L0",
      make_scenario(trapezoid(12.0, 2.0, 3.0, 2.5), trapezoid(8.0, 1.0, 2.0, 4.0, -2.0, 0.5)));
  {
    Scenario s =
        make_scenario(trapezoid(12.0, 2.0, 3.0, 2.5), trapezoid(8.0, 1.0, 2.0, 4.0, -2.0, 0.5));
    s.robot.motor.inductance = kPaperL;
    s.supply.regen_efficiency = 0.3;
    add("unequal_trapezoids_L066mH_regen03", s);
  }
  {
    // a ramp from 1 s and a step down from 3 V to -6 V at 4 s: a current spike and reversal
    Scenario s = make_scenario(RampSignal{10.0, 2.0, 0.0, 1.0}, StepSignal{-9.0, 3.0, 4.0}, 8.0);
    add("ramp_step_L0", s);
    s.robot.motor.inductance = kPaperL;
    add("ramp_step_L066mH", s);
    s.robot.dynamics = DynamicsModel::per_wheel;
    add("ramp_step_per_wheel_L066mH", s);
  }
  {
    TableSignal tab;
    tab.points = {{0.0, 0.0}, {0.5, 9.0}, {2.0, 9.0}, {2.2, -4.0}, {3.0, 6.0}, {4.0, 0.0}};
    tab.start_time = 0.3;
    Scenario s = make_scenario(tab, ConstantSignal{5.0}, 6.0);
    s.supply.regen_efficiency = 0.3;
    add("table_regen03_L0", s);
    s.robot.motor.inductance = 2e-3;
    s.robot.motor.back_emf_constant = 0.8;  // K_e != K_t: the conversion mismatch is not 0
    add("table_Ke08_L2mH", s);
  }
  {
    // L = 0.1 H: L/R = 0.14 s is longer than the mechanical time constant, and the (w, i) system
    // of each mode is underdamped (complex eigenvalues, test below)
    Scenario s = make_scenario(trapezoid(12.0, 0.5, 2.0, 0.5), trapezoid(6.0, 1.0, 1.0, 1.0), 5.0);
    s.robot.motor.inductance = 0.1;
    add("underdamped_L01H", s);
    s.robot.dynamics = DynamicsModel::per_wheel;
    add("underdamped_per_wheel_L01H", s);
  }
  {
    // the chassis offset cancelled by a payload: m_c d + m_p d_p = 0 exactly, so k = 0
    Scenario s = make_scenario(trapezoid(12.0, 1.0, 2.0, 1.0), ConstantSignal{3.0}, 5.0);
    s.robot.chassis_com_offset = -0.1;
    s.robot.payload_mass = s.robot.chassis_mass;
    s.robot.payload_offset = 0.1;
    s.initial = {1.0, -2.0, 0.7};
    add("cancelled_offset_turning_L0", s);
  }
  return out;
}

class ExactVsOde : public ::testing::TestWithParam<ExactCase> {};

/// |a - b| <= tol * scale, with the values in the message.
#define EXPECT_CLOSE(field, tol, scale)                                                          \
  EXPECT_LE(std::abs(ex.field - ode.field), (tol) * (scale))                                      \
      << #field << ": exact " << ex.field << ", ode " << ode.field << ", diff "                   \
      << (ex.field - ode.field) << ", scale " << (scale)

TEST_P(ExactVsOde, EverySummaryFieldMatchesTheTightOdeRun) {
  const Scenario& s = GetParam().scenario;
  ASSERT_TRUE(exact_applicable(s)) << exact_not_applicable_reason(s);
  const std::optional<SimulationResult> exact = simulate_exact(s);
  ASSERT_TRUE(exact.has_value());
  const SimulationResult ode_r = reference(s);
  ASSERT_TRUE(ode_r.ok()) << ode_r.failure_cause;
  ASSERT_TRUE(exact->ok());

  // Energies: the reference's error is ~1e-13 of the energy drawn (docs/integrators.md, dopri5 at
  // rtol 1e-12 against rosenbrock4), and its max(P, 0) quadratures see a kink at each sign change
  // that the step control resolves to about rtol; 1e-9 of the drawn energy leaves room for that.
  {
    const EnergySummary& ex = exact->energy;
    const EnergySummary& ode = ode_r.energy;
    const double scale = ode.drawn_J;
    ASSERT_GT(scale, 1.0);
    EXPECT_CLOSE(net_J, 1e-9, scale);
    EXPECT_CLOSE(drawn_J, 1e-9, scale);
    EXPECT_CLOSE(returned_J, 1e-9, scale);
    EXPECT_CLOSE(right_J, 1e-9, scale);
    EXPECT_CLOSE(left_J, 1e-9, scale);
    EXPECT_CLOSE(drawn_right_J, 1e-9, scale);
    EXPECT_CLOSE(drawn_left_J, 1e-9, scale);
    EXPECT_CLOSE(returned_right_J, 1e-9, scale);
    EXPECT_CLOSE(returned_left_J, 1e-9, scale);
    EXPECT_CLOSE(copper_loss_J, 1e-9, scale);
    EXPECT_CLOSE(friction_loss_J, 1e-9, scale);
    EXPECT_CLOSE(kinetic_final_J, 1e-9, scale);
    EXPECT_CLOSE(magnetic_final_J, 1e-9, scale);
    EXPECT_CLOSE(conversion_mismatch_J, 1e-9, scale);
    EXPECT_CLOSE(source_J, 1e-9, scale);
    // The exact path's balance is closed by independent closed forms (each loss and the kinetic
    // and magnetic energies are computed separately), so only rounding remains: ~1e-15 of the
    // energy per interval, summed over at most a dozen intervals.
    EXPECT_LE(std::abs(ex.balance_residual_J), 1e-13 * scale) << ex.balance_residual_J;
    EXPECT_DOUBLE_EQ(ex.source_J, ex.drawn_J - s.supply.regen_efficiency * ex.returned_J);
  }
  // Final state: the reference's global error at rtol 1e-12 is ~1e-12 of each state's scale.
  {
    const FinalState& ex = exact->final;
    const FinalState& ode = ode_r.final;
    const double w_scale = std::max(1.0, std::abs(ode.wheel_speed_right_radps) +
                                             std::abs(ode.wheel_speed_left_radps));
    const double i_scale = std::max(1.0, ode_r.peak.current_A);
    const double path = std::max(1.0, ode_r.peak.speed_mps * s.simulation.duration);
    EXPECT_EQ(ex.time_s, ode.time_s);
    EXPECT_CLOSE(x_m, 1e-9, path);
    EXPECT_CLOSE(y_m, 1e-9, path);
    EXPECT_CLOSE(heading_rad, 1e-9, std::max(1.0, std::abs(ode.heading_rad)));
    EXPECT_CLOSE(speed_mps, 1e-9, w_scale * 0.1);
    EXPECT_CLOSE(yaw_rate_radps, 1e-9, w_scale);
    EXPECT_CLOSE(wheel_speed_right_radps, 1e-9, w_scale);
    EXPECT_CLOSE(wheel_speed_left_radps, 1e-9, w_scale);
    EXPECT_CLOSE(current_right_A, 1e-9, i_scale);
    EXPECT_CLOSE(current_left_A, 1e-9, i_scale);
  }
  // Peaks: the exact ones are the true maxima (interior extremes located), the reference's are
  // taken at its steps and 0.1 ms samples, so it can only be lower (above by rounding only), by
  // about |f''| dt^2 / 8 between two of its points. L = 0: |f''|/|f| ~ 1e2 1/s^2 (mechanical time
  // constant), dt <= 1e-4 s, so 1e-6 of the peak. L > 0: a peak inside the electrical transient
  // after a corner has |f''|/|f| ~ (R/L)^2 ~ 1e6 1/s^2, where the reference's steps are ~1e-5 s:
  // 2e-5 of the peak (ExactPeaks checks such a peak against a 0.1 us sampling).
  {
    const Peaks& ex = exact->peak;
    const Peaks& ode = ode_r.peak;
    const double above = s.robot.motor.inductance > 0.0 ? 2e-5 : 1e-6;
    auto check = [above](const char* name, double e, double o) {
      const double scale = std::max(1.0, std::abs(o));
      EXPECT_GE(e, o - 1e-11 * scale) << name << ": exact " << e << " below the sampled " << o;
      EXPECT_LE(e, o + above * scale) << name << ": exact " << e << ", sampled " << o;
    };
    check("current_A", ex.current_A, ode.current_A);
    check("current_right_A", ex.current_right_A, ode.current_right_A);
    check("current_left_A", ex.current_left_A, ode.current_left_A);
    check("power_W", ex.power_W, ode.power_W);
    check("regen_power_W", ex.regen_power_W, ode.regen_power_W);
    check("speed_mps", ex.speed_mps, ode.speed_mps);
  }
  // The solver report marks the closed form: one "step" per input interval, no evaluations of f.
  EXPECT_EQ(exact->solver.stats.steps, segment_bounds(s).size() - 1);
  EXPECT_EQ(exact->solver.stats.segments, segment_bounds(s).size() - 1);
  EXPECT_EQ(exact->solver.stats.rhs_evaluations, 0u);
  EXPECT_EQ(exact->solver.stats.jacobian_evaluations, 0u);
  EXPECT_EQ(exact->solver.samples,
            SampleClock(s.simulation.duration, s.simulation.output_interval).count());
}

INSTANTIATE_TEST_SUITE_P(Cases, ExactVsOde, ::testing::ValuesIn(exact_cases()),
                         [](const ::testing::TestParamInfo<ExactCase>& i) { return i.param.name; });

// Seeded random tables on both motors (4 to 9 points, +-12 V, so P, P_R and P_L change sign many
// times), planar and per wheel, L from 0 to 0.1 H: the sign changes and extremes the scan finds must
// be all there are. The reference runs at rtol 1e-14 here: its max(P, 0) quadratures converge on
// the exact values only slowly (1e-7 of the energy at rtol 1e-13 in one of these cases, 1e-11 at
// 1e-14), and 1e-9 of the energy drawn is then far above what remains of its error.
TEST(ExactVsOdeSeeded, RandomTablesWithManySignChanges) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double inductances[] = {0.0, kPaperL, 5e-3, 0.1};
  for (int k = 0; k < 16; ++k) {
    TableSignal a, b;
    double t = 0.0;
    for (int i = 0; i < 4 + k % 6; ++i) {
      a.points.push_back({t, 12.0 * unit(rng)});
      b.points.push_back({0.9 * t, 12.0 * unit(rng)});
      t += 0.05 + (unit(rng) + 1.0);
    }
    Scenario s = make_scenario(a, b, t);
    s.robot.motor.inductance = inductances[k % 4];
    if (k % 3 == 0) s.robot.dynamics = DynamicsModel::per_wheel;
    const auto ex = simulate_exact(s);
    ASSERT_TRUE(ex.has_value());
    s.simulation.method = IntegratorMethod::dopri5;
    s.simulation.rtol = 1e-14;
    s.simulation.atol = 1e-15;
    s.simulation.output_interval = 1e-4;
    const SimulationResult ode = simulate(s);
    ASSERT_TRUE(ode.ok());
    const double scale = ode.energy.drawn_J;
    SCOPED_TRACE("case " + std::to_string(k));
    EXPECT_NEAR(ex->energy.drawn_J, ode.energy.drawn_J, 1e-9 * scale);
    EXPECT_NEAR(ex->energy.returned_J, ode.energy.returned_J, 1e-9 * scale);
    EXPECT_NEAR(ex->energy.drawn_right_J, ode.energy.drawn_right_J, 1e-9 * scale);
    EXPECT_NEAR(ex->energy.drawn_left_J, ode.energy.drawn_left_J, 1e-9 * scale);
    EXPECT_NEAR(ex->energy.returned_right_J, ode.energy.returned_right_J, 1e-9 * scale);
    EXPECT_NEAR(ex->energy.returned_left_J, ode.energy.returned_left_J, 1e-9 * scale);
    EXPECT_NEAR(ex->energy.copper_loss_J, ode.energy.copper_loss_J, 1e-9 * scale);
    EXPECT_LE(std::abs(ex->energy.balance_residual_J), 1e-13 * scale);
    const double path = std::max(1.0, ode.peak.speed_mps * t);
    EXPECT_NEAR(ex->final.x_m, ode.final.x_m, 1e-9 * path);
    EXPECT_NEAR(ex->final.y_m, ode.final.y_m, 1e-9 * path);
    // true maxima: never below the sampled ones (same bound as ExactVsOde)
    EXPECT_GE(ex->peak.current_A, ode.peak.current_A * (1.0 - 1e-11));
    EXPECT_GE(ex->peak.power_W, ode.peak.power_W - 1e-11 * std::max(1.0, ode.peak.power_W));
    EXPECT_GE(ex->peak.regen_power_W,
              ode.peak.regen_power_W - 1e-11 * std::max(1.0, ode.peak.regen_power_W));
    EXPECT_LE(ex->peak.current_A, ode.peak.current_A * (1.0 + 2e-5));
  }
}

// The underdamped cases are underdamped: the (w, i) matrix of a mode, A = [[-B/J, K_t/J],
// [-K_e/L, -R/L]], has a negative discriminant ((a11 - a22)/2)^2 + a12 a21 for L = 0.1 H.
TEST(ExactModes, LargeInductanceGivesComplexEigenvalues) {
  const DriveModel c = make_drive_model(testing::p3dx());
  for (double J : {c.M11 + c.M12 + c.Jd, c.M11 - c.M12 + c.Jd}) {
    const double L = 0.1;
    const double a11 = -c.Bm / J, a12 = c.Kt / J, a21 = -c.Ke / L, a22 = -c.R / L;
    const double disc = 0.25 * (a11 - a22) * (a11 - a22) + a12 * a21;
    EXPECT_LT(disc, 0.0) << "J = " << J;
  }
}

// Near-repeated eigenvalues: at the critical inductance the two eigenvalues of the sum mode meet;
// just above and below it the closed form switches between its real and complex branches, and
// both must agree with the ODE (no cancellation in the divided difference).
TEST(ExactModes, CriticallyDampedInductanceOnBothSides) {
  const DriveModel c = make_drive_model(testing::p3dx());
  const double J = c.M11 + c.M12 + c.Jd;
  // disc(L) = (R/L - B/J)^2/4 - K_t K_e/(J L) = 0, a quadratic in u = 1/L:
  // R^2 u^2 - (2 R B/J + 4 K_t K_e/J) u + (B/J)^2 = 0; the larger root is the small inductance
  const double a = c.R * c.R, b = -(2.0 * c.R * c.Bm / J + 4.0 * c.Kt * c.Ke / J),
               cc = (c.Bm / J) * (c.Bm / J);
  const double u = (-b + std::sqrt(b * b - 4.0 * a * cc)) / (2.0 * a);
  const double L_crit = 1.0 / u;
  for (double rel : {-1e-9, 0.0, 1e-9, 1e-4}) {
    Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid());
    s.robot.motor.inductance = L_crit * (1.0 + rel);
    const auto ex = simulate_exact(s);
    ASSERT_TRUE(ex.has_value());
    const SimulationResult ode = reference(s);
    const double scale = ode.energy.drawn_J;
    EXPECT_NEAR(ex->energy.net_J, ode.energy.net_J, 1e-9 * scale) << "L = " << s.robot.motor.inductance;
    EXPECT_NEAR(ex->energy.copper_loss_J, ode.energy.copper_loss_J, 1e-9 * scale);
    EXPECT_NEAR(ex->final.current_right_A, ode.final.current_right_A, 1e-9 * ode.peak.current_A);
    EXPECT_NEAR(ex->final.x_m, ode.final.x_m, 1e-9 * std::max(1.0, ode.final.x_m));
  }
}

// Straight line, L = 0, V on both motors from rest: w(t) = w_ss (1 - e^{-t/tau}) with
// tau = J_eq R / (R B + K_t K_e), w_ss = K_t V / (R B + K_t K_e), J_eq = J_d + m r^2/2; then
// x(t) = r w_ss (t - tau (1 - e^{-t/tau})), E(t) = 2 (V/R) (V t - K_e x(t)/r).
TEST(ExactClosedForm, StraightLineFirstOrderSolution) {
  const double V = 12.0, T = 0.37;
  Scenario s = make_scenario(ConstantSignal{V}, ConstantSignal{V}, T);
  s.initial.heading = 0.4;
  const DriveModel c = make_drive_model(s.robot);
  const double D = c.R * c.Bm + c.Kt * c.Ke;
  const double tau = (c.Jd + 0.5 * c.m * c.r * c.r) * c.R / D, w_ss = c.Kt * V / D;
  const double w = w_ss * -std::expm1(-T / tau);
  const double dist = c.r * w_ss * (T + tau * std::expm1(-T / tau));
  const double E = 2.0 * (V / c.R) * (V * T - c.Ke * dist / c.r);
  const auto r = simulate_exact(s);
  ASSERT_TRUE(r.has_value());
  // only rounding separates the two: a few ulps of each value
  EXPECT_NEAR(r->final.wheel_speed_right_radps, w, 1e-14 * w_ss);
  EXPECT_NEAR(r->final.wheel_speed_left_radps, w, 1e-14 * w_ss);
  EXPECT_NEAR(r->final.x_m, std::cos(0.4) * dist, 1e-14);
  EXPECT_NEAR(r->final.y_m, std::sin(0.4) * dist, 1e-14);
  EXPECT_EQ(r->final.heading_rad, 0.4);
  EXPECT_NEAR(r->energy.net_J, E, 1e-13 * E);
  EXPECT_NEAR(r->energy.drawn_J, E, 1e-13 * E);
  EXPECT_EQ(r->energy.returned_J, 0.0);
  EXPECT_NEAR(r->peak.current_A, V / c.R, 1e-14 * V / c.R);  // at t = 0, before any back-EMF
}

// Per wheel, 12 V / 0 V: the left wheel never moves and the centre describes a circle of radius b
// about (x0, y0 + b): the distance from that centre stays b at the end, to rounding.
TEST(ExactClosedForm, PerWheelCircleHasRadiusB) {
  Scenario s = make_scenario(ConstantSignal{12.0}, ConstantSignal{0.0}, 10.0);
  s.robot.dynamics = DynamicsModel::per_wheel;
  const auto r = simulate_exact(s);
  ASSERT_TRUE(r.has_value());
  const double b = 0.5 * s.robot.wheel_separation;
  EXPECT_EQ(r->final.wheel_speed_left_radps, 0.0);
  EXPECT_EQ(r->energy.left_J, 0.0);
  EXPECT_NEAR(std::hypot(r->final.x_m, r->final.y_m - b), b, 1e-12);
}

// The current peak after a 12 V step with L > 0 lies inside the electrical transient (it rises
// over ~L/R, then falls with the back-EMF). Sampled every 0.1 us by the reference over the first
// 20 ms, the sampled maximum is within (R/L)^2 dt^2 / 8 ~ 1e-8 relative of the true one.
TEST(ExactPeaks, InteriorCurrentPeakAfterAStep) {
  Scenario s = make_scenario(ConstantSignal{12.0}, ConstantSignal{0.0}, 0.02);
  s.robot.motor.inductance = kPaperL;
  s.robot.dynamics = DynamicsModel::per_wheel;
  const auto ex = simulate_exact(s);
  ASSERT_TRUE(ex.has_value());
  s.simulation.method = IntegratorMethod::dopri5;
  s.simulation.rtol = 1e-12;
  s.simulation.atol = 1e-13;
  s.simulation.output_interval = 1e-7;
  const SimulationResult ode = simulate(s);
  EXPECT_GE(ex->peak.current_right_A, ode.peak.current_right_A * (1.0 - 1e-12));
  EXPECT_NEAR(ex->peak.current_right_A, ode.peak.current_right_A, 1e-8 * ode.peak.current_right_A);
  // the peak is interior: larger than at both ends of the run
  EXPECT_GT(ex->peak.current_right_A, ex->final.current_right_A * 1.01);
  EXPECT_NEAR(ex->peak.power_W, ode.peak.power_W, 1e-8 * ode.peak.power_W);
}

TEST(ExactApplicability, RefusesNonlinearAndSpeedControlledScenarios) {
  Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid());
  EXPECT_TRUE(exact_applicable(s));
  EXPECT_TRUE(exact_not_applicable_reason(s).empty());

  Scenario offset = s;
  offset.robot.chassis_com_offset = 0.05;
  EXPECT_FALSE(exact_applicable(offset));
  EXPECT_FALSE(simulate_exact(offset).has_value());
  EXPECT_NE(exact_not_applicable_reason(offset).find("Coriolis"), std::string_view::npos);

  // the same offset is linear per wheel (no Coriolis term there)
  offset.robot.dynamics = DynamicsModel::per_wheel;
  EXPECT_TRUE(exact_applicable(offset));

  Scenario motion = s;
  TrapezoidRequest q;
  q.target = 2.0;
  q.duration = 4.0;
  q.accel_fraction = 0.25;
  q.max_speed = std::numeric_limits<double>::quiet_NaN();
  q.max_accel = std::numeric_limits<double>::quiet_NaN();
  motion.motion = MotionSpec{make_trapezoid_motion(q), std::nullopt, {}};
  // a trapezoid under speed control has its own closed form (test_exact_control.cpp); a velocity
  // table (a cubic reference) does not
  EXPECT_TRUE(exact_applicable(motion));
  motion.motion->profile = TableMotion{TableColumns::speed_yaw_rate,
                                       make_cubic_spline({0.0, 1.0, 2.0}, {0.0, 0.3, 0.0}),
                                       make_cubic_spline({0.0, 2.0}, {0.0, 0.0})};
  EXPECT_FALSE(exact_applicable(motion));
  EXPECT_FALSE(simulate_exact(motion).has_value());
  EXPECT_NE(exact_not_applicable_reason(motion).find("velocity table"), std::string_view::npos);
}

// Out of floating-point range: time constants that overflow are refused (the integrator path then
// reports them); an input that overflows the state is a reported failure, with no row written.
TEST(ExactFailure, OutOfRangeIsRefusedOrReportedNeverWritten) {
  Scenario tiny_l = make_scenario(paper_trapezoid(), paper_trapezoid());
  tiny_l.robot.motor.inductance = 1e-310;  // R / L overflows
  EXPECT_FALSE(exact_applicable(tiny_l));
  EXPECT_NE(exact_not_applicable_reason(tiny_l).find("range"), std::string_view::npos);

  Scenario huge_v = make_scenario(ConstantSignal{1e308}, ConstantSignal{-1e308}, 1.0);
  huge_v.simulation.output_interval = 0.1;
  CollectSink sink;
  const auto r = simulate_exact(huge_v, &sink);
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->ok());
  EXPECT_EQ(r->status, IntegrationStatus::non_finite_output);
  EXPECT_NE(r->failure_cause.find("non-finite"), std::string::npos) << r->failure_cause;
  EXPECT_FALSE(r->failure_hint.empty());
  for (const Sample& row : sink.rows) {
    EXPECT_TRUE(std::isfinite(row.power_W));
    EXPECT_TRUE(std::isfinite(row.energy_J));
  }
}

/// Rows of both paths on a 10 ms clock, compared column by column.
void compare_rows(const Scenario& base) {
  Scenario s = base;
  s.simulation.output_interval = 0.01;
  CollectSink ex_rows, ode_rows;
  const auto ex = simulate_exact(s, &ex_rows);
  ASSERT_TRUE(ex.has_value());
  const SimulationResult ode = reference(s, &ode_rows);
  ASSERT_EQ(ex_rows.rows.size(), ode_rows.rows.size());
  ASSERT_EQ(ex_rows.rows.size(), ex->solver.samples);
  const double e_scale = ode.energy.drawn_J, p_scale = ode.peak.power_W,
               i_scale = ode.peak.current_A, w_scale = ode.peak.speed_mps / s.robot.wheel_radius,
               path = std::max(1.0, ode.peak.speed_mps * s.simulation.duration);
  // 1e-9 of each column's scale: the reference's dense output (4th order) at rtol 1e-12
  for (std::size_t k = 0; k < ex_rows.rows.size(); ++k) {
    const Sample& a = ex_rows.rows[k];
    const Sample& b = ode_rows.rows[k];
    ASSERT_EQ(a.time_s, b.time_s) << k;
    EXPECT_NEAR(a.x_m, b.x_m, 1e-9 * path) << "t = " << a.time_s;
    EXPECT_NEAR(a.y_m, b.y_m, 1e-9 * path) << "t = " << a.time_s;
    EXPECT_NEAR(a.heading_rad, b.heading_rad, 1e-9) << "t = " << a.time_s;
    EXPECT_NEAR(a.speed_mps, b.speed_mps, 1e-9 * w_scale * s.robot.wheel_radius);
    EXPECT_NEAR(a.yaw_rate_radps, b.yaw_rate_radps, 1e-9 * w_scale);
    EXPECT_NEAR(a.wheel_speed_right_radps, b.wheel_speed_right_radps, 1e-9 * w_scale);
    EXPECT_NEAR(a.wheel_speed_left_radps, b.wheel_speed_left_radps, 1e-9 * w_scale);
    EXPECT_EQ(a.voltage_right_V, b.voltage_right_V) << "t = " << a.time_s;
    EXPECT_EQ(a.voltage_left_V, b.voltage_left_V) << "t = " << a.time_s;
    EXPECT_NEAR(a.current_right_A, b.current_right_A, 1e-9 * i_scale) << "t = " << a.time_s;
    EXPECT_NEAR(a.current_left_A, b.current_left_A, 1e-9 * i_scale) << "t = " << a.time_s;
    EXPECT_NEAR(a.power_right_W, b.power_right_W, 1e-9 * p_scale);
    EXPECT_NEAR(a.power_left_W, b.power_left_W, 1e-9 * p_scale);
    EXPECT_NEAR(a.power_W, b.power_W, 1e-9 * p_scale);
    EXPECT_NEAR(a.energy_J, b.energy_J, 1e-9 * e_scale) << "t = " << a.time_s;
  }
  // the last row is the end of the run and carries the summary's values
  EXPECT_EQ(ex_rows.rows.back().x_m, ex->final.x_m);
  EXPECT_NEAR(ex_rows.rows.back().energy_J, ex->energy.net_J, 1e-14 * e_scale);
}

TEST(ExactRows, MatchTheOdeRowsOnTheTrapezoid) {
  Scenario s = make_scenario(paper_trapezoid(), paper_trapezoid());
  s.robot.motor.inductance = kPaperL;
  compare_rows(s);
}

TEST(ExactRows, MatchTheOdeRowsWhileTurning) {
  // rows on corners (every 0.5 s corner is on the 10 ms clock) take the value after the corner
  compare_rows(make_scenario(RampSignal{10.0, 2.0, 0.0, 1.0}, StepSignal{-9.0, 3.0, 4.0}, 8.0));
  Scenario s = make_scenario(trapezoid(12.0, 0.5, 2.0, 0.5), trapezoid(6.0, 1.0, 1.0, 1.0), 5.0);
  s.robot.motor.inductance = 0.1;
  s.robot.dynamics = DynamicsModel::per_wheel;
  compare_rows(s);
}

// Summary-only runs reuse their buffers: after a first (warming) run, repeated runs allocate
// nothing, on a straight run and on a turning one (Gauss-Kronrod for the position).
TEST(ExactHotPath, SummaryOnlyRunsDoNotAllocate) {
  const Scenario cases[] = {
      make_scenario(paper_trapezoid(), paper_trapezoid()),
      make_scenario(trapezoid(12.0, 2.0, 3.0, 2.5), trapezoid(8.0, 1.0, 2.0, 4.0, -2.0, 0.5))};
  for (Scenario s : cases) {
    for (const bool power_train : {false, true}) {
      s.robot.motor.inductance = kPaperL;
      if (power_train) {
        // the power train's modes and events (docs/exact.md, "The power train") too
        s.robot.motor.coulomb_friction = 0.01;
        s.robot.motor.static_friction = 0.02;
        s.robot.gear_efficiency = 0.8;
        s.robot.gear_backdrive_efficiency = 0.6;
        s.robot.rolling_resistance = 0.02;
        s.robot.dynamics = DynamicsModel::per_wheel;
      }
      ASSERT_TRUE(simulate_exact(s).has_value());
      const long before = g_allocations.load();
      double sum = 0.0;
      for (int k = 0; k < 10; ++k) sum += simulate_exact(s)->energy.net_J;
      EXPECT_EQ(g_allocations.load() - before, 0);
      EXPECT_GT(sum, 0.0);
    }
  }
}

/// Keeps every row and its wheel motion (speeds, accelerations, jerks).
class MotionSink : public SampleSink {
 public:
  void on_sample(const Sample&) override { ADD_FAILURE() << "on_sample instead of with_motion"; }
  bool wants_motion() const override { return true; }
  void on_sample_with_motion(const Sample&, const WheelMotion& m) override { motion.push_back(m); }
  std::vector<WheelMotion> motion;
};

// A sink that wants the wheel motion gets it from the closed form (w, w' and w'' of the modes);
// the ODE path derives it from its state (f and J f + df/dt). They agree to 1e-9 of each scale.
TEST(ExactRows, WheelMotionMatchesTheOdePath) {
  Scenario s = make_scenario(RampSignal{10.0, 2.0, 0.0, 1.0}, StepSignal{-9.0, 3.0, 4.0}, 8.0);
  s.robot.motor.inductance = kPaperL;
  s.simulation.output_interval = 0.05;
  MotionSink ex_rows, ode_rows;
  ASSERT_TRUE(simulate_exact(s, &ex_rows).has_value());
  reference(s, &ode_rows);
  ASSERT_EQ(ex_rows.motion.size(), ode_rows.motion.size());
  double w = 0.0, a = 0.0, j = 0.0;
  for (const WheelMotion& m : ode_rows.motion) {
    w = std::max({w, std::abs(m.w_right), std::abs(m.w_left)});
    a = std::max({a, std::abs(m.a_right), std::abs(m.a_left)});
    j = std::max({j, std::abs(m.j_right), std::abs(m.j_left)});
  }
  for (std::size_t k = 0; k < ex_rows.motion.size(); ++k) {
    const WheelMotion& e = ex_rows.motion[k];
    const WheelMotion& o = ode_rows.motion[k];
    EXPECT_NEAR(e.w_right, o.w_right, 1e-9 * w) << k;
    EXPECT_NEAR(e.w_left, o.w_left, 1e-9 * w) << k;
    EXPECT_NEAR(e.a_right, o.a_right, 1e-9 * a) << k;
    EXPECT_NEAR(e.a_left, o.a_left, 1e-9 * a) << k;
    EXPECT_NEAR(e.j_right, o.j_right, 1e-9 * j) << k;
    EXPECT_NEAR(e.j_left, o.j_left, 1e-9 * j) << k;
  }
}

// With a sink or without, the summary is the same (the rows only add evaluations).
TEST(ExactRows, SinkDoesNotChangeTheSummary) {
  Scenario s = make_scenario(trapezoid(12.0, 2.0, 3.0, 2.5), trapezoid(8.0, 1.0, 2.0, 4.0, -2.0, 0.5));
  CollectSink rows;
  const auto a = simulate_exact(s, &rows);
  const auto b = simulate_exact(s);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->energy.net_J, b->energy.net_J);
  EXPECT_EQ(a->energy.drawn_J, b->energy.drawn_J);
  EXPECT_EQ(a->peak.power_W, b->peak.power_W);
  // the position is integrated sample to sample with a sink, in one piece per interval without
  EXPECT_NEAR(a->final.x_m, b->final.x_m, 1e-12);
  EXPECT_NEAR(a->final.y_m, b->final.y_m, 1e-12);
  EXPECT_EQ(rows.rows.size(), a->solver.samples);
}

}  // namespace
}  // namespace ddmr
