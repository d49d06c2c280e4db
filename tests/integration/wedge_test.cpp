// SPDX-License-Identifier: MIT
// The paper's wedge experiment: inflow statistics, refused geometry, and short runs
// that check the mass balance, overlaps, the shock at the tip and the free-stream acceleration.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "test_util.hpp"
#include "wedge/wedge.hpp"

using namespace granshock;

namespace {
wedge::WedgeConfig load(const std::string& name, const std::vector<std::string>& ov) {
  Config cfg = Config::load(std::string(GRANSHOCK_SOURCE_DIR) + "/configs/paper/" + name, ov);
  return wedge::parse_wedge_config(cfg);
}
std::string error_of(const std::vector<std::string>& ov) {
  try {
    load("wedge.toml", ov);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

// Flux-weighted injection: with p(v) ~ v N(v; U, s) on v > 0, <v> = <v^2>_N / <v>_N (moments of
// the positive half of the Gaussian); v_x has variance s^2, v_z alpha s^2. 2e5 draws: 4 SE bands.
TEST(Wedge, InflowVelocityStatistics) {
  const double U = 1.5, s = 0.6, alpha = 0.8;  // slow, hot: the flux weighting matters (U/s = 2.5)
  wedge::InflowSampler smp{U, s, alpha, 0.0, -10, 10, 5, 0.5, 1.1};
  const int n = 200000;
  double mv = 0, mv2 = 0, vx2 = 0, vz2 = 0, mx = 0;
  for (int k = 0; k < n; ++k) {
    Rng rng(RngPurpose::inflow, 5, k);
    const auto p = smp.velocity(rng);
    const Vec3 r = smp.position(rng);
    mv += -p.v.y / n;
    mv2 += p.v.y * p.v.y / n;
    vx2 += p.v.x * p.v.x / n;
    vz2 += p.v.z * p.v.z / n;
    mx += r.x / n;
    ASSERT_GE(r.z, 0.5);
    ASSERT_LE(r.z, 1.1);
  }
  // positive-half moments of N(U, s^2): m1 = U Phi + s phi, m2 = (U^2 + s^2) Phi + U s phi, m3
  const double x = U / s, Phi = 0.5 * std::erfc(-x / std::sqrt(2.0)),
               phi = std::exp(-0.5 * x * x) / std::sqrt(2 * std::numbers::pi);
  const double m1 = U * Phi + s * phi, m2 = (U * U + s * s) * Phi + U * s * phi,
               m3 = (U * U * U + 3 * U * s * s) * Phi + (U * U + 2 * s * s) * s * phi;
  const double mean = m2 / m1, var = m3 / m1 - mean * mean;
  EXPECT_NEAR(m1, wedge::inflow_flux_speed(U, s), 1e-12);
  EXPECT_NEAR(mv, mean, 4 * std::sqrt(var / n));
  EXPECT_NEAR(mv2 - mv * mv, var, 4 * var * std::sqrt(2.0 / n));
  EXPECT_NEAR(vx2, s * s, 4 * s * s * std::sqrt(2.0 / n));
  EXPECT_NEAR(vz2 / vx2, alpha, 4 * alpha * std::sqrt(4.0 / n));
  EXPECT_NEAR(mx, 0.0, 4 * 20 / std::sqrt(12.0 * n));
}

TEST(Wedge, BadGeometryIsRefusedWithTheKeysNamed) {
  auto msg = error_of({"wedge.half_angle_deg=45"});
  EXPECT_NE(msg.find("wedge.half_angle_deg"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cell.width"), std::string::npos) << msg;
  msg = error_of({"wedge.apex_x=70"});
  EXPECT_NE(msg.find("wedge.apex_x"), std::string::npos) << msg;
  msg = error_of({"cell.gap=0.9"});
  EXPECT_NE(msg.find("cell.gap"), std::string::npos) << msg;
  msg = error_of({"inflow.volume_fraction=0.4"});
  EXPECT_NE(msg.find("inflow.volume_fraction"), std::string::npos) << msg;
  msg = error_of({"cell.inlet_height=1"});
  EXPECT_NE(msg.find("cell.inlet_height"), std::string::npos) << msg;
}

// A short run without wall friction: mass balance within Poisson statistics, nothing removed
// except at the outlet, no overlap, a shock at the tip (ux of opposite signs beside the two faces,
// denser and hotter behind it) and a free-stream acceleration of g = 9.8 m/s^2 within 1 %.
TEST(Wedge, ShortRunShockMassBalanceAndFreeFall) {
  const auto cfg = load("wedge_no_wall_friction.toml",
                        {"sample.window=2.0", "run.warmup_time=0.6", "run.progress=false"});
  const auto out = test::scratch("wedge-short");
  const auto s = wedge::run_wedge(cfg, {out, true, false, {}});
  const double win = s["averaging_window_s"];
  const double in = s["inflow_rate"], outr = s["outflow_rate"];
  // in - out = change of the particle count / window; Poisson noise of both counts over the window
  const double se = std::sqrt((in + outr) / win);
  EXPECT_LT(std::abs(in - outr), 4 * se + 0.05 * s["particles_in_cell_mean"].get<double>() / win)
      << in << " vs " << outr;
  EXPECT_NEAR(in / s["inflow_rate_expected"].get<double>(), 1.0, 4 / std::sqrt(in * win));
  EXPECT_EQ(s["removed_other_total"].get<int>(), 0);
  EXPECT_EQ(s["inflow_rejected_total"].get<int>(), 0);
  EXPECT_LT(s["max_overlap"].get<double>(), 1e-9);
  EXPECT_NEAR(s["free_stream_acceleration_ms2"].get<double>() / 9.8, 1.0, 0.01);
  EXPECT_GT(s["mach_inlet"].get<double>(), 5.0);  // supersonic

  h5::File f((out / "fields.h5").string(), h5::File::Mode::read);
  const auto x = f.read_double("x"), y = f.read_double("y");
  const std::size_t nx = x.size();
  const auto ux = f.read_double("ux", nx), nu = f.read_double("volume_fraction", nx),
             T = f.read_double("T", nx);
  auto mean = [&](const std::vector<double>& v, double x0, double x1, double y0, double y1) {
    double m = 0;
    int n = 0;
    for (std::size_t j = 0; j < y.size(); ++j)
      for (std::size_t i = 0; i < nx; ++i)
        if (x[i] >= x0 && x[i] <= x1 && y[j] >= y0 && y[j] <= y1 && !std::isnan(v[j * nx + i]))
          m += v[j * nx + i], ++n;
    return n ? m / n : std::nan("");
  };
  // behind the shock, beside each face 40-60 sigma below the tip (faces at |x| = 0.27 |y|)
  const double right = mean(ux, 13, 20, -60, -40), left = mean(ux, -20, -13, -60, -40);
  const double upstream = mean(ux, -60, 60, 10, 35);
  EXPECT_GT(right, 0.1) << "ux behind the right shock [m/s]";
  EXPECT_LT(left, -0.1);
  EXPECT_LT(std::abs(upstream), 0.02);
  EXPECT_GT(mean(nu, 13, 20, -60, -40), 1.3 * mean(nu, 50, 70, -60, -40));
  EXPECT_GT(mean(T, 13, 20, -60, -40), 2.0 * mean(T, 50, 70, -60, -40));
  // Expansion fans at the base corners (x = +/-26.8, y = -100): below each corner the layer that
  // ran down the face spreads out: density and temperature fall, the Mach number rises.
  const auto mach = f.read_double("mach", nx);
  for (int side : {1, -1}) {
    auto box = [&](const std::vector<double>& v, double a, double b, double y0, double y1) {
      return mean(v, std::min(side * a, side * b), std::max(side * a, side * b), y0, y1);
    };
    const double nu_face = box(nu, 22, 30, -95, -85), nu_fan = box(nu, 26, 36, -125, -110);
    const double T_face = box(T, 22, 30, -95, -85), T_fan = box(T, 26, 36, -125, -110);
    const double M_face = box(mach, 22, 30, -95, -85), M_fan = box(mach, 26, 36, -125, -110);
    EXPECT_LT(nu_fan, 0.75 * nu_face) << "side " << side;
    EXPECT_LT(T_fan, 0.75 * T_face) << "side " << side;
    EXPECT_GT(M_fan, 1.3 * M_face) << "side " << side;
    EXPECT_LT(std::abs(box(ux, 26, 36, -125, -110)), std::abs(box(ux, 22, 30, -95, -85)));
  }
  EXPECT_TRUE(std::filesystem::exists(out / "profiles.csv"));
}

// The elastic hard-sphere reference (the paper's Fig. 2d): away from the tip the shock angle is
// within 2 degrees of the gamma = 5/3 oblique-shock relation at the measured upstream Mach number
// (docs/theory.md 7.1, docs/validation-cases.md D2; the 2-degree band is the issue's, engineering
// judgement).
TEST(Wedge, ElasticShockAngleMatchesObliqueShockRelation) {
  const auto cfg = load("wedge_elastic.toml",
                        {"sample.window=3.0", "run.warmup_time=0.6", "run.progress=false"});
  const auto s = wedge::run_wedge(cfg, {test::scratch("wedge-elastic"), true, false, {}});
  const double theory = s["shock_angle_ideal_gas_deg"];
  EXPECT_GT(s["shock_mach_upstream_ideal"].get<double>(), 5.0);
  EXPECT_NEAR(s["shock_angle_right_deg"].get<double>(), theory, 2.0);
  EXPECT_NEAR(s["shock_angle_left_deg"].get<double>(), theory, 2.0);
  EXPECT_LT(s["max_overlap"].get<double>(), 1e-9);
}
