// `ddmr help KEY` and `ddmr help` (issue 10 item 12): every key's unit, domain, default, whether
// it is derived and its documentation line, from the key registry; an unknown key is bad input
// (exit 2) in the one message format, with a did-you-mean.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <string>

#include "test_support.hpp"

#include "ddmr/sim/keys.hpp"

namespace ddmr {
namespace {

using testing::CliRun;

/// `ddmr ARGS`, run in the source folder (testing::run_ddmr).
CliRun ddmr(const std::string& args, bool with_stderr = true) {
  return testing::run_ddmr(args, with_stderr);
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(Help, AKeyShowsItsUnitDomainDefaultDerivationAndDoc) {
  const CliRun r = ddmr("help chassis.inertia");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out,
            "chassis.inertia (I_c): I_c, kg*m^2, yaw, about its centre of mass (>= 0)\n"
            "  unit      kg·m²\n"
            "  domain    >= 0\n"
            "  default   0.17012666666666665 (preset p3dx)\n"
            "  derived   yes, when not given: m_c (0.44^2 + 0.38^2) / 12, the P3-DX's 0.44 m x "
            "0.38 m box, uniform\n");
  const CliRun m = ddmr("help motor.resistance");
  ASSERT_EQ(m.code, 0) << m.out;
  EXPECT_TRUE(contains(m.out, "  unit      ohm\n  domain    > 0\n  default   0.7 (preset p3dx)\n"
                              "  derived   no\n"))
      << m.out;
  const CliRun d = ddmr("help dynamics.model");
  EXPECT_TRUE(contains(d.out, "  domain    \"planar\", \"per_wheel\"\n")) << d.out;
  EXPECT_TRUE(contains(d.out, "  default   \"planar\" (preset p3dx)\n")) << d.out;
}

TEST(Help, EveryAcceptedKeyHasHelp) {
  // the registry's keys, each signal and motion key: each prints its unit (exit 0)
  for (const std::string& key : all_scenario_key_names()) {
    std::string out;
    ASSERT_NO_THROW(out = scenario_key_help(key)) << key;
    EXPECT_EQ(out.rfind(key + ":", 0) == 0 || out.rfind(key + " (", 0) == 0, true) << out;
  }
  const CliRun t = ddmr("help motion.accel_fraction");
  EXPECT_EQ(t.code, 0);
  EXPECT_TRUE(contains(t.out, "  domain    (0, 0.5]\n  types     trapezoid\n")) << t.out;
  const CliRun s = ddmr("help input.left.amplitude");
  EXPECT_TRUE(contains(s.out, "  unit      V\n")) << s.out;
  EXPECT_TRUE(contains(s.out, "  required  for trapezoid\n")) << s.out;
}

TEST(Help, WithoutAKeyListsEveryKey) {
  const CliRun r = ddmr("help");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const std::string& key : all_scenario_key_names())
    EXPECT_TRUE(contains(r.out, "\n  " + key + "\n") || contains(r.out, "\n  " + key + " "))
        << key;
}

TEST(Help, AnUnknownKeyIsBadInputWithADidYouMean) {
  const CliRun r = ddmr("help motor.resistence");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out,
            "command line: motor.resistence: unknown key [hint: did you mean motor.resistance?]\n");
  const CliRun z = ddmr("help zzz.qqq.www");
  EXPECT_EQ(z.code, 2);
  EXPECT_EQ(z.out, "command line: zzz.qqq.www: unknown key [hint: `ddmr help` lists the keys]\n");
}

}  // namespace
}  // namespace ddmr
