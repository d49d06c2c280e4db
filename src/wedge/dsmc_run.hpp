// SPDX-License-Identifier: MIT
/// @file `granshock dsmc CONFIG --out DIR`: the thin-cell wedge by DSMC (src/dsmc) with the MD's
/// geometry, inflow, sampling and outputs (issue #15). A DSMC config is a wedge config (the same
/// [cell], [wedge], [inflow], [plates], [collision], [sample], [run], [units] keys) plus a [dsmc]
/// table: `weight` (grains per simulated particle), `cell` [sigma] (collision cells in x and y;
/// one across the gap), `dt` [s], `enskog`.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>

#include "core/config.hpp"

namespace granshock::wedge {

/// True if the config has a [dsmc] table.
bool is_dsmc_config(const Config& cfg);

/// Run and return the summary written to out/summary.json; fields.h5 (+ .xdmf) in the MD schema.
nlohmann::json run_dsmc(Config& cfg, const std::filesystem::path& out, bool quiet);

}  // namespace granshock::wedge
