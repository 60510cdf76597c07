// The one exception family for bad user input, and its message format.
//
// Every problem with a scenario file, a --set flag, a table file or an output folder is an
// InputError; the CLI catches it in one place and exits with code 2. The message is one line:
//
//   FILE:LINE:COL: key.path: problem; expected CONSTRAINT, got VALUE [hint: ...]
//
// e.g. `p3dx.toml:14:18: motor.resistance: must be > 0; expected > 0, got -0.7`.
// Parts that do not apply (no position, no key, no expectation) are left out.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace ddmr {

/// Where a value came from: a file (or "--set #N" for the N-th --set flag) and a 1-based position.
struct SourcePos {
  std::string file;   ///< path as the user gave it, "--set #N", or empty
  std::uint32_t line = 0;    ///< 1-based; 0 = unknown
  std::uint32_t column = 0;  ///< 1-based; 0 = unknown
};

/// A problem with user input: what is wrong, where, and what was expected.
class InputError : public std::runtime_error {
 public:
  InputError(SourcePos where, std::string key, std::string problem, std::string expected = {},
             std::string got = {}, std::string hint = {});

  const SourcePos& where() const { return where_; }
  const std::string& key() const { return key_; }
  const std::string& problem() const { return problem_; }
  const std::string& expected() const { return expected_; }
  const std::string& got() const { return got_; }
  const std::string& hint() const { return hint_; }

 private:
  SourcePos where_;
  std::string key_, problem_, expected_, got_, hint_;
};

/// Formats the one-line message of an InputError.
std::string format_input_error(const SourcePos& where, const std::string& key,
                               const std::string& problem, const std::string& expected,
                               const std::string& got, const std::string& hint);

/// Exit codes of the ddmr command (documented in --help and docs/errors.md).
enum ExitCode : int {
  kExitOk = 0,          ///< success
  kExitFailed = 1,      ///< a reproduce check failed, or the integration failed
  kExitBadInput = 2,    ///< bad scenario, flag, file or output folder
  kExitInterruptedBase = 128,  ///< interrupted: 128 + the signal (130 SIGINT, 143 SIGTERM)
};

}  // namespace ddmr
