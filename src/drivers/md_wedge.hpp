// SPDX-License-Identifier: MIT
/// @file The MD driver of the wedge experiment (`granshock md` on a wedge config): warm-up to the
/// steady state, the averaging window, checkpoints and `--resume`, fields.h5, snapshot.h5,
/// profiles.csv and summary.json.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>

#include "md/engine.hpp"
#include "setups/wedge/wedge.hpp"

namespace granshock::wedge {

struct WedgeRunOptions {
  std::filesystem::path out;
  bool quiet = false;
  bool resume = false;  ///< continue from out/checkpoint.h5
  /// Called at every sample of the averaging window (after the accumulator took it), with the
  /// time since the start of the window [s]: the synthetic camera's hook.
  std::function<void(const md::Engine&, double window_time_s)> on_sample;
};
nlohmann::json run_wedge(const WedgeConfig& cfg, const WedgeRunOptions& opt);

}  // namespace granshock::wedge
