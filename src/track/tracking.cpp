// SPDX-License-Identifier: MIT
/// @file Tracking pipeline and fields from tracks (see tracking.hpp).
#include "track/tracking.hpp"

#include <fmt/format.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>

#include "core/provenance.hpp"
#include "core/run_dir.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/io.hpp"
#include "core/progress.hpp"
#include "fields/accumulator.hpp"
#include "fields/knudsen.hpp"
#include "granshock/version.hpp"

namespace granshock::track {

namespace fs = std::filesystem;

void compute_velocities(Tracks& t, double kink) {
  const std::size_t n = t.size_rows();
  t.vx.assign(n, NAN);
  t.vy.assign(n, NAN);
  std::map<std::int64_t, std::vector<std::size_t>> by_id;
  for (std::size_t k = 0; k < n; ++k) by_id[t.id[k]].push_back(k);
  const double dt = t.frame_interval_s;
  for (auto& entry : by_id) {
    auto& rows =
        entry.second;  // a reference, not a structured binding: clang 14 cannot capture those
    std::sort(rows.begin(), rows.end(),
              [&](std::size_t a, std::size_t b) { return t.frame[a] < t.frame[b]; });
    const std::size_t m = rows.size();
    // displacement per frame over the interval (q-1, q), q = 1..m-1 (frames may be skipped: none
    // here)
    auto disp = [&](std::size_t q, double& dx, double& dy) {
      const double span = static_cast<double>(t.frame[rows[q]] - t.frame[rows[q - 1]]);
      dx = (t.x[rows[q]] - t.x[rows[q - 1]]) / span;
      dy = (t.y[rows[q]] - t.y[rows[q - 1]]) / span;
    };
    for (std::size_t q = 0; q < m; ++q) {
      double vx = NAN, vy = NAN;
      if (m == 1) {
      } else if (q == 0) {
        disp(1, vx, vy);
      } else if (q + 1 == m) {
        disp(q, vx, vy);
      } else {
        double bx, by, fx, fy;
        disp(q, bx, by);
        disp(q + 1, fx, fy);
        vx = 0.5 * (bx + fx);
        vy = 0.5 * (by + fy);
        if (kink > 0 && std::hypot(fx - bx, fy - by) > kink) {
          // A collision between the frames: the velocity at this frame is the one on the side
          // that agrees with its own neighbour (the course before, or the course after).
          double ex = NAN, ey = NAN, gx = NAN, gy = NAN;
          if (q >= 2) disp(q - 1, ex, ey);
          if (q + 2 < m) disp(q + 2, gx, gy);
          const double back_ok = std::isfinite(ex) ? std::hypot(bx - ex, by - ey) : INFINITY;
          const double fwd_ok = std::isfinite(gx) ? std::hypot(fx - gx, fy - gy) : INFINITY;
          if (back_ok < fwd_ok)
            vx = bx, vy = by;
          else if (fwd_ok < back_ok)
            vx = fx, vy = fy;
        }
      }
      t.vx[rows[q]] = vx / dt;
      t.vy[rows[q]] = vy / dt;
    }
  }
}

double localisation_error_px(const Tracks& t) {
  std::map<std::int64_t, std::vector<std::size_t>> by_id;
  for (std::size_t k = 0; k < t.size_rows(); ++k) by_id[t.id[k]].push_back(k);
  std::vector<double> d2x, d2y;
  for (auto& [id, rows] : by_id)
    for (std::size_t q = 1; q + 1 < rows.size(); ++q) {
      const std::size_t a = rows[q - 1], b = rows[q], c = rows[q + 1];
      if (t.frame[c] - t.frame[a] != 2) continue;
      d2x.push_back(t.x_px[a] - 2 * t.x_px[b] + t.x_px[c]);
      d2y.push_back(t.y_px[a] - 2 * t.y_px[b] + t.y_px[c]);
    }
  if (d2x.size() < 10) return NAN;
  auto mad = [](std::vector<double> v) {
    auto med = [](std::vector<double>& u) {
      std::nth_element(u.begin(), u.begin() + static_cast<std::ptrdiff_t>(u.size() / 2), u.end());
      return u[u.size() / 2];
    };
    const double m = med(v);
    for (auto& x : v) x = std::abs(x - m);
    return 1.4826 * med(v);
  };
  const double sx = mad(d2x), sy = mad(d2y);
  return std::sqrt(0.5 * (sx * sx + sy * sy) / 6.0);
}

namespace {
void renamed(Section& s, const char* old_key, const char* new_key, const char* meaning) {
  if (s.has(old_key))
    s.fail(old_key, fmt::format("'{}' ({}): the key was renamed", new_key, meaning),
           "the old name");
}
}  // namespace

TrackOptions parse_track_config(Config& cfg, double pixel_size_mm, double frame_interval_s) {
  TrackOptions o;
  o.cal = Calibration::parse(cfg.section("calibration"), pixel_size_mm);
  Section d = cfg.section("detect");
  // trackpy's names (one set for the CLI, Python and docs); the names used before are refused
  // naming the new one
  renamed(d, "min_mass", "minmass", "the same meaning");
  renamed(d, "smoothing", "smoothing_size",
          "the boxcar's side, 2 x smoothing + 1, as trackpy's smoothing_size");
  o.detect.diameter = static_cast<int>(d.get_int("diameter", 11, 3, 101));
  o.detect.noise_size = d.get_double("noise_size", 1.0, "px", 1e-3);
  o.detect.smoothing_size = static_cast<int>(d.get_int("smoothing_size", 0, 0, 401));
  o.detect.separation = static_cast<int>(d.get_int("separation", 0, 0, 200));
  o.detect.threshold = d.get_double("threshold", 0.0, "counts", 0.0);
  o.detect.minmass = d.get_double("minmass", 0.0, "counts", 0.0);
  o.detect.maxsize = d.get_double("maxsize", 0.0, "px", 0.0);
  o.detect.percentile = d.get_double("percentile", 0.0, "%", 0.0, 99.999);
  o.detect.topn = static_cast<int>(d.get_int("topn", 0, 0, 100000000));
  o.detect.preprocess = d.get_bool("preprocess", true);
  o.detect.invert = d.get_bool("invert", false);
  o.detect.refine = parse_refine(d.get_choice("refine", "centroid", {"centroid", "gaussian"}), "");
  validate(o.detect, "detect.");
  Section l = cfg.section("link");
  renamed(l, "search_radius", "search_range", "the same meaning, trackpy's name");
  renamed(l, "first_radius", "first_range", "the same meaning");
  o.link.search_radius = l.get_double("search_range", 6.0, "px", 0.1);
  o.link.flow_cell = l.get_double("flow_cell", 64.0, "px", 1.0);
  o.link.first_radius = l.get_double("first_range", 0.0, "px", 0.0);
  o.link.memory = static_cast<int>(l.get_int("memory", 0, 0, 1000));
  o.link.predict = l.get_choice("predictor", "flow", {"flow", "none"}) == "flow";
  o.link.strategy = parse_strategy(l.get_choice("strategy", "optimal", {"optimal", "greedy"}), "");
  o.frame_interval_s = frame_interval_s;
  return o;
}

void write_tracks(const fs::path& path, const Tracks& t) {
  AtomicPath ap(path);
  {
    h5::File f(ap.str(), h5::File::Mode::truncate);
    f.write("frame", t.frame);
    f.write("id", t.id);
    f.write("x_px", t.x_px, 1, "px");
    f.write("y_px", t.y_px, 1, "px");
    const char* len = t.in_pixels ? "px" : "sigma";  // tracked without a pixel size: pixels
    f.write("x", t.x, 1, len);
    f.write("y", t.y, 1, len);
    f.write("vx", t.vx, 1, t.in_pixels ? "px/s" : "sigma/s");
    f.write("vy", t.vy, 1, t.in_pixels ? "px/s" : "sigma/s");
    auto scaled = [](const std::vector<double>& v, double s) {
      std::vector<double> o(v);
      for (auto& x : o) x *= s;
      return o;
    };
    f.write("x_m", scaled(t.x, t.sigma_m), 1, "m");
    f.write("y_m", scaled(t.y, t.sigma_m), 1, "m");
    f.write("vx_ms", scaled(t.vx, t.sigma_m), 1, "m/s");
    f.write("vy_ms", scaled(t.vy, t.sigma_m), 1, "m/s");
    f.write("mass", t.mass, 1, "counts");
    f.write("size", t.size, 1, "px");
    f.write("signal", t.signal, 1, "counts");
    f.write("ecc", t.ecc, 1, "1");
    f.write("raw_mass", t.raw_mass, 1, "counts");
    f.write("ep", t.ep, 1, "px");
    // one dimension, `row`, as an HDF5 dimension scale on every column: xarray (h5netcdf) opens
    // the file as a Dataset of columns over `row` (without it, it refused the file)
    std::vector<std::int64_t> row(t.size_rows());
    for (std::size_t i = 0; i < row.size(); ++i) row[i] = static_cast<std::int64_t>(i);
    f.write("row", row);
    f.make_dimension_scale("row", "row");
    for (const char* c : {"frame", "id", "x_px", "y_px", "x", "y", "vx", "vy", "x_m", "y_m",
                          "vx_ms", "vy_ms", "mass", "size", "signal", "ecc", "raw_mass", "ep"})
      f.attach_dimension_scale(c, "row", 0);
    f.attr("/", "format", "granshock-tracks-1");
    f.attr("/", "frame_interval_s", t.frame_interval_s);
    f.attr("/", "sigma_m", t.sigma_m);
    f.attr("/", "calibration", t.calibration_toml);
    f.attr("/", "calibrated", std::int64_t{t.in_pixels ? 0 : 1});
    // not "coordinates": CF readers (xarray) take that attribute for a list of coordinate names
    f.attr("/", "coordinate_system",
           std::string("x_px along image columns, y_px along rows, origin at the centre of the "
                       "first pixel; x, y in ") +
               (t.in_pixels ? "px (no pixel size given; the metre columns are NaN)" : "sigma") +
               " from the calibration origin, y up");
    f.close();  // checked: a failed final write is an error, not a rename
  }
  ap.commit();
}

Tracks read_tracks(const fs::path& path) {
  if (!fs::exists(path))
    throw IoError(fmt::format("tracks file '{}': no such file", path.string()));
  h5::File f(path.string(), h5::File::Mode::read);
  std::string format;
  try {
    format = f.read_attr_string("/", "format");
  } catch (const Error&) {
  }
  if (format != "granshock-tracks-1")
    throw IoError(
        fmt::format("'{}': not a granshock tracks file (attribute 'format' is '{}', expected "
                    "'granshock-tracks-1')",
                    path.string(), format));
  Tracks t;
  t.frame = f.read_int64("frame");
  t.id = f.read_int64("id");
  t.x_px = f.read_double("x_px");
  t.y_px = f.read_double("y_px");
  t.x = f.read_double("x");
  t.y = f.read_double("y");
  t.vx = f.read_double("vx");
  t.vy = f.read_double("vy");
  t.mass = f.read_double("mass");
  t.size = f.read_double("size");
  t.signal = f.read_double("signal");
  if (f.exists("ecc")) {  // written since the trackpy columns (older files lack them)
    t.ecc = f.read_double("ecc");
    t.raw_mass = f.read_double("raw_mass");
    t.ep = f.read_double("ep");
  } else {
    t.ecc.assign(t.frame.size(), std::nan(""));
    t.raw_mass = t.ep = t.ecc;
  }
  t.frame_interval_s = f.read_attr_double("/", "frame_interval_s");
  t.sigma_m = f.read_attr_double("/", "sigma_m");
  t.calibration_toml = f.read_attr_string("/", "calibration");
  t.in_pixels = f.has_attr("/", "calibrated") && f.read_attr_int64("/", "calibrated") == 0;
  const std::size_t n = t.frame.size();
  for (const auto* v : {&t.x_px, &t.y_px, &t.x, &t.y, &t.vx, &t.vy, &t.mass, &t.size, &t.signal,
                        &t.ecc, &t.raw_mass, &t.ep})
    if (v->size() != n)
      throw IoError(
          fmt::format("'{}': datasets disagree in length ({} frames rows, another has {})",
                      path.string(), n, v->size()));
  if (t.id.size() != n)
    throw IoError(fmt::format("'{}': 'id' has {} rows, 'frame' {}", path.string(), t.id.size(), n));
  // a crafted or damaged file must not hang a consumer (frame 2^62 made `fields`
  // loop over 2^62 frames): frame numbers count camera frames, at most 2^31 of them
  constexpr std::int64_t kMaxFrame = (std::int64_t{1} << 31) - 1;
  for (std::size_t k = 0; k < n; ++k)
    if (t.frame[k] < 0 || t.frame[k] > kMaxFrame)
      throw IoError(
          fmt::format("'{}': dataset 'frame', row {}: expected a frame number in [0, {}], found {}",
                      path.string(), k, kMaxFrame, t.frame[k]));
  for (const auto& [name, v] :
       {std::pair{"x", &t.x}, {"y", &t.y}, {"x_px", &t.x_px}, {"y_px", &t.y_px}})
    for (std::size_t k = 0; k < n; ++k)
      if (!std::isfinite((*v)[k]))
        throw IoError(
            fmt::format("'{}': dataset '{}', row {}: expected a finite position, found {}",
                        path.string(), name, k, (*v)[k]));
  if (!(t.frame_interval_s > 0) || !std::isfinite(t.frame_interval_s))
    throw IoError(
        fmt::format("'{}': attribute 'frame_interval_s': expected a finite time > 0 s, found {}",
                    path.string(), t.frame_interval_s));
  if (!t.in_pixels && (!(t.sigma_m > 0) || !std::isfinite(t.sigma_m)))
    throw IoError(fmt::format("'{}': attribute 'sigma_m': expected a finite length > 0 m, found {}",
                              path.string(), t.sigma_m));
  return t;
}

namespace {

// ---- the stages of run_track

/// Every frame's features, and what the summary reports of the frames.
struct Detected {
  std::vector<std::vector<Feature>> feats;
  std::vector<std::string> source;
  std::vector<double> bg, noise;
  GaussianFitStats fits;  ///< the joint Gaussian fits' counts summed over the frames
  int W = -1, H = -1, bits = -1;
  std::string recorded_interval;  ///< "granshock:frame_interval_s" of every frame ("" none)
  double detect_s = 0;
};

// The time between frames: --frame-interval, or the one the frames record (granshock render
// writes it into each PNG); both given, they must agree to round-off.
TrackOptions with_interval(TrackOptions opt, const Detected& dt,
                           const std::vector<fs::path>& frames) {
  double rec = std::nan("");
  if (!dt.recorded_interval.empty()) {
    std::size_t used = 0;
    try {
      rec = std::stod(dt.recorded_interval, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != dt.recorded_interval.size() || !(rec > 0) || !std::isfinite(rec))
      throw IoError(
          fmt::format("frame '{}': text 'granshock:frame_interval_s': expected a "
                      "finite time > 0 s, found '{}'",
                      frames.front().string(), dt.recorded_interval));
  }
  if (std::isnan(opt.frame_interval_s)) {
    if (std::isnan(rec))
      throw ConfigError(
          "--frame-interval: required (the time between frames [s]); the frames record none "
          "(granshock render's frames do)");
    opt.frame_interval_s = rec;
  } else if (!std::isnan(rec) && std::abs(opt.frame_interval_s - rec) > 1e-9 * rec) {
    throw ConfigError(fmt::format(
        "--frame-interval: {} s, but the frames record {} s between them ('{}'); leave it out "
        "or give the frames' own",
        opt.frame_interval_s, rec, frames.front().string()));
  }
  return opt;
}

// 1. detection, frame by frame (multi-page TIFFs page by page); every frame one size and depth
Detected detect_frames(const std::vector<fs::path>& frames, const TrackOptions& opt) {
  Detected dt;
  std::string first_name;
  Progress progress(!opt.quiet);
  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    const auto pages = read_image(frames[fi]);
    for (std::size_t pg = 0; pg < pages.size(); ++pg) {
      const Image& img = pages[pg];
      const std::string name = pages.size() > 1 ? fmt::format("{} page {}", frames[fi].string(), pg)
                                                : frames[fi].string();
      if (dt.W < 0) {
        dt.W = img.width;
        dt.H = img.height;
        dt.bits = img.bits;
        first_name = name;
        dt.recorded_interval = img.text_value("granshock:frame_interval_s");
        (void)with_interval(opt, dt, frames);  // a missing or contradicted interval: now
      } else if (img.width != dt.W || img.height != dt.H) {
        throw IoError(fmt::format(
            "frame '{}': {} x {} px, but '{}' is {} x {} px (all frames must have one size)", name,
            img.width, img.height, first_name, dt.W, dt.H));
      } else if (img.bits != dt.bits) {
        throw IoError(fmt::format(
            "frame '{}': {} bits per pixel, but '{}' has {} (all frames must have one depth)", name,
            img.bits, first_name, dt.bits));
      } else if (img.text_value("granshock:frame_interval_s") != dt.recorded_interval) {
        throw IoError(fmt::format(
            "frame '{}': records a frame interval of '{}' s, but '{}' records '{}' (frames of "
            "different renders?)",
            name, img.text_value("granshock:frame_interval_s"), first_name, dt.recorded_interval));
      }
      const auto d0 = std::chrono::steady_clock::now();
      DetectStats ds;
      try {
        dt.feats.push_back(detect(img, opt.detect, &ds));
      } catch (const IoError& e) {
        throw IoError(fmt::format("frame '{}': {}", name, e.what()));
      }
      dt.detect_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - d0).count();
      dt.source.push_back(name);
      dt.bg.push_back(ds.background);
      dt.noise.push_back(ds.noise);
      dt.fits += ds.fits;
    }
    progress.update(
        static_cast<double>(fi + 1) / frames.size(),
        fmt::format("frame {} of {}, {} features, {:.0f} frames/s detection", fi + 1, frames.size(),
                    dt.feats.back().size(), dt.feats.size() / std::max(dt.detect_s, 1e-9)));
  }
  progress.finish();
  return dt;
}

// 3. the table of features with their track ids, in pixels and in the calibrated frame
Tracks tracks_of(const std::vector<std::vector<Feature>>& feats,
                 const std::vector<std::vector<std::int64_t>>& ids, const TrackOptions& opt) {
  Tracks t;
  t.frame_interval_s = opt.frame_interval_s;
  t.in_pixels = opt.cal.in_pixels;
  t.sigma_m = t.in_pixels ? std::nan("") : opt.cal.sigma_mm * 1e-3;
  t.calibration_toml = opt.cal.toml();
  for (std::size_t k = 0; k < feats.size(); ++k)
    for (std::size_t i = 0; i < feats[k].size(); ++i) {
      const Feature& f = feats[k][i];
      double x, y;
      opt.cal.to_sigma(f.x, f.y, x, y);
      t.frame.push_back(static_cast<std::int64_t>(k));
      t.id.push_back(ids[k][i]);
      t.x_px.push_back(f.x);
      t.y_px.push_back(f.y);
      t.x.push_back(x);
      t.y.push_back(y);
      t.mass.push_back(f.mass);
      t.size.push_back(f.size);
      t.signal.push_back(f.signal);
      t.ecc.push_back(f.ecc);
      t.raw_mass.push_back(f.raw_mass);
      t.ep.push_back(f.ep);
    }
  return t;
}

// 5. summary.json
nlohmann::ordered_json track_summary(const Detected& dt, const Tracks& t, const LinkStats& ls,
                                     const TrackOptions& opt, double eps, double kink,
                                     double wall) {
  std::vector<std::int64_t> per_frame;
  for (const auto& f : dt.feats) per_frame.push_back(static_cast<std::int64_t>(f.size()));
  std::map<std::int64_t, int> len;
  for (auto id : t.id) ++len[id];
  std::vector<int> lengths;
  for (auto& [id, n] : len) lengths.push_back(n);
  std::sort(lengths.begin(), lengths.end());
  const auto mean = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  };
  nlohmann::ordered_json j = provenance("track");
  j["frames"] = dt.feats.size();
  j["frame_size_px"] = {dt.W, dt.H};
  j["bits"] = dt.bits;
  j["frame_interval_s"] = opt.frame_interval_s;
  j["features_total"] = t.size_rows();
  j["features_per_frame"] = per_frame;
  j["features_per_frame_mean"] =
      dt.feats.empty() ? 0.0 : static_cast<double>(t.size_rows()) / dt.feats.size();
  j["background_counts_mean"] = mean(dt.bg);
  j["noise_counts_mean"] = mean(dt.noise);
  if (opt.detect.refine == DetectParams::Refine::gaussian)
    j["gaussian_fits"] = {{"groups_fitted_jointly", dt.fits.groups},
                          {"spots_in_groups", dt.fits.spots_in_groups},
                          {"spots_of_oversized_groups", dt.fits.oversized},
                          {"group_fits_not_taken", dt.fits.rejected},
                          {"merged_onto_another_spot", dt.fits.merged}};
  j["linking"] = {{"links", ls.links},
                  {"tracks", ls.tracks},
                  {"predicted_by_track", ls.predicted_by_track},
                  {"predicted_by_flow", ls.predicted_by_flow},
                  {"second_chance", ls.second_chance},
                  {"strategy", strategy_name(opt.link.strategy)},
                  {"subnets_solved", ls.subnets},
                  {"subnets_linked_greedily", ls.oversized_subnets},
                  {"median_track_length_frames", lengths.empty() ? 0 : lengths[lengths.size() / 2]},
                  {"gaps_closed", ls.gaps_closed},
                  {"search_range_px", opt.link.search_radius}};
  j["localisation_error_px"] = std::isfinite(eps) ? nlohmann::json(eps) : nlohmann::json();
  j["localisation_error_sigma"] =
      std::isfinite(eps) ? nlohmann::json(eps / opt.cal.px_per_sigma()) : nlohmann::json();
  j["localisation_error_definition"] =
      "robust rms of the second differences of pixel positions along tracks / sqrt(6); "
      "includes real accelerations (collisions are rejected by the MAD)";
  j["velocity_kink_threshold_sigma_per_frame"] = kink;
  j["velocity_definition"] =
      "central difference over the neighbouring frames; where the two one-sided displacements "
      "differ "
      "by more than the kink threshold (a collision), the side that agrees with its own neighbour";
  j["detect"] = {{"diameter_px", opt.detect.diameter},
                 {"noise_size_px", opt.detect.noise_size},
                 {"refine", refine_name(opt.detect.refine)},
                 {"invert", opt.detect.invert},
                 {"threshold", opt.detect.threshold},
                 {"minmass", opt.detect.minmass},
                 {"maxsize", opt.detect.maxsize},
                 {"percentile", opt.detect.percentile},
                 {"topn", opt.detect.topn},
                 {"preprocess", opt.detect.preprocess},
                 {"separation_px", opt.detect.separation},
                 {"smoothing_size_px", opt.detect.smoothing_size}};
  j["link"] = {{"first_range_px", opt.link.first_radius},
               {"memory_frames", opt.link.memory},
               {"predictor", opt.link.predict ? "flow" : "none"}};
  const auto unless_pixels = [&](double v) {
    return opt.cal.in_pixels ? nlohmann::json() : nlohmann::json(v);
  };
  j["calibration"] = {{"in_pixels", opt.cal.in_pixels},
                      {"pixel_size_mm", unless_pixels(opt.cal.pixel_size_mm)},
                      {"sigma_mm", unless_pixels(opt.cal.sigma_mm)},
                      {"px_per_sigma", unless_pixels(opt.cal.px_per_sigma())},
                      {"origin_px", {opt.cal.origin_x_px, opt.cal.origin_y_px}},
                      {"rotation_deg", opt.cal.rotation_deg}};
  j["detection_frames_per_second"] = dt.feats.size() / std::max(dt.detect_s, 1e-9);
  j["wall_seconds"] = wall;
  j["outputs"] = {"tracks.h5", "summary.json"};
  return j;
}

TrackResult run_track_detected(const Detected& dt, const TrackOptions& opt, const fs::path& out,
                               std::chrono::steady_clock::time_point t0) {
  LinkStats ls;
  const auto ids = link(dt.feats, opt.link, &ls);
  Tracks t = tracks_of(dt.feats, ids, opt);
  // 4. kink threshold: 5 standard deviations of the second difference of positions (sqrt(6) eps)
  // plus the free-fall change of displacement per frame, g dt^2 (in pixels the free-fall term is
  // unknown and left out)
  const double eps = localisation_error_px(t);
  const double g_sigma = t.in_pixels ? 0.0 : 9.81 / t.sigma_m;
  const double kink = std::isfinite(eps)
                          ? 5 * std::sqrt(6.0) * eps / opt.cal.px_per_sigma() +
                                2 * g_sigma * opt.frame_interval_s * opt.frame_interval_s
                          : 0.0;
  compute_velocities(t, kink);
  write_tracks(out / "tracks.h5", t);
  // 5.
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::ordered_json j = track_summary(dt, t, ls, opt, eps, kink, wall);
  write_summary(out, j.dump(2) + "\n");
  TrackResult res;
  res.frames = dt.feats.size();
  res.features_per_frame_mean =
      dt.feats.empty() ? 0.0 : static_cast<double>(t.size_rows()) / dt.feats.size();
  res.tracks = ls.tracks;
  res.median_track_length_frames = j["linking"]["median_track_length_frames"].get<int>();
  res.localisation_error_px = eps;
  res.detection_frames_per_second = dt.feats.size() / std::max(dt.detect_s, 1e-9);
  res.wall_seconds = wall;
  return res;
}

}  // namespace

// The pipeline: 1. detection per frame; 2. linking; 3. the table of tracks; 4. velocities (kink-
// aware) into tracks.h5; 5. summary.json.
TrackResult run_track(const std::vector<fs::path>& frames, const TrackOptions& opt,
                      const fs::path& out) {
#ifdef __GLIBC__
  // Frames are a few MB each, allocated and freed per frame: keep them on the heap instead of a
  // fresh mmap (and its page faults) every time.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
  validate(opt.detect, "detect.");
  if (!std::isnan(opt.frame_interval_s) &&
      (!(opt.frame_interval_s > 0) || !std::isfinite(opt.frame_interval_s)))
    throw ConfigError(fmt::format("--frame-interval: expected a finite time > 0 s, found {}",
                                  opt.frame_interval_s));
  fs::create_directories(out);
  const auto t0 = std::chrono::steady_clock::now();
  // 1.-3.
  const Detected dt = detect_frames(frames, opt);
  return run_track_detected(dt, with_interval(opt, dt, frames), out, t0);
}

nlohmann::json track_fields(const fs::path& tracks_h5, const TrackFieldsOptions& opt,
                            const fs::path& dir) {
  const Tracks t = read_tracks(tracks_h5);
  if (t.size_rows() == 0)
    throw IoError(fmt::format("'{}': no tracked features", tracks_h5.string()));
  if (t.in_pixels)
    throw ConfigError(fmt::format(
        "'{}': the tracks are in pixels (tracked without --pixel-size or a [calibration] "
        "pixel_size); fields need the pixel size and the grain diameter: track again with "
        "--pixel-size MM (and --sigma MM)",
        tracks_h5.string()));
  if (!(opt.bin > 0))
    throw ConfigError(fmt::format("--bin: expected > 0 sigma, found {}", opt.bin));
  double x0 = opt.x0, x1 = opt.x1, y0 = opt.y0, y1 = opt.y1;
  const char* extent = std::isnan(x0) ? "the tracks' extent (no --extent)" : "--extent";
  if (std::isnan(x0)) {
    x0 = *std::min_element(t.x.begin(), t.x.end());
    x1 = *std::max_element(t.x.begin(), t.x.end());
    y0 = *std::min_element(t.y.begin(), t.y.end());
    y1 = *std::max_element(t.y.begin(), t.y.end());
    x0 = std::floor(x0 / opt.bin) * opt.bin;
    y0 = std::floor(y0 / opt.bin) * opt.bin;
    x1 = std::ceil(x1 / opt.bin) * opt.bin;
    y1 = std::ceil(y1 / opt.bin) * opt.bin;
  }
  if (!(x1 > x0 && y1 > y0) || !std::isfinite(x1 - x0) || !std::isfinite(y1 - y0))
    throw ConfigError(fmt::format("{}: expected finite X0 < X1 and Y0 < Y1, found {},{},{},{}",
                                  extent, x0, x1, y0, y1));
  // the bins per direction as a double first: an extent of 1e300 overflowed the int, and a
  // single column ended in HDF5's "cannot attach the scale" after the whole accumulation
  const double nxd = std::round((x1 - x0) / opt.bin), nyd = std::round((y1 - y0) / opt.bin);
  constexpr double kMaxBins = 1 << 30;
  if (!(nxd >= 2 && nyd >= 2 && nxd <= kMaxBins && nyd <= kMaxBins))
    throw ConfigError(fmt::format(
        "{} {},{},{},{} with --bin {}: {:.3g} x {:.3g} bins; expected 2 to 2^30 bins in each "
        "direction",
        extent, x0, x1, y0, y1, opt.bin, nxd, nyd));
  fields::Grid2D g;
  g.x0 = x0;
  g.y0 = y0;
  g.dx = g.dy = opt.bin;
  g.nx = static_cast<int>(nxd);
  g.ny = static_cast<int>(nyd);
  fields::Accumulator acc(g, opt.blocks);
  const std::int64_t nframes = *std::max_element(t.frame.begin(), t.frame.end()) + 1;
  auto block = [&](std::int64_t f) {
    return static_cast<int>(std::min<std::int64_t>(f * opt.blocks / nframes, opt.blocks - 1));
  };
  for (std::int64_t f = 0; f < nframes; ++f) {
    acc.add_sample(block(f));
    acc.add_time(block(f), t.frame_interval_s);
  }
  std::size_t used = 0;
  for (std::size_t k = 0; k < t.size_rows(); ++k) {
    if (!std::isfinite(t.vx[k]) || !std::isfinite(t.vy[k])) continue;
    acc.add_particle(block(t.frame[k]), t.x[k], t.y[k], Vec3{t.vx[k], t.vy[k], 0.0});
    ++used;
  }
  fields::FinalizeParams fp;
  fp.gap = opt.gap;
  fp.velocity_unit = t.sigma_m;  // velocities are in sigma/s
  fp.sigma_m = t.sigma_m;
  fields::FieldSet fs = acc.finalize(fp);
  // Only in-plane quantities are measured: drop what needs v_z or the collisional stress.
  const std::vector<std::string> lacks{"uz",
                                       "T_zz",
                                       "T",
                                       "pressure_kinetic",
                                       "pressure_collisional",
                                       "sound_speed",
                                       "sound_speed_ideal",
                                       "mach",
                                       "mach_ideal"};
  std::erase_if(fs.fields, [&](const fields::Field& f) {
    return std::find(lacks.begin(), lacks.end(), f.name) != lacks.end();
  });
  fields::add_knudsen_fields(fs, {t.sigma_m, 1.0});
  fs::create_directories(dir);
  std::string lack_list;
  for (const auto& l : lacks) lack_list += (lack_list.empty() ? "" : ", ") + l;
  std::string config_text = t.calibration_toml;
  if (!opt.solid_config.empty()) config_text = opt.solid_config;
  fields::WriteExtras ex;
  ex.attrs = {{"lacks", lack_list},
              {"lacks_reason", "a camera measures in-plane positions and velocities only"}};
  ex.raw = &acc;  // sequences of several cameras or runs merge exactly with fields --merge
  ex.params = &fp;
  fields::write_fields(
      (dir / "fields.h5").string(), fs, config_text, "granshock track: " + tracks_h5.string(),
      static_cast<double>(nframes) * t.frame_interval_s, static_cast<double>(nframes), ex);
  nlohmann::ordered_json j = granshock::provenance("fields (tracks)");
  j["tracks"] = tracks_h5.string();
  j["frames"] = nframes;
  j["features_used"] = used;
  j["grid"] = {{"x0", g.x0}, {"y0", g.y0}, {"bin", opt.bin}, {"nx", g.nx}, {"ny", g.ny}};
  j["gap_sigma"] = opt.gap;
  j["lacks"] = lacks;
  j["lacks_reason"] =
      "a camera measures in-plane positions and velocities only: no v_z, no collisional stress";
  j["outputs"] = {"fields.h5", "fields.xdmf", "summary.json"};
  write_summary(dir, j.dump(2) + "\n");
  return j;
}

}  // namespace granshock::track
