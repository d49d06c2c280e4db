// SPDX-License-Identifier: MIT
/// @file Resource estimates before big allocations: a request that cannot fit in
/// this machine's memory is refused with what asked for it and the estimate, instead of ending
/// in std::bad_alloc or swapping for hours.
#pragma once
#include <string_view>

namespace granshock {

/// Physical memory of this machine in bytes (sysconf), or +inf if unknown.
double physical_memory_bytes();

/// ConfigError unless `bytes` fits in 90 % of the physical memory; `what` says what asked for it
/// ("particles.count = 100000000", "dataset 'ux' of f.h5").
void require_memory(double bytes, std::string_view what);

}  // namespace granshock
