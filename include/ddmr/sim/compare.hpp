// Three energy models on the same motion: the full model (forward simulation), the mixed model and
// the motor model (energy_models.hpp, with the power train's inverse); the paper's Fig. 11 and 12.
//
// Protocols, chosen by the scenario:
//   voltage-driven ([input], the paper's): the full model is simulated from the voltages; the mixed
//     and motor models are fed its wheel motion (speeds, accelerations, jerks, exact at each row);
//   profile-driven ([motion]): the mixed and motor models are evaluated on the profile; the full
//     model follows it under speed control (control.hpp).
// Energies of the mixed and motor models are quadratures over the output rows (trapezoid rule;
// profile corners are added as nodes), with E = int (R i^2 + K_e' w i) dt + L (i^2 - i0^2) / 2 so
// that a current jump at a corner of an acceleration profile is counted exactly.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "ddmr/sim/energy_models.hpp"
#include "ddmr/sim/scenario.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {

/// A model's bus power through the scenario's battery ([battery]): what the pack gives.
struct PackEnergy {
  double chemical_J = 0.0;     ///< chemical energy released, Q int OCV ds, J
  double loss_J = 0.0;         ///< R0, RC and coulombic losses, J
  double soc_final = 0.0;      ///< state of charge at the end
  double min_voltage_V = 0.0;  ///< the lowest terminal voltage at the nodes, V
  std::optional<double> cutoff_time_s;  ///< first node at or below the cutoff voltage (or s = 0)
};

/// One model's energy over the run, J, and its peaks.
struct ModelEnergy {
  double net_J = 0.0;           ///< regeneration credited
  double drawn_J = 0.0;         ///< int max(P, 0) dt on the bus
  double returned_J = 0.0;      ///< drawn - net
  double source_J = 0.0;        ///< drawn - regen_efficiency * returned
  double peak_power_W = 0.0;    ///< max of the bus power
  double peak_current_A = 0.0;  ///< max |i| of either motor
  double acceleration_J = 0.0;  ///< net energy up to the end of the acceleration phase
  /// with a [battery]: the model's bus power (motors, electronics, brake) through the same pack
  std::optional<PackEnergy> pack;
};

/// One output row of a comparison.
struct CompareRow {
  double time_s = 0.0;
  double wheel_speed_right_radps = 0.0;  ///< the motion the mixed and motor models see
  double wheel_speed_left_radps = 0.0;
  double wheel_speed_full_right_radps = 0.0;  ///< the full model's own wheel speeds
  double wheel_speed_full_left_radps = 0.0;
  Electrical full, mixed, motor;
  double energy_full_J = 0.0, energy_mixed_J = 0.0, energy_motor_J = 0.0;
};

/// Receives the rows of a comparison, in time order.
class CompareSink {
 public:
  virtual ~CompareSink() = default;
  virtual void on_row(const CompareRow& row) = 0;
};

/// Which protocol ran.
enum class CompareProtocol { voltage_driven, profile_driven };

/// The outcome of a comparison.
struct CompareResult {
  CompareProtocol protocol = CompareProtocol::voltage_driven;
  SimulationResult full;          ///< the forward (or speed-controlled) run
  ModelEnergy full_model, mixed_model, motor_model;
  double acceleration_end_s = 0.0;  ///< end of the acceleration phase: the first row where the
                                    ///< mean wheel acceleration falls to 0.1 % of its peak
  double max_mixed_power_error_relative = 0.0;  ///< max |P_mixed - P_full| / max |P_full|
  double full_quadrature_error_J = 0.0;  ///< the full model's energy by the rows' quadrature minus
                                         ///< its integrated value: the quadrature's error
  /// Profile-driven: the full model's motor energy over rows where the reference is at rest, J:
  /// its speed controller settling after a stop and holding a current against static friction
  /// (the wheels in stick), which the mixed and motor models (no motion, no current) cannot see
  double full_at_rest_J = 0.0;
  std::uint64_t rows = 0;
  bool ok() const { return full.ok(); }
  /// True when the supply cannot drive the profile (the speed-controlled full model's motors sat
  /// at the supply voltage): the mixed and motor energies are then those of a motion not made.
  bool profile_beyond_supply() const { return full.tracking && full.tracking->saturated(); }
};

/// Runs the three models on the scenario's motion; rows go to `sink` if given. The full model's
/// run takes `options` (its stop predicate stops the comparison).
CompareResult compare_models(const Scenario& scenario, CompareSink* sink = nullptr,
                             const RunOptions& options = {});

/// One column of a comparison's timeseries.csv: header name (unit in the name), unit, accessor.
struct CompareColumn {
  std::string_view name;                 ///< CSV header name, e.g. "power_mixed_W"
  std::string_view unit;                 ///< SI unit
  double (*value)(const CompareRow& r);  ///< the value in a row
};

/// The columns of a comparison's timeseries.csv, in file order.
inline constexpr std::array kCompareColumns = {
    CompareColumn{"time_s", "s", [](const CompareRow& r) { return r.time_s; }},
    CompareColumn{"wheel_speed_right_radps", "rad/s", [](const CompareRow& r) { return r.wheel_speed_right_radps; }},
    CompareColumn{"wheel_speed_left_radps", "rad/s", [](const CompareRow& r) { return r.wheel_speed_left_radps; }},
    CompareColumn{"wheel_speed_full_right_radps", "rad/s", [](const CompareRow& r) { return r.wheel_speed_full_right_radps; }},
    CompareColumn{"wheel_speed_full_left_radps", "rad/s", [](const CompareRow& r) { return r.wheel_speed_full_left_radps; }},
    CompareColumn{"power_full_W", "W", [](const CompareRow& r) { return r.full.power_right() + r.full.power_left(); }},
    CompareColumn{"power_mixed_W", "W", [](const CompareRow& r) { return r.mixed.power_right() + r.mixed.power_left(); }},
    CompareColumn{"power_motor_W", "W", [](const CompareRow& r) { return r.motor.power_right() + r.motor.power_left(); }},
    CompareColumn{"energy_full_J", "J", [](const CompareRow& r) { return r.energy_full_J; }},
    CompareColumn{"energy_mixed_J", "J", [](const CompareRow& r) { return r.energy_mixed_J; }},
    CompareColumn{"energy_motor_J", "J", [](const CompareRow& r) { return r.energy_motor_J; }},
    CompareColumn{"voltage_full_right_V", "V", [](const CompareRow& r) { return r.full.voltage_right; }},
    CompareColumn{"voltage_full_left_V", "V", [](const CompareRow& r) { return r.full.voltage_left; }},
    CompareColumn{"voltage_mixed_right_V", "V", [](const CompareRow& r) { return r.mixed.voltage_right; }},
    CompareColumn{"voltage_mixed_left_V", "V", [](const CompareRow& r) { return r.mixed.voltage_left; }},
    CompareColumn{"voltage_motor_right_V", "V", [](const CompareRow& r) { return r.motor.voltage_right; }},
    CompareColumn{"voltage_motor_left_V", "V", [](const CompareRow& r) { return r.motor.voltage_left; }},
    CompareColumn{"current_full_right_A", "A", [](const CompareRow& r) { return r.full.current_right; }},
    CompareColumn{"current_full_left_A", "A", [](const CompareRow& r) { return r.full.current_left; }},
    CompareColumn{"current_mixed_right_A", "A", [](const CompareRow& r) { return r.mixed.current_right; }},
    CompareColumn{"current_mixed_left_A", "A", [](const CompareRow& r) { return r.mixed.current_left; }},
    CompareColumn{"current_motor_right_A", "A", [](const CompareRow& r) { return r.motor.current_right; }},
    CompareColumn{"current_motor_left_A", "A", [](const CompareRow& r) { return r.motor.current_left; }},
};

/// The name of a protocol: "voltage-driven" or "profile-driven".
std::string compare_protocol_name(CompareProtocol p);

}  // namespace ddmr
