// SPDX-License-Identifier: MIT
/// @file Helpers shared by the tests: reference data, temporary run directories.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "core/io.hpp"

namespace granshock::test {

inline nlohmann::json data(const std::string& name) {
  return nlohmann::json::parse(read_text(std::filesystem::path(GRANSHOCK_TEST_DATA) / name));
}

inline std::filesystem::path scratch(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("granshock-test-" + name);
  std::filesystem::remove_all(p);
  return p;
}

}  // namespace granshock::test
