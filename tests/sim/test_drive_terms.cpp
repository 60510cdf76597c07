// The drive's term declarations (include/ddmr/sim/drive_terms.hpp): every key of optional physics
// in the key registry belongs to a declared term, and each closed form either solves a run with
// that term active or declines it naming the term's keys (summary.json solver.declined_by). The
// cases are generated from the registry: a new key of optional physics without a term fails here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "ddmr/inputs/profile.hpp"
#include "ddmr/sim/drive_terms.hpp"
#include "ddmr/sim/exact.hpp"
#include "ddmr/sim/keys.hpp"
#include "ddmr/sim/simulate.hpp"
#include "test_support.hpp"

namespace ddmr {
namespace {

const DriveTerm* term_of_key(std::string_view key) {
  for (const DriveTerm& t : kDriveTerms) {
    if (std::find(t.keys.begin(), t.keys.end(), key) != t.keys.end()) return &t;
  }
  return nullptr;
}

/// A value that turns the key's physics on: 0.05 from a neutral 0 (every such key takes it: a
/// small friction, slope, inductance, resistance, load, offset or limit), 0.9 from a neutral 1
/// (an efficiency).
double active_value(const ScenarioKey& k) { return *k.neutral == 0.0 ? 0.05 : 0.9; }

/// The paper's voltage run (open loop) and a 3-s, 1-m speed-controlled trapezoid.
Scenario open_loop() {
  Scenario s = default_scenario(presets().front());
  s.simulation.duration = 4.0;
  return s;
}
Scenario speed_controlled() {
  Scenario s = open_loop();
  TrapezoidRequest q;
  q.path = PathKind::straight;
  q.target = 1.0;
  q.duration = 3.0;
  q.accel_fraction = 1.0 / 3.0;
  q.max_speed = q.max_accel = std::numeric_limits<double>::quiet_NaN();
  s.motion = MotionSpec{make_trapezoid_motion(q), std::nullopt, {}};
  s.simulation.duration = 3.0;
  return s;
}

std::vector<const ScenarioKey*> optional_physics_keys() {
  std::vector<const ScenarioKey*> out;
  for (const ScenarioKey& k : scenario_key_registry()) {
    if (k.neutral && k.set != nullptr && (*k.neutral == 0.0 || *k.neutral == 1.0))
      out.push_back(&k);
  }
  return out;
}

TEST(DriveTerms, EveryKeyOfOptionalPhysicsBelongsToADeclaredTerm) {
  const auto keys = optional_physics_keys();
  ASSERT_GE(keys.size(), 10u);  // the registry's optional physics: friction, gear, slope, ...
  for (const ScenarioKey* k : keys) {
    const DriveTerm* t = term_of_key(k->key);
    EXPECT_NE(t, nullptr) << k->key << " sets optional physics that no term of kDriveTerms declares";
    if (t == nullptr) continue;
    // the term is off at the neutral value and on at the active one (its `active` reads the key)
    Scenario s = open_loop();
    k->set(s, *k->neutral);
    const bool off = t->active(s, make_drive_model(s.robot));
    k->set(s, active_value(*k));
    const bool on = t->active(s, make_drive_model(s.robot));
    if (t->id != "viscous" && t->id != "motor") {
      EXPECT_FALSE(off) << k->key;
    }
    EXPECT_TRUE(on) << k->key;
  }
}

TEST(DriveTerms, EachClosedFormSolvesOrNamesTheTermThatDeclinedIt) {
  struct Path {
    const char* name;
    Scenario base;
    const ClosedFormScope* scope;
  };
  const Path paths[] = {{"open loop", open_loop(), &kOpenLoopScope},
                        {"speed control", speed_controlled(), &kSpeedControlScope}};
  std::size_t declined = 0, solved = 0;
  for (const Path& p : paths) {
    {
      const SimulationResult base = simulate(p.base, nullptr, RunOptions{.output_clock = false});
      ASSERT_TRUE(base.solver.exact) << p.name << ": the base run must take the closed form";
    }
    for (const ScenarioKey* k : optional_physics_keys()) {
      const DriveTerm* t = term_of_key(k->key);
      if (t == nullptr) continue;  // failed above
      SCOPED_TRACE(std::string(p.name) + ", " + std::string(k->key));
      Scenario s = p.base;
      k->set(s, active_value(*k));
      const SimulationResult r = simulate(s, nullptr, RunOptions{.output_clock = false});
      ASSERT_TRUE(r.ok()) << r.failure_cause;
      const std::vector<std::string_view> by = r.solver.declined.keys();
      if (!p.scope->takes(*t)) {
        // the scope does not take the term: a derived decline that names the key
        EXPECT_FALSE(r.solver.exact);
        EXPECT_NE(std::find(by.begin(), by.end(), k->key), by.end()) << r.solver.declined.reason();
        EXPECT_NE(r.solver.declined.reason().find(t->what), std::string::npos);
        ++declined;
      } else if (r.solver.exact) {
        EXPECT_TRUE(by.empty());
        ++solved;
      } else {
        // taken by the scope but declined on the way (saturation, a mode met during the run):
        // still named
        EXPECT_FALSE(by.empty()) << r.solver.declined.reason();
        ++declined;
      }
    }
  }
  EXPECT_GT(declined, 0u);
  EXPECT_GT(solved, 0u);
}

TEST(DriveTerms, AnExplicitMethodHasNoDecline) {
  Scenario s = speed_controlled();
  s.robot.motor.coulomb_friction = 0.01;
  s.robot.motor.stribeck_speed = 1.0;
  s.simulation.method = IntegratorMethod::dopri5;
  const SimulationResult r = simulate(s, nullptr, RunOptions{.output_clock = false});
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.solver.declined.declined());
  s.simulation.method = IntegratorMethod::automatic;
  const SimulationResult a = simulate(s, nullptr, RunOptions{.output_clock = false});
  EXPECT_EQ(a.solver.declined.reason(),
            "a Stribeck friction curve (motor.stribeck_speed): no affine form inside a mode");
}

TEST(DriveTerms, ADeclineGroupsItsTermsByTheirReason) {
  // the inductance (a state of its own) and a Stribeck curve (no affine form) decline speed
  // control for different reasons: each group says its own, with its own keys; Coulomb friction
  // (affine inside each mode) declines nothing
  Scenario s = speed_controlled();
  s.robot.motor.inductance = 1e-3;
  s.robot.motor.coulomb_friction = 0.01;
  s.robot.motor.stribeck_speed = 1.0;
  EXPECT_EQ(exact_decline(s, make_drive_model(s.robot)).reason(),
            "the armature inductance (motor.inductance): the closed form under speed control has "
            "no state of its own for it; a Stribeck friction curve (motor.stribeck_speed): no "
            "affine form inside a mode");
  // every term at once fits the decline (no term's words or keys are dropped)
  s.robot.payload_mass = 1.0;
  s.robot.chassis_com_offset = 0.02;
  s.robot.motor.stribeck_speed = 1.0;
  s.robot.gear_efficiency = 0.9;
  s.robot.rolling_resistance = 0.01;
  s.robot.terrain.slope = 0.02;
  s.robot.driver.current_limit = 10.0;
  BatteryParams b;
  b.capacity_Ah = 2.0;
  b.ocv_full = 12.6;
  b.ocv_empty = 11.0;
  s.battery = b;
  const SolverDecline d = exact_decline(s, make_drive_model(s.robot));
  for (std::string_view w : {"a centre of mass off the axle", "a Stribeck friction curve"})
    EXPECT_NE(d.reason().find(w), std::string::npos) << w << " in " << d.reason();
  EXPECT_EQ(d.keys().back(), "payload.offset");
  // the pack is integrated beside both closed forms: neither declines it
  EXPECT_EQ(d.reason().find("a battery"), std::string::npos) << d.reason();
  Scenario open = s;
  open.motion.reset();
  const SolverDecline o = exact_decline(open, make_drive_model(open.robot));
  EXPECT_EQ(o.reason().find("a battery"), std::string::npos) << o.reason();
  EXPECT_EQ(o.keys().back(), "payload.offset");
}

TEST(ClosedFormBalance, EachClosedFormChecksItsLedgerAtTheEnd) {
  // A bound below the rounding of the ledger's sums (1e-300 of the energy drawn, atol 1e-300):
  // the closed forms' residual (about 1e-14 J) is over it, and the run fails as the ODE path's
  // would, naming the ledger's largest term; with the default bound the same runs pass.
  for (Scenario s : {open_loop(), speed_controlled()}) {
    SCOPED_TRACE(s.motion ? "speed control" : "open loop");
    const SimulationResult ok = simulate(s, nullptr, RunOptions{.output_clock = false});
    ASSERT_TRUE(ok.ok());
    ASSERT_TRUE(ok.solver.exact);
    ASSERT_NE(ok.energy.balance_residual_J, 0.0) << "a residual of exactly 0 would not test this";
    s.simulation.balance_relative = 1e-300;
    s.simulation.atol = 1e-300;
    const SimulationResult r = simulate(s, nullptr, RunOptions{.output_clock = false});
    EXPECT_EQ(r.status, IntegrationStatus::energy_balance_violated);
    EXPECT_NE(r.failure_cause.find("at the end of the closed form's run (its largest ledger term: "),
              std::string::npos)
        << r.failure_cause;
  }
}

}  // namespace
}  // namespace ddmr
