// SPDX-License-Identifier: MIT
/// @file The synthetic camera (see render.hpp).
#include "track/render.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"

namespace granshock::track {

void Calibration::to_pixel(double x, double y, double& px, double& py) const {
  const double a = rotation_deg * std::numbers::pi / 180.0, s = px_per_sigma();
  const double u = std::cos(a) * x - std::sin(a) * y, v = std::sin(a) * x + std::cos(a) * y;
  px = origin_x_px + s * u;
  py = origin_y_px - s * v;
}

void Calibration::to_sigma(double px, double py, double& x, double& y) const {
  const double a = rotation_deg * std::numbers::pi / 180.0, s = px_per_sigma();
  const double u = (px - origin_x_px) / s, v = -(py - origin_y_px) / s;
  x = std::cos(a) * u + std::sin(a) * v;
  y = -std::sin(a) * u + std::cos(a) * v;
}

Calibration Calibration::parse(Section s, double pixel_size_default) {
  Calibration c;
  c.pixel_size_mm = s.get_double("pixel_size", pixel_size_default, "mm/px", 1e-6);
  c.sigma_mm = s.get_double("sigma", 1.2, "mm", 1e-6);
  const Vec3 o = s.get_vec3("origin_px", {0, 0, 0}, "px");
  c.origin_x_px = o.x;
  c.origin_y_px = o.y;
  c.rotation_deg = s.get_double("rotation_deg", 0.0, "deg", -360, 360);
  return c;
}

std::string Calibration::toml() const {
  if (in_pixels)
    return fmt::format(
        "[calibration]\n# no pixel size given: x, y in px from origin_px (y up), nothing in "
        "metres\norigin_px    = [{:.10g}, {:.10g}, 0.0]   # [px]\nrotation_deg = {:.10g}\n",
        origin_x_px, origin_y_px, rotation_deg);
  return fmt::format(
      "[calibration]\npixel_size   = {:.10g}   # [mm/px]\nsigma        = {:.10g}   # [mm]\n"
      "origin_px    = [{:.10g}, {:.10g}, 0.0]   # [px] the wedge tip in pixel coordinates\n"
      "rotation_deg = {:.10g}\n",
      pixel_size_mm, sigma_mm, origin_x_px, origin_y_px, rotation_deg);
}

CameraParams CameraParams::parse(Config& cfg, double pixel_size_mm, double sigma_mm) {
  CameraParams c;
  Section s = cfg.section("camera");
  c.width = static_cast<int>(s.get_int("width", 1024, 16, 16384));
  c.height = static_cast<int>(s.get_int("height", 1024, 16, 16384));
  c.bits = static_cast<int>(s.get_int("bits", 16, 8, 16));
  if (c.bits != 8 && c.bits != 16) s.fail("bits", "8 or 16", fmt::format("{}", c.bits));
  const Vec3 ctr = s.get_vec3("center", {-45.0, -35.0, 0.0}, "sigma");
  c.center_x = ctr.x;
  c.center_y = ctr.y;
  c.spot = s.get_choice("spot", "gaussian", {"gaussian", "disk"}) == "disk" ? Spot::disk
                                                                            : Spot::gaussian;
  c.spot_width = s.get_double("spot_width", 0.2, "sigma", 1e-3, 2.0);
  c.blur = s.get_double("blur", 0.5, "px", 0.0, 50.0);
  const double top = std::pow(2.0, c.bits) - 1;
  c.peak = s.get_double("peak", c.bits == 16 ? 20000.0 : 150.0, "counts", 0.0, top);
  c.background = s.get_double("background", c.bits == 16 ? 400.0 : 20.0, "counts", 0.0, top);
  c.gain = s.get_double("gain", c.bits == 16 ? 1.0 : 0.05, "counts/electron", 0.0);
  c.read_noise = s.get_double("read_noise", c.bits == 16 ? 8.0 : 1.0, "counts", 0.0);
  c.exposure_s = s.get_double("exposure", 5e-5, "s", 0.0);
  c.dark_particles = s.get_bool("dark_particles", false);
  c.cal.pixel_size_mm = pixel_size_mm;
  c.cal.sigma_mm = sigma_mm;
  c.cal.rotation_deg = s.get_double("rotation_deg", 0.0, "deg", -360, 360);
  // the physical origin in pixels, from the image centre's physical position
  Calibration rel = c.cal;
  rel.origin_x_px = 0.5 * (c.width - 1);
  rel.origin_y_px = 0.5 * (c.height - 1);
  double px, py;
  rel.to_pixel(-c.center_x, -c.center_y, px, py);
  c.cal.origin_x_px = px;
  c.cal.origin_y_px = py;
  return c;
}

Image render_frame(const std::vector<CameraParticle>& particles, const CameraParams& cam,
                   Rng& rng) {
  Image img;
  img.width = cam.width;
  img.height = cam.height;
  img.bits = cam.bits;
  std::vector<float> sig(static_cast<std::size_t>(cam.width) * cam.height, 0.0f);
  const double s = cam.cal.px_per_sigma();
  const bool disk = cam.spot == CameraParams::Spot::disk;
  const double wg =
      disk ? cam.blur : std::hypot(cam.spot_width * s, cam.blur);  // Gaussian width [px]
  const double rdisk = 0.5 * s;
  const int reach = static_cast<int>(std::ceil((disk ? rdisk : 0.0) + 4.5 * std::max(wg, 0.3))) + 1;
  // supersampled disk edge (4 x 4 per pixel), optionally blurred by the Gaussian below
  for (const auto& p : particles) {
    double x0, y0, x1, y1;
    cam.cal.to_pixel(p.x - 0.5 * p.vx * cam.exposure_s, p.y - 0.5 * p.vy * cam.exposure_s, x0, y0);
    cam.cal.to_pixel(p.x + 0.5 * p.vx * cam.exposure_s, p.y + 0.5 * p.vy * cam.exposure_s, x1, y1);
    const double streak = std::hypot(x1 - x0, y1 - y0);
    const int nsub = std::max(1, static_cast<int>(std::ceil(streak / 0.2)));
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    if (cx < -reach - streak || cy < -reach - streak || cx > cam.width + reach + streak ||
        cy > cam.height + reach + streak)
      continue;
    const int ia = std::max(0, static_cast<int>(std::floor(std::min(x0, x1))) - reach),
              ib = std::min(cam.width - 1, static_cast<int>(std::ceil(std::max(x0, x1))) + reach);
    const int ja = std::max(0, static_cast<int>(std::floor(std::min(y0, y1))) - reach),
              jb = std::min(cam.height - 1, static_cast<int>(std::ceil(std::max(y0, y1))) + reach);
    for (int q = 0; q < nsub; ++q) {
      const double f = nsub == 1 ? 0.5 : static_cast<double>(q) / (nsub - 1);
      const double sx = x0 + f * (x1 - x0), sy = y0 + f * (y1 - y0);
      const double a = cam.peak / nsub;
      for (int j = ja; j <= jb; ++j)
        for (int i = ia; i <= ib; ++i) {
          double v;
          if (!disk) {
            const double dx = i - sx, dy = j - sy;
            v = a * std::exp(-(dx * dx + dy * dy) / (2 * wg * wg));
          } else {
            // disk coverage of the pixel (4 x 4 subsamples), edge softened by the blur width
            double cov = 0;
            for (int u = 0; u < 4; ++u)
              for (int w = 0; w < 4; ++w) {
                const double dx = i - 0.375 + 0.25 * u - sx, dy = j - 0.375 + 0.25 * w - sy;
                const double r = std::sqrt(dx * dx + dy * dy);
                cov += wg > 0 ? 0.5 * std::erfc((r - rdisk) / (std::sqrt(2.0) * wg))
                              : (r <= rdisk ? 1.0 : 0.0);
              }
            v = a * cov / 16;
          }
          sig[static_cast<std::size_t>(j) * cam.width + i] += static_cast<float>(v);
        }
    }
  }
  const double top = std::pow(2.0, cam.bits) - 1;
  img.pixels.resize(sig.size());
  for (std::size_t k = 0; k < sig.size(); ++k) {
    double mean = cam.dark_particles ? cam.background - sig[k] : cam.background + sig[k];
    mean = std::max(mean, 0.0);
    double v = mean;
    if (cam.gain > 0)
      v += std::sqrt(cam.gain * mean) * rng.normal();  // shot noise (Gaussian limit of Poisson)
    if (cam.read_noise > 0) v += cam.read_noise * rng.normal();
    img.pixels[k] = static_cast<float>(std::clamp(std::round(v), 0.0, top));
  }
  return img;
}

}  // namespace granshock::track
