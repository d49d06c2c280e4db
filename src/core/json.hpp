// SPDX-License-Identifier: MIT
/// @file JSON output helper: NaN and infinity are not JSON, so every summary and report writes
/// them as null.
#pragma once
#include <nlohmann/json.hpp>

#include <cmath>

namespace granshock {

/// Replace every non-finite number in `j` (recursively) by null.
template <class Json>
void null_non_finite(Json& j) {
  if (j.is_number_float() && !std::isfinite(j.template get<double>())) j = nullptr;
  if (j.is_structured())
    for (auto& v : j) null_non_finite(v);
}

}  // namespace granshock
