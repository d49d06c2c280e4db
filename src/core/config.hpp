// SPDX-License-Identifier: MIT
/// @file TOML configuration with `--set section.key=value` overrides, typed access with
/// defaults, unknown-key detection and the effective config (every value used, defaults
/// included) for writing next to each output.
///
/// Usage: load a Config, read every key through a Section (which records it), then call
/// `check_unknown()`. A key present in the file but never read is an error that names it.
#pragma once
#include <toml++/toml.h>

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/vec3.hpp"

namespace granshock {

class Config;

/// A view on one table of the config (a `[section]` or one entry of an `[[array]]`).
class Section {
 public:
  /// A finite number in [min, max]: inf, -inf and NaN are refused naming the key, whatever the
  /// bounds (use get_limit for a key where inf means "no limit").
  double get_double(std::string_view key, double def, std::string_view unit,
                    double min = -std::numeric_limits<double>::infinity(),
                    double max = std::numeric_limits<double>::infinity());
  /// A number >= min, or inf meaning "no limit" (an end time, a collision budget).
  double get_limit(std::string_view key, double def, std::string_view unit, double min);
  /// Required key (no default).
  double require_double(std::string_view key, std::string_view unit,
                        double min = -std::numeric_limits<double>::infinity(),
                        double max = std::numeric_limits<double>::infinity());
  std::int64_t get_int(std::string_view key, std::int64_t def,
                       std::int64_t min = std::numeric_limits<std::int64_t>::min(),
                       std::int64_t max = std::numeric_limits<std::int64_t>::max());
  bool get_bool(std::string_view key, bool def);
  std::string get_string(std::string_view key, std::string_view def);
  /// A string restricted to `choices`.
  std::string get_choice(std::string_view key, std::string_view def,
                         const std::vector<std::string>& choices);
  Vec3 get_vec3(std::string_view key, Vec3 def, std::string_view unit);
  std::vector<bool> get_bool3(std::string_view key, std::vector<bool> def);
  /// A list of 3-vectors; empty if absent.
  std::vector<Vec3> get_vec3_list(std::string_view key, std::string_view unit);
  bool has(std::string_view key) const;
  /// Full dotted path of `key` in this section, for messages.
  std::string path(std::string_view key) const;
  /// Throw a ConfigError about `key`.
  [[noreturn]] void fail(std::string_view key, std::string_view expected,
                         std::string_view found) const;

 private:
  friend class Config;
  Section(Config* cfg, const toml::table* src, toml::table* eff, std::string prefix)
      : cfg_(cfg), src_(src), eff_(eff), prefix_(std::move(prefix)) {}
  const toml::node* lookup(std::string_view key);
  void record(std::string_view key, toml::node&& value, std::string_view unit);
  Config* cfg_;
  const toml::table* src_;  // may be null when the section is absent
  toml::table* eff_;
  std::string prefix_;
};

class Config {
 public:
  /// Parse `path` and apply overrides of the form `section.key=value` (value in TOML syntax;
  /// a bare word is taken as a string).
  static Config load(const std::string& path, const std::vector<std::string>& overrides = {});
  /// Parse TOML text (for tests and built-in configs).
  static Config parse(std::string_view text, const std::string& source_name,
                      const std::vector<std::string>& overrides = {});

  Section section(std::string_view name);
  /// Entries of an array of tables (`[[name]]`), each a Section.
  std::vector<Section> table_array(std::string_view name);
  /// Throws ConfigError listing every key in the file that no Section read.
  void check_unknown() const;
  /// The effective config as TOML text, with unit comments.
  std::string effective_toml() const;
  const std::string& source() const { return source_; }
  /// True if the file (after overrides) has a top-level table `name`.
  bool has_table(std::string_view name) const {
    const toml::node* n = src_->get(name);
    return n && n->is_table();
  }

 private:
  friend class Section;
  Config() = default;
  std::string source_;
  std::unique_ptr<toml::table> src_ = std::make_unique<toml::table>();
  std::unique_ptr<toml::table> eff_ = std::make_unique<toml::table>();
  std::set<std::string> used_;
  std::set<std::string> overridden_;
  std::string provenance_;  ///< the file the config was first made from (kept through resumes) ///<
                            ///< keys given with --set (named as such in errors)
  std::map<std::string, std::string> units_;
};

/// The Levenshtein distance of two strings (the nearest known key or option to a typo).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// One key whose value differs between two effective configs (flattened: "run.end_time",
/// arrays of tables as "walls.0.restitution"); a missing side is "(absent)".
struct ConfigChange {
  std::string key, before, after;
};
/// The keys that differ between two TOML texts, in key order. ConfigError if either is not TOML.
std::vector<ConfigChange> config_changes(const std::string& before_toml,
                                         const std::string& after_toml);
/// A resume may change only the keys in `safe` (exact keys, or "section.*"): any other change
/// would mix two physics in one result, so it is refused with a ConfigError listing each change
/// (`what` names the checkpoint). Returns the safe changes made.
std::vector<ConfigChange> check_resume_config(const std::string& checkpoint_toml,
                                              const std::string& now_toml,
                                              const std::vector<std::string>& safe,
                                              const std::string& what);

}  // namespace granshock
