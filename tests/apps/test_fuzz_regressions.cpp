// Replays every kept fuzz input (tests/fuzz/regressions/NAME) and every seed (tests/fuzz/corpus/
// NAME) through the same entry points the libFuzzer targets drive (fuzz/fuzz_entries.hpp). Each
// input must be accepted or refused with an InputError: another exception fails here, a crash or
// a broken invariant aborts the test, and a sanitizer build reports memory and UB errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/scenario/toml_text.hpp"
#include "fuzz_entries.hpp"
#include "test_support.hpp"
#include "toml_family.hpp"

namespace ddmr {
namespace {

namespace fs = std::filesystem;

const fs::path kFuzzDir = fs::path(DDMR_SOURCE_DIR) / "tests" / "fuzz";

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().filename().string().front() != '.') out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());  // a stable order, so a failure names the same input
  return out;
}

/// Feeds each file to the entry; returns how many it fed.
std::size_t replay(const fuzz::NamedEntry& entry, const fs::path& dir) {
  std::size_t n = 0;
  for (const fs::path& p : files_in(dir)) {
    SCOPED_TRACE(p.string());
    const std::string bytes = testing::read_file(p);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      entry.function(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << "escaped: " << e.what();
    } catch (...) {
      ADD_FAILURE() << "escaped: a non-standard exception";
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // The fuzzer calls an input that takes over 1 s a hang; 5 s leaves room for a sanitizer
    // build on a loaded machine while still catching a real hang.
    EXPECT_LT(seconds, 5.0) << "slow input";
    ++n;
  }
  return n;
}

TEST(FuzzRegressions, EveryEntryHasSeedsAndARegressionFolder) {
  ASSERT_GE(fuzz::entries().size(), 3u);
  for (const fuzz::NamedEntry& e : fuzz::entries()) {
    EXPECT_GE(files_in(kFuzzDir / "corpus" / e.name).size(), 5u) << e.name;
    EXPECT_TRUE(fs::is_directory(kFuzzDir / "regressions" / e.name)) << e.name;
  }
}

TEST(FuzzRegressions, KeptInputsAreAcceptedOrRefused) {
  std::size_t n = 0;
  for (const fuzz::NamedEntry& e : fuzz::entries()) {
    SCOPED_TRACE(e.name);
    n += replay(e, kFuzzDir / "regressions" / e.name);
  }
  std::printf("replayed %zu kept fuzz inputs\n", n);
}

TEST(FuzzRegressions, SeedsAreAcceptedOrRefused) {
  for (const fuzz::NamedEntry& e : fuzz::entries()) {
    SCOPED_TRACE(e.name);
    EXPECT_GT(replay(e, kFuzzDir / "corpus" / e.name), 0u);
  }
}

TEST(FuzzRegressions, TheTomlFamilyIsParsedOrRefusedOnTheOnePath) {
  // The family of the toml++ 3.3 finding (tests/toml_family.hpp): every code point of its
  // defective ranges in every template, 256,410 texts, through the one TOML path; under the
  // sanitizer build (toml++ compiled in, DDMR_TOML_HEADER_ONLY) UBSan stops at any unreachable
  // point reached. Then every 31st code point through each TOML entry of the fuzz targets.
  std::size_t accepted = 0, refused = 0;
  for (const std::string& text : testing::toml_family(testing::defective_code_points())) {
    try {
      (void)parse_toml_text(text, "family.toml");
      ++accepted;
    } catch (const InputError&) {
      ++refused;
    }
  }
  EXPECT_EQ(accepted + refused, 256410u);
  EXPECT_GT(accepted, 0u);
  EXPECT_GT(refused, 0u);
  const std::vector<std::string> sample = testing::toml_family(testing::defective_code_points(31));
  for (const fuzz::NamedEntry& e : fuzz::entries()) {
    const std::string name = e.name;
    if (name != "scenario" && name != "set" && name != "mission" && name != "sweep_file") continue;
    SCOPED_TRACE(name);
    for (const std::string& text : sample) {
      try {
        e.function(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
      } catch (const std::exception& ex) {
        ADD_FAILURE() << "escaped: " << ex.what() << "\ntext: " << text;
      }
    }
  }
}

}  // namespace
}  // namespace ddmr
