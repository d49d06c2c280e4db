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
  if (p.smoothing < 0 || p.separation < 0)
    throw ConfigError(
        fmt::format("{}smoothing, separation: expected whole pixels >= 0, found {}, {}", prefix,
                    p.smoothing, p.separation));
  for (const auto& [name, v] : {std::pair{"threshold", p.threshold}, {"min_mass", p.min_mass}})
    if (!(std::isfinite(v) && v >= 0))
      throw ConfigError(
          fmt::format("{}{}: expected a finite number >= 0 [counts], found {}", prefix, name, v));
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

// Median and median absolute deviation of integer counts by histogram.
std::pair<double, double> median_mad(const std::vector<float>& v, std::size_t stride) {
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
  return {med, quantile(dev, n / 2)};
}

struct Max {
  int x, y;
  float v;
};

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

// centroid refinement on the filtered image, circular mask of radius R, recentred while the
// offset exceeds 0.6 px (at most 10 times); features lighter than min_mass, or whose mask leaves
// the frame, are dropped
std::vector<Feature> centroids(const std::vector<float>& bp, int w, int h,
                               const std::vector<Max>& maxima, int R, double min_mass) {
  std::vector<Feature> out;
  out.reserve(maxima.size());
  const double R2 = (R + 0.5) * (R + 0.5);
  for (const auto& m : maxima) {
    int cx = m.x, cy = m.y;
    double ox = 0, oy = 0, mass = 0, rg2 = 0, signal = 0;
    for (int it = 0; it < 10; ++it) {
      double s = 0, sx = 0, sy = 0, sr = 0, mx = 0;
      for (int dy = -R; dy <= R; ++dy)
        for (int dx = -R; dx <= R; ++dx) {
          if (dx * dx + dy * dy > R2) continue;
          const int x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0 || x >= w || y >= h) continue;
          const double v = bp[static_cast<std::size_t>(y) * w + x];
          s += v;
          sx += v * dx;
          sy += v * dy;
          sr += v * (dx * dx + dy * dy);
          mx = std::max(mx, v);
        }
      if (!(s > 0)) break;
      ox = sx / s;
      oy = sy / s;
      mass = s;
      rg2 = sr / s - ox * ox - oy * oy;
      signal = mx;
      const int shx = std::abs(ox) > 0.6 ? static_cast<int>(std::lround(ox)) : 0;
      const int shy = std::abs(oy) > 0.6 ? static_cast<int>(std::lround(oy)) : 0;
      if ((shx == 0 && shy == 0) || cx + shx < 0 || cy + shy < 0 || cx + shx >= w || cy + shy >= h)
        break;
      cx += shx;
      cy += shy;
    }
    if (mass < min_mass) continue;
    // a spot cut by the frame's edge has a biased centroid: only features whose mask lies
    // wholly inside the frame are kept
    if (cx + ox < R || cy + oy < R || cx + ox > w - 1 - R || cy + oy > h - 1 - R) continue;
    Feature f;
    f.x = cx + ox;
    f.y = cy + oy;
    f.mass = mass;
    f.size = std::sqrt(std::max(rg2, 0.0));
    f.signal = signal;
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
  const int smooth = p.smoothing > 0 ? p.smoothing : R;
  const int sep = p.separation > 0 ? p.separation : R + 1;
  thread_local std::vector<float> inverted;
  if (p.invert) {
    const float top = static_cast<float>((1 << img.bits) - 1);
    inverted.resize(img.pixels.size());
    for (std::size_t k = 0; k < inverted.size(); ++k) inverted[k] = top - img.pixels[k];
  }
  const std::vector<float>& raw = p.invert ? inverted : img.pixels;
  // 1. background level and noise of the raw frame, from every 7th pixel (robust: median and MAD)
  const auto [bg, mad] = median_mad(raw, 7);
  const double noise = std::max(1.4826 * mad, 0.5);
  // 2. band pass: Gaussian low-pass minus boxcar background, clipped at zero
  thread_local std::vector<float> lo, box;
  gaussian_blur(raw, lo, w, h, p.noise_size);
  boxcar(raw, box, w, h, smooth);
  std::vector<float>& bp = lo;
  band_pass(bp, box);
  // noise of the filtered image: white noise through the Gaussian (sum of squared weights)
  const double filtered_noise = noise / (2 * std::sqrt(std::numbers::pi) * p.noise_size);
  const double thr = p.threshold > 0 ? p.threshold : 5 * filtered_noise;
  // 3.-4.
  const std::vector<Max> maxima = local_maxima(bp, w, h, thr, sep);
  std::vector<Feature> kept = without_duplicates(centroids(bp, w, h, maxima, R, p.min_mass));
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
