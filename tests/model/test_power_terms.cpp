// The power-term ledger: its entries, the quadrature states it generates, the one balance residual.
#include "ddmr/model/power_terms.hpp"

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
    EXPECT_EQ(t.kind == TermKind::dissipated, t.partials != nullptr) << t.id;
    EXPECT_EQ(t.kind == TermKind::stored, t.stored != nullptr) << t.id;
  }
  for (const char* k : {"copper_loss_J", "friction_loss_J", "conversion_mismatch_J",
                        "kinetic_final_J", "kinetic_initial_J", "magnetic_final_J", "net_J",
                        "drawn_J", "returned_J", "source_J"}) {
    EXPECT_EQ(keys.count(k), 1u) << k;
  }
  EXPECT_EQ(kDissipatedTermCount, 3u);
  EXPECT_EQ(dissipated_index("copper"), 0u);
  EXPECT_EQ(dissipated_index("kinetic"), kDissipatedTermCount);  // a stored term has no state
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
  EXPECT_EQ(balance_equation(),
            "net = copper + friction + mismatch + ΔE_kinetic + ΔE_magnetic");
}

TEST(PowerTerms, PowersAreTheModelsLossesAndExactIntegralsMatch) {
  const DriveModel c = make_drive_model(find_preset("p3dx")->robot);
  const DriveInstant s{3.0, 2.0, 5.0, -1.0, 12.0, 6.0};
  EXPECT_DOUBLE_EQ(kDissipatedTerms[0].power(c, s), c.R * (25.0 + 1.0));
  EXPECT_DOUBLE_EQ(kDissipatedTerms[1].power(c, s), c.Bm * (9.0 + 4.0));
  EXPECT_EQ(kDissipatedTerms[2].power(c, s), 0.0);  // K_t = K_e on the P3-DX
  // constant i and w over 1 s: the exact integral equals the power
  const ModeQuadratics q{25.0, 15.0, 9.0};
  const DriveInstant one{3.0, 0.0, 5.0, 0.0, 0.0, 0.0};
  for (const PowerTerm& t : kDissipatedTerms) {
    ASSERT_TRUE(t.exact_supported());
    EXPECT_DOUBLE_EQ(t.exact(c, q), t.power(c, one)) << t.id;
  }
  EXPECT_EQ(first_term_without_exact(c), nullptr);
}

}  // namespace
}  // namespace ddmr
