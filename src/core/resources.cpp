// SPDX-License-Identifier: MIT
#include "core/resources.hpp"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>

#include "core/error.hpp"

namespace granshock {

double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || size <= 0) return std::numeric_limits<double>::infinity();
  return static_cast<double>(pages) * static_cast<double>(size);
}

namespace {

// The soft limit of a resource in bytes (+inf when unlimited).
double rlimit_bytes(int resource) {
  struct rlimit rl {};
  if (::getrlimit(resource, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY)
    return std::numeric_limits<double>::infinity();
  return static_cast<double>(rl.rlim_cur);
}

// The cgroup v2 limit of this process (memory.max; "max" or absent: +inf).
double cgroup_bytes() {
  std::ifstream f("/sys/fs/cgroup/memory.max");
  std::string v;
  if (!(f >> v) || v == "max") return std::numeric_limits<double>::infinity();
  char* end = nullptr;
  const double b = std::strtod(v.c_str(), &end);
  return end && *end == '\0' && b > 0 ? b : std::numeric_limits<double>::infinity();
}

}  // namespace

MemoryBudget memory_budget() {
  MemoryBudget m{physical_memory_bytes(), "this machine has"};
  const auto lower = [&](double b, const char* what) {
    if (b < m.bytes) m = {b, what};
  };
  lower(rlimit_bytes(RLIMIT_AS), "the address-space limit (ulimit -v) is");
  lower(rlimit_bytes(RLIMIT_DATA), "the data-segment limit (ulimit -d) is");
  lower(cgroup_bytes(), "this process's cgroup allows");
  if (const char* env = std::getenv("GRANSHOCK_MEMORY_LIMIT_GB"); env && *env) {
    char* end = nullptr;
    const double gb = std::strtod(env, &end);
    if (end && *end == '\0' && gb > 0) lower(gb * 1e9, "GRANSHOCK_MEMORY_LIMIT_GB is");
  }
  return m;
}

void require_memory(double bytes, std::string_view what) {
  const MemoryBudget have = memory_budget();
  if (!(bytes <= 0.9 * have.bytes))
    throw ConfigError(fmt::format("{} needs about {:.3g} GB of memory; {} {:.3g} GB", what,
                                  bytes / 1e9, have.what, have.bytes / 1e9));
}

}  // namespace granshock
