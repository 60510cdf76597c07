#pragma once
// The drive's physics terms, each declared once: the keys that set it, whether a run has it, and
// the form it takes inside one mode of the closed forms (docs/exact.md, "What the closed forms
// take"). A closed form states what it takes (ClosedFormScope); the terms that decline it are
// derived from the two, never listed by the solver, and named to the user by their keys
// (summary.json solver.declined_by, the terminal's solver line).
//
// (Scenario, DriveModel) => (the active terms; for a closed form, those that decline it)
//
// C++17 as well: the Rosenbrock unit (src/sim/drive_rosenbrock4.cpp) includes it through run.hpp.
//
// The forms, inside a mode (a sign pattern of the wheel speeds and of the power flow through the
// gear, and a clamp state of the driver):
//   affine            the term is affine in the state (w, i) and the input (V or the reference)
//                     everywhere: K_t' i, K_e' w, B_m' w, R i, the rotor inertia, P_e
//   piecewise_affine  affine inside each mode; the modes switch at events located on the run
//                     (Coulomb and breakaway friction, rolling resistance, gear efficiency, the
//                     current limit). The brake resistor acts on the bus only, not in the drive's
//                     equations: affine there.
//   heading           enters through cos and sin of the heading (gravity on a slope): affine
//                     only while the heading is constant
//   nonlinear         no affine form in any mode (a Stribeck curve, the Coriolis term of a
//                     centre of mass off the axle, a battery's open-circuit voltage and
//                     polarisation driving the bus voltage)
#include <array>
#include <initializer_list>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "ddmr/model/drive_model.hpp"
#include "ddmr/sim/scenario.hpp"

namespace ddmr {

/// How a term enters the drive's equations inside one mode (ordered: each form includes the
/// ones before it in what a solver must handle).
enum class TermForm { affine, piecewise_affine, heading, nonlinear };

/// One physics term of the drive.
struct DriveTerm {
  std::string_view id;                 ///< short name, e.g. "coulomb"
  std::array<std::string_view, 2> keys;  ///< the scenario keys that set it ("" unused)
  std::string_view what;               ///< a few words, e.g. "Coulomb and breakaway friction"
  TermForm form;                       ///< its form inside a mode
  /// states of its own per wheel, beside the wheel speed (the armature current with L > 0: 1)
  int states;
  /// whether a run of this scenario has the term
  bool (*active)(const Scenario&, const DriveModel&);
  /// the pack: it drives the bus only, while the driver does not clamp at its terminal voltage
  /// (a closed form that takes it integrates it beside the drive, ClosedFormScope::pack)
  bool pack = false;
};

namespace drive_terms {
inline bool always(const Scenario&, const DriveModel&) { return true; }
}  // namespace drive_terms

/// Every term of the drive, in the order of docs/models.md.
inline constexpr std::array kDriveTerms = {
    DriveTerm{"motor", {"motor.resistance", "motor.torque_constant"},
              "the DC motor (R, K_t, K_e)", TermForm::affine, 0, drive_terms::always},
    DriveTerm{"gear_ratio", {"gear.ratio", ""}, "the gear ratio and the reflected rotor inertia",
              TermForm::affine, 0, drive_terms::always},
    DriveTerm{"payload", {"payload.mass", ""}, "a payload", TermForm::affine, 0,
              [](const Scenario& s, const DriveModel&) { return s.robot.payload_mass > 0.0; }},
    DriveTerm{"inductance", {"motor.inductance", ""}, "the armature inductance",
              TermForm::affine, 1,
              [](const Scenario&, const DriveModel& c) { return c.has_inductance(); }},
    DriveTerm{"viscous", {"motor.viscous_friction", ""}, "viscous friction", TermForm::affine, 0,
              [](const Scenario&, const DriveModel& c) { return c.Bm > 0.0; }},
    DriveTerm{"coulomb", {"motor.coulomb_friction", "motor.static_friction"},
              "Coulomb and breakaway friction", TermForm::piecewise_affine, 0,
              [](const Scenario&, const DriveModel& c) { return c.tau_c > 0.0 || c.tau_s > 0.0; }},
    DriveTerm{"stribeck", {"motor.stribeck_speed", ""}, "a Stribeck friction curve",
              TermForm::nonlinear, 0,
              [](const Scenario&, const DriveModel& c) { return c.stribeck > 0.0; }},
    DriveTerm{"gear_loss", {"gear.efficiency", "gear.backdrive_efficiency"},
              "a gear efficiency below 1", TermForm::piecewise_affine, 0,
              [](const Scenario&, const DriveModel& c) { return c.has_gear_loss(); }},
    DriveTerm{"rolling", {"wheel.rolling_resistance", ""}, "rolling resistance",
              TermForm::piecewise_affine, 0,
              [](const Scenario&, const DriveModel& c) { return c.tau_rr > 0.0; }},
    DriveTerm{"slope", {"terrain.slope", ""}, "a slope", TermForm::heading, 0,
              [](const Scenario&, const DriveModel& c) { return c.has_slope(); }},
    DriveTerm{"coriolis", {"chassis.com_offset", "payload.offset"},
              "a centre of mass off the axle (the Coriolis term of the planar body)",
              TermForm::nonlinear, 0,
              [](const Scenario&, const DriveModel& c) {
                return c.dynamics == DynamicsModel::planar && c.k != 0.0;
              }},
    DriveTerm{"driver_resistance", {"driver.resistance", ""}, "the driver's conduction resistance",
              TermForm::affine, 0, [](const Scenario&, const DriveModel& c) { return c.Rd > 0.0; }},
    DriveTerm{"current_limit", {"driver.current_limit", ""}, "the driver's current limit",
              TermForm::piecewise_affine, 0,
              [](const Scenario&, const DriveModel& c) { return c.has_current_limit(); }},
    DriveTerm{"brake", {"driver.regeneration", ""}, "the brake resistor (no regeneration)",
              TermForm::affine, 0,
              [](const Scenario&, const DriveModel& c) { return !c.regeneration; }},
    DriveTerm{"electronics", {"electronics.power", ""}, "the electronics load", TermForm::affine, 0,
              [](const Scenario&, const DriveModel& c) { return c.electronics > 0.0; }},
    DriveTerm{"battery", {"battery", ""}, "a battery", TermForm::nonlinear, 0,
              [](const Scenario& s, const DriveModel&) { return s.battery.has_value(); }, true},
};

/// The term with that id (the id must exist: a wrong one fails loudly).
const DriveTerm& drive_term(std::string_view id);

/// What a closed form takes: terms up to a form, and a number of states of their own per wheel.
struct ClosedFormScope {
  TermForm widest;  ///< the widest form it solves
  int states;       ///< the most states of a term's own per wheel it solves
  std::string_view too_wide;   ///< why it declines a term of a wider form
  std::string_view no_state;   ///< why it declines a term with states of its own
  bool pack = false;           ///< it integrates a pack beside the drive (DriveTerm::pack)
  std::string_view no_pack = "the closed form does not integrate the pack beside the drive";
  bool takes(const DriveTerm& t) const {
    if (t.pack) return pack && t.states <= states;
    return t.form <= widest && t.states <= states;
  }
  /// Why it declines t (t not taken).
  std::string_view why(const DriveTerm& t) const {
    if (t.pack) return no_pack;
    return t.form <= widest ? no_state : too_wide;
  }
};

/// The open-loop closed form (voltage inputs, src/sim/exact_run.cpp): the power train's modes and
/// events, the inductance; a slope while the heading is constant (it declines a turn on a slope
/// when it meets one); a pack beside it (src/sim/pack_beside.hpp: it declines the clamp, the
/// cutoff, an empty pack and a held current on a pack when it meets them).
inline constexpr ClosedFormScope kOpenLoopScope{TermForm::heading, 1,
                                                "no affine form inside a mode",
                                                "the closed form has no state of its own for it",
                                                true};
/// The closed form under speed control (src/sim/exact_control.cpp): the power train's modes and
/// events (stick and slip, the gear's direction of power flow); a slope while the heading is
/// constant; a pack beside it (src/sim/pack_beside.hpp). It declines, when a run meets them, a
/// held current, two gear directions on the planar body, and the pack's clamp, cutoff or
/// emptying.
inline constexpr ClosedFormScope kSpeedControlScope{
    TermForm::heading, 0, "no affine form inside a mode",
    "the closed form under speed control has no state of its own for it", true};

/// Why a closed form did not solve a run: the keys to name, and one line for the terminal. It
/// holds only views of static text and numbers (no allocation: batches of declined runs stay
/// allocation-free); reason() writes the line.
struct SolverDecline {
  static constexpr std::size_t kMaxKeys = 12;
  std::array<std::string_view, kMaxKeys> key_list{};  ///< solver.declined_by, in order
  std::size_t key_count = 0;
  /// the declining terms (entries of kDriveTerms) and each one's why, in declaration order;
  /// empty for a condition
  std::array<const DriveTerm*, kDriveTerms.size()> terms{};
  std::array<std::string_view, kDriveTerms.size()> term_why{};
  std::size_t term_count = 0;
  /// a condition's text, a format string of `values` ({:g} each); for terms, the first term's why
  std::string_view text;
  std::array<double, 3> values{};
  std::size_t value_count = 0;

  bool declined() const { return !text.empty(); }
  /// The keys, in order.
  std::vector<std::string_view> keys() const {
    return {key_list.begin(), key_list.begin() + static_cast<std::ptrdiff_t>(key_count)};
  }
  /// One line: "WHAT, WHAT (KEYS): WHY; WHAT (KEYS): WHY" for terms, grouped by their why (each
  /// group with its own keys), "TEXT (KEYS)" for a condition; "" if not declined.
  std::string reason() const;
  void add_key(std::string_view k);
};

/// The active terms of the run that `scope` does not take, as a decline (empty if none).
SolverDecline terms_declining(const ClosedFormScope& scope, const Scenario& s, const DriveModel& c);

/// A condition of a solver's own domain (not a term): a value range, an input kind, a controller
/// setting. Its keys are the ones a user changes to meet it.
struct SolverCondition {
  std::string_view reason;                ///< what is outside the domain
  std::array<std::string_view, 4> keys;   ///< the keys to name ("" unused)
  bool (*applies)(const Scenario&, const DriveModel&);  ///< true: the solver declines
};

/// The first of the `n` conditions that applies, as a decline (empty if none).
SolverDecline first_condition(const SolverCondition* conditions, std::size_t n, const Scenario& s,
                              const DriveModel& c);
/// The same over an array of conditions.
template <std::size_t N>
SolverDecline first_condition(const SolverCondition (&conditions)[N], const Scenario& s,
                              const DriveModel& c) {
  return first_condition(conditions, N, s, c);
}

/// A decline for a condition met during a run: `format` (static text, {:g} for each value) and
/// the keys to name.
SolverDecline condition_decline_at(std::string_view format, std::initializer_list<double> values,
                                   std::initializer_list<std::string_view> keys);

/// A decline met during a run, named by the keys of the active terms among `ids`.
SolverDecline run_decline(std::string_view format, std::initializer_list<double> values,
                          const Scenario& s, const DriveModel& c,
                          std::initializer_list<std::string_view> ids);

}  // namespace ddmr
