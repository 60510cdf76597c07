// (scenario, result) => (timeseries.csv, summary.json, scenario.toml, terminal summary)
#include "ddmr/io/output.hpp"

#include <iterator>
#include <optional>
#include <sstream>
#include <tuple>
#include <utility>

#include <fmt/format.h>

#include "ddmr/scenario/toml_text.hpp"

#include "ddmr/base/text.hpp"
#include "ddmr/sim/keys.hpp"
#include "ddmr/base/error.hpp"
#include "ddmr/base/interrupt.hpp"
#include "ddmr/model/power_terms.hpp"
#include "ddmr/sim/drive_system.hpp"
#include "ddmr/base/version.hpp"

namespace ddmr {
namespace fs = std::filesystem;

std::string timeseries_header(bool with_battery) {
  std::string h;
  for (const SampleColumn& c : kSampleColumns) {
    if (!h.empty()) h += ',';
    h += c.name;
  }
  if (with_battery) {
    for (const SampleColumn& c : kBatteryColumns) {
      h += ',';
      h += c.name;
    }
  }
  return h + "\n";
}

CsvTimeseriesWriter::CsvTimeseriesWriter(const fs::path& path, bool with_battery)
    : file_(path), with_battery_(with_battery) {
  buffer_.reserve(1 << 20);
  buffer_ += timeseries_header(with_battery);
}

void CsvTimeseriesWriter::on_sample(const Sample& s) {
  // Shortest representation that reads back to the same double, one per column.
  bool first = true;
  for (const SampleColumn& c : kSampleColumns) {
    if (!first) buffer_ += ',';
    fmt::format_to(std::back_inserter(buffer_), "{}", text::csv_number(s.*c.field));
    first = false;
  }
  if (with_battery_) {
    for (const SampleColumn& c : kBatteryColumns)
      fmt::format_to(std::back_inserter(buffer_), ",{}", text::csv_number(s.*c.field));
  }
  buffer_ += '\n';
  if (buffer_.size() > (1u << 20)) flush_buffer();
}

void CsvTimeseriesWriter::flush_buffer() {
  file_.write(buffer_);
  buffer_.clear();
}

void CsvTimeseriesWriter::commit() {
  flush_buffer();
  file_.commit();
}

nlohmann::json scenario_json(const Scenario& scenario) {
  // The TOML writer is the one definition of the resolved keys; convert its document.
  const toml::table doc = parse_toml_text(scenario_to_toml(scenario), "(the resolved scenario)");
  std::ostringstream os;
  os << toml::json_formatter{doc};
  nlohmann::json j = nlohmann::json::parse(os.str());
  // A derived value that was not given is a comment in the TOML (so that it follows an edit of
  // what it derives from); the run's summary still records the value the run used.
  for (const ScenarioKey& k : scenario_key_registry()) {
    if (!k.derived || k.get == nullptr) continue;
    if (k.given != nullptr && k.given(scenario)) continue;
    if (k.written != nullptr && !k.written(scenario)) continue;
    const std::size_t dot = k.key.find('.');
    const std::string section(k.key.substr(0, dot)), name(k.key.substr(dot + 1));
    // into the sections the TOML holds values of (not the gains' section of derived values only)
    if (j.contains(section) && !j[section].empty() && !j[section].contains(name))
      j[section][name] = k.get(scenario);
  }
  for (auto it = j.begin(); it != j.end();) {
    it = it->is_object() && it->empty() ? j.erase(it) : std::next(it);
  }
  return j;
}

nlohmann::json summary_json(const Scenario& scenario, const SimulationResult& r) {
  using nlohmann::json;
  const DriveModel c = make_drive_model(scenario.robot);
  json j;
  j["ddmr_version"] = kVersion;
  j["status"] = r.ok() ? "ok" : "failed";
  if (!r.ok()) {
    j["failure"] = {{"time_s", r.failure_time_s}, {"cause", r.failure_cause}, {"hint", r.failure_hint}};
  }
  // energy.*: every field of the ledger (model/power_terms.hpp)
  const EnergySummary& e = r.energy;
  json energy = json::object();
  for (const SourceField& f : kSourceFields) energy[std::string(f.key)] = e.*f.field;
  for (const PowerTerm& t : kPowerTerms) {
    energy[std::string(t.key)] = e.*t.field;
    if (t.initial_field != nullptr) energy[std::string(t.initial_key)] = e.*t.initial_field;
  }
  energy[std::string(kBalanceResidualKey)] = e.balance_residual_J;
  j["energy"] = std::move(energy);
  const FinalState& f = r.final;
  j["final"] = {{"time_s", f.time_s},
                {"x_m", f.x_m},
                {"y_m", f.y_m},
                {"heading_rad", f.heading_rad},
                {"speed_mps", f.speed_mps},
                {"yaw_rate_radps", f.yaw_rate_radps},
                {"wheel_speed_right_radps", f.wheel_speed_right_radps},
                {"wheel_speed_left_radps", f.wheel_speed_left_radps},
                {"current_right_A", f.current_right_A},
                {"current_left_A", f.current_left_A}};
  j["peak"] = {{"current_A", r.peak.current_A},
               {"current_right_A", r.peak.current_right_A},
               {"current_left_A", r.peak.current_left_A},
               {"power_W", r.peak.power_W},
               {"regen_power_W", r.peak.regen_power_W},
               {"speed_mps", r.peak.speed_mps}};
  const IntegratorStats& st = r.solver.stats;
  // method: what ran; stepper: the integrator that ran, or that the ODE path would have used
  j["solver"] = {{"path", r.solver.exact ? "exact" : "integrator"},
                 {"method", r.solver.exact ? std::string("exact")
                                           : std::string(integrator_method_name(r.solver.method))},
                 {"stepper", std::string(integrator_method_name(r.solver.method))},
                 {"rtol", r.solver.rtol},
                 {"atol", r.solver.atol},
                 {"steps", st.steps},
                 {"rejected_steps", st.rejected_steps},
                 {"rhs_evaluations", st.rhs_evaluations},
                 {"jacobian_evaluations", st.jacobian_evaluations},
                 {"segments", st.segments},
                 {"events", st.events},
                 {"samples", r.solver.samples}};
  // why the closed form did not solve it (sim/drive_terms.hpp): the keys, and the reason
  nlohmann::json declined_by = nlohmann::json::array();
  for (std::string_view k : r.solver.declined.keys()) declined_by.push_back(std::string(k));
  j["solver"]["declined_by"] = std::move(declined_by);
  j["solver"]["declined_reason"] = r.solver.declined.reason();
  j["derived"] = {{"total_mass_kg", c.m},
                  {"yaw_inertia_kgm2", c.I},
                  {"drive_inertia_kgm2", c.Jd},
                  {"torque_constant_wheel_NmpA", c.Kt},
                  {"back_emf_constant_wheel_Vspr", c.Ke},
                  {"electrical_time_constant_s", c.L / c.R}};
  j["supply"] = {{"voltage_V", scenario.supply.voltage},
                 {"regen_efficiency", scenario.supply.regen_efficiency}};
  if (r.tracking) {
    const TrackingReport& t = *r.tracking;
    j["tracking"] = {{"max_wheel_speed_error_radps", t.max_wheel_speed_error_radps},
                     {"rms_wheel_speed_error_radps", t.rms_wheel_speed_error_radps},
                     {"final_position_error_m", t.final_position_error_m},
                     {"final_heading_error_rad", t.final_heading_error_rad},
                     {"peak_reference_wheel_speed_radps", t.peak_reference_wheel_speed_radps},
                     {"saturated_time_s", t.saturated_time_s},
                     {"saturated", t.saturated()},
                     {"kp", t.kp},
                     {"ki", t.ki}};
  }
  if (r.distance_m) j["final"]["distance_m"] = *r.distance_m;
  if (r.battery) {
    const BatteryReport& b = *r.battery;
    j["battery"] = {{"initial_soc", b.initial_soc},
                    {"soc_final", b.soc_final},
                    {"charge_Ah", b.charge_Ah},
                    {"chemical_energy_J", b.chemical_energy_J},
                    {"terminal_energy_J", b.terminal_energy_J},
                    {"loss_J", b.loss_J},
                    {"r0_loss_J", b.r0_loss_J},
                    {"rc_loss_J", b.rc_loss_J},
                    {"coulombic_loss_J", b.coulombic_loss_J},
                    {"rc_stored_J", b.rc_stored_J},
                    {"charge_limited_J", b.charge_limited_J},
                    {"min_voltage_V", b.min_voltage_V},
                    {"cutoff_time_s", b.cutoff_time_s ? nlohmann::json(*b.cutoff_time_s)
                                                      : nlohmann::json(nullptr)},
                    {"cutoff_reason", !b.cutoff_time_s ? nlohmann::json(nullptr)
                                      : nlohmann::json(b.emptied ? "empty" : "cutoff_voltage")},
                    {"balance_residual_J", b.balance_residual_J},
                    {"bus_residual_J", b.bus_residual_J}};
  }
  if (r.power_train) {
    j["power_train"] = {{"current_limited_s", r.power_train->current_limited_s},
                        {"current_limited", r.power_train->limited()},
                        {"events", r.power_train->events}};
  }
  j["scenario_file"] = scenario.source;
  j["parameters"] = scenario_json(scenario);
  return j;
}

std::string saturation_warning(const SimulationResult& r) {
  std::string limit;
  if (r.power_train && r.power_train->limited()) {
    limit = fmt::format("warning: the driver held a motor current at driver.current_limit for "
                        "{:.4g} s: the motors gave less torque than the inputs ask, and the "
                        "energies are those of the motion the robot made\n",
                        r.power_train->current_limited_s);
  }
  if (!r.tracking || !r.tracking->saturated()) return limit;
  const TrackingReport& t = *r.tracking;
  // on a battery the limit is the pack's terminal voltage, not supply.voltage
  const std::string at = r.battery ? fmt::format("the pack's terminal voltage (lowest {:.4g} V)",
                                                 r.battery->min_voltage_V)
                                   : fmt::format("the supply voltage ({:g} V)", t.supply_voltage);
  return limit +
         fmt::format("warning: the motors sat at {} for {:.4g} s: the profile asks more than the "
                     "{} gives, so the robot does not follow it (max wheel-speed error {:.3g} "
                     "rad/s, final position error {:.3g} m)\n",
                     at, t.saturated_time_s, r.battery ? "pack" : "supply",
                     t.max_wheel_speed_error_radps, t.final_position_error_m);
}

std::string human_summary(const SimulationResult& r, double regen_efficiency, bool regeneration) {
  if (!r.ok()) return fmt::format("integration failed: {}\n  hint: {}\n", r.failure_cause, r.failure_hint);
  const EnergySummary& e = r.energy;
  const IntegratorStats& st = r.solver.stats;
  std::string s;
  s += fmt::format("energy  net {:.6g} J   drawn {:.6g} J   returned {:.6g} J   (right {:.6g} J, left {:.6g} J)\n",
                   e.net_J, e.drawn_J, e.returned_J, e.right_J, e.left_J);
  if (!regeneration) {
    // driver.regeneration = false: the brake resistor takes what the motors return
    s += fmt::format("        from the source {:.6g} J: drawn (driver.regeneration = false: nothing "
                     "returns to the supply)\n",
                     e.source_J);
  } else {
    s += fmt::format("        from the source {:.6g} J: drawn - {:g} x returned "
                     "(supply.regen_efficiency {:g}; net assumes all of the returned energy is "
                     "recovered)\n",
                     e.source_J, regen_efficiency, regen_efficiency);
  }
  if (e.bus_J != e.net_J) {
    s += fmt::format("        bus {:.6g} J = net + electronics {:.6g} J + brake resistor {:.6g} J\n",
                     e.bus_J, e.electronics_J, e.brake_loss_J);
  }
  // the ledger's terms that have a terminal label, then the residual
  s += "losses  ";
  for (const PowerTerm& t : kPowerTerms) {
    if (t.human.empty()) continue;
    // a stored term's change; the power train's terms only where they are not 0
    const double v = t.initial_field != nullptr && t.id != "kinetic"
                         ? e.*t.field - e.*t.initial_field
                         : e.*t.field;
    if (t.figure_always || v != 0.0) s += fmt::format("{} {:.6g} J   ", t.human, v);
  }
  s += fmt::format("balance residual {:.3g} J\n", e.balance_residual_J);
  if (r.battery) {
    const BatteryReport& b = *r.battery;
    s += fmt::format("battery soc {:.6g} -> {:.6g}   {:.6g} Ah   chemical {:.6g} J   loss {:.6g} J   "
                     "min {:.6g} V   cutoff {}\n",
                     b.initial_soc, b.soc_final, b.charge_Ah, b.chemical_energy_J, b.loss_J,
                     b.min_voltage_V,
                     b.cutoff_time_s ? fmt::format("at {:.6g} s", *b.cutoff_time_s) : "none");
  }
  s += fmt::format("final   t {:.6g} s   x {:.6g} m   y {:.6g} m   heading {:.6g} rad   speed {:.6g} m/s\n",
                   r.final.time_s, r.final.x_m, r.final.y_m, r.final.heading_rad, r.final.speed_mps);
  s += fmt::format("peak    current {:.6g} A   power {:.6g} W   regeneration {:.6g} W\n",
                   r.peak.current_A, r.peak.power_W, r.peak.regen_power_W);
  if (r.tracking) {
    const TrackingReport& t = *r.tracking;
    s += fmt::format("speed control  max wheel-speed error {:.3g} rad/s (RMS {:.3g}) of a {:.4g} rad/s "
                     "peak; final position error {:.3g} m; kp {:.4g} V/(rad/s), ki {:.4g} V/rad\n",
                     t.max_wheel_speed_error_radps, t.rms_wheel_speed_error_radps,
                     t.peak_reference_wheel_speed_radps, t.final_position_error_m, t.kp, t.ki);
  }
  const std::string events =
      st.events > 0 ? fmt::format(", {} mode change{}", st.events, st.events == 1 ? "" : "s") : "";
  if (r.solver.exact) {
    s += fmt::format("solver  exact (closed form, piecewise-linear dynamics): {} input interval{}{}, "
                     "{} rows\n",
                     st.segments, st.segments == 1 ? "" : "s", events, r.solver.samples);
  } else {
    s += fmt::format("solver  {} rtol {:g}: {} steps ({} rejected), {} rhs evaluations{}, {} rows\n",
                     integrator_method_name(r.solver.method), r.solver.rtol, st.steps,
                     st.rejected_steps, st.rhs_evaluations, events, r.solver.samples);
    if (r.solver.declined.declined())
      s += fmt::format("        closed form declined: {}\n", r.solver.declined.reason());
  }
  return s;
}

namespace {

/// An interrupt that arrived after the last step but before the first rename still cancels the
/// outputs; once the renames have begun they finish (the handler only records the signal).
void mark_if_interrupted(SimulationResult& r) {
  if (interrupt_signal() == 0) return;
  r.status = IntegrationStatus::interrupted;
  r.failure_time_s = r.final.time_s;
  r.failure_cause = fmt::format("interrupted at t = {:.9g} s", r.final.time_s);
  r.failure_hint = "the run was stopped before its outputs were written";
}

/// Passes each row to two sinks; the wheel motion too, when either wants it (each sink gets the
/// call it asked for).
class TeeSink : public SampleSink {
 public:
  TeeSink(SampleSink& a, SampleSink* b) : a_(a), b_(b) {}
  void on_sample(const Sample& s) override {
    a_.on_sample(s);
    if (b_ != nullptr) b_->on_sample(s);
  }
  bool wants_motion() const override {
    return a_.wants_motion() || (b_ != nullptr && b_->wants_motion());
  }
  void on_sample_with_motion(const Sample& s, const WheelMotion& w) override {
    pass(a_, s, w);
    if (b_ != nullptr) pass(*b_, s, w);
  }

 private:
  static void pass(SampleSink& sink, const Sample& s, const WheelMotion& w) {
    if (sink.wants_motion()) {
      sink.on_sample_with_motion(s, w);
    } else {
      sink.on_sample(s);
    }
  }

  SampleSink& a_;
  SampleSink* b_;
};

}  // namespace

SimulationResult simulate_to_dir(const Scenario& scenario, const fs::path& dir, SampleSink* also,
                                 bool write_timeseries) {
  prepare_output_dir(dir);
  std::optional<CsvTimeseriesWriter> csv;
  if (write_timeseries) csv.emplace(dir / "timeseries.csv", scenario.battery.has_value());
  RunOptions options;
  options.stop = &interrupt_requested;  // a SIGINT or SIGTERM stops the run (base/interrupt.hpp)
  // summary only: no output clock (rows at t = 0 and at the end), as a sweep's runs; a
  // speed-controlled run keeps it, since its tracking error is measured at the rows
  options.output_clock = write_timeseries || also != nullptr || scenario.motion.has_value();
  SimulationResult r;
  if (csv) {
    TeeSink tee(*csv, also);
    r = simulate(scenario, &tee, options);
  } else {
    r = simulate(scenario, also, options);
  }
  if (r.ok()) mark_if_interrupted(r);
  if (!r.ok()) return r;  // the writer's destructor removes its temporary file
  // Prepare everything before the first rename, so a failure leaves no mixed set behind.
  const std::string summary = summary_json(scenario, r).dump(2) + "\n";
  const std::string toml = scenario_to_toml(scenario);
  AtomicFile summary_file(dir / "summary.json");
  summary_file.write(summary);
  AtomicFile scenario_file(dir / "scenario.toml");
  scenario_file.write(toml);
  if (csv) csv->commit();
  summary_file.commit();
  scenario_file.commit();
  return r;
}

}  // namespace ddmr

namespace ddmr {

std::string compare_header() {
  std::string h;
  for (const CompareColumn& c : kCompareColumns) {
    if (!h.empty()) h += ',';
    h += c.name;
  }
  return h + "\n";
}

namespace {

/// Streams comparison rows into a CSV file; it appears on commit().
class CsvCompareWriter : public CompareSink {
 public:
  explicit CsvCompareWriter(const fs::path& path) : file_(path) {
    buffer_.reserve(1 << 20);
    buffer_ += compare_header();
  }
  void on_row(const CompareRow& r) override {
    bool first = true;
    for (const CompareColumn& c : kCompareColumns) {
      if (!first) buffer_ += ',';
      fmt::format_to(std::back_inserter(buffer_), "{}", text::csv_number(c.value(r)));
      first = false;
    }
    buffer_ += '\n';
    if (buffer_.size() > (1u << 20)) {
      file_.write(buffer_);
      buffer_.clear();
    }
  }
  void commit() {
    file_.write(buffer_);
    buffer_.clear();
    file_.commit();
  }

 private:
  AtomicFile file_;
  std::string buffer_;
};

nlohmann::json model_json(const ModelEnergy& m) {
  nlohmann::json j = {{"net_J", m.net_J},           {"drawn_J", m.drawn_J},
                      {"returned_J", m.returned_J}, {"source_J", m.source_J},
                      {"peak_power_W", m.peak_power_W}, {"peak_current_A", m.peak_current_A},
                      {"acceleration_J", m.acceleration_J}};
  if (m.pack) {
    const PackEnergy& p = *m.pack;
    j["pack"] = {{"chemical_J", p.chemical_J},
                 {"loss_J", p.loss_J},
                 {"soc_final", p.soc_final},
                 {"min_voltage_V", p.min_voltage_V},
                 {"cutoff_time_s", p.cutoff_time_s ? nlohmann::json(*p.cutoff_time_s) : nlohmann::json()}};
  }
  return j;
}

nlohmann::json difference_json(const ModelEnergy& a, const ModelEnergy& b) {
  auto pct = [](double x, double ref) { return ref != 0.0 ? 100.0 * x / ref : 0.0; };
  return {{"net_J", a.net_J - b.net_J},
          {"net_percent", pct(a.net_J - b.net_J, b.net_J)},
          {"drawn_J", a.drawn_J - b.drawn_J},
          {"drawn_percent", pct(a.drawn_J - b.drawn_J, b.drawn_J)},
          {"returned_J", a.returned_J - b.returned_J},
          {"source_J", a.source_J - b.source_J},
          {"source_percent", pct(a.source_J - b.source_J, b.source_J)}};
}

}  // namespace

nlohmann::json compare_summary_json(const Scenario& scenario, const CompareResult& r) {
  nlohmann::json j;
  j["ddmr_version"] = kVersion;
  j["status"] = r.ok() ? "ok" : "failed";
  j["protocol"] = compare_protocol_name(r.protocol);
  j["models"] = {{"full", model_json(r.full_model)},
                 {"mixed", model_json(r.mixed_model)},
                 {"motor", model_json(r.motor_model)}};
  j["models"]["mixed"]["profile_beyond_supply"] = r.profile_beyond_supply();
  j["models"]["motor"]["profile_beyond_supply"] = r.profile_beyond_supply();
  j["differences"] = {{"mixed_minus_full", difference_json(r.mixed_model, r.full_model)},
                      {"motor_minus_full", difference_json(r.motor_model, r.full_model)},
                      {"motor_minus_mixed", difference_json(r.motor_model, r.mixed_model)}};
  j["acceleration_end_s"] = r.acceleration_end_s;
  j["max_mixed_power_error_relative"] = r.max_mixed_power_error_relative;
  j["full_quadrature_error_J"] = r.full_quadrature_error_J;
  j["full_at_rest_J"] = r.full_at_rest_J;
  j["rows"] = r.rows;
  j["full_run"] = summary_json(scenario, r.full);
  return j;
}

std::string compare_human_summary(const CompareResult& r, double regen_efficiency) {
  if (!r.ok()) return human_summary(r.full, regen_efficiency);
  std::string s = fmt::format("protocol {}; acceleration phase ends at {:.4g} s\n",
                              compare_protocol_name(r.protocol), r.acceleration_end_s);
  const bool unreachable = r.profile_beyond_supply();
  s += "model   net J       drawn J     returned J  source J    peak W      acceleration J\n";
  // the mixed and motor rows of a profile the supply cannot drive carry a mark (*)
  for (const auto& [name, m, marked] :
       {std::tuple{"full", &r.full_model, false}, std::tuple{"mixed", &r.mixed_model, unreachable},
        std::tuple{"motor", &r.motor_model, unreachable}}) {
    const std::string shown = std::string(name) + (marked ? "*" : "");
    s += fmt::format("{:<7} {:<11.6g} {:<11.6g} {:<11.6g} {:<11.6g} {:<11.5g} {:.6g}\n", shown, m->net_J,
                     m->drawn_J, m->returned_J, m->source_J, m->peak_power_W, m->acceleration_J);
  }
  s += fmt::format("source J: drawn - {:g} x returned (supply.regen_efficiency); net J assumes all of "
                   "the returned energy is recovered\n",
                   regen_efficiency);
  if (r.full_model.pack) {
    // each model's bus power (motors, electronics, brake) through the same pack
    s += "pack    chemical J  loss J      final SoC   lowest V\n";
    for (const auto& [name, m] : {std::pair{"full", &r.full_model}, std::pair{"mixed", &r.mixed_model},
                                  std::pair{"motor", &r.motor_model}}) {
      if (!m->pack) continue;
      const PackEnergy& p = *m->pack;
      s += fmt::format("{:<7} {:<11.6g} {:<11.4g} {:<11.6g} {:.5g}{}\n", name, p.chemical_J, p.loss_J,
                       p.soc_final, p.min_voltage_V,
                       p.cutoff_time_s ? fmt::format("  (cutoff at {:.4g} s)", *p.cutoff_time_s) : "");
    }
  }
  if (unreachable) {
    s += "* the supply cannot drive this profile (the full model's motors sat at the supply "
         "voltage): the mixed and motor energies are those of a motion the robot does not make\n";
  }
  auto pct = [](double a, double b) { return b != 0.0 ? 100.0 * (a - b) / b : 0.0; };
  s += fmt::format("mixed - full: {:+.4g} J ({:+.3g} %); motor - full: {:+.4g} J ({:+.3g} %)\n",
                   r.mixed_model.net_J - r.full_model.net_J, pct(r.mixed_model.net_J, r.full_model.net_J),
                   r.motor_model.net_J - r.full_model.net_J, pct(r.motor_model.net_J, r.full_model.net_J));
  if (r.full.tracking) {
    const TrackingReport& t = *r.full.tracking;
    s += fmt::format("speed control: max wheel-speed error {:.3g} rad/s, final position error {:.3g} m\n",
                     t.max_wheel_speed_error_radps, t.final_position_error_m);
  }
  return s;
}

CompareResult compare_to_dir(const Scenario& scenario, const fs::path& dir,
                             bool write_timeseries) {
  prepare_output_dir(dir);
  std::optional<CsvCompareWriter> csv;
  if (write_timeseries) csv.emplace(dir / "timeseries.csv");
  RunOptions options;
  options.stop = &interrupt_requested;
  // the mixed and motor models are costed over the rows, so the rows are computed either way
  CompareResult r = compare_models(scenario, csv ? &*csv : nullptr, options);
  if (r.ok()) mark_if_interrupted(r.full);
  if (!r.ok()) return r;
  const std::string summary = compare_summary_json(scenario, r).dump(2) + "\n";
  AtomicFile summary_file(dir / "summary.json");
  summary_file.write(summary);
  AtomicFile scenario_file(dir / "scenario.toml");
  scenario_file.write(scenario_to_toml(scenario));
  if (csv) csv->commit();
  summary_file.commit();
  scenario_file.commit();
  return r;
}

}  // namespace ddmr
