// `ddmr motor`: the scenario's motor as a datasheet and as constants, and its characteristic at
// the datasheet's voltage (or the supply's): speed, current, efficiency and output power against
// the shaft torque (docs/models.md, "Motors from datasheets").
//
// (Scenario) => (text; figures of the characteristic)
#pragma once

#include <string>
#include <vector>

#include "ddmr/model/motor_curve.hpp"
#include "ddmr/report/xy_plot.hpp"
#include "ddmr/sim/scenario.hpp"

namespace ddmr {

/// The voltage the motor is described at: the datasheet's, else the supply's, V.
double motor_sheet_voltage(const Scenario& s);

/// The characteristic from stall torque to free run at the sheet's voltage, `n` points (>= 2).
std::vector<MotorOperatingPoint> motor_characteristic(const Scenario& s, int n = 101);

/// The text `ddmr motor` prints: the datasheet (given, or implied by the constants), the derived
/// constants with their formulas, K_t / K_e, and the peak power and efficiency.
std::string motor_sheet_text(const Scenario& s);

/// The two figures of `ddmr motor --plot`: speed and current, output power and efficiency, each
/// against the shaft torque.
std::vector<XyFigure> motor_sheet_figures(const Scenario& s);

}  // namespace ddmr
