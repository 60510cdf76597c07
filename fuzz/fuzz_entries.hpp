// Fuzz entry points: each feeds arbitrary bytes to one of ddmr's input parsers.
//
// An entry returns normally when the input is accepted or refused with an InputError (the one
// exception family for bad input). Anything else escapes: another exception, a crash, a sanitizer
// report, or a broken invariant (reported through std::abort with a message on stderr). The
// libFuzzer targets (fuzz_main.cpp) and the regression replay (tests/apps/test_fuzz_regressions.cpp)
// call the same functions, so an input found by the fuzzer is kept and replayed as a test.
//
// Adding a target (e.g. for sweep files): write the entry here and in fuzz_entries.cpp, list it
// in entries(), add `ddmr_add_fuzz_target(NAME entry_function)` in fuzz/CMakeLists.txt and a seed
// folder tests/fuzz/corpus/NAME; the replay and `make fuzz` pick it up by name.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ddmr::fuzz {

/// One entry point: bytes in; returns normally on success or on an InputError.
using EntryFunction = void (*)(const std::uint8_t* data, std::size_t size);

/// The bytes as a scenario file: load_scenario on them, then the resolved scenario must write
/// (scenario_to_toml) a file that reads back to the same scenario, and its breakpoints must be
/// computable.
void scenario_file(const std::uint8_t* data, std::size_t size);

/// The bytes as --set arguments, one per line (or NUL-separated when the input holds a NUL, so a
/// newline inside one argument can be tried too): load_scenario with no file and those sets.
void set_arguments(const std::uint8_t* data, std::size_t size);

/// The bytes as a table CSV: read_table_csv, whose result must be finite with strictly increasing
/// times.
void table_csv(const std::uint8_t* data, std::size_t size);

/// The bytes as a data file of `ddmr fit` (parse_measured_data): an accepted file has named
/// columns of equal length, finite values, at least one output column, and strictly increasing
/// times when it is a time series.
void data_csv(const std::uint8_t* data, std::size_t size);

/// The bytes as a sweep file: load_sweep on them; an accepted sweep must have runs whose value
/// cells and --set flags can be formed, and the base must resolve those flags or refuse them with
/// an InputError.
void sweep_file(const std::uint8_t* data, std::size_t size);

/// The bytes as a path file (parse_path_csv), then as the waypoints of a path from the origin
/// (path_from_waypoints, corner radius 0 and 0.1 m): an accepted file has finite, distinct
/// consecutive points; an accepted path has a finite length and ends on the last point.
void path_csv(const std::uint8_t* data, std::size_t size);

/// A named entry; the name is its corpus folder under tests/fuzz/corpus and tests/fuzz/regressions.
struct NamedEntry {
  std::string name;
  EntryFunction function;
};

/// Every entry point.
const std::vector<NamedEntry>& entries();

}  // namespace ddmr::fuzz
