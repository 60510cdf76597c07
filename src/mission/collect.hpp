// The pieces of the mission loader shared by its files (not a public header).
//
// collect.cpp  the mission file and its --set flags walked against the mission's keys (Collected)
// load.cpp     the collected keys resolved: the robot, the limits, the followers, the paths and
//              their plans (MissionTemplate)
#pragma once

#include <toml++/toml.h>

#include <deque>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "ddmr/base/error.hpp"

namespace ddmr::mission_detail {

namespace fs = std::filesystem;

/// One key as last given: its value node (owned by a document that outlives it) and positions.
struct Entry {
  const toml::node* node = nullptr;
  SourcePos key_pos;
  SourcePos value_pos;
};

using EntryMap = std::map<std::string, Entry>;

/// One [[leg]]: its own keys (limits, path, payload, dwell, name) and its follower overrides.
struct LegEntries {
  SourcePos where;  ///< the [[leg]] header
  EntryMap keys;
  EntryMap follower;
};

/// What the mission file and the --set flags gave, the last value of each key.
struct Collected {
  EntryMap top;       ///< robot, repeat, until (preset and the robot sections go to the scenario)
  EntryMap limits;    ///< [limits]
  EntryMap follower;  ///< [follower]
  std::vector<LegEntries> legs;
  std::optional<SourcePos> legs_given;  ///< where the first [[leg]] was written
};

/// The mission's own top-level keys (the rest are the robot's sections).
const std::vector<std::string>& mission_top_keys();
/// The keys of [limits] (a leg takes them too, and `duration`).
const std::vector<std::string>& limit_keys();
/// The keys of [follower] (and of a leg's `follower`).
const std::vector<std::string>& follower_keys();
/// A leg's own keys besides the limits.
const std::vector<std::string>& leg_keys();

/// The position a toml++ source region starts at.
SourcePos pos_of(const toml::source_region& r);
/// What a node holds, for the "got ..." part of a message.
std::string describe(const toml::node& n);
/// Throws "unknown key" with a did-you-mean hint among `valid`.
[[noreturn]] void throw_unknown(const SourcePos& where, const std::string& key,
                                std::string_view name, const std::vector<std::string>& valid,
                                const std::string& prefix);

/// Walks the mission file's document into `c`. Robot sections are checked to be known sections
/// and left to the scenario layer; [motion] and [input] are refused (the legs give the motion).
void walk_file(const toml::table& root, Collected& c);
/// Parses one mission --set flag ("limits.max_speed=0.4", "leg[2].payload_mass=3") into a
/// document (kept in `docs`) and records it in `c`. `n`: its number among all the flags.
void walk_set(const std::string& arg, std::size_t n, std::deque<toml::table>& docs, Collected& c);
/// True if a --set flag's key is a mission key (limits., follower., leg[N]., repeat, until, robot).
bool is_mission_set(std::string_view arg);

}  // namespace ddmr::mission_detail
