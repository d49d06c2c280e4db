// SPDX-License-Identifier: MIT
/// @file `granshock dsmc CONFIG --out DIR`: the thin-cell wedge by DSMC (src/dsmc) with the MD's
/// geometry, inflow, sampling and outputs. A DSMC config is a wedge config (the same
/// [cell], [wedge], [inflow], [plates], [collision], [sample], [run], [units] keys) plus a [dsmc]
/// table: `weight` (grains per simulated particle), `cell` [sigma] (collision cells in x and y;
/// one across the gap), `dt` [s], `enskog`.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "core/config.hpp"

namespace granshock::wedge {

/// Run (or, with `resume`, continue from out/checkpoint.h5, bit for bit; a changed config is
/// refused) and return the summary written to out/summary.json; fields.h5 (+ .xdmf) in the MD
/// schema; checkpoint.h5 every run.checkpoint_interval and at the end.
nlohmann::json run_dsmc(Config& cfg, const std::filesystem::path& out, bool quiet,
                        bool resume = false);

/// The warning `granshock dsmc` prints when the run was under-resolved: more than 5 % of the mass
/// in collision cells coarser than its mean free path (dsmc.cell), or where dsmc.dt exceeds half
/// the collision time; "" when neither. From the summary's `resolution` block.
std::string dsmc_resolution_warning(const nlohmann::json& summary);

}  // namespace granshock::wedge
