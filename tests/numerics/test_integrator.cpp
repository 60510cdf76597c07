// The generic integrators on systems with known solutions: order, dense output, breakpoints.
#include "ddmr/numerics/integrator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace ddmr {
namespace {

/// y' = cos(w t) - y with a corner-free input; exact y = (cos wt + w sin wt)/(1+w^2) - e^{-t}/(1+w^2).
struct ForcedDecay {
  double w = 3.0;
  int segments_seen = 0;
  void set_segment(double, double) { ++segments_seen; }
  template <class S, class D>
  void operator()(const S& x, D& dx, double t) const {
    dx[0] = std::cos(w * t) - x[0];
  }
  template <class S, class M, class D>
  void jacobian(const S&, M& J, double t, D& dfdt) const {
    J(0, 0) = -1.0;
    dfdt[0] = -w * std::sin(w * t);
  }
  double exact(double t) const {
    return (std::cos(w * t) + w * std::sin(w * t)) / (1 + w * w) - std::exp(-t) / (1 + w * w);
  }
};

/// y' = u(t) with u = 1 before t = 1 and -2 after: stepping across the corner would smear it.
struct Kinked {
  double slope = 1.0;
  std::vector<double> step_ends;
  void set_segment(double a, double b) { slope = 0.5 * (a + b) < 1.0 ? 1.0 : -2.0; }
  template <class S, class D>
  void operator()(const S&, D& dx, double) const {
    dx[0] = slope;
  }
  template <class S, class M, class D>
  void jacobian(const S&, M& J, double, D& dfdt) const {
    J(0, 0) = 0.0;
    dfdt[0] = 0.0;
  }
};

struct Recorder {
  std::vector<double> t, y, step_t;
  void sample(double ts, const std::array<double, 1>& x) {
    t.push_back(ts);
    y.push_back(x[0]);
  }
  void step(double ts, const std::array<double, 1>&) { step_t.push_back(ts); }
};

template <class Integrate>
void expect_dense_output_accurate(Integrate integrate, double rtol, double bound) {
  ForcedDecay sys;
  std::array<double, 1> x{0.0};
  Recorder rec;
  IntegratorSettings set;
  set.rtol = rtol;
  set.atol = rtol * 1e-2;
  const IntegrationOutcome out = integrate(sys, x, std::vector<double>{0.0, 10.0}, 0.01, set, rec);
  ASSERT_EQ(out.status, IntegrationStatus::ok);
  ASSERT_EQ(rec.t.size(), 1001u);
  double err = 0.0;
  for (std::size_t i = 0; i < rec.t.size(); ++i) {
    EXPECT_NEAR(rec.t[i], 0.01 * static_cast<double>(i), 1e-12);
    err = std::max(err, std::abs(rec.y[i] - sys.exact(rec.t[i])));
  }
  // dense output between steps is one order below the step: still within bound
  EXPECT_LT(err, bound);
  EXPECT_GT(out.stats.steps, 0u);
  EXPECT_GE(out.stats.rhs_evaluations, 6 * out.stats.steps);
}

TEST(Integrator, Dopri5DenseOutputMatchesExactSolution) {
  expect_dense_output_accurate(
      [](auto& s, auto& x, const auto& b, double dt, const auto& set, auto& o) {
        return integrate_dopri5(s, x, b, dt, set, o);
      },
      1e-10, 1e-8);
}

TEST(Integrator, Rosenbrock4DenseOutputMatchesExactSolution) {
  expect_dense_output_accurate(
      [](auto& s, auto& x, const auto& b, double dt, const auto& set, auto& o) {
        return integrate_rosenbrock4(s, x, b, dt, set, o);
      },
      1e-10, 1e-8);
}

// The d4 fix: on a non-autonomous problem the corrected Rosenbrock 4 converges at 4th order (error
// ratio ~16 per halving); Boost 1.74's coefficients give 1st order (ratio ~2).
template <class Coefficients>
double fixed_step_error(double h) {
  namespace odeint = boost::numeric::odeint;
  using Vec = boost::numeric::ublas::vector<double>;
  using Mat = boost::numeric::ublas::matrix<double>;
  ForcedDecay sys;
  odeint::rosenbrock4<double, Coefficients> stepper;
  Vec x(1);
  x[0] = 0.0;
  const int n = static_cast<int>(std::lround(1.0 / h));
  auto f = [&](const Vec& xs, Vec& dx, double t) { sys(xs, dx, t); };
  auto j = [&](const Vec& xs, Mat& J, double t, Vec& dfdt) { sys.jacobian(xs, J, t, dfdt); };
  for (int k = 0; k < n; ++k) stepper.do_step(std::make_pair(f, j), x, k * h, h);
  return std::abs(x[0] - sys.exact(1.0));
}

TEST(Integrator, CorrectedRosenbrockIsFourthOrderOnNonAutonomousSystems) {
  const double e1 = fixed_step_error<RosenbrockCoefficients>(0.05);
  const double e2 = fixed_step_error<RosenbrockCoefficients>(0.025);
  EXPECT_GT(e1 / e2, 12.0);  // 2^4 = 16 in the asymptotic range; 12 allows pre-asymptotic drift
  const double b1 = fixed_step_error<boost::numeric::odeint::default_rosenbrock_coefficients<double>>(0.05);
  const double b2 = fixed_step_error<boost::numeric::odeint::default_rosenbrock_coefficients<double>>(0.025);
  EXPECT_LT(b1 / b2, 3.0);  // first order: the defect this coefficient set corrects
  EXPECT_LT(e2, 1e-3 * b2);
}

template <class Integrate>
void expect_corner_stepped_onto(Integrate integrate) {
  Kinked sys;
  std::array<double, 1> x{0.0};
  Recorder rec;
  IntegratorSettings set;
  const IntegrationOutcome out =
      integrate(sys, x, std::vector<double>{0.0, 1.0, 2.5}, 0.1, set, rec);
  ASSERT_EQ(out.status, IntegrationStatus::ok);
  EXPECT_EQ(out.stats.segments, 2u);
  // a step ends exactly on the corner
  EXPECT_NE(std::find(rec.step_t.begin(), rec.step_t.end(), 1.0), rec.step_t.end());
  // y = t before 1, 1 - 2 (t - 1) after: exact for any step that does not straddle the corner
  for (std::size_t i = 0; i < rec.t.size(); ++i) {
    const double t = rec.t[i];
    EXPECT_NEAR(rec.y[i], t <= 1.0 ? t : 1.0 - 2.0 * (t - 1.0), 1e-12) << t;
  }
  EXPECT_NEAR(x[0], -2.0, 1e-12);
  EXPECT_DOUBLE_EQ(rec.t.back(), 2.5);
}

TEST(Integrator, Dopri5StepsOntoBreakpoints) {
  expect_corner_stepped_onto([](auto& s, auto& x, const auto& b, double dt, const auto& set,
                                auto& o) { return integrate_dopri5(s, x, b, dt, set, o); });
}

TEST(Integrator, Rosenbrock4StepsOntoBreakpoints) {
  expect_corner_stepped_onto([](auto& s, auto& x, const auto& b, double dt, const auto& set,
                                auto& o) { return integrate_rosenbrock4(s, x, b, dt, set, o); });
}

/// y' = y^2 from y(0) = 1 blows up at t = 1.
struct BlowUp {
  void set_segment(double, double) {}
  template <class S, class D>
  void operator()(const S& x, D& dx, double) const {
    dx[0] = x[0] * x[0];
  }
};

TEST(Integrator, BlowUpIsReportedAsFailureWithItsTime) {
  BlowUp sys;
  std::array<double, 1> x{1.0};
  Recorder rec;
  IntegratorSettings set;
  const IntegrationOutcome out = integrate_dopri5(sys, x, std::vector<double>{0.0, 2.0}, 0.1, set, rec);
  EXPECT_NE(out.status, IntegrationStatus::ok);
  EXPECT_NEAR(out.time, 1.0, 1e-3);
  for (double y : rec.y) EXPECT_TRUE(std::isfinite(y));
}

TEST(Integrator, StepBudgetIsEnforced) {
  ForcedDecay sys;
  std::array<double, 1> x{0.0};
  Recorder rec;
  IntegratorSettings set;
  set.max_steps = 10;
  const IntegrationOutcome out = integrate_dopri5(sys, x, std::vector<double>{0.0, 10.0}, 0.1, set, rec);
  EXPECT_EQ(out.status, IntegrationStatus::step_budget_exceeded);
  EXPECT_LE(out.stats.steps + out.stats.rejected_steps, 10u);
}

TEST(SampleClock, MultiplesOfTheIntervalThenTheEnd) {
  const SampleClock a(10.0, 1e-3);
  EXPECT_EQ(a.count(), 10001u);
  EXPECT_EQ(a.time(0), 0.0);
  EXPECT_EQ(a.time(10000), 10.0);
  const SampleClock b(1.05, 0.1);  // 0, 0.1, ..., 1.0, then 1.05
  EXPECT_EQ(b.count(), 12u);
  EXPECT_DOUBLE_EQ(b.time(10), 1.0);
  EXPECT_EQ(b.time(11), 1.05);
  const SampleClock c(0.5, 2.0);  // interval longer than the run: start and end
  EXPECT_EQ(c.count(), 2u);
  EXPECT_EQ(c.time(1), 0.5);
}

}  // namespace
}  // namespace ddmr
