// SPDX-License-Identifier: MIT
/// @file `granshock render MD_RUN_DIR`: the synthetic camera over a wedge MD run. The run's
/// config is run again (same seed: the same trajectory) with its averaging window set to the
/// frames asked for; every sample becomes a frame (PNG), with the truth (ids, positions,
/// velocities, in sigma and pixels) in truth.h5, the calibration in calibration.toml and the MD's
/// own fields of exactly these frames in FRAMES_DIR/md/.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace granshock::wedge {

struct RenderOptions {
  std::filesystem::path md_run, out, camera_config;  ///< camera_config: optional TOML with [camera]
  std::vector<std::string> camera_sets;              ///< --set camera.key=value
  int frames = 100;
  double frame_interval_s = 0;  ///< [s]; 0: 1e-3, or the trajectory's with from_trajectory
  bool from_trajectory =
      false;  ///< draw the last `frames` frames of md_run/trajectory.h5 instead of re-running
  double pixel_size_mm = 0.1;
  bool quiet = false;
};

/// What `render` gives back: the headline of its summary.json.
struct RenderResult {
  int frames = 0;
  int width_px = 0, height_px = 0;
  double px_per_sigma = 0;                 ///< the camera's scale
  double particles_in_view_per_frame = 0;  ///< mean over the frames
  double wall_seconds = 0;
};

RenderResult run_render(const RenderOptions& opt);

}  // namespace granshock::wedge
