// Running missions: the checks at the mission level. An ideal straight leg is the
// [motion] trapezoid; a mirrored mission is mirrored; the legs sum to the totals and the rows; a
// dwell costs the electronics' power times its time; a payload picked up changes the following
// legs as a scenario with that payload would.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "ddmr/mission/mission.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/simulate.hpp"

namespace {

using ddmr::load_mission_text;
using ddmr::MissionResult;
using ddmr::MissionRow;
using ddmr::MissionSpec;

class Rows final : public ddmr::MissionSink {
 public:
  void on_row(const MissionRow& r) override { rows.push_back(r); }
  std::vector<MissionRow> rows;
};

TEST(MissionRun, IdealStraightLegIsTheMotionTrapezoid) {
  // the plan of a line under max_speed, max_accel = max_decel is the trapezoid of [motion] with
  // the same limits; the ideal follower gives the controller the plan's wheel speeds, so both
  // runs integrate the same references
  const MissionSpec m = load_mission_text(
      "[limits]\nmax_speed = 0.5\nmax_accel = 0.4\nmax_decel = 0.4\n"
      "[follower]\ntype = \"ideal\"\n"
      "[[leg]]\nsegments = [{type = \"line\", length = 2.0}]\n",
      "m.toml");
  const MissionResult r = ddmr::run_mission(m);
  ASSERT_TRUE(r.ok()) << r.failure;
  const ddmr::Scenario s = ddmr::load_scenario_text(
      "[motion]\ntype = \"trapezoid\"\ndistance = 2.0\nmax_speed = 0.5\nmax_accel = 0.4\n",
      "s.toml", std::nullopt, {});
  const ddmr::SimulationResult t = ddmr::simulate(s);
  ASSERT_TRUE(t.ok()) << t.failure_cause;
  EXPECT_NEAR(r.duration_s(), s.simulation.duration, 1e-9);
  // the bound: 1e-6 of the energy
  EXPECT_NEAR(r.energy().net_J, t.energy.net_J, 1e-6 * std::abs(t.energy.net_J));
  EXPECT_NEAR(r.energy().drawn_J, t.energy.drawn_J, 1e-6 * t.energy.drawn_J);
  EXPECT_NEAR(r.legs[0].end_pose.x, t.final.x_m, 1e-6);
}

std::string mirrored_mission(double sign) {
  const auto y = [sign](double v) { return std::to_string(sign * v); };
  return "[limits]\nmax_speed = 0.5\n"
         "[[leg]]\nwaypoints = [[2.0, " + y(0.0) + "], [2.0, " + y(1.5) + "], [0.5, " + y(2.0) + "]]\n"
         "dwell = 1.0\n"
         "[[leg]]\nsegments = [{type = \"arc\", radius = 0.8, angle = " + y(1.2) +
         "}, {type = \"turn\", angle = " + y(-0.7) + "}, {type = \"line\", length = 1.0}]\n"
         "follower = { type = \"ramsete\" }\n";
}

TEST(MissionRun, MirroredMissionMirrorsTheTrajectoryAndKeepsTheEnergy) {
  const MissionSpec a = load_mission_text(mirrored_mission(1.0), "a.toml");
  const MissionSpec b = load_mission_text(mirrored_mission(-1.0), "b.toml");
  Rows ra, rb;
  const MissionResult A = ddmr::run_mission(a, &ra);
  const MissionResult B = ddmr::run_mission(b, &rb);
  ASSERT_TRUE(A.ok() && B.ok()) << A.failure << B.failure;
  ASSERT_EQ(ra.rows.size(), rb.rows.size());
  // the two runs are each other's mirror image, up to the integrator's error control on states
  // that differ in sign (rtol 1e-8 of the default settings)
  double worst = 0.0;
  for (std::size_t i = 0; i < ra.rows.size(); ++i) {
    const auto& p = ra.rows[i].sample;
    const auto& q = rb.rows[i].sample;
    ASSERT_EQ(p.time_s, q.time_s);
    worst = std::max({worst, std::abs(p.x_m - q.x_m), std::abs(p.y_m + q.y_m),
                      std::abs(p.heading_rad + q.heading_rad),
                      std::abs(ra.rows[i].cross_track_m + rb.rows[i].cross_track_m)});
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_NEAR(A.energy().net_J, B.energy().net_J, 1e-6 * std::abs(A.energy().net_J));
  EXPECT_NEAR(A.distance_m(), B.distance_m(), 1e-6);
}

TEST(MissionRun, PurePursuitThatCutsACornerStopsAtTheGoalNotPastIt) {
  // Two rounded corners cut by pure pursuit put the robot's projection ahead of the plan. With
  // the plan's speed alone it drove on along the end's tangent until the plan's speed reached 0
  // and stopped 0.184 m past the goal (p3dx_measured); the progress term holds it back to the
  // plan, so it ends within the follower's ordinary end error (a few mm of PI lag). 2 cm is a
  // tenth of the old overshoot.
  const MissionSpec m = load_mission_text(
      "preset = \"p3dx_measured\"\n[initial]\nx = 5.0\ny = 6.0\n"
      "[limits]\nmax_speed = 0.5\n[follower]\ntype = \"pure_pursuit\"\n"
      "[[leg]]\nwaypoints = [[5.5, 6.0], [5.5, 4.5], [0.5, 4.5]]\n",
      "m.toml");
  const MissionResult r = ddmr::run_mission(m);
  ASSERT_TRUE(r.ok()) << r.failure;
  const ddmr::Pose2 end = r.legs[0].end_pose;
  EXPECT_LT(std::hypot(end.x - 0.5, end.y - 4.5), 0.02) << end.x << ", " << end.y;
  EXPECT_LT(r.legs[0].end_position_error_m, 0.02);
  // the robot never went past the goal (x < 0.5 while heading -x)
  Rows rows;
  ASSERT_TRUE(ddmr::run_mission(m, &rows).ok());
  double min_x = 1e9;
  for (const MissionRow& q : rows.rows) min_x = std::min(min_x, q.sample.x_m);
  EXPECT_GT(min_x, 0.5 - 0.02);
}

TEST(MissionRun, SummaryOnlyCrossTrackStatisticsAreTheRowsOnTheSameClock) {
  // Summary only, a leg's cross-track statistics come from its run's own tracking report, on a
  // 50-ms clock (kSummaryRowInterval); with a sink and rows every 50 ms the mission measures them
  // itself at its rows: the same rows and the same projection, so the same numbers (to the
  // rounding of the two sums). The leg cuts two rounded corners, so the errors are not 0; both
  // the closed form (P3-DX) and the ODE (p3dx_measured: friction) are run.
  for (const char* preset : {"p3dx", "p3dx_measured"}) {
    const MissionSpec m = load_mission_text(
        std::string("preset = \"") + preset +
            "\"\n[simulation]\noutput_interval = 0.05\n[initial]\nx = 5.0\ny = 6.0\n"
            "[limits]\nmax_speed = 0.5\n[follower]\ntype = \"pure_pursuit\"\n"
            "[[leg]]\nwaypoints = [[5.5, 6.0], [5.5, 4.5], [0.5, 4.5]]\n",
        "m.toml");
    ASSERT_EQ(ddmr::kSummaryRowInterval, 0.05);
    const MissionResult a = ddmr::run_mission(m);
    Rows rows;
    const MissionResult b = ddmr::run_mission(m, &rows);
    ASSERT_TRUE(a.ok() && b.ok()) << a.failure << b.failure;
    const ddmr::LegResult &la = a.legs[0], &lb = b.legs[0];
    EXPECT_EQ(la.cross_track_rows, lb.cross_track_rows) << preset;
    EXPECT_GT(la.cross_track_rows, 100u) << preset;
    EXPECT_GT(la.cross_track_max_m, 0.01) << preset;
    EXPECT_NEAR(la.cross_track_rms_m, lb.cross_track_rms_m, 1e-12) << preset;
    EXPECT_NEAR(la.cross_track_max_m, lb.cross_track_max_m, 1e-12) << preset;
  }
}

TEST(MissionRun, AHeavyLegThatComesToRestAtItsPlansEndRuns) {
  // With 10 or 12 kg this leg failed with a step size underflow at the plan's end: the wheels
  // came to rest (Coulomb friction's stick events) at the plan's end, where the reference jumped
  // to rest inside the step landing on it. The segment's left limit and the progress term both
  // take part; the run must end, at the goal, with the energy balance closed.
  for (const char* kg : {"10.0", "12.0"}) {
    const MissionSpec m = load_mission_text(
        std::string("preset = \"p3dx_measured\"\n[initial]\nx = 5.0\ny = 6.0\n"
                    "[limits]\nmax_speed = 0.5\n[follower]\ntype = \"pure_pursuit\"\n"
                    "[[leg]]\npayload_mass = ") + kg +
            "\nwaypoints = [[5.5, 6.0], [5.5, 4.5], [0.5, 4.5]]\n",
        "m.toml");
    const MissionResult r = ddmr::run_mission(m);
    ASSERT_TRUE(r.ok()) << kg << " kg: " << r.failure;
    EXPECT_LT(r.legs[0].end_position_error_m, 0.02) << kg;
    // the run's own ledger bound (max(1e-6, rtol) of the energy drawn)
    EXPECT_LT(std::abs(r.energy().balance_residual_J), 1e-6 * r.energy().drawn_J) << kg;
  }
}

TEST(MissionRun, ARouteThatDoesNotCloseIsWarnedOnceWhenItRepeats) {
  // every round drives the first round's plans: a route ending 2 m from its start makes round 2
  // start 2 m off its plan, which one warning says (not once per round); a closed route says
  // nothing, and neither does a single round of the open one
  const std::string open = "[limits]\nmax_speed = 0.5\n[[leg]]\nwaypoints = [[2.0, 0.0]]\n";
  const auto closure_warnings = [](const MissionResult& r) {
    return std::count_if(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
      return w.find("do not come back to where they begin") != std::string::npos;
    });
  };
  const MissionResult a = ddmr::run_mission(load_mission_text("repeat = 3\n" + open, "a.toml"));
  ASSERT_TRUE(a.ok()) << a.failure;
  EXPECT_EQ(closure_warnings(a), 1);
  EXPECT_NE(a.warnings.front().find("ends 2 m from the first leg's start (0, 0)"), std::string::npos)
      << a.warnings.front();
  const MissionResult once = ddmr::run_mission(load_mission_text(open, "o.toml"));
  EXPECT_EQ(closure_warnings(once), 0);
  const MissionResult closed = ddmr::run_mission(load_mission_text(
      "repeat = 2\n" + open + "[[leg]]\nwaypoints = [[0.0, 0.0]]\n", "c.toml"));
  ASSERT_TRUE(closed.ok()) << closed.failure;
  EXPECT_EQ(closure_warnings(closed), 0);
}

TEST(MissionRun, LegsSumToTheTotalsAndTheRows) {
  const MissionSpec m = load_mission_text(
      "preset = \"p3dx_measured\"\nrepeat = 2\n"
      "[[leg]]\nwaypoints = [[2.0, 0.0], [2.0, 1.0]]\ndwell = 2.0\n"
      "[[leg]]\nwaypoints = [[0.0, 0.0]]\npayload_mass = 3.0\n",
      "m.toml");
  Rows rows;
  const MissionResult r = ddmr::run_mission(m, &rows);
  ASSERT_TRUE(r.ok()) << r.failure;
  ASSERT_EQ(r.legs.size(), 4u);
  EXPECT_EQ(r.rounds, 2);
  double dist = 0.0, dur = 0.0, net = 0.0, drawn = 0.0, returned = 0.0, elec = 0.0;
  for (const ddmr::LegResult& l : r.legs) {
    dist += l.distance_m;
    dur += l.duration_s;
    net += l.energy.net_J;
    drawn += l.energy.drawn_J;
    returned += l.energy.returned_J;
    elec += l.energy.electronics_J;
  }
  const ddmr::EnergySummary e = r.energy();
  EXPECT_DOUBLE_EQ(r.distance_m(), dist);
  EXPECT_DOUBLE_EQ(r.duration_s(), dur);
  EXPECT_DOUBLE_EQ(e.net_J, net);
  EXPECT_DOUBLE_EQ(e.drawn_J, drawn);
  EXPECT_DOUBLE_EQ(e.returned_J, returned);
  EXPECT_DOUBLE_EQ(e.electronics_J, elec);
  // the rows run on across the legs: the last row is at the total duration with the total energy
  ASSERT_FALSE(rows.rows.empty());
  EXPECT_NEAR(rows.rows.back().sample.time_s, dur, 1e-9);
  EXPECT_NEAR(rows.rows.back().sample.energy_J, net, 1e-9 * std::abs(net));
  for (std::size_t i = 1; i < rows.rows.size(); ++i)
    ASSERT_LT(rows.rows[i - 1].sample.time_s, rows.rows[i].sample.time_s) << i;
  // int |v| dt over the rows (trapezoid rule at 1 ms; the speed is smooth) is the distance
  double integral = 0.0;
  for (std::size_t i = 1; i < rows.rows.size(); ++i) {
    const auto& p = rows.rows[i - 1].sample;
    const auto& q = rows.rows[i].sample;
    integral += 0.5 * (std::abs(p.speed_mps) + std::abs(q.speed_mps)) * (q.time_s - p.time_s);
  }
  EXPECT_NEAR(integral, dist, 1e-5 * dist);
  // the second round starts where the first ended, and repeats its legs' geometry
  EXPECT_EQ(r.legs[2].leg, 0);
  EXPECT_EQ(r.legs[2].round, 2);
  // the payload of leg 1 is carried on into the second round's leg 0
  EXPECT_EQ(r.legs[2].payload_mass, 3.0);
  // summary only gives the same energies (the same steps; only the rows differ)
  const MissionResult s = ddmr::run_mission(m);
  EXPECT_NEAR(s.energy().net_J, net, 1e-9 * std::abs(net));
}

TEST(MissionRun, DwellCostsTheElectronicsPowerTimesItsTime) {
  // p3dx_measured: electronics.power P_e and Coulomb friction; standing still, the stuck wheels
  // draw no motor power once the controller has settled, so a longer dwell adds P_e x time
  const std::string base =
      "preset = \"p3dx_measured\"\n[electronics]\npower = 5.0\n"
      "[[leg]]\nwaypoints = [[1.5, 0.0]]\ndwell = ";
  const MissionSpec a = load_mission_text(base + "2.0\n", "a.toml");
  const MissionSpec b = load_mission_text(base + "32.0\n", "b.toml");
  const MissionResult A = ddmr::run_mission(a);
  const MissionResult B = ddmr::run_mission(b);
  ASSERT_TRUE(A.ok() && B.ok());
  const double dt = B.duration_s() - A.duration_s();
  EXPECT_NEAR(dt, 30.0, 1e-9);
  // the electronics integrate a constant: exact to rounding
  EXPECT_NEAR(B.energy().electronics_J - A.energy().electronics_J, 5.0 * 30.0, 1e-9);
  EXPECT_NEAR(A.legs[0].energy.electronics_J, 5.0 * A.duration_s(), 1e-9);
  // and the motors take nothing more while standing (to the solver's tolerances)
  EXPECT_NEAR(B.energy().net_J, A.energy().net_J, 1e-6 * A.energy().net_J);
  EXPECT_NEAR(B.energy().bus_J - A.energy().bus_J, 150.0, 1e-6 * A.energy().bus_J);
}

TEST(MissionRun, PayloadPickedUpIsAScenarioWithThatPayload) {
  const MissionSpec m = load_mission_text(
      "preset = \"p3dx_measured\"\n"
      "[[leg]]\nwaypoints = [[2.0, 0.0]]\n"
      "[[leg]]\nwaypoints = [[2.0, 2.0]]\npayload_mass = 8.0\n"
      "[[leg]]\nwaypoints = [[2.0, 4.0]]\n",
      "m.toml");
  const MissionResult r = ddmr::run_mission(m);
  ASSERT_TRUE(r.ok()) << r.failure;
  // legs 1 and 2 carry 8 kg: each is the scenario with payload.mass = 8, from the previous
  // leg's end pose, driven by its plan
  const ddmr::Scenario loaded =
      ddmr::load_scenario_text("preset = \"p3dx_measured\"\n[payload]\nmass = 8.0\n", "s.toml",
                               std::nullopt, {});
  for (std::size_t leg : {1u, 2u}) {
    ddmr::Scenario s = loaded;
    const ddmr::WheelGeometry w{s.robot.wheel_radius, 0.5 * s.robot.wheel_separation};
    ddmr::MotionSpec ms;
    ms.profile = ddmr::FollowerMotion{m.legs[leg].plan, m.legs[leg].follower, w};
    s.motion = ms;
    const ddmr::Pose2 p = r.legs[leg - 1].end_pose;
    s.initial = ddmr::InitialPose{p.x, p.y, p.heading};
    s.simulation.duration = m.legs[leg].plan->duration();
    s.simulation.duration_given = true;
    ddmr::RunOptions o;
    o.output_clock = true;
    s.simulation.output_interval = ddmr::kSummaryRowInterval;
    const ddmr::SimulationResult t = ddmr::simulate(s, nullptr, o);
    ASSERT_TRUE(t.ok());
    // the same run: the same steps, so to rounding
    EXPECT_NEAR(r.legs[leg].energy.net_J, t.energy.net_J, 1e-9 * std::abs(t.energy.net_J)) << leg;
  }
  // and the box costs energy: leg 1 without it takes less
  const MissionSpec light = load_mission_text(
      "preset = \"p3dx_measured\"\n"
      "[[leg]]\nwaypoints = [[2.0, 0.0]]\n"
      "[[leg]]\nwaypoints = [[2.0, 2.0]]\n",
      "m.toml");
  const MissionResult q = ddmr::run_mission(light);
  EXPECT_LT(q.legs[1].energy.net_J, r.legs[1].energy.net_J);
}

TEST(MissionRun, BatchGivesTheSameResultsForAnyThreadCount) {
  const ddmr::MissionTemplate t = [] {
    return ddmr::MissionTemplate(std::filesystem::path(DDMR_SOURCE_DIR) / "tests" / "fuzz" /
                                 "corpus" / "mission" / "segments.toml");
  }();
  std::vector<MissionSpec> ms;
  for (const char* v : {"0.2", "0.3", "0.4"}) ms.push_back(t.resolve({std::string("limits.max_speed=") + v}));
  std::vector<MissionResult> one(ms.size()), two(ms.size());
  ddmr::run_mission_batch(ms, one, 1);
  ddmr::run_mission_batch(ms, two, 2);
  for (std::size_t i = 0; i < ms.size(); ++i) {
    ASSERT_TRUE(one[i].ok()) << one[i].failure;
    EXPECT_EQ(one[i].energy().net_J, two[i].energy().net_J);  // the same arithmetic: bit for bit
    EXPECT_EQ(one[i].duration_s(), two[i].duration_s());
  }
  // a slower mission takes longer
  EXPECT_GT(one[0].duration_s(), one[2].duration_s());
}

}  // namespace

namespace {

// The geared warehouse robot of issue 24 (bench/bench_cases.hpp's values) on a two-leg
// pure-pursuit mission with dwells and a 20 kg pickup, turning at rounded corners: its legs run in
// closed form (speed control with the power train's modes; the two gears in different directions
// of power flow in the turns, the eigen frame; the pack beside it), and agree with the same
// mission on dopri5 at rtol 1e-11. The follower's commands feed the state back at 20 Hz, so the
// agreement is the ODE's own error carried through a stable loop: 1e-8 of the energy drawn
// (measured ~1e-10), the end pose to 1e-8 m.
std::string warehouse_mission(bool battery) {
  std::string t =
      "[motor]\nresistance = 0.6\ntorque_constant = 0.0302\nback_emf_constant = 0.0302\n"
      "rotor_inertia = 1.2e-5\nviscous_friction = 2e-6\ncoulomb_friction = 0.004\n"
      "static_friction = 0.005\n[gear]\nratio = 24.0\nefficiency = 0.82\n"
      "backdrive_efficiency = 0.7\n[wheel]\nradius = 0.075\nmass = 1.0\n"
      "rolling_resistance = 0.012\n[geometry]\nwheel_separation = 0.42\n[chassis]\nmass = 38.0\n"
      "[driver]\nresistance = 0.05\ncurrent_limit = 12.0\n[electronics]\npower = 5.0\n"
      "[supply]\nvoltage = 24.0\n"
      "[limits]\nmax_speed = 0.8\nmax_accel = 0.5\nmax_decel = 0.5\ncorner_radius = 0.5\n"
      "[follower]\ntype = \"pure_pursuit\"\n"
      "[[leg]]\nwaypoints = [[6.0, 0.0], [6.0, 3.0]]\ndwell = 10.0\n"
      "[[leg]]\npayload_mass = 20.0\nwaypoints = [[0.0, 3.0], [0.0, 0.0]]\ndwell = 5.0\n";
  if (battery) {
    t += "[battery]\ncapacity = 3.0\ninitial_soc = 0.9\nocv = [{ soc = 0.0, voltage = 3.0 }, "
         "{ soc = 1.0, voltage = 4.15 }]\nresistance = 0.03\n"
         "rc = [{ resistance = 0.015, capacitance = 2000.0 }]\ncutoff_voltage = 3.0\n"
         "cells_series = 7\ncells_parallel = 2\n";
  }
  return t;
}

TEST(MissionRun, TheGearedRobotsLegsRunInClosedFormAndAgreeWithTheOde) {
  for (bool battery : {false, true}) {
    SCOPED_TRACE(battery ? "on its pack" : "ideal supply");
    const MissionResult ex = ddmr::run_mission(load_mission_text(warehouse_mission(battery), "w.toml"));
    ASSERT_TRUE(ex.ok()) << ex.failure;
    const MissionResult od = ddmr::run_mission(load_mission_text(
        warehouse_mission(battery), "w.toml",
        {"simulation.method=dopri5", "simulation.rtol=1e-11", "simulation.atol=1e-13"}));
    ASSERT_TRUE(od.ok()) << od.failure;
    ASSERT_EQ(ex.legs.size(), 2u);
    ASSERT_EQ(od.legs.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      const ddmr::LegResult &a = ex.legs[i], &b = od.legs[i];
      EXPECT_TRUE(a.exact) << i << ": " << a.declined_reason;
      EXPECT_FALSE(b.exact);
      EXPECT_TRUE(b.declined_by.empty());  // an explicit method declines nothing
      const double d = b.energy.drawn_J;
      EXPECT_NEAR(a.energy.net_J, b.energy.net_J, 1e-8 * d) << i;
      EXPECT_NEAR(a.energy.drawn_J, b.energy.drawn_J, 1e-8 * d) << i;
      EXPECT_NEAR(a.energy.gear_loss_J, b.energy.gear_loss_J, 1e-8 * d) << i;
      EXPECT_NEAR(a.energy.coulomb_loss_J, b.energy.coulomb_loss_J, 1e-8 * d) << i;
      EXPECT_NEAR(a.energy.bus_J, b.energy.bus_J, 1e-8 * d) << i;
      EXPECT_NEAR(a.end_pose.x, b.end_pose.x, 1e-8) << i;
      EXPECT_NEAR(a.end_pose.y, b.end_pose.y, 1e-8) << i;
      EXPECT_NEAR(a.distance_m, b.distance_m, 1e-8) << i;
      if (battery) {
        ASSERT_TRUE(a.soc_end && b.soc_end);
        EXPECT_NEAR(*a.soc_end, *b.soc_end, 1e-11) << i;
        // the chemical energy includes the dwell, standing on its pack: the open loop's closed
        // form does not take the pack, so the dwell is the ODE's at the scenario's rtol 1e-8
        EXPECT_NEAR(a.chemical_J, b.chemical_J, 2e-8 * b.chemical_J) << i;
      }
    }
  }
}

}  // namespace

namespace {

TEST(MissionRun, AMissionUpASlopeGainsItsWholeLiftEvenEndingWithADwell) {
  // each run (leg, dwell) measures its potential energy from its own start: the mission's is the
  // sum of their gains, m g sin(theta) times the distance climbed (heading 0, ascent along x),
  // not the last run's. The frictionless P3-DX at 0 V rolls back a little in each dwell (the
  // motors brake it, they do not hold it): the next leg starts where the dwell left it, and the
  // climb is measured to the mission's last pose
  const MissionSpec m = load_mission_text(
      "preset = \"p3dx\"\n[terrain]\nslope = 0.05\n[limits]\nmax_speed = 0.5\n"
      "[follower]\ntype = \"ideal\"\n"
      "[[leg]]\nsegments = [{type = \"line\", length = 2.0}]\ndwell = 1.0\n"
      "[[leg]]\nsegments = [{type = \"line\", length = 1.5}]\ndwell = 2.0\n",
      "m.toml");
  const MissionResult r = ddmr::run_mission(m);
  ASSERT_TRUE(r.ok()) << r.failure;
  const ddmr::DriveModel c = ddmr::make_drive_model(m.robot.robot);
  const double climbed = r.legs.back().end_pose.x - m.robot.initial.x;
  EXPECT_NEAR(climbed, 3.5, 0.05);
  EXPECT_LT(climbed, 3.5);  // the roll-back in the dwells
  const double lift = c.m * c.g_sin * climbed;
  EXPECT_NEAR(r.energy().potential_final_J, lift, 1e-9 * lift);
  // and each leg's own gain: its distance (the dwell after it adds nothing)
  EXPECT_NEAR(r.legs[0].energy.potential_final_J,
              c.m * c.g_sin * (r.legs[0].end_pose.x - m.robot.initial.x), 1e-9 * lift);
}

}  // namespace
