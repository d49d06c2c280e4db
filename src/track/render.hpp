// SPDX-License-Identifier: MIT
/// @file The synthetic camera: MD particles as the thin cell looks to a high-speed camera (bright
/// spots on a dark background, or shadows on a bright one), with a Gaussian or disk spot, optical
/// blur, motion blur over the exposure, shot noise (gain counts per photoelectron) and read noise,
/// quantised to 8 or 16 bits. Spots of particles that overlap through the gap add up. Also the
/// pixel <-> sigma calibration shared with `granshock track`.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/rng.hpp"
#include "track/image.hpp"

namespace granshock::track {

/// Pixel coordinates (x along columns, y along rows, origin at the centre of pixel (0, 0)) to
/// physical coordinates in sigma (origin at the wedge tip, y up), and back.
struct Calibration {
  double pixel_size_mm = 0.1;  ///< [mm/px]
  double sigma_mm = 1.2;       ///< particle diameter [mm]
  double origin_x_px = 0,
         origin_y_px = 0;   ///< pixel position of the physical origin (the wedge tip)
  double rotation_deg = 0;  ///< camera rotation: physical axes turned by this angle in the image
  /// no pixel size given (as trackpy works): x, y in px from origin_px (y up), nothing in metres;
  /// pixel_size_mm is then sigma_mm, so that px_per_sigma() = 1
  bool in_pixels = false;
  double px_per_sigma() const { return sigma_mm / pixel_size_mm; }
  void to_pixel(double x, double y, double& px, double& py) const;
  void to_sigma(double px, double py, double& x, double& y) const;
  /// Reads [calibration] (pixel_size, sigma, origin_px, rotation_deg) from a config.
  static Calibration parse(Section s, double pixel_size_default);
  std::string toml() const;
};

struct CameraParams {
  int width = 1024, height = 1024, bits = 16;
  double center_x = -45.0, center_y = -35.0;  ///< the physical point at the image centre [sigma]
  enum class Spot { gaussian, disk };         ///< a Gaussian spot, or the particle's projected disk
  Spot spot = Spot::gaussian;
  double spot_width = 0.2;      ///< Gaussian spot width [sigma]
  double blur = 0.5;            ///< optical blur, Gaussian width [px]
  double peak = 20000;          ///< spot peak above the background [counts]
  double background = 400;      ///< [counts]
  double gain = 1.0;            ///< counts per photoelectron (shot noise); 0: none
  double read_noise = 8.0;      ///< [counts rms]
  double exposure_s = 5e-5;     ///< motion blur: the spot is averaged over the exposure [s]
  bool dark_particles = false;  ///< shadows on a bright background
  Calibration cal;
  static CameraParams parse(Config& cfg, double pixel_size_mm, double sigma_mm);
};

struct CameraParticle {
  double x, y, z, vx, vy;  ///< [sigma], [sigma/s]
  std::uint64_t id;
};

/// Render one frame; the particle positions are those at the middle of the exposure.
Image render_frame(const std::vector<CameraParticle>& particles, const CameraParams& cam, Rng& rng);

}  // namespace granshock::track
