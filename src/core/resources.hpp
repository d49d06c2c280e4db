// SPDX-License-Identifier: MIT
/// @file Resource estimates before big allocations: a request that cannot fit in
/// this machine's memory is refused with what asked for it and the estimate, instead of ending
/// in std::bad_alloc or swapping for hours.
#pragma once
#include <string_view>

namespace granshock {

/// Physical memory of this machine in bytes (sysconf), or +inf if unknown.
double physical_memory_bytes();

/// The memory this process may use: the least of the physical memory, the address-space and
/// data-segment limits (ulimit -v, -d), the cgroup v2 limit (memory.max) and
/// $GRANSHOCK_MEMORY_LIMIT_GB; `what` names the one that binds.
struct MemoryBudget {
  double bytes;
  const char* what;
};
MemoryBudget memory_budget();

/// ConfigError unless `bytes` fits in 90 % of memory_budget(); `what` says what asked for it
/// ("particles.count = 100000000", "dataset 'ux' of f.h5").
void require_memory(double bytes, std::string_view what);

}  // namespace granshock
