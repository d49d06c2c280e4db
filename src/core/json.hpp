// SPDX-License-Identifier: MIT
/// @file JSON output helper: NaN and infinity are not JSON, so every summary and report writes
/// them as null.
#pragma once
#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace granshock {

/// Replace every non-finite number in `j` (recursively) by null.
template <class Json>
void null_non_finite(Json& j) {
  if (j.is_number_float() && !std::isfinite(j.template get<double>())) j = nullptr;
  if (j.is_structured())
    for (auto& v : j) null_non_finite(v);
}

/// The number `key` of the summary object `j` for a typed result: NaN where it is null (not
/// measured); std::logic_error naming the key when `j` lacks it (a quantity renamed in the
/// document but not in the struct that reads it: a bug, not a measurement).
template <class Json>
double number_of(const Json& j, const char* key) {
  if (!j.is_object() || !j.contains(key))
    throw std::logic_error(std::string("summary: no '") + key + "' (renamed?)");
  return j[key].is_number() ? j[key].template get<double>() : std::nan("");
}
/// The value `key` of `j` as T, with the same std::logic_error when it is absent.
template <class T, class Json>
T value_of(const Json& j, const char* key) {
  if (!j.is_object() || !j.contains(key))
    throw std::logic_error(std::string("summary: no '") + key + "' (renamed?)");
  return j[key].template get<T>();
}

}  // namespace granshock
