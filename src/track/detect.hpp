// SPDX-License-Identifier: MIT
/// @file Particle detection in one frame, after Crocker & Grier (J. Colloid Interface Sci. 179,
/// 298, 1996) and trackpy: background subtraction and band-pass filtering (Gaussian of width
/// `noise_size` minus a boxcar of side `smoothing_size`), local maxima of the filtered image above
/// a threshold, each the brightest within a disc of radius `separation`, then sub-pixel
/// refinement: the intensity-weighted centroid within a circular mask (recentred until the offset
/// is below 0.6 px), or 2-D Gaussian fits (Levenberg-Marquardt) in which spots that overlap are
/// fitted jointly (track/gaussian_fit.hpp), so that spots that touch do not pull on each other.
/// Each feature carries trackpy's columns: mass (integrated filtered brightness), size (radius of
/// gyration), ecc (eccentricity), signal (peak), raw_mass (integrated raw brightness) and ep (the
/// static position error), so that false detections can be filtered out. The parameters carry
/// trackpy's names and meanings (minmass, maxsize, smoothing_size, percentile, topn, preprocess).
/// Features closer than diameter/2 to the frame's edge are dropped (their spot is cut).
#pragma once
#include <string>
#include <vector>

#include "track/image.hpp"

namespace granshock::track {

struct DetectParams {
  int diameter = 11;        ///< feature mask diameter [px], odd
  double noise_size = 1.0;  ///< Gaussian low-pass width [px]
  int smoothing_size = 0;   ///< side of the background boxcar [px], odd; 0: the diameter
  int separation = 0;       ///< minimum distance between maxima [px]; 0: diameter/2 + 1
  double threshold = 0.0;   ///< on the filtered image [counts]; 0: 4.5 x its estimated noise
  double minmass = 0.0;     ///< drop features with a smaller mass [counts]
  double maxsize = 0.0;     ///< drop features with a larger size (radius of gyration) [px]; 0: none
  double percentile = 0.0;  ///< maxima must also exceed this percentile of the filtered image's
                            ///< lit pixels (trackpy's default 64); 0: the noise threshold alone
  int topn = 0;             ///< keep only the topn most massive features; 0: all
  bool preprocess = true;   ///< false: the frame is already band-passed (no filtering)
  bool invert = false;      ///< dark particles on a bright background
  /// the sub-pixel refinement: the centroid of the filtered spot, or Gaussians fitted to the raw
  /// frame, overlapping spots jointly
  enum class Refine { centroid, gaussian };
  Refine refine = Refine::centroid;
};

/// "centroid" or "gaussian" (a ConfigError naming `prefix`refine otherwise), and back.
DetectParams::Refine parse_refine(const std::string& text, const std::string& prefix);
const char* refine_name(DetectParams::Refine r);

struct Feature {
  double x = 0, y = 0;  ///< pixel coordinates: x along columns, y along rows, origin at the centre
                        ///< of pixel (0, 0)
  double mass = 0, size = 0, signal = 0;
  double ecc = 0;       ///< eccentricity of the filtered spot, 0 (round) to 1 (a line)
  double raw_mass = 0;  ///< the raw frame summed over the mask [counts]
  double ep = 0;        ///< static position error [px] (Savin & Doyle 2005, trackpy's definition)
  double width = 0;     ///< fitted Gaussian width [px] (gaussian refinement), else 0
};

/// What the Gaussian refinement's joint fits did (track/gaussian_fit.hpp), also summed over
/// frames.
struct GaussianFitStats {
  int groups = 0;           ///< groups of two or more spots fitted jointly
  int spots_in_groups = 0;  ///< spots in those groups
  int oversized = 0;  ///< spots in groups above kMaxGroup (gaussian_fit.hpp), fitted one by one
  int rejected = 0;   ///< group fits not taken (a spot left its mask)
  int merged = 0;     ///< fits that converged onto another spot and were dropped
};
GaussianFitStats& operator+=(GaussianFitStats& a, const GaussianFitStats& b);

struct DetectStats {
  double background = 0, noise = 0, threshold = 0;
  int maxima = 0;
  GaussianFitStats fits;  ///< zero with the centroid refinement
};

/// Validate parameters (ConfigError naming the key under `prefix`).
void validate(const DetectParams& p, const std::string& prefix);

std::vector<Feature> detect(const Image& img, const DetectParams& p, DetectStats* stats = nullptr);

}  // namespace granshock::track
