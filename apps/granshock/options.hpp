// SPDX-License-Identifier: MIT
/// @file Strict parsing of comma-separated numeric options ("X,Y", "X0,X1,Y0,Y1,BIN", ...), one
/// helper for every command (sscanf accepted "1051.5,91.5xyz" and NaN reached grids).
#pragma once
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace granshock::app {

/// Exactly `count` finite numbers separated by commas, each token consumed whole; otherwise a
/// ConfigError naming the option, what it expects and what was given.
inline std::vector<double> parse_numbers(const std::string& text, std::size_t count,
                                         const char* option, const char* expected) {
  std::vector<double> v;
  std::size_t start = 0;
  try {
    while (true) {
      const auto comma = text.find(',', start);
      const std::string part =
          text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      std::size_t used = 0;
      const double x = std::stod(part, &used);
      if (used != part.size() || !std::isfinite(x))
        throw std::invalid_argument("not a whole finite number");
      v.push_back(x);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  } catch (const std::exception&) {
    v.clear();
  }
  if (v.size() != count)
    throw ConfigError(fmt::format("{}: expected {}, found '{}'", option, expected, text));
  return v;
}

}  // namespace granshock::app
