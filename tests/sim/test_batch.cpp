// The batch API: the same summaries as single runs, for any thread count, and no memory allocated
// per run once the workers are warm.
#include "ddmr/sim/batch.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "test_support.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// Counts every allocation of this test program.
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }  // NOLINT: pairs with the malloc above
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace ddmr {
namespace {

using testing::make_scenario;
using testing::paper_trapezoid;

/// Variants of the paper trapezoid: payload, amplitude, dynamics and inductance differ.
std::vector<Scenario> variants(std::size_t n) {
  std::vector<Scenario> out;
  for (std::size_t i = 0; i < n; ++i) {
    TrapezoidSignal left = std::get<TrapezoidSignal>(paper_trapezoid());
    left.amplitude = 6.0 + static_cast<double>(i % 7);
    Scenario s = make_scenario(paper_trapezoid(), left, 2.0 + static_cast<double>(i % 3));
    s.robot.payload_mass = static_cast<double>(i % 5);
    s.robot.dynamics = i % 4 == 3 ? DynamicsModel::per_wheel : DynamicsModel::planar;
    s.robot.chassis_com_offset = i % 2 == 0 ? 0.0 : 0.03;
    out.push_back(s);
  }
  return out;
}

void expect_same(const SimulationResult& a, const SimulationResult& b, std::size_t i) {
  // bit-identical: the same code on the same inputs (the issue asks 1e-12 relative)
  EXPECT_EQ(a.status, b.status) << i;
  EXPECT_EQ(a.energy.net_J, b.energy.net_J) << i;
  EXPECT_EQ(a.energy.drawn_J, b.energy.drawn_J) << i;
  EXPECT_EQ(a.energy.returned_J, b.energy.returned_J) << i;
  EXPECT_EQ(a.energy.copper_loss_J, b.energy.copper_loss_J) << i;
  EXPECT_EQ(a.peak.current_A, b.peak.current_A) << i;
  EXPECT_EQ(a.final.x_m, b.final.x_m) << i;
  EXPECT_EQ(a.final.y_m, b.final.y_m) << i;
  EXPECT_EQ(a.final.heading_rad, b.final.heading_rad) << i;
  EXPECT_EQ(a.solver.stats.steps, b.solver.stats.steps) << i;
}

TEST(Batch, SameSummariesAsSingleRunsOnAnyThreadCount) {
  const std::vector<Scenario> s = variants(40);
  std::vector<SimulationResult> one(s.size()), two(s.size());
  simulate_batch(s, one, 1);
  simulate_batch(s, two, 2);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const SimulationResult single = simulate(s[i], nullptr, RunOptions{.output_clock = false});
    ASSERT_TRUE(single.ok()) << i;
    expect_same(one[i], single, i);
    expect_same(two[i], single, i);
  }
}

TEST(Batch, SummaryOnlyKeepsTheEnergiesOfAClockedRun) {
  // the output clock only adds interpolated samples: the steps, energies and final state agree
  const std::vector<Scenario> s = variants(4);
  std::vector<SimulationResult> r(s.size());
  simulate_batch(s, r, 1);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const SimulationResult clocked = simulate(s[i]);
    EXPECT_EQ(r[i].energy.net_J, clocked.energy.net_J) << i;
    EXPECT_EQ(r[i].final.x_m, clocked.final.x_m) << i;
    EXPECT_EQ(r[i].solver.stats.steps, clocked.solver.stats.steps) << i;
    EXPECT_EQ(r[i].solver.samples, 2u);
    EXPECT_GT(clocked.solver.samples, 2000u);
    // peaks: at the steps and corners only, so never above the clocked run's
    EXPECT_LE(r[i].peak.current_A, clocked.peak.current_A) << i;
  }
}

TEST(Batch, NoAllocationPerRunOnceWarm) {
  const std::vector<Scenario> s = variants(200);
  std::vector<SimulationResult> r(s.size());
  simulate_batch(std::span(s).first(20), std::span(r).first(20), 1);  // warm the thread's buffers
  const long before = g_allocations.load();
  simulate_batch(s, r, 1);
  const long during = g_allocations.load() - before;
  EXPECT_EQ(during, 0) << during << " allocations for " << s.size() << " runs";
  for (const auto& x : r) EXPECT_TRUE(x.ok());
}

TEST(Batch, GivenOptionsAreEachRunsOptions) {
  // with the output clock on, each result is the clocked single run's (samples included); a stop
  // predicate that is always true stops every run as interrupted
  const std::vector<Scenario> s = variants(6);
  std::vector<SimulationResult> r(s.size());
  simulate_batch(s, r, 2, RunOptions{.output_clock = true, .stop = nullptr});
  for (std::size_t i = 0; i < s.size(); ++i) {
    const SimulationResult clocked = simulate(s[i], nullptr, RunOptions{.stop = nullptr});
    expect_same(r[i], clocked, i);
    EXPECT_EQ(r[i].solver.samples, clocked.solver.samples) << i;
  }
  simulate_batch(s, r, 2, RunOptions{.output_clock = false, .stop = [] { return true; }});
  for (const auto& x : r) EXPECT_EQ(x.status, IntegrationStatus::interrupted);
}

TEST(Batch, MismatchedSpansAreRefused) {
  const std::vector<Scenario> s = variants(2);
  std::vector<SimulationResult> r(1);
  EXPECT_THROW(simulate_batch(s, r, 1), std::invalid_argument);
}

}  // namespace
}  // namespace ddmr
