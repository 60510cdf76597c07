// A scenario in layers: a robot file (or a preset), then the [section] tables of another TOML file
// laid over it (a mission file's inline robot keys), then --set flags numbered as on their whole
// command line. Each layer is read with the scenario layer's own schema, validation and
// positions (load.hpp): a bad value is reported where it was written.
//
// (robot file, overlay file's tables, numbered --set flags) => (Scenario)
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ddmr/base/error.hpp"
#include "ddmr/sim/scenario.hpp"

namespace ddmr {

/// One --set flag and its number among all the --set flags of its command line (messages name
/// it "--set #N").
struct NumberedSet {
  std::string text;         ///< KEY=VALUE
  std::size_t number = 0;   ///< 1-based
};

/// A robot file and an overlay file parsed once, resolved many times with numbered --set flags.
/// Thread-safe: resolve is const.
class LayeredScenarioTemplate {
 public:
  /// `robot_file`: a scenario file (table files in it are relative to its folder), or nullopt for
  /// the preset alone. `preset_override`: the preset (as --preset). `overlay_text` (named
  /// `overlay_display` in messages): a TOML file whose top-level keys other than `skip_keys` are
  /// scenario keys laid over the robot file; the skip keys belong to the overlay's own format.
  /// Throws InputError at the offending value; validates the base (without sets) at once.
  LayeredScenarioTemplate(const std::optional<std::filesystem::path>& robot_file,
                          const std::optional<std::string>& preset_override,
                          const std::string& overlay_text, const std::string& overlay_display,
                          const std::vector<std::string>& skip_keys);
  /// The scenario with `sets` applied after both files; throws InputError.
  Scenario resolve(const std::vector<NumberedSet>& sets = {}) const;
  /// Where `key` ("section.name") was last written in the files (the overlay wins), or nullopt.
  std::optional<SourcePos> locate(const std::string& key) const;

 private:
  std::shared_ptr<const void> impl_;  // the parsed documents (src/scenario/internal.hpp)
};

}  // namespace ddmr
