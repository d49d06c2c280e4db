// SPDX-License-Identifier: MIT
/// @file Detection (see detect.hpp).
#include "track/detect.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <utility>

#include "core/error.hpp"
#include "track/gaussian_fit.hpp"

namespace granshock::track {

void validate(const DetectParams& p, const std::string& prefix) {
  if (p.diameter < 3 || p.diameter % 2 == 0 || p.diameter > 101)
    throw ConfigError(fmt::format(
        "{}diameter: expected an odd number of pixels in [3, 101], found {}", prefix, p.diameter));
  if (!(p.noise_size > 0 && p.noise_size < p.diameter))
    throw ConfigError(fmt::format("{}noise_size: expected a width in (0, diameter) px, found {}",
                                  prefix, p.noise_size));
  if (p.smoothing_size < 0 || (p.smoothing_size > 0 && p.smoothing_size % 2 == 0))
    throw ConfigError(
        fmt::format("{}smoothing_size: expected an odd side in pixels (0: the diameter), found {}",
                    prefix, p.smoothing_size));
  if (p.separation < 0 || p.topn < 0)
    throw ConfigError(fmt::format("{}separation, topn: expected whole numbers >= 0, found {}, {}",
                                  prefix, p.separation, p.topn));
  for (const auto& [name, v] : {std::pair{"threshold", p.threshold}, {"minmass", p.minmass}})
    if (!(std::isfinite(v) && v >= 0))
      throw ConfigError(
          fmt::format("{}{}: expected a finite number >= 0 [counts], found {}", prefix, name, v));
  if (!(std::isfinite(p.maxsize) && p.maxsize >= 0))
    throw ConfigError(fmt::format("{}maxsize: expected a finite size >= 0 px (0: none), found {}",
                                  prefix, p.maxsize));
  if (!(p.percentile >= 0 && p.percentile < 100))
    throw ConfigError(
        fmt::format("{}percentile: expected a percentile in [0, 100) (0: off), found {}", prefix,
                    p.percentile));
}

GaussianFitStats& operator+=(GaussianFitStats& a, const GaussianFitStats& b) {
  a.groups += b.groups;
  a.spots_in_groups += b.spots_in_groups;
  a.oversized += b.oversized;
  a.rejected += b.rejected;
  a.merged += b.merged;
  return a;
}

DetectParams::Refine parse_refine(const std::string& text, const std::string& prefix) {
  if (text == "centroid") return DetectParams::Refine::centroid;
  if (text == "gaussian") return DetectParams::Refine::gaussian;
  throw ConfigError(
      fmt::format("{}refine: expected \"centroid\" or \"gaussian\", found \"{}\"", prefix, text));
}

const char* refine_name(DetectParams::Refine r) {
  return r == DetectParams::Refine::gaussian ? "gaussian" : "centroid";
}

namespace {

// Separable Gaussian blur (clamped edges) of `in` into `out`, width s [px], truncated at 3 s.
// Both passes work on whole rows held in cache: the horizontal pass tap by tap along a padded
// row, the vertical pass as a weighted sum of 2r+1 rows of the horizontal result.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define GRANSHOCK_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define GRANSHOCK_CLONES
#endif

GRANSHOCK_CLONES void gaussian_blur(const std::vector<float>& in, std::vector<float>& out, int w,
                                    int h, double s) {
  const int r = std::max(1, static_cast<int>(std::ceil(3 * s)));
  std::vector<float> k(2 * r + 1);
  double sum = 0;
  for (int i = -r; i <= r; ++i)
    sum += k[i + r] = static_cast<float>(std::exp(-0.5 * i * i / (s * s)));
  for (auto& v : k) v = static_cast<float>(v / sum);
  thread_local std::vector<float> tmp, row;
  tmp.resize(in.size());
  row.resize(static_cast<std::size_t>(w + 2 * r));
  for (int y = 0; y < h; ++y) {
    const float* src = in.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < r; ++x) row[x] = src[0], row[w + r + x] = src[w - 1];
    std::copy(src, src + w, row.begin() + r);
    float* dst = tmp.data() + static_cast<std::size_t>(y) * w;
    const float k0 = k[0];
    for (int x = 0; x < w; ++x) dst[x] = k0 * row[x];
    for (int i = 1; i <= 2 * r; ++i) {
      const float ki = k[i];
      const float* src_i = row.data() + i;
      for (int x = 0; x < w; ++x) dst[x] += ki * src_i[x];
    }
  }
  out.resize(in.size());
  for (int y = 0; y < h; ++y) {
    float* dst = out.data() + static_cast<std::size_t>(y) * w;
    const float* s0 = tmp.data() + static_cast<std::size_t>(std::clamp(y - r, 0, h - 1)) * w;
    for (int x = 0; x < w; ++x) dst[x] = k[0] * s0[x];
    for (int i = 1; i <= 2 * r; ++i) {
      const float ki = k[i];
      const float* si = tmp.data() + static_cast<std::size_t>(std::clamp(y - r + i, 0, h - 1)) * w;
      for (int x = 0; x < w; ++x) dst[x] += ki * si[x];
    }
  }
}

// Boxcar mean over (2r+1)^2 with clamped edges. Frame values are integer counts (at most
// 65535), so every sum is an exact integer: horizontal box sums from a row prefix sum, then a
// running sum down the columns; 32-bit when the largest sum fits, else 64-bit.
template <class I>
GRANSHOCK_CLONES void boxcar_t(const std::vector<float>& in, std::vector<float>& out, int w, int h,
                               int r) {
  thread_local std::vector<I> tmp, acc, prefix;
  tmp.resize(in.size());
  prefix.resize(static_cast<std::size_t>(w + 2 * r + 2));
  for (int y = 0; y < h; ++y) {
    const float* src = in.data() + static_cast<std::size_t>(y) * w;
    // prefix[j] = sum of the padded row before padded index j (padded index = x + r)
    I a = 0;
    prefix[0] = 0;
    for (int j = 0; j < r; ++j) prefix[j + 1] = a += static_cast<I>(src[0]);
    for (int x = 0; x < w; ++x) prefix[x + r + 1] = a += static_cast<I>(src[x]);
    for (int j = 0; j <= r; ++j) prefix[w + r + 1 + j] = a += static_cast<I>(src[w - 1]);
    I* dst = tmp.data() + static_cast<std::size_t>(y) * w;
    const I* hi = prefix.data() + 2 * r + 1;
    const I* lo = prefix.data();
    for (int x = 0; x < w; ++x) dst[x] = hi[x] - lo[x];
  }
  out.resize(in.size());
  acc.assign(static_cast<std::size_t>(w), 0);
  for (int i = -r; i <= r; ++i) {
    const I* src = tmp.data() + static_cast<std::size_t>(std::clamp(i, 0, h - 1)) * w;
    for (int x = 0; x < w; ++x) acc[x] += src[x];
  }
  const float norm = static_cast<float>(1.0 / ((2.0 * r + 1) * (2.0 * r + 1)));
  for (int y = 0; y < h; ++y) {
    float* dst = out.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) dst[x] = static_cast<float>(acc[x]) * norm;
    const I* add = tmp.data() + static_cast<std::size_t>(std::min(y + r + 1, h - 1)) * w;
    const I* sub = tmp.data() + static_cast<std::size_t>(std::max(y - r, 0)) * w;
    for (int x = 0; x < w; ++x) acc[x] += add[x] - sub[x];
  }
}

void boxcar(const std::vector<float>& in, std::vector<float>& out, int w, int h, int r) {
  const double largest = 65535.0 * (w + 2.0 * r + 1) * (2.0 * r + 1);
  if (largest < 2.0e9)
    boxcar_t<std::int32_t>(in, out, w, h, r);
  else
    boxcar_t<std::int64_t>(in, out, w, h, r);
}

GRANSHOCK_CLONES void band_pass(std::vector<float>& lo, const std::vector<float>& box) {
  float* a = lo.data();
  const float* b = box.data();
  const std::size_t n = lo.size();
  for (std::size_t k = 0; k < n; ++k) {
    const float v = a[k] - b[k];
    a[k] = v > 0.0f ? v : 0.0f;
  }
}

// Background and noise of integer counts by histogram: the median, and the standard deviation
// of the values within 3 standard deviations of it (iterated from 1.4826 x the median absolute
// deviation, corrected for the cut tails of a Gaussian: x 1.0136). The MAD alone is the standard
// deviation only for Gaussian noise: it read uniform noise (trackpy's test frames) 1.28-1.31 x
// too high, and the default threshold then missed faint spots.
std::pair<double, double> background_noise(const std::vector<float>& v, std::size_t stride) {
  thread_local std::vector<std::uint32_t> hist;
  hist.assign(65536, 0);
  std::size_t n = 0;
  for (std::size_t k = 0; k < v.size(); k += stride, ++n)
    ++hist[static_cast<std::size_t>(std::clamp(v[k], 0.0f, 65535.0f))];
  auto quantile = [&](const std::vector<std::uint32_t>& hh, std::size_t half) {
    std::size_t c = 0;
    for (std::size_t b = 0; b < hh.size(); ++b) {
      c += hh[b];
      if (c > half) return static_cast<double>(b);
    }
    return 0.0;
  };
  const double med = quantile(hist, n / 2);
  thread_local std::vector<std::uint32_t> dev;
  dev.assign(65536, 0);
  for (std::size_t b = 0; b < hist.size(); ++b)
    if (hist[b]) dev[static_cast<std::size_t>(std::abs(static_cast<double>(b) - med))] += hist[b];
  double sd = 1.4826 * quantile(dev, n / 2);
  for (int it = 0; it < 5 && sd > 0; ++it) {
    const auto lo = static_cast<std::size_t>(std::max(0.0, std::ceil(med - 3 * sd)));
    const auto hi = static_cast<std::size_t>(std::min(65535.0, std::floor(med + 3 * sd)));
    double c = 0, s1 = 0, s2 = 0;
    for (std::size_t b = lo; b <= hi; ++b) {
      const double w = hist[b], x = static_cast<double>(b) - med;
      c += w;
      s1 += w * x;
      s2 += w * x * x;
    }
    if (c < 2) break;
    const double next = 1.0136 * std::sqrt(std::max(s2 / c - (s1 / c) * (s1 / c), 0.0));
    if (std::abs(next - sd) < 1e-3 * sd) {
      sd = next;
      break;
    }
    sd = next;
  }
  return {med, sd};
}

struct Max {
  int x, y;
  float v;
};

// The p-th percentile of the filtered image's lit (> 0) pixels: trackpy's `percentile` floor for
// the maxima.
double lit_percentile(const std::vector<float>& bp, double pct) {
  std::vector<float> lit;
  for (float v : bp)
    if (v > 0) lit.push_back(v);
  if (lit.empty()) return 0.0;
  const auto k =
      static_cast<std::size_t>(std::min(static_cast<double>(lit.size() - 1),
                                        std::floor(pct / 100.0 * static_cast<double>(lit.size()))));
  std::nth_element(lit.begin(), lit.begin() + static_cast<std::ptrdiff_t>(k), lit.end());
  return lit[k];
}

// local maxima of the band-passed frame: above threshold and the largest within the separation
// square (ties: the first in reading order)
std::vector<Max> local_maxima(const std::vector<float>& bp, int w, int h, double thr, int sep) {
  std::vector<Max> maxima;
  const float thr_f = static_cast<float>(thr);
  for (int y = 0; y < h; ++y) {
    const float* brow = bp.data() + static_cast<std::size_t>(y) * w;
    for (int x0 = 0; x0 < w; x0 += 16) {
      // skip 16 pixels at a time when none is above the threshold (most of the frame)
      const int xe = std::min(w, x0 + 16);
      int above = 0;
      for (int x = x0; x < xe; ++x) above += brow[x] > thr_f ? 1 : 0;
      if (!above) continue;
      for (int x = x0; x < xe; ++x) {
        const float v = brow[x];
        if (v <= thr_f) continue;
        // quick rejection against the 8 neighbours before the full separation square
        if (x > 0 && x + 1 < w && y > 0 && y + 1 < h) {
          const float* r0 = bp.data() + static_cast<std::size_t>(y - 1) * w + x;
          const float* r1 = r0 + w;
          const float* r2 = r1 + w;
          if (r0[-1] >= v || r0[0] >= v || r0[1] >= v || r1[-1] >= v || r1[1] > v || r2[-1] > v ||
              r2[0] > v || r2[1] > v)
            continue;
        }
        bool is_max = true;
        for (int yy = std::max(0, y - sep); yy <= std::min(h - 1, y + sep) && is_max; ++yy)
          for (int xx = std::max(0, x - sep); xx <= std::min(w - 1, x + sep); ++xx) {
            if ((xx - x) * (xx - x) + (yy - y) * (yy - y) > sep * sep) continue;
            const float u = bp[static_cast<std::size_t>(yy) * w + xx];
            if (u > v || (u == v && (yy < y || (yy == y && xx < x)))) {
              is_max = false;
              break;
            }
          }
        if (is_max) maxima.push_back({x, y, v});
      }
    }
  }
  return maxima;
}

// The sums over the mask (r <= R, trackpy's mask) around one pixel of the filtered image bp that
// the centroid iteration needs: sum, first and second moments, peak.
struct MaskSums {
  double s = 0, sx = 0, sy = 0, sr = 0, mx = 0;
};
MaskSums mask_sums(const std::vector<float>& bp, int w, int h, int cx, int cy, int R) {
  MaskSums m;
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx) {
      const int r2 = dx * dx + dy * dy;
      if (r2 > R * R) continue;
      const int x = cx + dx, y = cy + dy;
      if (x < 0 || y < 0 || x >= w || y >= h) continue;
      const double v = bp[static_cast<std::size_t>(y) * w + x];
      m.s += v;
      m.sx += v * dx;
      m.sy += v * dy;
      m.sr += v * r2;
      m.mx = std::max(m.mx, v);
    }
  return m;
}

// What trackpy's characterisation adds, over the mask at the converged pixel (once per feature,
// not per centroid iteration): the eccentricity's cos 2 theta and
// sin 2 theta moments and the centre pixel of bp, the raw frame's sum, and sum dx^2 and the pixel
// count of the mask (pixels outside the frame left out, as in mask_sums).
struct Shape {
  double c2 = 0, s2 = 0, centre = 0, raw = 0, x2 = 0;
  int pixels = 0;
};
Shape mask_shape(const std::vector<float>& bp, const std::vector<float>& raw, int w, int h, int cx,
                 int cy, int R) {
  Shape m;
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx) {
      const int r2 = dx * dx + dy * dy;
      if (r2 > R * R) continue;
      const int x = cx + dx, y = cy + dy;
      if (x < 0 || y < 0 || x >= w || y >= h) continue;
      const std::size_t k = static_cast<std::size_t>(y) * w + x;
      const double v = bp[k];
      if (r2 == 0) {
        m.centre = v;
      } else {  // cos 2t = (dx^2 - dy^2) / r^2, sin 2t = 2 dx dy / r^2
        m.c2 += v * (dx * dx - dy * dy) / r2;
        m.s2 += v * 2.0 * dx * dy / r2;
      }
      m.raw += raw[k];
      m.x2 += dx * dx;
      ++m.pixels;
    }
  return m;
}

// centroid refinement on the filtered image, circular mask r <= R (trackpy's; r <= R + 0.5, used
// before, took in the next ring and pulled a spot toward a neighbour), recentred while the offset
// exceeds 0.6 px (at most 10 times); features lighter than minmass, larger than maxsize, or whose
// mask leaves the frame, are dropped. ep: the static error noise x noise_size x
// sqrt(sum of dx^2 over the mask) / (raw mass - background x mask pixels), as trackpy defines it
// (after Savin & Doyle, Biophys. J. 88, 623, 2005).
std::vector<Feature> centroids(const std::vector<float>& bp, const std::vector<float>& raw, int w,
                               int h, const std::vector<Max>& maxima, int R, const DetectParams& p,
                               double bg, double noise) {
  std::vector<Feature> out;
  out.reserve(maxima.size());
  for (const auto& mx : maxima) {
    int cx = mx.x, cy = mx.y;
    MaskSums m;
    double ox = 0, oy = 0;
    for (int it = 0; it < 10; ++it) {
      const MaskSums here = mask_sums(bp, w, h, cx, cy, R);
      if (!(here.s > 0)) break;
      m = here;
      ox = m.sx / m.s;
      oy = m.sy / m.s;
      const int shx = std::abs(ox) > 0.6 ? static_cast<int>(std::lround(ox)) : 0;
      const int shy = std::abs(oy) > 0.6 ? static_cast<int>(std::lround(oy)) : 0;
      if ((shx == 0 && shy == 0) || it == 9 || cx + shx < 0 || cy + shy < 0 || cx + shx >= w ||
          cy + shy >= h)
        break;
      cx += shx;
      cy += shy;
    }
    if (!(m.s > 0) || m.s < p.minmass) continue;
    // a spot cut by the frame's edge has a biased centroid: only features whose mask lies
    // wholly inside the frame are kept
    if (cx + ox < R || cy + oy < R || cx + ox > w - 1 - R || cy + oy > h - 1 - R) continue;
    Feature f;
    f.x = cx + ox;
    f.y = cy + oy;
    f.mass = m.s;
    f.size = std::sqrt(std::max(m.sr / m.s - ox * ox - oy * oy, 0.0));
    if (p.maxsize > 0 && f.size > p.maxsize) continue;
    f.signal = m.mx;
    const Shape sh = mask_shape(bp, raw, w, h, cx, cy, R);
    f.ecc = std::hypot(sh.c2, sh.s2) / (m.s - sh.centre + 1e-6);
    f.raw_mass = sh.raw;
    const double net = sh.raw - bg * sh.pixels;
    f.ep = net > 0 ? noise * (p.preprocess ? p.noise_size : 1.0) * std::sqrt(sh.x2) / net
                   : std::nan("");
    out.push_back(f);
  }
  return out;
}

// the refinement can make two maxima converge: keep the brighter of pairs closer than 1 px; the
// result in reading order
std::vector<Feature> without_duplicates(std::vector<Feature> out) {
  std::sort(out.begin(), out.end(),
            [](const Feature& a, const Feature& b) { return a.mass > b.mass; });
  std::vector<Feature> kept;
  for (const auto& f : out) {
    bool dup = false;
    for (const auto& k : kept)
      if (std::abs(k.x - f.x) < 1 && std::abs(k.y - f.y) < 1) {
        dup = true;
        break;
      }
    if (!dup) kept.push_back(f);
  }
  std::sort(kept.begin(), kept.end(), [](const Feature& a, const Feature& b) {
    return a.y < b.y || (a.y == b.y && a.x < b.x);
  });
  return kept;
}

}  // namespace

// Crocker & Grier's steps: 1. background and noise of the raw frame; 2. the band pass;
// 3. local maxima above the threshold; 4. centroids (and merged duplicates); 5. optionally the
// Gaussian fits, overlapping spots jointly (gaussian_fit.hpp).
std::vector<Feature> detect(const Image& img, const DetectParams& p, DetectStats* stats) {
  validate(p, "detect.");
  const int w = img.width, h = img.height;
  if (w < p.diameter || h < p.diameter)
    throw IoError(fmt::format("frame of {} x {} px is smaller than the feature diameter {} px", w,
                              h, p.diameter));
  const int R = p.diameter / 2;
  const int smooth = p.smoothing_size > 0 ? p.smoothing_size / 2 : R;  // the boxcar's half-width
  const int sep = p.separation > 0 ? p.separation : R + 1;
  thread_local std::vector<float> inverted;
  if (p.invert) {
    const float top = static_cast<float>((1 << img.bits) - 1);
    inverted.resize(img.pixels.size());
    for (std::size_t k = 0; k < inverted.size(); ++k) inverted[k] = top - img.pixels[k];
  }
  const std::vector<float>& raw = p.invert ? inverted : img.pixels;
  // 1. background level and noise of the raw frame, from every 7th pixel (robust: the median and
  // a clipped standard deviation)
  const auto [bg, sd] = background_noise(raw, 7);
  const double noise = std::max(sd, 0.5);
  // 2. band pass: Gaussian low-pass minus boxcar background, clipped at zero (or the frame as it
  // is, already filtered: preprocess = false)
  thread_local std::vector<float> lo, box;
  double filtered_noise = noise, level = 0;
  if (p.preprocess) {
    gaussian_blur(raw, lo, w, h, p.noise_size);
    boxcar(raw, box, w, h, smooth);
    band_pass(lo, box);
    // noise of the filtered image: white noise through the Gaussian (sum of squared weights)
    filtered_noise = noise / (2 * std::sqrt(std::numbers::pi) * p.noise_size);
  } else {
    lo = raw;
    level = bg;
  }
  const std::vector<float>& bp = lo;
  // the threshold: 4.5 x the filtered noise, with the clipped standard deviation: 99.7-100 % of
  // faint small spots (d 7, SNR 5, trackpy-style and Gaussian noise) and no false feature
  // (bench/track_faint.py; 5 x the MAD estimate, used before, found 0-2 % of the trackpy-style
  // ones); 4 x made one false feature in the crowded frames of track_test.cpp
  double thr = p.threshold > 0 ? p.threshold : level + 4.5 * filtered_noise;
  if (p.percentile > 0) thr = std::max(thr, lit_percentile(bp, p.percentile));
  // 3.-4.
  const std::vector<Max> maxima = local_maxima(bp, w, h, thr, sep);
  std::vector<Feature> kept = without_duplicates(centroids(bp, raw, w, h, maxima, R, p, bg, noise));
  if (p.topn > 0 && kept.size() > static_cast<std::size_t>(p.topn)) {
    std::stable_sort(kept.begin(), kept.end(),
                     [](const Feature& a, const Feature& b) { return a.mass > b.mass; });
    kept.resize(static_cast<std::size_t>(p.topn));
    std::sort(kept.begin(), kept.end(), [](const Feature& a, const Feature& b) {
      return a.y < b.y || (a.y == b.y && a.x < b.x);
    });
  }
  // 5.
  GaussianFitStats fits;
  if (p.refine == DetectParams::Refine::gaussian && !kept.empty())
    refine_gaussian(raw, w, h, R, p.diameter, bg, kept, &fits);
  if (stats) {
    stats->background = bg;
    stats->noise = noise;
    stats->threshold = thr;
    stats->maxima = static_cast<int>(maxima.size());
    stats->fits = fits;
  }
  return kept;
}

}  // namespace granshock::track
