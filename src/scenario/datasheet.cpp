// motor.datasheet: the motor's datasheet, read whole as one inline table, checked field by field
// and then as a motor (model/datasheet.hpp: the energy balance), and turned into R, K_t, K_e and
// tau_c. Giving any of those four keys as well is an error: which of the two would win is not
// obvious, so neither does (docs/scenario.md, "Motor datasheet").
//
// (collected motor.datasheet entry) => (RobotParams: motor constants and the datasheet)
#include <fmt/format.h>

#include <algorithm>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "internal.hpp"

namespace ddmr::scenario_detail {

namespace {

constexpr const char* kKey = "motor.datasheet";
constexpr const char* kExample =
    "{ voltage = 12.0, stall_torque = 2.42, stall_current = 133.0, free_speed_rpm = 5310.0, "
    "free_current = 2.7 }";

/// The keys the datasheet derives, which cannot be given beside it.
constexpr const char* kDerivedKeys[] = {"motor.resistance", "motor.torque_constant",
                                        "motor.back_emf_constant", "motor.coulomb_friction"};

}  // namespace

const std::vector<std::string>& datasheet_fields() {
  static const std::vector<std::string> f = {"voltage", "stall_torque", "stall_current",
                                             "free_speed", "free_speed_rpm", "free_current"};
  return f;
}

void resolve_datasheet(const Collected& c, Scenario& s) {
  const Entry* e = c.find(kKey);
  if (e == nullptr) return;
  const toml::table* t = e->node->as_table();
  if (!t) throw InputError(e->value_pos, kKey, "must be a table", kExample, describe(*e->node));
  for (const char* derived : kDerivedKeys) {
    if (const Entry* d = c.find(derived)) {
      throw InputError(d->key_pos, derived, "cannot be given together with motor.datasheet",
                       "either the datasheet or the motor constants", "both",
                       fmt::format("the datasheet at line {} derives {}; remove one of them "
                                   "(`ddmr motor` prints what the datasheet gives)",
                                   e->value_pos.line, derived));
    }
  }
  for (auto&& [k, v] : *t) {
    const std::string name(k.str());
    const auto& f = datasheet_fields();
    if (std::find(f.begin(), f.end(), name) == f.end())
      throw_unknown_key(pos_of(k.source()), kKey, name, f);
  }
  auto field = [&](const char* name, Domain d) -> std::optional<double> {
    const toml::node* n = t->get(name);
    if (!n) return std::nullopt;
    return number_at(*n, pos_of(n->source()), std::string(kKey) + "." + name, d);
  };
  auto required = [&](const char* name, Domain d) {
    const auto v = field(name, d);
    if (!v) throw InputError(e->value_pos, std::string(kKey) + "." + name, "missing key", kExample);
    return *v;
  };
  MotorDatasheet ds;
  ds.voltage = required("voltage", Domain::positive);
  ds.stall_torque = required("stall_torque", Domain::positive);
  ds.stall_current = required("stall_current", Domain::positive);
  ds.free_current = required("free_current", Domain::nonnegative);
  const auto rads = field("free_speed", Domain::positive);
  const auto rpm = field("free_speed_rpm", Domain::positive);
  if (rads && rpm) {
    throw InputError(pos_of(t->get("free_speed_rpm")->source()), std::string(kKey) + ".free_speed_rpm",
                     "cannot be given together with free_speed",
                     "free_speed (rad/s) or free_speed_rpm, not both", "both");
  }
  if (!rads && !rpm) {
    throw InputError(e->value_pos, std::string(kKey) + ".free_speed", "missing key",
                     "free_speed (rad/s) or free_speed_rpm");
  }
  ds.free_speed = rads ? *rads : rpm_to_radps(*rpm);
  if (const auto issue = datasheet_issue(ds)) {
    const toml::node* n = t->get(issue->field);
    throw InputError(n ? pos_of(n->source()) : e->value_pos, std::string(kKey) + "." + issue->field,
                     issue->problem, issue->expected, issue->got,
                     "check the datasheet's numbers (all at the motor shaft, at the one voltage)");
  }
  const DerivedMotor m = derive_motor(ds);
  s.robot.motor.resistance = m.resistance;
  s.robot.motor.torque_constant = m.torque_constant;
  s.robot.motor.back_emf_constant = m.back_emf_constant;
  s.robot.motor.coulomb_friction = m.coulomb_friction;
  // the free current holds all of the no-load friction: a preset's viscous friction would count
  // it twice, so it is 0 unless given (then it comes on top of the datasheet's)
  if (!c.find("motor.viscous_friction")) s.robot.motor.viscous_friction = 0.0;
  s.robot.motor_datasheet = ds;
}

std::string datasheet_toml(const MotorDatasheet& d) {
  return fmt::format("{{ voltage = {}, stall_torque = {}, stall_current = {}, free_speed = {}, "
                     "free_current = {} }}",
                     toml_float(d.voltage), toml_float(d.stall_torque),
                     toml_float(d.stall_current), toml_float(d.free_speed),
                     toml_float(d.free_current));
}

}  // namespace ddmr::scenario_detail
