// SPDX-License-Identifier: MIT
#include "drivers/run_kind.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.hpp"

namespace granshock::wedge {

RunKind classify(const Config& cfg) {
  if (cfg.has_table("continuum")) return RunKind::continuum;
  if (cfg.has_table("dsmc")) {
    if (!cfg.has_table("cell"))
      throw ConfigError(fmt::format(
          "{}: a [dsmc] table without the wedge's [cell]: the DSMC runs the wedge experiment "
          "(configs/paper/dsmc_no_wall_friction.toml)",
          cfg.source()));
    return RunKind::dsmc;
  }
  return cfg.has_table("cell") ? RunKind::wedge_md : RunKind::box_md;
}

std::string describe(RunKind k) {
  switch (k) {
    case RunKind::box_md:
      return "a homogeneous MD config (no [cell], [dsmc] or [continuum] table)";
    case RunKind::wedge_md:
      return "a wedge config (it has a [cell] table)";
    case RunKind::dsmc:
      return "a DSMC config (it has a [dsmc] table)";
    case RunKind::continuum:
      return "a continuum config (it has a [continuum] table)";
  }
  return "";
}

std::string runner_of(RunKind k, bool python) {
  switch (k) {
    case RunKind::box_md:
    case RunKind::wedge_md:
      return python ? "granshock.md.run" : "granshock md";
    case RunKind::dsmc:
      return python ? "granshock.dsmc.run" : "granshock dsmc";
    case RunKind::continuum:
      return python ? "granshock.continuum.solve" : "granshock continuum";
  }
  return "";
}

RunKind require_kind(const Config& cfg, std::initializer_list<RunKind> accepted,
                     std::string_view source, bool python, std::string_view runner_suffix) {
  const RunKind k = classify(cfg);
  if (std::find(accepted.begin(), accepted.end(), k) == accepted.end())
    throw ConfigError(fmt::format("{}: {}: run it with {}{}", source, describe(k),
                                  runner_of(k, python), runner_suffix));
  return k;
}

}  // namespace granshock::wedge
