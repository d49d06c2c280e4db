// SPDX-License-Identifier: MIT
/// @file `granshock track`: frames -> features -> tracks -> velocities, written to tracks.h5, and
/// `granshock fields tracks.h5`: the tracks accumulated into fields.h5 with the MD's accumulator.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "track/detect.hpp"
#include "track/link.hpp"
#include "track/render.hpp"

namespace granshock::track {

struct TrackOptions {
  DetectParams detect;
  LinkParams link;
  Calibration cal;
  double frame_interval_s = 1e-3;  ///< [s]; NaN: the one the frames record (granshock render)
  bool quiet = false;
};

/// One row per feature per frame, ordered by frame.
struct Tracks {
  std::vector<std::int64_t> frame, id;
  std::vector<double> x_px, y_px, x, y, vx, vy, mass, size, signal, ecc, raw_mass,
      ep;                                    ///< x, y [sigma]; vx, vy [sigma/s]; ep [px]
  double frame_interval_s = 0, sigma_m = 0;  ///< sigma_m NaN when in_pixels
  bool in_pixels = false;  ///< tracked without a pixel size: x, y [px], vx, vy [px/s], no metres
  std::string calibration_toml;
  std::size_t size_rows() const { return frame.size(); }
};

/// Velocities by finite differences along each track: central where both neighbours exist,
/// one-sided at the ends, NaN for a track of one frame. Where the two one-sided displacements
/// differ by more than `kink` [sigma per frame] (a collision between the frames), the side whose
/// displacement agrees with its own neighbour is used. kink = 0: always central.
void compute_velocities(Tracks& t, double kink);
/// Localisation error from the second differences of positions along tracks,
/// eps = 1.4826 MAD(d2 - median d2) / sqrt(6) [px] (robust against collisions).
double localisation_error_px(const Tracks& t);

/// Parse [calibration], [detect], [link] of a track config (any may be absent).
TrackOptions parse_track_config(Config& cfg, double pixel_size_mm, double frame_interval_s);

/// What `track` gives back: the headline of its summary.json.
struct TrackResult {
  std::size_t frames = 0;
  double features_per_frame_mean = 0;
  std::uint64_t tracks = 0;
  int median_track_length_frames = 0;
  double localisation_error_px = 0;  ///< NaN when no track is long enough to measure it
  double detection_frames_per_second = 0;
  double wall_seconds = 0;
};

TrackResult run_track(const std::vector<std::filesystem::path>& frames, const TrackOptions& opt,
                      const std::filesystem::path& out);

void write_tracks(const std::filesystem::path& path, const Tracks& t);
/// IoError naming the file and dataset if it is not a granshock tracks file.
Tracks read_tracks(const std::filesystem::path& path);

struct TrackFieldsOptions {
  double bin = 1.0;                               ///< [sigma]
  double x0 = NAN, x1 = NAN, y0 = NAN, y1 = NAN;  ///< extent [sigma]; NaN: the tracks' bounding box
  double gap = 1.6;                               ///< cell depth [sigma] for the volume fraction
  int blocks = 10;
  std::string solid_config;  ///< TOML text with a [wedge] table: solid bins masked
};
/// Accumulate the tracked velocities into fields.h5 (+ .xdmf) in dir; only in-plane quantities
/// are written and the file's `lacks` attribute lists the rest.
nlohmann::json track_fields(const std::filesystem::path& tracks_h5, const TrackFieldsOptions& opt,
                            const std::filesystem::path& dir);

}  // namespace granshock::track
