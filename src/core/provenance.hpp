// SPDX-License-Identifier: MIT
/// @file The provenance every summary.json and report.json starts with: which granshock wrote it
/// (version and git description), which command, the run's own description and its seed. One
/// function, so that every output names its origin with the same keys (docs/formats.md).
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>

#include "granshock/version.hpp"

namespace granshock {

/// {"granshock_version", "git", "command"[, "description"][, "seed"]}, in that order; the
/// description and the seed are left out for commands that have none (a config's description
/// is written even when empty).
inline nlohmann::ordered_json provenance(const std::string& command,
                                         std::optional<std::string> description = std::nullopt,
                                         std::optional<std::uint64_t> seed = std::nullopt) {
  nlohmann::ordered_json j;
  j["granshock_version"] = kVersion;
  j["git"] = kGitDescribe;
  j["command"] = command;
  if (description) j["description"] = *description;
  if (seed) j["seed"] = *seed;
  return j;
}

/// The same in one line, for file attributes: "granshock VERSION (GIT)" and, when given, what
/// wrote the file ("md wedge, seed 7").
inline std::string provenance_text(const std::string& what = {}) {
  std::string t = std::string("granshock ") + kVersion + " (" + kGitDescribe + ")";
  return what.empty() ? t : t + " " + what;
}

}  // namespace granshock
