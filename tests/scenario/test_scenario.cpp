// Tests of src/scenario.cpp: reading scenarios (files, --set, presets), the error messages and
// their positions, table CSVs, and the scenario_to_toml round trip.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/paper/reproduce.hpp"
#include "ddmr/scenario/load.hpp"

namespace fs = std::filesystem;
using namespace ddmr;

namespace {

const fs::path kSourceDir = DDMR_SOURCE_DIR;

/// A fresh folder under the system temp folder, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("ddmr_test_scenario_") + std::to_string(::getpid()) + "_" +
                       std::to_string(counter++) + "_" + (info ? info->name() : "x");
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = fs::temp_directory_path() / name;
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& p) const { return path_ / p; }

 private:
  fs::path path_;
};

/// Changes the working folder for the scope.
class CwdGuard {
 public:
  explicit CwdGuard(const fs::path& p) : old_(fs::current_path()) { fs::current_path(p); }
  ~CwdGuard() { fs::current_path(old_); }
  CwdGuard(const CwdGuard&) = delete;
  CwdGuard& operator=(const CwdGuard&) = delete;

 private:
  fs::path old_;
};

void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << p;
}

Scenario load_text(const TempDir& dir, const std::string& text,
                   const std::vector<std::string>& sets = {}) {
  const fs::path file = dir / "scenario.toml";
  write_file(file, text);
  return load_scenario(file, std::nullopt, sets);
}

Scenario load_sets(const std::vector<std::string>& sets) {
  return load_scenario(std::nullopt, std::nullopt, sets);
}

Scenario load_example(const std::string& name) {
  return load_scenario(kSourceDir / "examples" / name, std::nullopt, {});
}

// ---- exact comparisons -------------------------------------------------------------------------

void expect_same_signal(const Signal& a, const Signal& b) {
  ASSERT_EQ(a.index(), b.index()) << signal_type_name(a) << " vs " << signal_type_name(b);
  if (const auto* x = std::get_if<ConstantSignal>(&a)) {
    const auto& y = std::get<ConstantSignal>(b);
    EXPECT_EQ(x->value, y.value);
  } else if (const auto* x1 = std::get_if<StepSignal>(&a)) {
    const auto& y = std::get<StepSignal>(b);
    EXPECT_EQ(x1->height, y.height);
    EXPECT_EQ(x1->offset, y.offset);
    EXPECT_EQ(x1->start_time, y.start_time);
  } else if (const auto* x2 = std::get_if<RampSignal>(&a)) {
    const auto& y = std::get<RampSignal>(b);
    EXPECT_EQ(x2->height, y.height);
    EXPECT_EQ(x2->duration, y.duration);
    EXPECT_EQ(x2->offset, y.offset);
    EXPECT_EQ(x2->start_time, y.start_time);
  } else if (const auto* x3 = std::get_if<TrapezoidSignal>(&a)) {
    const auto& y = std::get<TrapezoidSignal>(b);
    EXPECT_EQ(x3->amplitude, y.amplitude);
    EXPECT_EQ(x3->rising, y.rising);
    EXPECT_EQ(x3->width, y.width);
    EXPECT_EQ(x3->falling, y.falling);
    EXPECT_EQ(x3->period, y.period);
    EXPECT_EQ(x3->nperiod, y.nperiod);
    EXPECT_EQ(x3->offset, y.offset);
    EXPECT_EQ(x3->start_time, y.start_time);
  } else {
    const auto& x4 = std::get<TableSignal>(a);
    const auto& y = std::get<TableSignal>(b);
    ASSERT_EQ(x4.points.size(), y.points.size());
    for (std::size_t i = 0; i < x4.points.size(); ++i) {
      EXPECT_EQ(x4.points[i].time, y.points[i].time) << i;
      EXPECT_EQ(x4.points[i].value, y.points[i].value) << i;
    }
    EXPECT_EQ(x4.offset, y.offset);
    EXPECT_EQ(x4.start_time, y.start_time);
  }
}

/// Same robot as the model sees it: every plain value and every derived value, exactly.
void expect_same_robot(const RobotParams& a, const RobotParams& b) {
  EXPECT_EQ(a.motor.resistance, b.motor.resistance);
  EXPECT_EQ(a.motor.inductance, b.motor.inductance);
  EXPECT_EQ(a.motor.torque_constant, b.motor.torque_constant);
  EXPECT_EQ(a.motor.back_emf_constant, b.motor.back_emf_constant);
  EXPECT_EQ(a.motor.rotor_inertia, b.motor.rotor_inertia);
  EXPECT_EQ(a.motor.viscous_friction, b.motor.viscous_friction);
  EXPECT_EQ(a.gear_ratio, b.gear_ratio);
  EXPECT_EQ(a.wheel_radius, b.wheel_radius);
  EXPECT_EQ(a.wheel_mass, b.wheel_mass);
  EXPECT_EQ(derived_wheel_inertia(a), derived_wheel_inertia(b));
  EXPECT_EQ(derived_wheel_inertia_diameter(a), derived_wheel_inertia_diameter(b));
  EXPECT_EQ(a.chassis_mass, b.chassis_mass);
  EXPECT_EQ(derived_chassis_inertia(a), derived_chassis_inertia(b));
  EXPECT_EQ(a.chassis_com_offset, b.chassis_com_offset);
  EXPECT_EQ(a.payload_mass, b.payload_mass);
  EXPECT_EQ(a.payload_offset, b.payload_offset);
  EXPECT_EQ(a.wheel_separation, b.wheel_separation);
  EXPECT_EQ(a.dynamics, b.dynamics);
  if (a.dynamics == DynamicsModel::per_wheel) {
    EXPECT_EQ(derived_side_mass(a), derived_side_mass(b));
  }
}

void expect_same_scenario(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.preset, b.preset);
  expect_same_robot(a.robot, b.robot);
  EXPECT_EQ(a.simulation.duration, b.simulation.duration);
  EXPECT_EQ(a.simulation.output_interval, b.simulation.output_interval);
  EXPECT_EQ(a.simulation.rtol, b.simulation.rtol);
  EXPECT_EQ(a.simulation.atol, b.simulation.atol);
  EXPECT_EQ(a.simulation.method, b.simulation.method);
  EXPECT_EQ(a.initial.x, b.initial.x);
  EXPECT_EQ(a.initial.y, b.initial.y);
  EXPECT_EQ(a.initial.heading, b.initial.heading);
  {
    SCOPED_TRACE("input_right");
    expect_same_signal(a.input_right, b.input_right);
  }
  {
    SCOPED_TRACE("input_left");
    expect_same_signal(a.input_left, b.input_left);
  }
}

const Preset& p3dx() {
  const Preset* p = find_preset("p3dx");
  EXPECT_NE(p, nullptr);
  return *p;
}

// ================================================================================================
// Examples and defaults

TEST(ScenarioExamples, PaperStraight) {
  const Scenario s = load_example("paper_straight.toml");
  EXPECT_EQ(s.preset, "p3dx");
  EXPECT_EQ(s.source, (kSourceDir / "examples" / "paper_straight.toml").string());
  expect_same_signal(s.input_right, ConstantSignal{12.0});
  expect_same_signal(s.input_left, ConstantSignal{12.0});
  EXPECT_EQ(s.robot.dynamics, DynamicsModel::planar);
  EXPECT_EQ(s.simulation.duration, 3.0);
  EXPECT_EQ(s.simulation.output_interval, 1e-3);
  expect_same_robot(s.robot, p3dx().robot);
}

TEST(ScenarioExamples, PaperCircle) {
  const Scenario s = load_example("paper_circle.toml");
  expect_same_signal(s.input_right, ConstantSignal{12.0});
  expect_same_signal(s.input_left, ConstantSignal{0.0});
  EXPECT_EQ(s.robot.dynamics, DynamicsModel::per_wheel);
  EXPECT_FALSE(s.robot.side_mass.has_value());
  EXPECT_EQ(s.simulation.duration, 10.0);
  EXPECT_EQ(s.robot.motor.resistance, 0.7);
}

TEST(ScenarioExamples, SameRunsAsReproduce) {
  // include/ddmr/reproduce.hpp: examples/paper_*.toml hold the same runs as paper_scenario.
  for (const char* name : {"straight", "circle", "trapezoid"}) {
    SCOPED_TRACE(name);
    expect_same_scenario(load_example(std::string("paper_") + name + ".toml"),
                         paper_scenario(name, p3dx()));
  }
}

TEST(ScenarioExamples, PaperTrapezoid) {
  const Scenario s = load_example("paper_trapezoid.toml");
  expect_same_signal(s.input_right, paper_trapezoid_signal());
  expect_same_signal(s.input_left, paper_trapezoid_signal());
  const auto& t = std::get<TrapezoidSignal>(s.input_right);
  EXPECT_EQ(t.period, 10.0);
  EXPECT_EQ(t.nperiod, 1);
  EXPECT_EQ(s.simulation.duration, 10.0);
  EXPECT_EQ(s.robot.dynamics, DynamicsModel::planar);
  // The paper's trapezoid file is the preset's default run.
  expect_same_scenario(s, default_scenario(p3dx()));
}

TEST(ScenarioExamples, TableFromCsv) {
  const Scenario s = load_example("table_from_csv.toml");
  const auto& r = std::get<TableSignal>(s.input_right);
  ASSERT_EQ(r.points.size(), 5u);
  EXPECT_EQ(r.points[1].time, 1.0);
  EXPECT_EQ(r.points[1].value, 6.0);
  EXPECT_EQ(r.points[4].time, 7.0);
  EXPECT_EQ(r.points[4].value, 0.0);
  const auto& l = std::get<TableSignal>(s.input_left);
  ASSERT_EQ(l.points.size(), 5u);
  EXPECT_EQ(l.points[2].value, 11.0);
  EXPECT_EQ(s.simulation.duration, 8.0);
}

TEST(ScenarioDefaults, PaperTrapezoidSignal) {
  const auto t = std::get<TrapezoidSignal>(paper_trapezoid_signal());
  EXPECT_EQ(t.amplitude, 12.0);
  EXPECT_EQ(t.rising, 3.0);
  EXPECT_EQ(t.width, 4.0);
  EXPECT_EQ(t.falling, 3.0);
  EXPECT_EQ(t.period, 10.0);
  EXPECT_EQ(t.nperiod, 1);
  EXPECT_EQ(t.offset, 0.0);
  EXPECT_EQ(t.start_time, 0.0);
}

TEST(ScenarioDefaults, DefaultScenarioIsThePreset) {
  const Scenario d = default_scenario(p3dx());
  EXPECT_EQ(d.preset, "p3dx");
  EXPECT_EQ(d.robot.motor.resistance, 0.7);
  EXPECT_EQ(d.robot.motor.inductance, 0.0);
  EXPECT_EQ(d.robot.motor.torque_constant, 0.88);
  EXPECT_EQ(d.robot.motor.back_emf_constant, 0.88);
  EXPECT_EQ(d.robot.motor.rotor_inertia, 0.0713);
  EXPECT_EQ(d.robot.motor.viscous_friction, 0.035);
  EXPECT_EQ(d.robot.gear_ratio, 1.0);
  EXPECT_EQ(d.robot.wheel_radius, 0.095);
  EXPECT_EQ(d.robot.wheel_mass, 1.48);
  EXPECT_EQ(d.robot.chassis_mass, 6.04);
  EXPECT_EQ(d.robot.wheel_separation, 0.33);
  EXPECT_EQ(d.robot.dynamics, DynamicsModel::planar);
  EXPECT_FALSE(d.robot.wheel_inertia.has_value());
  EXPECT_FALSE(d.robot.chassis_inertia.has_value());
  EXPECT_FALSE(d.robot.side_mass.has_value());
  EXPECT_EQ(d.simulation.duration, 10.0);
  EXPECT_EQ(d.simulation.output_interval, 1e-3);
  EXPECT_EQ(d.simulation.rtol, 1e-8);
  EXPECT_EQ(d.simulation.atol, 1e-9);
  EXPECT_EQ(d.simulation.method, IntegratorMethod::automatic);
  EXPECT_EQ(d.initial.x, 0.0);
  EXPECT_EQ(d.initial.y, 0.0);
  EXPECT_EQ(d.initial.heading, 0.0);
  expect_same_signal(d.input_right, paper_trapezoid_signal());
  expect_same_signal(d.input_left, paper_trapezoid_signal());
  EXPECT_TRUE(d.source.empty());
}

TEST(ScenarioDefaults, NoFileNoSetsGivesTheDefault) {
  const Scenario s = load_sets({});
  expect_same_scenario(s, default_scenario(p3dx()));
  EXPECT_TRUE(s.source.empty());
}

TEST(ScenarioDefaults, EmptyFileGivesTheDefault) {
  TempDir dir;
  const Scenario s = load_text(dir, "# nothing here\n");
  expect_same_scenario(s, default_scenario(p3dx()));
  EXPECT_EQ(s.source, (dir / "scenario.toml").string());
}

TEST(ScenarioDefaults, PresetKeyAndOverride) {
  TempDir dir;
  EXPECT_EQ(load_text(dir, "preset = \"p3dx\"\n").preset, "p3dx");
  // --preset wins over the file's preset key (even a bad one).
  write_file(dir / "p.toml", "preset = \"p4dx\"\n");
  const Scenario s = load_scenario(dir / "p.toml", std::string("p3dx"), {});
  EXPECT_EQ(s.preset, "p3dx");
  EXPECT_EQ(load_scenario(std::nullopt, std::string("p3dx"), {}).preset, "p3dx");
}

TEST(ScenarioDefaults, Names) {
  EXPECT_EQ(dynamics_model_name(DynamicsModel::planar), "planar");
  EXPECT_EQ(dynamics_model_name(DynamicsModel::per_wheel), "per_wheel");
  EXPECT_EQ(integrator_method_name(IntegratorMethod::automatic), "auto");
  EXPECT_EQ(integrator_method_name(IntegratorMethod::dopri5), "dopri5");
  EXPECT_EQ(integrator_method_name(IntegratorMethod::rosenbrock4), "rosenbrock4");
}

TEST(ScenarioDefaults, ScenarioKeys) {
  const auto& k = scenario_keys();
  const std::vector<std::string> expected = {
      "preset",
      "motor.resistance",
      "motor.inductance",
      "motor.torque_constant",
      "motor.back_emf_constant",
      "motor.rotor_inertia",
      "motor.viscous_friction",
      "gear.ratio",
      "wheel.radius",
      "wheel.mass",
      "wheel.inertia",
      "wheel.inertia_diameter",
      "chassis.mass",
      "chassis.inertia",
      "chassis.com_offset",
      "payload.mass",
      "payload.offset",
      "geometry.wheel_separation",
      "dynamics.model",
      "dynamics.side_mass",
      "motor.coulomb_friction",
      "motor.static_friction",
      "motor.stribeck_speed",
      "motor.datasheet",
      "gear.efficiency",
      "gear.backdrive_efficiency",
      "wheel.rolling_resistance",
      "wheel.load_share",
      "terrain.slope",
      "terrain.slope_heading",
      "driver.resistance",
      "driver.current_limit",
      "driver.regeneration",
      "electronics.power",
      "simulation.duration",
      "simulation.output_interval",
      "simulation.rtol",
      "simulation.atol",
      "simulation.method",
      "simulation.stop_at_cutoff",
      "initial.x",
      "initial.y",
      "initial.heading",
      "input.right",
      "input.left",
      "supply.voltage",
      "supply.regen_efficiency",
      "battery.capacity",
      "battery.initial_soc",
      "battery.ocv",
      "battery.ocv_full",
      "battery.ocv_empty",
      "battery.resistance",
      "battery.rc",
      "battery.cutoff_voltage",
      "battery.cells_series",
      "battery.cells_parallel",
      "battery.charge_efficiency",
      "battery.max_charge_current",
      "control.kp",
      "control.ki",
      "optimize.objective",
      "optimize.duration",
      "motion",
  };
  EXPECT_EQ(k, expected);
}

// ================================================================================================
// Values

TEST(ScenarioValues, EveryKeyIsRead) {
  TempDir dir;
  const Scenario s = load_text(dir, R"(
preset = "p3dx"
[motor]
resistance = 1.5
inductance = 0.00066
torque_constant = 0.05
back_emf_constant = 0.051
rotor_inertia = 1e-5
viscous_friction = 2e-6
[gear]
ratio = 19.7
[wheel]
radius = 0.1
mass = 2
inertia = 0.01
inertia_diameter = 0.005
[chassis]
mass = 9
inertia = 0.3
com_offset = -0.05
[payload]
mass = 3
offset = 0.1
[geometry]
wheel_separation = 0.4
[dynamics]
model = "per_wheel"
side_mass = 7
[simulation]
duration = 5
output_interval = 0.01
rtol = 1e-6
atol = 1e-7
method = "rosenbrock4"
[initial]
x = 1
y = -2
heading = 0.5
)");
  const RobotParams& r = s.robot;
  EXPECT_EQ(r.motor.resistance, 1.5);
  EXPECT_EQ(r.motor.inductance, 0.00066);
  EXPECT_EQ(r.motor.torque_constant, 0.05);
  EXPECT_EQ(r.motor.back_emf_constant, 0.051);
  EXPECT_EQ(r.motor.rotor_inertia, 1e-5);
  EXPECT_EQ(r.motor.viscous_friction, 2e-6);
  EXPECT_EQ(r.gear_ratio, 19.7);
  EXPECT_EQ(r.wheel_radius, 0.1);
  EXPECT_EQ(r.wheel_mass, 2.0);  // a TOML integer where a float is expected
  EXPECT_EQ(r.wheel_inertia, 0.01);
  EXPECT_EQ(r.wheel_inertia_diameter, 0.005);
  EXPECT_EQ(r.chassis_mass, 9.0);
  EXPECT_EQ(r.chassis_inertia, 0.3);
  EXPECT_EQ(r.chassis_com_offset, -0.05);
  EXPECT_EQ(r.payload_mass, 3.0);
  EXPECT_EQ(r.payload_offset, 0.1);
  EXPECT_EQ(r.wheel_separation, 0.4);
  EXPECT_EQ(r.dynamics, DynamicsModel::per_wheel);
  EXPECT_EQ(r.side_mass, 7.0);
  EXPECT_EQ(s.simulation.duration, 5.0);
  EXPECT_EQ(s.simulation.output_interval, 0.01);
  EXPECT_EQ(s.simulation.rtol, 1e-6);
  EXPECT_EQ(s.simulation.atol, 1e-7);
  EXPECT_EQ(s.simulation.method, IntegratorMethod::rosenbrock4);
  EXPECT_EQ(s.initial.x, 1.0);
  EXPECT_EQ(s.initial.y, -2.0);
  EXPECT_EQ(s.initial.heading, 0.5);
  // Not given: the preset's signals.
  expect_same_signal(s.input_right, paper_trapezoid_signal());
}

TEST(ScenarioValues, BoundaryValuesAreAccepted) {
  TempDir dir;
  const Scenario s = load_text(dir, R"(
motor.inductance = 0
motor.rotor_inertia = 0.0
motor.viscous_friction = 0
wheel.mass = 0
wheel.inertia = 0.001
chassis.mass = 0
payload.mass = 0
chassis.com_offset = -1e3
simulation.method = "dopri5"
simulation.duration = 100
simulation.output_interval = 1e-6
)");
  EXPECT_EQ(s.robot.motor.inductance, 0.0);
  EXPECT_EQ(s.robot.wheel_mass, 0.0);
  EXPECT_EQ(s.simulation.method, IntegratorMethod::dopri5);
  EXPECT_EQ(s.simulation.output_interval, 1e-6);  // exactly 1e8 rows is allowed
}

TEST(ScenarioSignals, EveryType) {
  TempDir dir;
  const Scenario s = load_text(dir, R"(
[input]
right = { type = "step", height = 12, offset = -1, start_time = 0.5 }
left = { type = "ramp", height = 6, duration = 2, start_time = 1 }
)");
  const auto& st = std::get<StepSignal>(s.input_right);
  EXPECT_EQ(st.height, 12.0);
  EXPECT_EQ(st.offset, -1.0);
  EXPECT_EQ(st.start_time, 0.5);
  const auto& ra = std::get<RampSignal>(s.input_left);
  EXPECT_EQ(ra.height, 6.0);
  EXPECT_EQ(ra.duration, 2.0);
  EXPECT_EQ(ra.offset, 0.0);
  EXPECT_EQ(ra.start_time, 1.0);

  const Scenario d = load_text(dir, "[input]\nright = { type = \"step\", height = 3 }\n");
  const auto& st2 = std::get<StepSignal>(d.input_right);
  EXPECT_EQ(st2.offset, 0.0);
  EXPECT_EQ(st2.start_time, 0.0);
}

TEST(ScenarioSignals, TrapezoidPeriodAndNperiod) {
  TempDir dir;
  const std::string base =
      "[input.right]\ntype = \"trapezoid\"\namplitude = 12\nrising = 1\nwidth = 2\nfalling = 1\n";
  {  // no period: one pulse
    const auto t = std::get<TrapezoidSignal>(load_text(dir, base).input_right);
    EXPECT_EQ(t.period, 4.0);
    EXPECT_EQ(t.nperiod, 1);
  }
  {  // a period: forever
    const auto t = std::get<TrapezoidSignal>(load_text(dir, base + "period = 5\n").input_right);
    EXPECT_EQ(t.period, 5.0);
    EXPECT_EQ(t.nperiod, -1);
  }
  {  // a period and a count; period = pulse exactly is allowed
    const auto t = std::get<TrapezoidSignal>(
        load_text(dir, base + "period = 4\nnperiod = 3\noffset = 1\nstart_time = 2\n").input_right);
    EXPECT_EQ(t.period, 4.0);
    EXPECT_EQ(t.nperiod, 3);
    EXPECT_EQ(t.offset, 1.0);
    EXPECT_EQ(t.start_time, 2.0);
  }
  {  // no period but a count: back-to-back pulses
    const auto t = std::get<TrapezoidSignal>(load_text(dir, base + "nperiod = 2\n").input_right);
    EXPECT_EQ(t.period, 4.0);
    EXPECT_EQ(t.nperiod, 2);
  }
  {  // zero-length pulse is fine with a period
    const auto t = std::get<TrapezoidSignal>(
        load_text(dir,
                  "[input.right]\ntype = \"trapezoid\"\namplitude = 1\nrising = 0\nwidth = 0\n"
                  "falling = 0\nperiod = 1\nnperiod = -1\n")
            .input_right);
    EXPECT_EQ(t.period, 1.0);
    EXPECT_EQ(t.nperiod, -1);
  }
}

TEST(ScenarioSignals, InlinePointsTable) {
  TempDir dir;
  const Scenario s = load_text(dir, R"(
[input.right]
type = "table"
points = [[0, 0], [0.5, 6], [1, 12.5]]
offset = 0.25
start_time = 1
)");
  const auto& t = std::get<TableSignal>(s.input_right);
  ASSERT_EQ(t.points.size(), 3u);
  EXPECT_EQ(t.points[0].time, 0.0);
  EXPECT_EQ(t.points[1].time, 0.5);
  EXPECT_EQ(t.points[1].value, 6.0);
  EXPECT_EQ(t.points[2].value, 12.5);
  EXPECT_EQ(t.offset, 0.25);
  EXPECT_EQ(t.start_time, 1.0);
  // One point is enough; negative times are allowed.
  const auto one = std::get<TableSignal>(
      load_text(dir, "input.left = { type = \"table\", points = [[-1, 3]] }\n").input_left);
  ASSERT_EQ(one.points.size(), 1u);
  EXPECT_EQ(one.points[0].time, -1.0);
}

TEST(ScenarioSignals, CsvTableRelativeToTheScenarioFolder) {
  TempDir dir;
  write_file(dir / "case" / "data" / "v.csv", "time,value\n0,0\n1,12\n");
  write_file(dir / "case" / "s.toml", "[input.right]\ntype = \"table\"\nfile = \"data/v.csv\"\n");
  // A data/v.csv in the working folder would be the wrong one.
  write_file(dir / "data" / "v.csv", "0,99\n");
  CwdGuard cwd(dir.path());
  for (const fs::path& scenario : {fs::path("case/s.toml"), dir / "case" / "s.toml"}) {
    const Scenario s = load_scenario(scenario, std::nullopt, {});
    const auto& t = std::get<TableSignal>(s.input_right);
    ASSERT_EQ(t.points.size(), 2u) << scenario;
    EXPECT_EQ(t.points[1].time, 1.0);
    EXPECT_EQ(t.points[1].value, 12.0);
  }
  // With no file, a --set table file is relative to the working folder.
  const Scenario s = load_sets({"input.right.type=table", "input.right.file=data/v.csv"});
  const auto& t = std::get<TableSignal>(s.input_right);
  ASSERT_EQ(t.points.size(), 1u);
  EXPECT_EQ(t.points[0].value, 99.0);
}

TEST(ScenarioSignals, CsvAbsolutePath) {
  TempDir dir;
  write_file(dir / "abs.csv", "0,1\n2,3\n");
  write_file(dir / "sub" / "s.toml", "input.left = { type = \"table\", file = \"" +
                                         (dir / "abs.csv").generic_string() + "\" }\n");
  const auto t =
      std::get<TableSignal>(load_scenario(dir / "sub" / "s.toml", std::nullopt, {}).input_left);
  ASSERT_EQ(t.points.size(), 2u);
  EXPECT_EQ(t.points[1].value, 3.0);
}

TEST(ReadTableCsv, FormatDetails) {
  TempDir dir;
  write_file(dir / "t.csv",
             "# a comment\n"
             "\n"
             "time_s , voltage_V\n"
             "  0 , 0   \r\n"
             "# another comment\n"
             "1.5,6   # trailing comment\n"
             "\t\n"
             "2e0, -12.25\n"
             "+3,1e1");  // no final newline
  const auto pts = read_table_csv(dir / "t.csv", "t.csv");
  ASSERT_EQ(pts.size(), 4u);
  EXPECT_EQ(pts[0].time, 0.0);
  EXPECT_EQ(pts[0].value, 0.0);
  EXPECT_EQ(pts[1].time, 1.5);
  EXPECT_EQ(pts[1].value, 6.0);
  EXPECT_EQ(pts[2].time, 2.0);
  EXPECT_EQ(pts[2].value, -12.25);
  EXPECT_EQ(pts[3].time, 3.0);
  EXPECT_EQ(pts[3].value, 10.0);
  // Without a header.
  write_file(dir / "u.csv", "0,1\n");
  EXPECT_EQ(read_table_csv(dir / "u.csv", "u.csv").size(), 1u);
}

std::string csv_error(const TempDir& dir, const std::string& text) {
  write_file(dir / "e.csv", text);
  try {
    read_table_csv(dir / "e.csv", "e.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ReadTableCsv, Errors) {
  TempDir dir;
  EXPECT_EQ(csv_error(dir, "time,value\n0,0\n1,abc\n"),
            "e.csv:3:3: value: must be a number; expected a number, got \"abc\"");
  EXPECT_EQ(csv_error(dir, "0,0\n  x1,2\n"),
            "e.csv:2:3: time: must be a number; expected a number, got \"x1\"");
  EXPECT_EQ(csv_error(dir, "time,value\n"),
            "e.csv: needs at least one point; expected at least one [time, value] pair, got none");
  EXPECT_EQ(csv_error(dir, ""),
            "e.csv: needs at least one point; expected at least one [time, value] pair, got none");
  EXPECT_EQ(csv_error(dir, "0,0\n1,1\n1,2\n"),
            "e.csv:3:1: time not increasing; expected a time > 1 (times strictly increasing), "
            "got 1");
  EXPECT_EQ(csv_error(dir, "0\n"),
            "e.csv:1:1: must have 2 columns; expected time,value, got 1 columns");
  EXPECT_EQ(csv_error(dir, "0,1,2\n"),
            "e.csv:1:1: must have 2 columns; expected time,value, got 3 columns");
  EXPECT_EQ(csv_error(dir, "0,inf\n"),
            "e.csv:1:3: value: must be finite; expected a finite number, got inf");
  EXPECT_EQ(csv_error(dir, "a,b\nc,d\n"),  // only one header line
            "e.csv:2:1: time: must be a number; expected a number, got \"c\"");
  try {
    read_table_csv(dir / "nope.csv", "nope.csv");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("nope.csv: cannot open table file (no such file)", 0), 0u)
        << e.what();
  }
}

// ================================================================================================
// --set

TEST(ScenarioSet, WinsOverTheFile) {
  TempDir dir;
  const Scenario s = load_text(dir, "[motor]\nresistance = 1.0\ninductance = 0.001\n",
                               {"motor.resistance=2.5", "motor.resistance=3"});
  EXPECT_EQ(s.robot.motor.resistance, 3.0);  // the last --set wins
  EXPECT_EQ(s.robot.motor.inductance, 0.001);
}

TEST(ScenarioSet, ValueForms) {
  const Scenario s =
      load_sets({"motor.inductance=0.00066", "dynamics.model=per_wheel",
                 "simulation.method=\"dopri5\"", "dynamics.side_mass = 4", "input.right.type=table",
                 "input.right.points=[[0,0],[1,12]]", "initial.heading=-1.5e-1", "preset=p3dx"});
  EXPECT_EQ(s.robot.motor.inductance, 0.00066);
  EXPECT_EQ(s.robot.dynamics, DynamicsModel::per_wheel);
  EXPECT_EQ(s.simulation.method, IntegratorMethod::dopri5);
  EXPECT_EQ(s.robot.side_mass, 4.0);
  EXPECT_EQ(s.initial.heading, -0.15);
  const auto& t = std::get<TableSignal>(s.input_right);
  ASSERT_EQ(t.points.size(), 2u);
  EXPECT_EQ(t.points[1].value, 12.0);
  // quoted TOML string and bare string are the same
  EXPECT_EQ(load_sets({"dynamics.model=\"per_wheel\""}).robot.dynamics, DynamicsModel::per_wheel);
}

TEST(ScenarioSet, TypeStartsANewSignal) {
  TempDir dir;
  const Scenario s = load_text(dir, R"(
[input.left]
type = "trapezoid"
amplitude = 12
rising = 3
width = 4
falling = 3
)",
                               {"input.left.type=constant", "input.left.value=0"});
  expect_same_signal(s.input_left, ConstantSignal{0.0});
  expect_same_signal(s.input_right, paper_trapezoid_signal());
}

TEST(ScenarioSet, WholeSignalTable) {
  TempDir dir;
  const Scenario s = load_text(dir, "[input]\nright = { type = \"constant\", value = 12 }\n",
                               {"input.right = { type = \"step\", height = 6, start_time = 1 }"});
  const auto& st = std::get<StepSignal>(s.input_right);
  EXPECT_EQ(st.height, 6.0);
  EXPECT_EQ(st.start_time, 1.0);
}

TEST(ScenarioSet, ParamChangesTheCurrentSignal) {
  TempDir dir;
  // ... of the file
  const Scenario s = load_text(dir, "[input]\nright = { type = \"constant\", value = 12 }\n",
                               {"input.right.value=5"});
  expect_same_signal(s.input_right, ConstantSignal{5.0});
  // ... or of the preset (one trapezoid pulse; its period follows the new times)
  const Scenario d = load_sets({"input.right.amplitude=6", "input.right.rising=1"});
  const auto& t = std::get<TrapezoidSignal>(d.input_right);
  EXPECT_EQ(t.amplitude, 6.0);
  EXPECT_EQ(t.rising, 1.0);
  EXPECT_EQ(t.width, 4.0);
  EXPECT_EQ(t.period, 8.0);
  EXPECT_EQ(t.nperiod, 1);
  expect_same_signal(d.input_left, paper_trapezoid_signal());
}

// ================================================================================================
// Errors

enum class FileMode { write, none, missing };

struct BadCase {
  std::string name;
  std::string toml;               // written to bad.toml (FileMode::write)
  std::vector<std::string> sets;  // --set arguments
  std::string fragment;           // must appear in what(), position included
  std::string csv = {};           // written to bad.csv next to bad.toml when not empty
  FileMode mode = FileMode::write;
};

std::vector<BadCase> bad_cases() {
  const std::string trap =
      "[input.right]\ntype = \"trapezoid\"\namplitude = 12\nrising = 3\n"
      "width = 4\nfalling = 3\n";                                 // lines 1-6
  const std::string table = "[input.right]\ntype = \"table\"\n";  // lines 1-2
  return {
      // ---- syntax and structure
      {"syntax error", "[motor]\nresistance = = 1\n", {}, "bad.toml:2:14: invalid TOML: "},
      {"syntax error unterminated string",
       "[dynamics]\nmodel = \"planar\n",
       {},
       "bad.toml:2:16: invalid TOML: "},
      {"unknown top-level table",
       "[motr]\nresistance = 1\n",
       {},
       "bad.toml:1:2: motr: unknown key [hint: did you mean motor?]"},
      {"unknown top-level key",
       "colour = 1\n",
       {},
       "bad.toml:1:1: colour: unknown key; expected one of preset, motor, gear, wheel"},
      {"unknown key did-you-mean",
       "[motor]\nresistence = 1\n",
       {},
       "bad.toml:2:1: motor.resistence: unknown key [hint: did you mean motor.resistance?]"},
      {"unknown key in dotted form",
       "wheel.raduis = 0.1\n",
       {},
       "bad.toml:1:7: wheel.raduis: unknown key [hint: did you mean wheel.radius?]"},
      {"unknown quoted key with a newline",
       "[motor]\n\"a\\nb\" = 1\n",
       {},
       "bad.toml:2:1: motor.a\\nb: unknown key"},
      {"unknown input side",
       "[input]\nmiddle = { type = \"constant\", value = 1 }\n",
       {},
       "bad.toml:2:1: input.middle: unknown key; expected one of right, left"},
      {"section not a table",
       "motor = 3\n",
       {},
       "bad.toml:1:9: motor: must be a table; expected a table, got 3"},
      {"signal not a table",
       "[input]\nright = 3\n",
       {},
       "bad.toml:2:9: input.right: must be a table; expected a signal table"},
      // ---- domains of the robot keys
      {"resistance negative",
       "[motor]\nresistance = -0.7\n",
       {},
       "bad.toml:2:14: motor.resistance: must be > 0; expected > 0, got -0.7"},
      {"resistance zero",
       "[motor]\nresistance = 0\n",
       {},
       "bad.toml:2:14: motor.resistance: must be > 0; expected > 0, got 0"},
      {"inductance negative",
       "[motor]\ninductance = -1e-3\n",
       {},
       "bad.toml:2:14: motor.inductance: must be >= 0; expected >= 0, got -0.001"},
      {"torque constant zero",
       "[motor]\ntorque_constant = 0.0\n",
       {},
       "bad.toml:2:19: motor.torque_constant: must be > 0; expected > 0, got 0"},
      {"back-emf negative",
       "[motor]\nback_emf_constant = -0.88\n",
       {},
       "bad.toml:2:21: motor.back_emf_constant: must be > 0; expected > 0, got -0.88"},
      {"rotor inertia negative",
       "[motor]\nrotor_inertia = -1\n",
       {},
       "bad.toml:2:17: motor.rotor_inertia: must be >= 0; expected >= 0, got -1"},
      {"viscous friction negative",
       "[motor]\nviscous_friction = -0.035\n",
       {},
       "bad.toml:2:20: motor.viscous_friction: must be >= 0; expected >= 0, got -0.035"},
      {"gear ratio zero",
       "[gear]\nratio = 0\n",
       {},
       "bad.toml:2:9: gear.ratio: must be > 0; expected > 0, got 0"},
      {"wheel radius negative",
       "[wheel]\nradius = -0.095\n",
       {},
       "bad.toml:2:10: wheel.radius: must be > 0; expected > 0, got -0.095"},
      {"wheel mass negative",
       "[wheel]\nmass = -1.48\n",
       {},
       "bad.toml:2:8: wheel.mass: must be >= 0; expected >= 0, got -1.48"},
      {"wheel inertia negative",
       "[wheel]\ninertia = -1\n",
       {},
       "bad.toml:2:11: wheel.inertia: must be >= 0; expected >= 0, got -1"},
      {"wheel inertia diameter negative",
       "[wheel]\ninertia_diameter = -1\n",
       {},
       "bad.toml:2:20: wheel.inertia_diameter: must be >= 0; expected >= 0, got -1"},
      {"chassis mass negative",
       "[chassis]\nmass = -6\n",
       {},
       "bad.toml:2:8: chassis.mass: must be >= 0; expected >= 0, got -6"},
      {"chassis inertia negative",
       "[chassis]\ninertia = -0.5\n",
       {},
       "bad.toml:2:11: chassis.inertia: must be >= 0; expected >= 0, got -0.5"},
      {"com offset inf",
       "[chassis]\ncom_offset = inf\n",
       {},
       "bad.toml:2:14: chassis.com_offset: must be finite; expected a finite number, got inf"},
      {"payload mass negative",
       "[payload]\nmass = -2\n",
       {},
       "bad.toml:2:8: payload.mass: must be >= 0; expected >= 0, got -2"},
      {"payload offset nan",
       "[payload]\noffset = nan\n",
       {},
       "bad.toml:2:10: payload.offset: must be finite; expected a finite number, got nan"},
      {"resistance -inf",
       "[motor]\nresistance = -inf\n",
       {},
       "bad.toml:2:14: motor.resistance: must be finite; expected a finite number, got -inf"},
      {"wheel separation zero",
       "[geometry]\nwheel_separation = 0\n",
       {},
       "bad.toml:2:20: geometry.wheel_separation: must be > 0; expected > 0, got 0"},
      // ---- dynamics
      {"dynamics model unknown",
       "[dynamics]\nmodel = \"planer\"\n",
       {},
       "bad.toml:2:9: dynamics.model: unknown value; expected one of \"planar\", \"per_wheel\", "
       "got \"planer\" [hint: did you mean \"planar\"?]"},
      {"dynamics model not a string",
       "[dynamics]\nmodel = 3\n",
       {},
       "bad.toml:2:9: dynamics.model: must be a string; expected one of \"planar\", "
       "\"per_wheel\", got 3"},
      {"side mass with planar",
       "[dynamics]\nside_mass = 5\n",
       {},
       "bad.toml:2:1: dynamics.side_mass: only allowed with the per_wheel model; expected "
       "dynamics.model = \"per_wheel\", got \"planar\""},
      {"side mass negative",
       "[dynamics]\nmodel = \"per_wheel\"\nside_mass = -5\n",
       {},
       "bad.toml:3:13: dynamics.side_mass: must be >= 0; expected >= 0, got -5"},
      // ---- simulation
      {"duration zero",
       "[simulation]\nduration = 0\n",
       {},
       "bad.toml:2:12: simulation.duration: must be > 0; expected > 0, got 0"},
      {"output interval negative",
       "[simulation]\noutput_interval = -0.1\n",
       {},
       "bad.toml:2:19: simulation.output_interval: must be > 0; expected > 0, got -0.1"},
      {"too many output rows",
       "[simulation]\nduration = 1e6\noutput_interval = 1e-3\n",
       {},
       "bad.toml:3:19: simulation.output_interval: too many output rows; expected duration / "
       "output_interval <= 1e8, got 1000000000 rows"},
      {"no inertia at all",
       "[motor]\nrotor_inertia = 0\n[wheel]\nmass = 0\n[chassis]\nmass = 0\n",
       {},
       "bad.toml: robot: the drive has no inertia, so its acceleration is undefined; expected "
       "J_d + m r^2 / 2 > 0, got 0 kg*m^2"},
      {"too many trapezoid periods",
       "[input.right]\ntype = \"trapezoid\"\namplitude = 12\nrising = 0\nwidth = 1e-7\n"
       "falling = 0\nperiod = 1e-6\n",
       {},
       "bad.toml:7:10: input.right.period: too many periods in the run (each has four corners to "
       "step onto); expected (duration - start_time) / period <= 1e6, got 10000000 periods"},
      {"too many output rows from duration",
       "[simulation]\nduration = 1e6\n",
       {},
       "bad.toml:2:12: simulation.duration: too many output rows"},
      {"rtol too large",
       "[simulation]\nrtol = 0.1\n",
       {},
       "bad.toml:2:8: simulation.rtol: must be in (0, 0.1); expected 0 < rtol < 0.1, got 0.1"},
      {"rtol zero",
       "[simulation]\nrtol = 0\n",
       {},
       "bad.toml:2:8: simulation.rtol: must be in (0, 0.1); expected 0 < rtol < 0.1, got 0"},
      {"atol zero",
       "[simulation]\natol = 0\n",
       {},
       "bad.toml:2:8: simulation.atol: must be > 0; expected > 0, got 0"},
      {"method unknown",
       "[simulation]\nmethod = \"euler\"\n",
       {},
       "bad.toml:2:10: simulation.method: unknown value; expected one of \"auto\", \"dopri5\", "
       "\"rosenbrock4\", got \"euler\""},
      // ---- types
      {"string for a number",
       "[initial]\nx = \"abc\"\n",
       {},
       "bad.toml:2:5: initial.x: must be a number; expected a number, got a string \"abc\""},
      {"boolean for a number",
       "[initial]\nheading = true\n",
       {},
       "bad.toml:2:11: initial.heading: must be a number; expected a number, got a boolean true"},
      {"array for a number",
       "[initial]\ny = [1]\n",
       {},
       "bad.toml:2:5: initial.y: must be a number; expected a number, got an array"},
      {"table for a number",
       "[motor]\nresistance = { value = 1 }\n",
       {},
       "bad.toml:2:14: motor.resistance: must be a number; expected a number, got a table"},
      {"date for a number",
       "[simulation]\nduration = 2024-01-01\n",
       {},
       "bad.toml:2:12: simulation.duration: must be a number; expected a number, got a date"},
      // ---- presets
      {"unknown preset",
       "preset = \"p4dx\"\n",
       {},
       "bad.toml:1:10: preset: unknown preset; expected one of \"p3dx\", \"p3dx_measured\", got \"p4dx\" [hint: did "
       "you mean \"p3dx\"?]"},
      {"preset not a string",
       "preset = 3\n",
       {},
       "bad.toml:1:10: preset: must be a string; expected one of \"p3dx\", \"p3dx_measured\", got 3"},
      // ---- signals
      {"signal type missing",
       "[input.right]\nvalue = 1\n",
       {},
       "bad.toml:1:1: input.right.type: missing required key; expected one of \"constant\", "
       "\"step\", \"ramp\", \"trapezoid\", \"table\""},
      {"signal type missing inline",
       "[input]\nleft = { value = 1 }\n",
       {},
       "bad.toml:2:8: input.left.type: missing required key"},
      {"signal type unknown",
       "[input]\nright = { type = \"sine\" }\n",
       {},
       "bad.toml:2:18: input.right.type: unknown value; expected one of \"constant\", \"step\", "
       "\"ramp\", \"trapezoid\", \"table\", got \"sine\""},
      {"signal type not a string",
       "[input]\nright = { type = 1 }\n",
       {},
       "bad.toml:2:18: input.right.type: must be a string"},
      {"param not of the type",
       "[input]\nright = { type = \"constant\", value = 1, height = 2 }\n",
       {},
       "bad.toml:2:41: input.right.height: unknown key; expected one of type, value for a "
       "constant signal"},
      {"signal param did-you-mean",
       "[input]\nright = { type = \"constant\", valeu = 1 }\n",
       {},
       "bad.toml:2:30: input.right.valeu: unknown key [hint: did you mean input.right.value?]"},
      {"constant value inf",
       "[input]\nright = { type = \"constant\", value = inf }\n",
       {},
       "bad.toml:2:38: input.right.value: must be finite; expected a finite number, got inf"},
      {"constant value missing",
       "[input]\nright = { type = \"constant\" }\n",
       {},
       "bad.toml:2:9: input.right.value: missing required key [hint: a constant signal needs "
       "value]"},
      {"trapezoid amplitude missing",
       "[input.right]\ntype = \"trapezoid\"\nrising = 1\nwidth = 1\nfalling = 1\n",
       {},
       "bad.toml:1:1: input.right.amplitude: missing required key [hint: a trapezoid signal "
       "needs amplitude, rising, width, falling]"},
      {"trapezoid rising negative",
       "[input.right]\ntype = \"trapezoid\"\namplitude = 12\nrising = -1\nwidth = 1\nfalling = 1\n",
       {},
       "bad.toml:4:10: input.right.rising: must be >= 0; expected >= 0, got -1"},
      {"trapezoid period too short",
       trap + "period = 5\n",
       {},
       "bad.toml:7:10: input.right.period: must be >= rising + width + falling; expected >= 10, "
       "got 5"},
      {"trapezoid period zero",
       trap + "period = 0\n",
       {},
       "bad.toml:7:10: input.right.period: must be > 0; expected > 0, got 0"},
      {"trapezoid nperiod zero",
       trap + "period = 10\nnperiod = 0\n",
       {},
       "bad.toml:8:11: input.right.nperiod: must not be 0; expected a positive count, or < 0 to "
       "repeat forever, got 0"},
      {"trapezoid nperiod not an integer",
       trap + "nperiod = 1.5\n",
       {},
       "bad.toml:7:11: input.right.nperiod: must be an integer; expected an integer (< 0 repeats "
       "forever), got 1.5"},
      {"trapezoid nperiod out of range",
       trap + "nperiod = 9999999999\n",
       {},
       "bad.toml:7:11: input.right.nperiod: out of range"},
      {"trapezoid zero pulse without period",
       "[input.right]\ntype = \"trapezoid\"\namplitude = 12\nrising = 0\nwidth = 0\nfalling = 0\n",
       {},
       "bad.toml:1:1: input.right.period: missing required key; expected a period > 0 [hint: "
       "rising + width + falling is 0, so a single pulse has no length]"},
      {"step start time negative",
       "[input]\nleft = { type = \"step\", height = 12, start_time = -1 }\n",
       {},
       "bad.toml:2:51: input.left.start_time: must be >= 0; expected >= 0, got -1"},
      {"ramp duration negative",
       "[input.left]\ntype = \"ramp\"\nheight = 12\nduration = -1\n",
       {},
       "bad.toml:4:12: input.left.duration: must be >= 0; expected >= 0, got -1"},
      {"ramp duration missing",
       "[input.left]\ntype = \"ramp\"\nheight = 12\n",
       {},
       "bad.toml:1:1: input.left.duration: missing required key [hint: a ramp signal needs "
       "height, duration]"},
      // ---- table signals
      {"table times not increasing",
       table + "points = [[0, 0], [1, 1], [1, 2]]\n",
       {},
       "bad.toml:3:27: input.right.points[2]: time not increasing; expected a time > 1 (times "
       "strictly increasing), got 1"},
      {"table times decreasing",
       table + "points = [\n  [0, 0],\n  [-1, 1],\n]\n",
       {},
       "bad.toml:5:3: input.right.points[1]: time not increasing; expected a time > 0"},
      {"table both points and file",
       table + "points = [[0, 0]]\nfile = \"x.csv\"\n",
       {},
       "bad.toml:4:1: input.right.file: conflicts with input.right.points; expected exactly one "
       "of points or file"},
      {"table neither points nor file",
       table,
       {},
       "bad.toml:1:1: input.right.points: missing required key; expected points or file"},
      {"table empty points",
       table + "points = []\n",
       {},
       "bad.toml:3:10: input.right.points: needs at least one point"},
      {"table point not a pair",
       table + "points = [[0, 0, 1]]\n",
       {},
       "bad.toml:3:11: input.right.points[0]: must be a [time, value] pair; expected [time, "
       "value], got an array of 3 elements"},
      {"table point a number",
       table + "points = [[0, 0], 5]\n",
       {},
       "bad.toml:3:19: input.right.points[1]: must be a [time, value] pair; expected [time, "
       "value], got 5"},
      {"table points not an array",
       table + "points = 3\n",
       {},
       "bad.toml:3:10: input.right.points: must be an array of [time, value] pairs"},
      {"table point time a string",
       table + "points = [[\"a\", 1]]\n",
       {},
       "bad.toml:3:12: input.right.points[0][0]: must be a number; expected a number, got a "
       "string \"a\""},
      {"table point value nan",
       table + "points = [[0, nan]]\n",
       {},
       "bad.toml:3:15: input.right.points[0][1]: must be finite"},
      {"table file not a string",
       table + "file = 3\n",
       {},
       "bad.toml:3:8: input.right.file: must be a string; expected a CSV file path, got 3"},
      {"table file missing",
       table + "file = \"nope.csv\"\n",
       {},
       "bad.toml:3:8: input.right.file: cannot open table file (no such file); expected a "
       "readable CSV file, got \"nope.csv\" [hint: looked for "},
      {"table file bad number",
       table + "file = \"bad.csv\"\n",
       {},
       "bad.csv:3:4: value: must be a number; expected a number, got \"1x2\"",
       "time,value\n0,0\n1, 1x2\n"},
      {"table file not increasing",
       table + "file = \"bad.csv\"\n",
       {},
       "bad.csv:4:1: time not increasing; expected a time > 2",
       "0,0\n2,1\n# c\n1.5,3\n"},
      {"table file no points",
       table + "file = \"bad.csv\"\n",
       {},
       "bad.csv: needs at least one point",
       "# only a header\ntime,value\n"},
      // ---- the scenario file itself
      {"missing scenario file",
       "",
       {},
       "missing.toml: cannot open scenario file (no such file)",
       {},
       FileMode::missing},
      // ---- --set
      {"set without =",
       "",
       {"motor.resistance"},
       "--set #1: must be KEY=VALUE; expected KEY=VALUE such as motor.inductance=0.00066, got "
       "\"motor.resistance\""},
      {"set unknown key",
       "",
       {"motor.resistence=1"},
       "--set #1:1:7: motor.resistence: unknown key [hint: did you mean motor.resistance?]"},
      {"set unknown section",
       "",
       {"gearbox.ratio=2"},
       "--set #1:1:1: gearbox: unknown key [hint: did you mean gear?]"},
      {"set unknown section far from any",
       "",
       {"colour.red=2"},
       "--set #1:1:1: colour: unknown key; expected one of preset, motor, gear"},
      {"set bad key syntax",
       "",
       {"motor..resistance=1"},
       "--set #1:1:1: motor..resistance: unknown key [hint: did you mean motor.resistance?]"},
      {"set bad value",
       "",
       {"motor.inductance=0.001", "motor.resistance=abc"},
       "--set #2:1:18: motor.resistance: must be a number; expected a number, got a string "
       "\"abc\""},
      {"set empty value",
       "",
       {"motor.resistance="},
       "--set #1:1:18: motor.resistance: must be a number; expected a number, got a string \"\""},
      {"set out of domain over a good file",
       "[wheel]\nradius = 0.1\n",
       {"wheel.radius=-1"},
       "--set #1:1:14: wheel.radius: must be > 0; expected > 0, got -1"},
      {"set side mass with planar",
       "",
       {"dynamics.side_mass=3"},
       "--set #1:1:10: dynamics.side_mass: only allowed with the per_wheel model"},
      {"set side mass after file per_wheel, then planar",
       "[dynamics]\nmodel = \"per_wheel\"\nside_mass = 3\n",
       {"dynamics.model=planar"},
       "bad.toml:3:1: dynamics.side_mass: only allowed with the per_wheel model; expected "
       "dynamics.model = \"per_wheel\", got \"planar\""},
      {"set unknown signal type",
       "",
       {"input.left.type=sine"},
       "--set #1:1:17: input.left.type: unknown value"},
      {"set param not of the file's type",
       "[input]\nright = { type = \"constant\", value = 1 }\n",
       {"input.right.height=1"},
       "--set #1:1:13: input.right.height: unknown key; expected one of type, value for a "
       "constant signal"},
      {"set old param after type change",
       "",
       {"input.left.type=constant", "input.left.rising=1"},
       "--set #2:1:12: input.left.rising: unknown key"},
      {"set new type needs its params",
       "",
       {"input.left.type=ramp", "input.left.height=1"},
       "--set #1:1:7: input.left.duration: missing required key"},
      {"set whole table without type",
       "",
       {"input.right={value=3}"},
       "--set #1:1:13: input.right.type: missing required key"},
      {"set signal as a string",
       "",
       {"input.right=constant"},
       "--set #1:1:13: input.right: must be a table; expected a signal table"},
      {"set section as a number",
       "",
       {"motor=3"},
       "--set #1:1:7: motor: must be a table; expected a table, got 3"},
      {"set two assignments",
       "",
       {"motor.resistance=1\ngear.ratio=2"},
       "--set #1:1:1: must be a single KEY=VALUE; expected KEY=VALUE, got "
       "\"motor.resistance=1\\ngear.ratio=2\""},
      {"string with a newline",
       "[dynamics]\nmodel = \"per\\nwheel\"\n",
       {},
       "bad.toml:2:9: dynamics.model: unknown value; expected one of \"planar\", \"per_wheel\", "
       "got \"per\\nwheel\""},
      {"set table points not increasing",
       "",
       {"input.right.type=table", "input.right.points=[[0,0],[0,12]]"},
       "--set #2:1:27: input.right.points[1]: time not increasing"},
      {"set too many rows",
       "",
       {"simulation.output_interval=1e-9"},
       "--set #1:1:28: simulation.output_interval: too many output rows"},
      {"set nan",
       "",
       {"initial.x=nan"},
       "--set #1:1:11: initial.x: must be finite; expected a finite number, got nan"},
      {"set table file missing, relative to the working folder",
       "",
       {"input.left.type=table", "input.left.file=no/such/file.csv"},
       "--set #2:1:17: input.left.file: cannot open table file (no such file); expected a "
       "readable CSV file, got \"no/such/file.csv\" [hint: looked for no/such/file.csv (relative "
       "to the working folder)]",
       {},
       FileMode::none},
      {"set unknown preset",
       "",
       {"preset=p4dx"},
       "--set #1:1:8: preset: unknown preset; expected one of \"p3dx\", \"p3dx_measured\", got \"p4dx\""},
      {"motion missing type",
       "[motion]\ndistance = 2\n",
       {},
       "bad.toml:1:1: motion.type: missing required key; expected one of \"trapezoid\", \"speed_table\", \"wheel_table\", \"sequence\""},
      {"motion unknown type",
       "[motion]\ntype = \"spiral\"\n",
       {},
       "bad.toml:2:8: motion.type: unknown value; expected one of \"trapezoid\", \"speed_table\", \"wheel_table\", \"sequence\", got \"spiral\""},
      {"motion not a table",
       "motion = 3\n",
       {},
       "bad.toml:1:10: motion: must be a table; expected a table such as { type = \"trapezoid\", distance = 2, ... }, got 3"},
      {"motion unknown key",
       "[motion]\ntype = \"trapezoid\"\ndistance = 2\nduration = 4\naccel_fraction = 0.25\nspeed = 1\n",
       {},
       "bad.toml:6:1: motion.speed: unknown key; expected one of type, distance, angle, radius, duration, accel_fraction, max_speed, max_accel, start_time"},
      {"motion trapezoid without timing",
       "[motion]\ntype = \"trapezoid\"\ndistance = 2\n",
       {},
       "bad.toml:1:1: motion: give either duration and accel_fraction, or max_speed and max_accel [hint: a trapezoid takes duration and accel_fraction, or max_speed and max_accel]"},
      {"motion accel_fraction above half",
       "[motion]\ntype = \"trapezoid\"\ndistance = 2\nduration = 4\naccel_fraction = 0.6\n",
       {},
       "bad.toml:5:18: motion.accel_fraction: must be in (0, 0.5]; expected 0 < accel_fraction <= 0.5, got 0.6"},
      {"motion accel_fraction zero",
       "[motion]\ntype = \"trapezoid\"\ndistance = 2\nduration = 4\naccel_fraction = 0\n",
       {},
       "bad.toml:5:18: motion.accel_fraction: must be in (0, 0.5]; expected 0 < accel_fraction <= 0.5, got 0"},
      {"motion distance and angle",
       "[motion]\ntype = \"trapezoid\"\ndistance = 2\nangle = 1\nduration = 4\naccel_fraction = 0.25\n",
       {},
       "bad.toml:3:1: motion.distance: give distance or angle, not both; expected distance (m) for a straight line or an arc, or angle (rad) to rotate in place"},
      {"motion neither distance nor angle",
       "[motion]\ntype = \"trapezoid\"\nduration = 4\naccel_fraction = 0.25\n",
       {},
       "bad.toml:1:1: motion: missing required key; expected distance (m) for a straight line or an arc, or angle (rad) to rotate in place"},
      {"motion zero radius",
       "[motion]\ntype = \"trapezoid\"\ndistance = 2\nradius = 0\nduration = 4\naccel_fraction = 0.25\n",
       {},
       "bad.toml:4:10: motion.radius: must not be 0; expected a non-zero number, got 0"},
      {"motion radius with angle",
       "[motion]\ntype = \"trapezoid\"\nangle = 2\nradius = 1\nduration = 4\naccel_fraction = 0.25\n",
       {},
       "bad.toml:4:1: motion.radius: only allowed with distance (an arc); expected no radius with angle"},
      {"motion not reachable in time",
       "[motion]\ntype = \"trapezoid\"\ndistance = 2\nduration = 2\naccel_fraction = 0.25\nmax_speed = 1\n",
       {},
       "bad.toml:1:1: motion: not reachable: moving 2 in 2 s with accel_fraction 0.25 needs a peak speed of 1.3333333333333333, above max_speed 1 [hint: a trapezoid takes duration and accel_fraction, or max_speed and max_accel]"},
      {"motion max_speed without max_accel",
       "[motion]\ntype = \"trapezoid\"\ndistance = 2\nmax_speed = 1\n",
       {},
       "bad.toml:1:1: motion: give either duration and accel_fraction, or max_speed and max_accel [hint: a trapezoid takes duration and accel_fraction, or max_speed and max_accel]"},
      {"motion negative max_accel",
       "[motion]\ntype = \"trapezoid\"\ndistance = 2\nmax_speed = 1\nmax_accel = -1\n",
       {},
       "bad.toml:5:13: motion.max_accel: must be > 0; expected > 0, got -1"},
      {"motion distance wrong type",
       "[motion]\ntype = \"trapezoid\"\ndistance = \"far\"\nduration = 4\naccel_fraction = 0.25\n",
       {},
       "bad.toml:3:12: motion.distance: must be a number; expected a number, got a string \"far\""},
      {"motion table without points",
       "[motion]\ntype = \"speed_table\"\n",
       {},
       "bad.toml:1:1: motion.points: missing required key; expected an array of [time, a, b] rows"},
      {"motion table one point",
       "[motion]\ntype = \"speed_table\"\npoints = [[0, 0, 0]]\n",
       {},
       "bad.toml:3:10: motion.points: needs at least 2 rows; expected 2 or more rows, got 1"},
      {"motion table short row",
       "[motion]\ntype = \"wheel_table\"\npoints = [[0, 0], [1, 1]]\n",
       {},
       "bad.toml:3:11: motion.points[0]: must be a row of 3 numbers; expected [time, wheel_speed_right, wheel_speed_left], got an array of 2 elements"},
      {"motion table times not increasing",
       "[motion]\ntype = \"speed_table\"\npoints = [[0, 0, 0], [1, 1, 0], [1, 0, 0]]\n",
       {},
       "bad.toml:3:33: motion.points[2]: time not increasing; expected a time > 1 (times strictly increasing), got 1"},
      {"motion table non-finite speed",
       "[motion]\ntype = \"wheel_table\"\npoints = [[0, 0, 0], [1, inf, 0]]\n",
       {},
       "bad.toml:3:26: motion.points[1][1]: must be finite; expected a finite number, got inf"},
      {"motion table trapezoid key",
       "[motion]\ntype = \"speed_table\"\npoints = [[0, 0, 0], [1, 1, 0]]\ndistance = 3\n",
       {},
       "bad.toml:4:1: motion.distance: unknown key; expected one of type, points"},
      {"motion with input",
       "[motion]\ntype = \"trapezoid\"\ndistance = 2\nduration = 4\naccel_fraction = 0.25\n[input.right]\ntype = \"constant\"\nvalue = 1\n",
       {},
       "bad.toml:1:2: motion: cannot be given together with input; expected either [input] (motor voltages) or [motion] (a velocity profile), got both [hint: a motion scenario drives the motors by speed control]"},
      {"supply voltage zero",
       "[supply]\nvoltage = 0\n",
       {},
       "bad.toml:2:11: supply.voltage: must be > 0; expected > 0, got 0"},
      {"supply regen above one",
       "[supply]\nregen_efficiency = 1.5\n",
       {},
       "bad.toml:2:20: supply.regen_efficiency: must be in [0, 1]; expected 0 <= value <= 1, got 1.5"},
      {"supply unknown key",
       "[supply]\ncapacity = 3\n",
       {},
       "bad.toml:2:1: supply.capacity: unknown key; expected one of voltage, regen_efficiency"},
      {"control negative ki",
       "[control]\nki = -1\n",
       {},
       "bad.toml:2:6: control.ki: must be >= 0; expected >= 0, got -1"},
      {"control unknown key",
       "[control]\nkd = 1\n",
       {},
       "bad.toml:2:1: control.kd: unknown key [hint: did you mean control.kp?]"},
      // ---- non-ASCII text: toml++ is given it moved out of its defective range
      // (ddmr/scenario/toml_text.hpp); outside strings and comments it is refused where it is
      {"non-ascii bare key",
       "[motor]\nr\xc3\xa9sistance = 1\n",
       {},
       "bad.toml:2:2: invalid TOML: Error while parsing key-value pair: expected '=', saw "
       "'\xc3\xa9'; expected non-ASCII text only inside strings and comments"},
      {"non-ascii after a value",
       "[motor]\nresistance = 1 \xc2\xba\n",
       {},
       "bad.toml:2:16: invalid TOML: Error while parsing key-value pair: expected a comment or "
       "whitespace, saw '\xc2\xba'; expected non-ASCII text only inside strings and comments"},
      {"non-ascii after a line-ending backslash is the string's",
       "input.right = {type=\"table\",file=\"\"\"a\\\n   \xc3\xa9.csv\"\"\"}\n",
       {},
       "bad.toml:1:34: input.right.file: cannot open table file (no such file); expected a "
       "readable CSV file, got \"a\xc3\xa9.csv\""},
      {"non-ascii in a comment is fine, the key is not",
       "# r\xc3\xa9sistance in \xce\xa9\n[motor]\nresistence = 1\n",
       {},
       "bad.toml:3:1: motor.resistence: unknown key [hint: did you mean motor.resistance?]"},
      {"non-ascii in a string value reaches the file lookup",
       "input.right = {type=\"table\",file=\"\xc3\xa9.csv\"}\n",
       {},
       "bad.toml:1:34: input.right.file: cannot open table file (no such file); expected a "
       "readable CSV file, got \"\xc3\xa9.csv\""},
      {"non-ascii in a quote that follows a number",
       "[motor]\nresistance = 0\"\xc3\xa9\"\n",
       {},
       "bad.toml:2:15: invalid TOML: Error while parsing decimal integer: expected digit, saw '\"'"},
      {"inductance below a nanosecond",
       "[motor]\ninductance = 1e-12\n",
       {},
       "bad.toml:2:14: motor.inductance: the electrical time constant L/R = 1.43e-12 s is below 1 "
       "ns; expected 0, or L >= 7e-10 H (L/R >= 1e-9 s), got 1e-12 [hint: inductance 1e-12 H makes "
       "the electrical time constant 1.43e-12 s; use 0 to neglect it]"},
      {"dopri5 beyond the step budget",
       "[motor]\ninductance = 1e-8\n[simulation]\nmethod = \"dopri5\"\nduration = 100\n",
       {},
       "bad.toml:4:10: simulation.method: dopri5 would exceed the step budget"},
      {"table file is a device",
       table + "file = \"/dev/zero\"\n",
       {},
       "bad.toml:3:8: input.right.file: cannot open table file (not a regular file)"},
      {"set value with a non-ascii character is a string",
       "",
       {"motor.resistance=\xc2\xba"},
       "--set #1:1:18: motor.resistance: must be a number; expected a number, got a string"},
      {"set motion accel_fraction",
       "",
       {"motion.type=trapezoid", "motion.distance=2", "motion.duration=4", "motion.accel_fraction=0.7"},
       "--set #4:1:23: motion.accel_fraction: must be in (0, 0.5]; expected 0 < accel_fraction <= 0.5, got 0.7"},
  };
}

TEST(ScenarioErrors, TableOfBadInputs) {
  const auto cases = bad_cases();
  EXPECT_GE(cases.size(), 40u);
  std::size_t i = 0;
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    TempDir dir;
    std::optional<fs::path> file;
    if (c.mode == FileMode::write) {
      file = dir / "bad.toml";
      write_file(*file, c.toml);
      if (!c.csv.empty()) write_file(dir / "bad.csv", c.csv);
    } else if (c.mode == FileMode::missing) {
      file = dir / "missing.toml";
    }
    std::string what = "(no error)";
    try {
      (void)load_scenario(file, std::nullopt, c.sets);
    } catch (const InputError& e) {
      what = e.what();
    }
    EXPECT_NE(what.find(c.fragment), std::string::npos)
        << "case " << i << "\n  expected fragment: " << c.fragment << "\n  got: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
    if (std::getenv("DDMR_PRINT_ERRORS")) std::printf("%s\n", what.c_str());
    ++i;
  }
}

TEST(ScenarioErrors, NamesEachCaseOnce) {
  const auto cases = bad_cases();
  std::set<std::string> names;
  for (const auto& c : cases) EXPECT_TRUE(names.insert(c.name).second) << c.name;
}

TEST(ScenarioErrors, FileIsNamedAsGiven) {
  TempDir dir;
  write_file(dir / "p3dx.toml",
             "# robot\n\n[motor]\n\n\n\n\n\n\n\n\n\n\n   resistance     = -0.7\n");
  CwdGuard cwd(dir.path());
  try {
    (void)load_scenario(fs::path("p3dx.toml"), std::nullopt, {});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "p3dx.toml:14:21: motor.resistance: must be > 0; expected > 0, got -0.7");
    EXPECT_EQ(e.where().file, "p3dx.toml");
    EXPECT_EQ(e.where().line, 14u);
    EXPECT_EQ(e.where().column, 21u);
    EXPECT_EQ(e.key(), "motor.resistance");
    EXPECT_EQ(e.problem(), "must be > 0");
    EXPECT_EQ(e.expected(), "> 0");
    EXPECT_EQ(e.got(), "-0.7");
  }
  try {
    (void)load_scenario(fs::path("nope.toml"), std::nullopt, {});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "nope.toml: cannot open scenario file (no such file)");
  }
  fs::create_directories(dir / "folder.toml");
  try {
    (void)load_scenario(fs::path("folder.toml"), std::nullopt, {});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "folder.toml: cannot open scenario file (is a directory)");
  }
}

TEST(ScenarioErrors, CsvErrorNamesTheResolvedPath) {
  TempDir dir;
  write_file(dir / "sc" / "data" / "v.csv", "0,0\n1,x\n");
  write_file(dir / "sc" / "s.toml", "input.right = { type = \"table\", file = \"data/v.csv\" }\n");
  CwdGuard cwd(dir.path());
  try {
    (void)load_scenario(fs::path("sc/s.toml"), std::nullopt, {});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "sc/data/v.csv:2:3: value: must be a number; expected a number, got \"x\"");
  }
}

TEST(ScenarioErrors, UnknownPresetOverride) {
  try {
    (void)load_scenario(std::nullopt, std::string("p4dx"), {});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "--preset: unknown preset; expected one of \"p3dx\", \"p3dx_measured\", got \"p4dx\" [hint: did you "
                 "mean \"p3dx\"?]");
  }
  try {
    (void)load_scenario(std::nullopt, std::string("turtlebot"), {});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--preset: unknown preset; expected one of \"p3dx\", \"p3dx_measured\", got \"turtlebot\"");
  }
}

// ================================================================================================
// scenario_to_toml

Scenario reload(const TempDir& dir, const Scenario& s) {
  const std::string text = scenario_to_toml(s);
  write_file(dir / "round.toml", text);
  try {
    return load_scenario(dir / "round.toml", std::nullopt, {});
  } catch (const InputError& e) {
    ADD_FAILURE() << e.what() << "\n" << text;
    throw;
  }
}

TEST(ScenarioToToml, DefaultRoundTrip) {
  TempDir dir;
  const Scenario d = default_scenario(p3dx());
  const Scenario back = reload(dir, d);
  expect_same_scenario(d, back);
  // The derived inertias and the duration are not written as inputs (issue 10): they read back
  // as derived, to the same values, and follow the masses and the motion when those are edited.
  EXPECT_FALSE(back.robot.wheel_inertia.has_value());
  EXPECT_EQ(derived_wheel_inertia(back.robot), derived_wheel_inertia(d.robot));
  EXPECT_FALSE(back.robot.chassis_inertia.has_value());
  EXPECT_EQ(derived_chassis_inertia(back.robot), derived_chassis_inertia(d.robot));
  EXPECT_FALSE(back.simulation.duration_given);
  EXPECT_EQ(back.simulation.duration, d.simulation.duration);
  const std::string text = scenario_to_toml(d);
  EXPECT_NE(text.find("preset = \"p3dx\""), std::string::npos) << text;
  EXPECT_NE(text.find("resistance = 0.7"), std::string::npos) << text;
  EXPECT_NE(text.find("# R, ohm"), std::string::npos) << text;
  EXPECT_NE(text.find("method = \"auto\""), std::string::npos) << text;
  EXPECT_EQ(text.find("side_mass"), std::string::npos) << text;  // planar: no side mass
  EXPECT_NE(text.find("right = { type = \"trapezoid\", amplitude = 12.0, rising = 3.0, width = "
                      "4.0, falling = 3.0, period = 10.0, nperiod = 1, offset = 0.0, start_time "
                      "= 0.0 }"),
            std::string::npos)
      << text;
}

TEST(ScenarioToToml, ModifiedRoundTrip) {
  TempDir dir;
  Scenario s = default_scenario(p3dx());
  s.robot.motor.resistance = 0.1 + 0.2;  // 0.30000000000000004
  s.robot.motor.inductance = 6.6e-4;
  s.robot.motor.rotor_inertia = 1e-300;
  s.robot.gear_ratio = 19.7;
  s.robot.wheel_mass = 1.0 / 3.0;
  s.robot.chassis_com_offset = -0.0123456789012345;
  s.robot.payload_mass = 5;
  s.robot.payload_offset = 1e20;
  s.robot.dynamics = DynamicsModel::per_wheel;
  s.robot.chassis_inertia = 0.25;
  s.simulation.duration = 7.5;
  s.simulation.output_interval = 1e-4;
  s.simulation.rtol = 1e-10;
  s.simulation.atol = 1e-12;
  s.simulation.method = IntegratorMethod::rosenbrock4;
  s.initial = {1.25, -3.0, 3.141592653589793};
  TableSignal t;
  t.points = {{0.0, 0.0}, {0.1, 1.0 / 7.0}, {2.0, -12.0}};
  t.offset = 0.5;
  t.start_time = 0.25;
  s.input_right = t;
  TrapezoidSignal z;
  z.amplitude = -6;
  z.rising = 0.5;
  z.width = 1;
  z.falling = 0;
  z.period = 3;
  z.nperiod = -1;
  z.offset = 1;
  z.start_time = 2;
  s.input_left = z;
  {
    const Scenario back = reload(dir, s);
    expect_same_scenario(s, back);
    // side_mass is shown in per_wheel mode, as a derived value: it reads back derived, the same
    EXPECT_FALSE(back.robot.side_mass.has_value());
    EXPECT_EQ(derived_side_mass(back.robot), derived_side_mass(s.robot));
    // a given inertia stays given
    ASSERT_TRUE(back.robot.chassis_inertia.has_value());
    EXPECT_EQ(*back.robot.chassis_inertia, 0.25);
  }
  s.input_right = StepSignal{12.0, -0.5, 1.5};
  s.input_left = RampSignal{6.0, 2.0, 0.0, 0.125};
  s.robot.side_mass = 3.5;
  expect_same_scenario(s, reload(dir, s));
  s.input_right = ConstantSignal{-0.0};
  s.input_left = ConstantSignal{1e-7};
  const Scenario back = reload(dir, s);
  expect_same_scenario(s, back);
  EXPECT_TRUE(std::signbit(std::get<ConstantSignal>(back.input_right).value));
  // Reading the output again gives the same text.
  EXPECT_EQ(scenario_to_toml(back), scenario_to_toml(reload(dir, back)));
}

TEST(ScenarioToToml, ExamplesRoundTrip) {
  TempDir dir;
  for (const char* name : {"paper_straight.toml", "paper_circle.toml", "paper_trapezoid.toml",
                           "table_from_csv.toml"}) {
    SCOPED_TRACE(name);
    const Scenario s = load_example(name);
    expect_same_scenario(s, reload(dir, s));
  }
}

}  // namespace

// ================================================================================================
// Velocity profiles ([motion]), supply and control

namespace ddmr {
namespace {

TEST(ScenarioMotion, TrapezoidVariantsResolveToTheirProfiles) {
  TempDir dir;
  {
    const Scenario s = load_text(dir, "[motion]\ntype = \"trapezoid\"\ndistance = 2.0\n"
                                      "duration = 4.0\naccel_fraction = 0.25\n");
    ASSERT_TRUE(s.motion.has_value());
    const auto& m = std::get<TrapezoidMotion>(s.motion->profile);
    EXPECT_EQ(m.path, PathKind::straight);
    EXPECT_DOUBLE_EQ(m.peak_rate, 2.0 / 3.0);
    EXPECT_DOUBLE_EQ(s.simulation.duration, 4.0);  // defaults to the profile's end
  }
  {
    const Scenario s = load_text(dir, "[motion]\ntype = \"trapezoid\"\nangle = -3.0\n"
                                      "max_speed = 1.5\nmax_accel = 3.0\nstart_time = 0.5\n"
                                      "[simulation]\nduration = 6.0\n");
    const auto& m = std::get<TrapezoidMotion>(s.motion->profile);
    EXPECT_EQ(m.path, PathKind::rotate);
    EXPECT_DOUBLE_EQ(m.peak_rate, -1.5);
    EXPECT_DOUBLE_EQ(m.t_total, 3.0 / 1.5 + 1.5 / 3.0);
    EXPECT_DOUBLE_EQ(m.start_time, 0.5);
    EXPECT_DOUBLE_EQ(s.simulation.duration, 6.0);  // given: kept
  }
  {
    const Scenario s = load_text(dir, "[motion]\ntype = \"trapezoid\"\ndistance = 1.0\n"
                                      "radius = -0.5\nduration = 3.0\naccel_fraction = 0.5\n");
    const auto& m = std::get<TrapezoidMotion>(s.motion->profile);
    EXPECT_EQ(m.path, PathKind::arc);
    EXPECT_DOUBLE_EQ(m.radius, -0.5);
  }
}

TEST(ScenarioMotion, TablesAndTheirColumns) {
  TempDir dir;
  const Scenario s = load_text(dir, "[motion]\ntype = \"speed_table\"\n"
                                    "points = [[0, 0, 0], [1, 0.5, 0.1], [3, 0, 0]]\n");
  const auto& tab = std::get<TableMotion>(s.motion->profile);
  EXPECT_EQ(tab.columns, TableColumns::speed_yaw_rate);
  EXPECT_EQ(tab.first.y, (std::vector<double>{0.0, 0.5, 0.0}));
  EXPECT_EQ(tab.second.y, (std::vector<double>{0.0, 0.1, 0.0}));
  EXPECT_DOUBLE_EQ(s.simulation.duration, 3.0);
  const Scenario w = load_text(dir, "[motion]\ntype = \"wheel_table\"\n"
                                    "points = [[0, 0, 0], [2, 5, -5]]\n");
  EXPECT_EQ(std::get<TableMotion>(w.motion->profile).columns, TableColumns::wheel_speeds);
}

TEST(ScenarioMotion, SupplyAndControlAreRead) {
  TempDir dir;
  const Scenario s = load_text(dir, "[supply]\nvoltage = 24\nregen_efficiency = 0.6\n"
                                    "[control]\nkp = 3.5\nki = 0\n");
  EXPECT_DOUBLE_EQ(s.supply.voltage, 24.0);
  EXPECT_DOUBLE_EQ(s.supply.regen_efficiency, 0.6);
  ASSERT_TRUE(s.control.kp && s.control.ki);
  EXPECT_DOUBLE_EQ(*s.control.kp, 3.5);
  EXPECT_DOUBLE_EQ(*s.control.ki, 0.0);
  const Scenario d = load_sets({});
  EXPECT_DOUBLE_EQ(d.supply.voltage, 12.0);
  EXPECT_DOUBLE_EQ(d.supply.regen_efficiency, 1.0);
  EXPECT_FALSE(d.control.kp.has_value());
}

TEST(ScenarioMotion, RoundTripsThroughToml) {
  TempDir dir;
  for (const std::string text :
       {"[motion]\ntype = \"trapezoid\"\ndistance = 2.5\nduration = 4.0\naccel_fraction = 0.2\n"
        "[supply]\nregen_efficiency = 0.25\n[control]\nkp = 2.0\n",
        "[motion]\ntype = \"trapezoid\"\nangle = 1.0\nmax_speed = 0.5\nmax_accel = 0.25\n",
        "[motion]\ntype = \"trapezoid\"\ndistance = 1.0\nradius = 0.7\nmax_speed = 0.3\n"
        "max_accel = 1.0\nstart_time = 0.1\n",
        "[motion]\ntype = \"wheel_table\"\npoints = [[0, 0, 0], [0.5, 1.0e-3, 2], [1, 0, 0]]\n"}) {
    SCOPED_TRACE(text);
    const Scenario s = load_text(dir, text);
    const std::string toml = scenario_to_toml(s);
    const fs::path again = dir / "again.toml";
    write_file(again, toml);
    const Scenario back = load_scenario(again, std::nullopt, {});
    // the same text, but for the comment naming the file it was resolved from
    auto body = [](std::string t) { return t.substr(t.find("\npreset")); };
    EXPECT_EQ(body(scenario_to_toml(back)), body(toml));
    ASSERT_TRUE(back.motion.has_value());
    EXPECT_EQ(back.motion->profile.index(), s.motion->profile.index());
    EXPECT_DOUBLE_EQ(motion_end_time(back.motion->profile), motion_end_time(s.motion->profile));
    EXPECT_DOUBLE_EQ(back.supply.regen_efficiency, s.supply.regen_efficiency);
    EXPECT_EQ(back.control.kp, s.control.kp);
  }
}

}  // namespace
}  // namespace ddmr
