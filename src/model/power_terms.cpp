// (EnergySummary, DriveModel) => (balance residual, balance text, exact-path support)
#include "ddmr/model/power_terms.hpp"

namespace ddmr {

double balance_residual(const EnergySummary& e) {
  // E_net = sum of the dissipated terms + sum of the stored terms' changes
  return balance_residual(e.net_J, [&e](const PowerTerm& t) {
    const double final_value = e.*t.field;
    return t.initial_field != nullptr ? final_value - e.*t.initial_field : final_value;
  });
}

std::string balance_equation() {
  std::string s = "net =";
  bool first = true;
  for (const PowerTerm& t : kPowerTerms) {
    if (t.balance_sign == 0) continue;  // bus side, outside E_net
    s += first ? " " : (t.balance_sign < 0 ? " + " : " - ");
    s += t.balance_symbol;
    first = false;
  }
  return s;
}

const PowerTerm* first_term_without_exact(const DriveModel& c) {
  for (const PowerTerm& t : kPowerTerms) {
    if (t.is_active(c) && !t.exact_supported()) return &t;
  }
  return nullptr;
}

}  // namespace ddmr
