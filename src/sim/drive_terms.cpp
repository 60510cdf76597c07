// (Scenario, DriveModel, a closed form's scope) => (the terms that decline it, by their keys)
#include "ddmr/sim/drive_terms.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <vector>
#include <type_traits>

namespace ddmr {

// a batch of declined runs must not allocate per run (tests/sim: Batch.NoAllocationPerRunOnceWarm)
static_assert(std::is_trivially_copyable_v<SolverDecline>);

const DriveTerm& drive_term(std::string_view id) {
  for (const DriveTerm& t : kDriveTerms) {
    if (t.id == id) return t;
  }
  std::abort();  // an id that is not declared: a programming error
}

void SolverDecline::add_key(std::string_view k) {
  if (k.empty() || key_count == kMaxKeys) return;
  for (std::size_t n = 0; n < key_count; ++n) {
    if (key_list[n] == k) return;
  }
  key_list[key_count++] = k;
}

std::string SolverDecline::reason() const {
  if (!declined()) return {};
  auto joined = [](auto first, auto last) {
    std::string out;
    for (auto it = first; it != last; ++it) out += (out.empty() ? "" : ", ") + std::string(*it);
    return out;
  };
  if (term_count > 0) {
    // one group per why, in the order each why first appears; each group names its terms' keys
    std::string out;
    std::array<bool, kDriveTerms.size()> done{};
    for (std::size_t n = 0; n < term_count; ++n) {
      if (done[n]) continue;
      std::vector<std::string_view> words, keys;
      for (std::size_t m = n; m < term_count; ++m) {
        if (term_why[m] != term_why[n]) continue;
        done[m] = true;
        words.push_back(terms[m]->what);
        for (std::string_view k : terms[m]->keys) {
          if (!k.empty()) keys.push_back(k);
        }
      }
      if (!out.empty()) out += "; ";
      out += joined(words.begin(), words.end()) + " (" + joined(keys.begin(), keys.end()) +
             "): " + std::string(term_why[n]);
    }
    return out;
  }
  std::string body;
  switch (value_count) {
    case 0: body = std::string(text); break;
    case 1: body = fmt::format(fmt::runtime(text), values[0]); break;
    case 2: body = fmt::format(fmt::runtime(text), values[0], values[1]); break;
    default: body = fmt::format(fmt::runtime(text), values[0], values[1], values[2]); break;
  }
  const auto keys_end = key_list.begin() + static_cast<std::ptrdiff_t>(key_count);
  return key_count > 0 ? body + " (" + joined(key_list.begin(), keys_end) + ")" : body;
}

namespace {

void add_term_keys(SolverDecline& d, const DriveTerm& t) {
  for (std::string_view k : t.keys) d.add_key(k);
}

void set_values(SolverDecline& d, std::initializer_list<double> values) {
  for (double v : values) {
    if (d.value_count < d.values.size()) d.values[d.value_count++] = v;
  }
}

}  // namespace

SolverDecline terms_declining(const ClosedFormScope& scope, const Scenario& s, const DriveModel& c) {
  SolverDecline d;
  for (const DriveTerm& t : kDriveTerms) {
    if (scope.takes(t) || !t.active(s, c)) continue;
    add_term_keys(d, t);
    const std::string_view why = scope.why(t);
    d.terms[d.term_count] = &t;
    d.term_why[d.term_count++] = why;
    if (d.text.empty()) d.text = why;
  }
  return d;
}

SolverDecline first_condition(const SolverCondition* conditions, std::size_t n, const Scenario& s,
                              const DriveModel& c) {
  SolverDecline d;
  for (std::size_t m = 0; m < n; ++m) {
    const SolverCondition& k = conditions[m];
    if (!k.applies(s, c)) continue;
    for (std::string_view key : k.keys) d.add_key(key);
    d.text = k.reason;
    break;
  }
  return d;
}

SolverDecline condition_decline_at(std::string_view format, std::initializer_list<double> values,
                                   std::initializer_list<std::string_view> keys) {
  SolverDecline d;
  for (std::string_view k : keys) d.add_key(k);
  d.text = format;
  set_values(d, values);
  return d;
}

SolverDecline run_decline(std::string_view format, std::initializer_list<double> values,
                          const Scenario& s, const DriveModel& c,
                          std::initializer_list<std::string_view> ids) {
  SolverDecline d;
  for (const DriveTerm& t : kDriveTerms) {
    for (std::string_view id : ids) {
      if (t.id == id && t.active(s, c)) add_term_keys(d, t);
    }
  }
  d.text = format;
  set_values(d, values);
  return d;
}

}  // namespace ddmr
