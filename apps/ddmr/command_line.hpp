// The command line in the one message format of bad input (base/error.hpp):
//
//   command line: simulat: unknown command; expected one of simulate, ... [hint: did you mean simulate?]
//
// check_command_line runs before CLI11 parses, so that a typo gets a did-you-mean and a --set
// without '=' is named as such (CLI11 would take its value as the scenario file); the errors
// CLI11 itself raises (a missing argument, a value that does not convert) are translated by
// command_line_error. Both exit with code 2 through the CLI's one InputError handler.
#pragma once

#include <CLI/CLI.hpp>

#include "ddmr/base/error.hpp"

namespace ddmr::cli {

/// Throws InputError for an unknown command or option (with did-you-mean) or a --set whose value
/// has no '='. Leaves everything else to CLI11.
void check_command_line(const CLI::App& app, int argc, const char* const* argv);

/// The InputError for a CLI11 parse error, in the one message format.
InputError command_line_error(const CLI::App& app, const CLI::ParseError& e);

}  // namespace ddmr::cli
