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
/// What run_wedge gives back: summary.json's content (`summary`: Python's dict, a sweep point's
/// row, the paper's stage) and, as typed members, what the command line reports of it (filled in
/// one place: a quantity renamed in the summary fails there, naming it). NaN: not measured.
struct WedgeResult {
  nlohmann::json summary;
  double averaging_window_s = 0, steady_state_time_s = 0;  ///< [s]
  double particles_in_cell_mean = 0;
  double mach_inlet = 0, mach_tip = 0;
  double free_stream_acceleration_ms2 = 0, max_horizontal_velocity_ms = 0;
  double inflow_rate = 0, outflow_rate = 0;  ///< [grains/s]
  double events_per_second = 0;
};
WedgeResult run_wedge(const WedgeConfig& cfg, const WedgeRunOptions& opt);

}  // namespace granshock::wedge
