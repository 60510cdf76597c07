// The power-term ledger: its entries, the quadrature states it generates, the one balance residual.
#include <stdexcept>
#include <vector>
#include "ddmr/model/power_terms.hpp"

#include <cmath>
#include <set>
#include <string>

#include <gtest/gtest.h>

namespace ddmr {
namespace {

TEST(PowerTerms, KeysAreTheSummaryNamesAndUnique) {
  std::set<std::string_view> keys;
  for (const SourceField& f : kSourceFields) {
    EXPECT_TRUE(keys.insert(f.key).second) << f.key;
    EXPECT_EQ(f.unit, "J");
    EXPECT_EQ(f.balance_sign, f.key == "net_J" ? 1 : 0) << f.key;  // E_net is the supply side
  }
  for (const PowerTerm& t : kPowerTerms) {
    EXPECT_TRUE(keys.insert(t.key).second) << t.key;
    if (!t.initial_key.empty()) {
      EXPECT_TRUE(keys.insert(t.initial_key).second);
    }
    EXPECT_EQ(t.unit, "J");
    EXPECT_EQ(t.kind == TermKind::dissipated, t.power != nullptr) << t.id;
    if (t.kind != TermKind::dissipated) {
      EXPECT_EQ(t.partials, nullptr) << t.id;
    }
    EXPECT_EQ(t.kind == TermKind::stored, t.stored != nullptr) << t.id;
  }
  for (const char* k : {"copper_loss_J", "friction_loss_J", "conversion_mismatch_J",
                        "kinetic_final_J", "kinetic_initial_J", "magnetic_final_J", "net_J",
                        "drawn_J", "returned_J", "source_J", "coulomb_loss_J", "gear_loss_J",
                        "rolling_loss_J", "driver_loss_J", "potential_initial_J",
                        "potential_final_J", "electronics_J", "brake_loss_J", "bus_J"}) {
    EXPECT_EQ(keys.count(k), 1u) << k;
  }
  EXPECT_EQ(kDissipatedTermCount, 9u);
  EXPECT_EQ(dissipated_index("copper"), 0u);
  EXPECT_EQ(dissipated_index("kinetic"), kDissipatedTermCount);  // a stored term has no state
}

// The speed-controlled exact path sums the quadratics over a run and calls each term once
// (sim/exact_control.cpp): that is the sum of the per-interval calls only if every exact term is
// linear in them for one gear factor. Each term, every coefficient non-zero, both brake settings:
// f(q1 + q2) = f(q1) + f(q2) and f(a q) = a f(q), to the rounding of a few products (1e-14).
TEST(PowerTerms, ExactTermsAreLinearInTheQuadratics) {
  for (bool regen : {true, false}) {
    DriveModel c;
    c.Rm = 0.71;
    c.Rd = 0.13;
    c.Kt = 0.0233 * 19.7;
    c.Ke = 0.0241 * 19.7;
    c.Bm = 3.1e-4;
    c.tau_c = 0.021;
    c.tau_rr = 0.017;
    c.electronics = 5.3;
    c.regeneration = regen;
    ModeQuadratics q1, q2, sum, scaled;
    q1 = {2.5, -1.25, 40.0, 7.0, 0.8, 0.05, 0.3};
    q2 = {0.75, 3.5, 12.0, 2.0, 0.8, 0.02, 0.9};
    sum = {q1.ii + q2.ii, q1.iw + q2.iw, q1.ww + q2.ww, q1.w_abs + q2.w_abs, 0.8,
           q1.duration + q2.duration, q1.bus_returned + q2.bus_returned};
    const double a = 3.0;
    scaled = {a * q1.ii, a * q1.iw, a * q1.ww, a * q1.w_abs, 0.8, a * q1.duration,
              a * q1.bus_returned};
    int checked = 0;
    for (const PowerTerm& t : kPowerTerms) {
      if (t.exact == nullptr) continue;
      const double f1 = t.exact(c, q1), f2 = t.exact(c, q2);
      const double scale = std::abs(f1) + std::abs(f2) + 1e-300;
      EXPECT_NEAR(t.exact(c, sum), f1 + f2, 1e-14 * scale) << t.id << " regen " << regen;
      EXPECT_NEAR(t.exact(c, scaled), a * f1, 1e-14 * a * std::abs(f1) + 1e-300) << t.id;
      // and no constant part: the run's sums of an empty run are 0
      ModeQuadratics zero;
      zero.gear_factor = 0.8;
      EXPECT_EQ(t.exact(c, zero), 0.0) << t.id;
      ++checked;
    }
    EXPECT_EQ(checked, static_cast<int>(kDissipatedTermCount));
  }
}

TEST(PowerTerms, BalanceResidualIsNetMinusEveryTerm) {
  EnergySummary e;
  e.net_J = 100.0;
  e.copper_loss_J = 60.0;
  e.friction_loss_J = 20.0;
  e.conversion_mismatch_J = 1.0;
  e.kinetic_initial_J = 2.0;
  e.kinetic_final_J = 16.0;
  e.magnetic_final_J = 0.5;
  // 100 - (60 + 20 + 1 + (16 - 2) + 0.5): all exact in binary
  EXPECT_EQ(balance_residual(e), 4.5);
  // the power train's terms: 4.5 - (0.5 + 1 + 0.25 + 0.125 + (3 - 1)) = 0.625
  e.coulomb_loss_J = 0.5;
  e.gear_loss_J = 1.0;
  e.rolling_loss_J = 0.25;
  e.driver_loss_J = 0.125;
  e.potential_initial_J = 1.0;
  e.potential_final_J = 3.0;
  EXPECT_EQ(balance_residual(e), 0.625);
  // the bus side is outside E_net: electronics and the brake resistor change nothing
  e.electronics_J = 7.0;
  e.brake_loss_J = 3.0;
  EXPECT_EQ(balance_residual(e), 0.625);
  EXPECT_EQ(balance_equation(),
            "net = copper + friction + mismatch + coulomb + gear + rolling + driver + ΔE_kinetic + "
            "ΔE_potential + ΔE_magnetic");
}

TEST(PowerTerms, PowerTrainPowersAreTheirClosedForms) {
  RobotParams p = find_preset("p3dx")->robot;
  p.gear_ratio = 2.0;
  p.motor.coulomb_friction = 0.05;
  p.gear_efficiency = 0.8;
  p.gear_backdrive_efficiency = 0.5;
  p.rolling_resistance = 0.02;
  p.driver.resistance = 0.1;
  p.driver.regeneration = false;
  p.electronics_power = 4.0;
  const DriveModel c = make_drive_model(p);
  EXPECT_DOUBLE_EQ(c.R, p.motor.resistance + 0.1);
  EXPECT_DOUBLE_EQ(c.tau_c, 2.0 * 0.05);  // referred: n tau_c
  // tau_rr = r C_rr f m g / 2 on flat ground
  EXPECT_DOUBLE_EQ(c.tau_rr, c.r * 0.02 * c.m * kGravity_mps2 / 2.0);
  const DriveInstant s{3.0, -2.0, 5.0, 1.0, 12.0, -6.0, 4.0};
  auto term = [](std::string_view id) -> const PowerTerm& {
    for (const PowerTerm& t : kDissipatedTerms)
      if (t.id == id) return t;
    throw std::logic_error("no term");
  };
  EXPECT_DOUBLE_EQ(term("copper").power(c, s), c.Rm * 26.0);
  EXPECT_DOUBLE_EQ(term("driver").power(c, s), 0.1 * 26.0);
  EXPECT_DOUBLE_EQ(term("coulomb").power(c, s), c.tau_c * (3.0 + 2.0));
  EXPECT_DOUBLE_EQ(term("rolling").power(c, s), c.tau_rr * (3.0 + 2.0));
  EXPECT_DOUBLE_EQ(term("electronics").power(c, s), 4.0);
  // right: T_m = K_t' 5 - B' 3 - tau_c' > 0 with w > 0: the motor drives, (1 - eta_f) T_m w;
  // left: T_m = K_t' 1 + 2 B' + tau_c' > 0 with w < 0: the wheel drives, (1/eta_b - 1) |T_m w|
  const double TmR = c.Kt * 5.0 - c.Bm * 3.0 - c.tau_c;
  const double TmL = c.Kt * 1.0 + c.Bm * 2.0 + c.tau_c;
  ASSERT_GT(TmR, 0.0);
  EXPECT_NEAR(term("gear").power(c, s), 0.2 * TmR * 3.0 + (1.0 / 0.5 - 1.0) * TmL * 2.0, 1e-12);
  // P_bus = 12 * 5 - 6 * 1 + 4 > 0: nothing to brake; reversed, the brake takes -P_bus
  EXPECT_EQ(term("brake").power(c, s), 0.0);
  const DriveInstant back{3.0, -2.0, -5.0, 1.0, 12.0, -6.0, 4.0};
  EXPECT_DOUBLE_EQ(term("brake").power(c, back), -(12.0 * -5.0 - 6.0 + 4.0));
}

TEST(PowerTerms, ATermWithoutPartialsNeverMeetsTheClosedJacobian) {
  // the analytic Jacobian skips a term without partials; it must then be constant or inactive
  // wherever that Jacobian is used (DriveSystem: not hybrid and with regeneration)
  std::vector<RobotParams> models;
  const RobotParams base = find_preset("p3dx")->robot;
  models.push_back(base);
  for (int k = 0; k < 8; ++k) {
    RobotParams p = base;
    switch (k) {
      case 0: p.motor.coulomb_friction = 0.1; break;
      case 1: p.gear_efficiency = 0.9; break;
      case 2: p.rolling_resistance = 0.01; break;
      case 3: p.terrain.slope = 0.05; break;
      case 4: p.driver.current_limit = 2.0; break;
      case 5: p.driver.regeneration = false; break;
      case 6: p.electronics_power = 3.0; break;
      case 7: p.driver.resistance = 0.2; break;
    }
    models.push_back(p);
  }
  for (const RobotParams& p : models) {
    const DriveModel c = make_drive_model(p);
    const bool closed_jacobian = !c.is_hybrid() && c.regeneration;
    for (const PowerTerm& t : kDissipatedTerms) {
      if (t.partials != nullptr || !closed_jacobian || !t.is_active(c)) continue;
      EXPECT_EQ(t.id, "electronics") << "an active term without partials: " << t.id;
    }
  }
}

TEST(PowerTerms, PowersAreTheModelsLossesAndExactIntegralsMatch) {
  const DriveModel c = make_drive_model(find_preset("p3dx")->robot);
  const DriveInstant s{3.0, 2.0, 5.0, -1.0, 12.0, 6.0};
  EXPECT_DOUBLE_EQ(kDissipatedTerms[0].power(c, s), c.Rm * (25.0 + 1.0));
  EXPECT_DOUBLE_EQ(kDissipatedTerms[1].power(c, s), c.Bm * (9.0 + 4.0));
  EXPECT_EQ(kDissipatedTerms[2].power(c, s), 0.0);  // K_t = K_e on the P3-DX
  // constant i and w over 1 s: the exact integral equals the power
  const ModeQuadratics q{25.0, 15.0, 9.0};
  const DriveInstant one{3.0, 0.0, 5.0, 0.0, 0.0, 0.0};
  for (const PowerTerm& t : kDissipatedTerms) {
    if (!t.is_active(c)) continue;  // the power train's terms are off on the paper's P3-DX
    ASSERT_TRUE(t.exact_supported());
    EXPECT_DOUBLE_EQ(t.exact(c, q), t.power(c, one)) << t.id;
  }
  EXPECT_EQ(first_term_without_exact(c), nullptr);
}

}  // namespace
}  // namespace ddmr
