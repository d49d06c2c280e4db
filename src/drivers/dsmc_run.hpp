// SPDX-License-Identifier: MIT
/// @file `granshock dsmc CONFIG --out DIR`: the thin-cell wedge by DSMC (src/dsmc) with the MD's
/// geometry, inflow, sampling and outputs. A DSMC config is a wedge config (the same
/// [cell], [wedge], [inflow], [plates], [collision], [sample], [run], [units] keys) plus a [dsmc]
/// table: `weight` (grains per simulated particle), `cell` [sigma] (collision cells in x and y;
/// one across the gap), `dt` [s], `enskog`.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/config.hpp"

namespace granshock::wedge {

/// Run (or, with `resume`, continue from out/checkpoint.h5, bit for bit; a changed config is
/// refused) and return the summary written to out/summary.json; fields.h5 (+ .xdmf) in the MD
/// schema; checkpoint.h5 every run.checkpoint_interval and at the end.
/// What run_dsmc gives back: summary.json's content (`summary`) and, as typed members, what
/// callers read of it (filled in one place: a quantity renamed in the summary fails there).
struct DsmcResult {
  nlohmann::ordered_json summary;
  double averaging_window_s = 0, steady_state_time_s = 0, grains_in_cell_mean = 0;
  std::uint64_t collisions_total = 0;
  double collisions_per_second = 0;
  double free_stream_acceleration_ms2 = 0;  ///< [m/s^2]; NaN if not measured
  std::string resolution_warning;           ///< dsmc_resolution_warning of the summary
};
DsmcResult run_dsmc(Config& cfg, const std::filesystem::path& out, bool quiet, bool resume = false);

/// The warning `granshock dsmc` prints when the run was under-resolved: more than 5 % of the mass
/// in collision cells coarser than its mean free path (dsmc.cell), or where dsmc.dt exceeds half
/// the collision time; "" when neither. From the summary's `resolution` block.
std::string dsmc_resolution_warning(const nlohmann::json& summary);

}  // namespace granshock::wedge
