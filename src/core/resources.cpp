// SPDX-License-Identifier: MIT
#include "core/resources.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <limits>

#include "core/error.hpp"

namespace granshock {

double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || size <= 0) return std::numeric_limits<double>::infinity();
  return static_cast<double>(pages) * static_cast<double>(size);
}

void require_memory(double bytes, std::string_view what) {
  const double have = physical_memory_bytes();
  if (!(bytes <= 0.9 * have))
    throw ConfigError(fmt::format("{} needs about {:.3g} GB of memory; this machine has {:.3g} GB",
                                  what, bytes / 1e9, have / 1e9));
}

}  // namespace granshock
