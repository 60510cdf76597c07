#include "ddmr/base/error.hpp"

#include <utility>

namespace ddmr {

std::string format_input_error(const SourcePos& where, const std::string& key,
                               const std::string& problem, const std::string& expected,
                               const std::string& got, const std::string& hint) {
  std::string msg;
  if (!where.file.empty()) {
    msg += where.file;
    if (where.line > 0) {
      msg += ':' + std::to_string(where.line);
      if (where.column > 0) msg += ':' + std::to_string(where.column);
    }
    msg += ": ";
  }
  if (!key.empty()) msg += key + ": ";
  msg += problem;
  if (!expected.empty() || !got.empty()) {
    msg += ';';
    if (!expected.empty()) msg += " expected " + expected;
    if (!got.empty()) msg += (expected.empty() ? " got " : ", got ") + got;
  }
  if (!hint.empty()) msg += " [hint: " + hint + "]";
  return msg;
}

InputError::InputError(SourcePos where, std::string key, std::string problem, std::string expected,
                       std::string got, std::string hint)
    : std::runtime_error(format_input_error(where, key, problem, expected, got, hint)),
      where_(std::move(where)),
      key_(std::move(key)),
      problem_(std::move(problem)),
      expected_(std::move(expected)),
      got_(std::move(got)),
      hint_(std::move(hint)) {}

}  // namespace ddmr
