// The one-line message format of bad input.
#include "ddmr/base/error.hpp"

#include <gtest/gtest.h>

namespace ddmr {
namespace {

TEST(InputError, FullMessage) {
  const InputError e(SourcePos{"p3dx.toml", 14, 18}, "motor.resistance", "must be > 0", "> 0", "-0.7");
  EXPECT_STREQ(e.what(), "p3dx.toml:14:18: motor.resistance: must be > 0; expected > 0, got -0.7");
  EXPECT_EQ(e.key(), "motor.resistance");
  EXPECT_EQ(e.where().line, 14u);
}

TEST(InputError, PartsThatDoNotApplyAreLeftOut) {
  EXPECT_STREQ(InputError(SourcePos{"out", 0, 0}, "", "output folder is not writable", "",
                          "Permission denied")
                   .what(),
               "out: output folder is not writable; got Permission denied");
  EXPECT_STREQ(InputError(SourcePos{"a.toml", 3, 1}, "motor.resistence", "unknown key", "", "",
                          "did you mean motor.resistance?")
                   .what(),
               "a.toml:3:1: motor.resistence: unknown key [hint: did you mean motor.resistance?]");
  EXPECT_STREQ(InputError(SourcePos{}, "", "no file").what(), "no file");
}

}  // namespace
}  // namespace ddmr
