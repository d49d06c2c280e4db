// SPDX-License-Identifier: MIT
// The paper's wedge experiment: inflow statistics, refused geometry, and short runs
// that check the mass balance, overlaps, the shock at the tip and the free-stream acceleration.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <numbers>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "test_util.hpp"
#include "fields/analysis.hpp"
#include "analysis/wedge_analysis.hpp"
#include "drivers/md_wedge.hpp"
#include "setups/wedge/wedge.hpp"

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
  const auto s = wedge::run_wedge(cfg, {out, true, false, {}}).summary;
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
  // the mean of a field over a box of bins and its standard error from the bins' block errors
  // (bins taken as independent; bins too thinly sampled for a block error are left out)
  struct Box {
    double mean, se;
  };
  auto box_mean = [&](const std::vector<double>& v, const std::vector<double>& err, double x0,
                      double x1, double y0, double y1) {
    double m = 0, s2 = 0;
    int n = 0;
    for (std::size_t j = 0; j < y.size(); ++j)
      for (std::size_t i = 0; i < nx; ++i)
        if (x[i] >= x0 && x[i] <= x1 && y[j] >= y0 && y[j] <= y1 && !std::isnan(v[j * nx + i]) &&
            std::isfinite(err[j * nx + i]))
          m += v[j * nx + i], s2 += err[j * nx + i] * err[j * nx + i], ++n;
    return n ? Box{m / n, std::sqrt(s2) / n} : Box{std::nan(""), std::nan("")};
  };
  auto mean = [&](const std::vector<double>& v, double x0, double x1, double y0, double y1) {
    return box_mean(v, std::vector<double>(v.size(), 0.0), x0, x1, y0, y1).mean;
  };
  // The jumps across the shock and the fan are the paper's qualitative claims (denser and hotter
  // behind the shock; thinner, cooler and faster in the fan), each asserted significant: the
  // difference of the two box means exceeds 4 combined standard errors (one-sided false alarm
  // 3e-5 for Gaussian errors).
  auto significantly_above = [](Box a, Box b) {
    return a.mean - b.mean > 4 * std::hypot(a.se, b.se);
  };
  const auto nu_se = f.read_double("volume_fraction_stderr", nx),
             T_se = f.read_double("T_stderr", nx);
  // behind the shock, beside each face 40-60 sigma below the tip (faces at |x| = 0.27 |y|)
  const double right = mean(ux, 13, 20, -60, -40), left = mean(ux, -20, -13, -60, -40);
  const double upstream = mean(ux, -60, 60, 10, 35);
  EXPECT_GT(right, 0.1) << "ux behind the right shock [m/s]";
  EXPECT_LT(left, -0.1);
  EXPECT_LT(std::abs(upstream), 0.02);
  EXPECT_TRUE(significantly_above(box_mean(nu, nu_se, 13, 20, -60, -40),
                                  box_mean(nu, nu_se, 50, 70, -60, -40)));
  EXPECT_TRUE(significantly_above(box_mean(T, T_se, 13, 20, -60, -40),
                                  box_mean(T, T_se, 50, 70, -60, -40)));
  // Expansion fans at the base corners (x = +/-26.8, y = -100): below each corner the layer that
  // ran down the face spreads out: density and temperature fall, the Mach number rises.
  const auto mach = f.read_double("mach", nx), mach_se = f.read_double("mach_stderr", nx);
  for (int side : {1, -1}) {
    auto box = [&](const std::vector<double>& v, const std::vector<double>& err, double a, double b,
                   double y0, double y1) {
      return box_mean(v, err, std::min(side * a, side * b), std::max(side * a, side * b), y0, y1);
    };
    const Box nu_face = box(nu, nu_se, 22, 30, -95, -85),
              nu_fan = box(nu, nu_se, 26, 36, -125, -110);
    const Box T_face = box(T, T_se, 22, 30, -95, -85), T_fan = box(T, T_se, 26, 36, -125, -110);
    const Box M_face = box(mach, mach_se, 22, 30, -95, -85),
              M_fan = box(mach, mach_se, 26, 36, -125, -110);
    std::printf(
        "fan, side %+d: nu %.4g+-%.2g -> %.4g+-%.2g; volume fraction x%.2f, T x%.2f, Mach x%.2f\n",
        side, nu_face.mean, nu_face.se, nu_fan.mean, nu_fan.se, nu_fan.mean / nu_face.mean,
        T_fan.mean / T_face.mean, M_fan.mean / M_face.mean);
    EXPECT_TRUE(significantly_above(nu_face, nu_fan)) << "side " << side;
    EXPECT_TRUE(significantly_above(T_face, T_fan)) << "side " << side;
    EXPECT_TRUE(significantly_above(M_fan, M_face)) << "side " << side;
    const auto ux_se = f.read_double("ux_stderr", nx);
    EXPECT_LT(std::abs(box(ux, ux_se, 26, 36, -125, -110).mean),
              std::abs(box(ux, ux_se, 22, 30, -95, -85).mean));  // the fan turns the flow down
  }
  // profiles.csv: the fields' own rows every 10 sigma below the tip (y = 0, -10, ... each in the
  // bin that holds it), ux as in fields.h5 to the CSV's 8 significant digits (it only checked that
  // the file existed)
  std::istringstream csv(read_text(out / "profiles.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "y,x,count,volume_fraction,ux,uy,T,T_inplane,mach");
  std::set<long> cuts;
  std::size_t rows = 0, compared = 0;
  while (std::getline(csv, line)) {
    double yc, xc, cnt, v[6];
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &yc, &xc, &cnt,
                          &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]),
              9)
        << line;
    ++rows;
    const auto j = static_cast<std::size_t>(
        std::lround((yc - y[0]) / (y[1] - y[0])));  // the bin the row came from
    const auto i = static_cast<std::size_t>(std::lround((xc - x[0]) / (x[1] - x[0])));
    ASSERT_LT(j, y.size());
    ASSERT_LT(i, nx);
    cuts.insert(std::lround(std::floor(yc / 10.0 + 0.5) * 10));
    const double want = ux[j * nx + i];
    if (std::isnan(want)) {
      EXPECT_TRUE(std::isnan(v[1])) << line;
    } else {
      EXPECT_NEAR(v[1], want, 1e-7 * std::abs(want) + 1e-300) << line;
      ++compared;
    }
  }
  EXPECT_EQ(rows, cuts.size() * nx);
  EXPECT_GE(cuts.size(), 10u);  // 0 ... -120 sigma (the cell reaches 126 sigma below the tip)
  EXPECT_GT(compared, rows / 2);
}

// The elastic hard-sphere reference (the paper's Fig. 2d): away from the tip the shock angle
// matches the gamma = 5/3 oblique-shock relation at the measured upstream Mach number
// (docs/theory.md 7.1, docs/validation-cases.md D2). The tolerance, from this run: 3 standard
// errors of the fitted angle (the front's scatter about its line, fit_rms, over the fitted rows:
// se(slope) = rms / sqrt(S_yy), S_yy = h^2 n (n^2 - 1) / 12 for n rows h apart, and
// x = |y| tan(beta) gives se(beta) = cos^2(beta) se(slope)), plus half the change of the
// relation's angle between the upper and lower halves of the fitted rows (the upstream Mach
// number grows as the stream falls; one straight line is fitted to a gently curved shock).
TEST(Wedge, ElasticShockAngleMatchesObliqueShockRelation) {
  const auto cfg = load("wedge_elastic.toml",
                        {"sample.window=3.0", "run.warmup_time=0.6", "run.progress=false"});
  const auto out = test::scratch("wedge-elastic");
  const auto s = wedge::run_wedge(cfg, {out, true, false, {}}).summary;
  const double theory = s["shock_angle_ideal_gas_deg"];
  EXPECT_GT(s["shock_mach_upstream_ideal"].get<double>(), 5.0);
  const double n = s["shock_fit_rows"].get<double>() / 2, h = cfg.bin;  // rows per side
  const double se_slope =
      s["shock_fit_rms_sigma"].get<double>() / std::sqrt(h * h * n * (n * n - 1) / 12);
  const double b = theory * std::numbers::pi / 180;
  const double se_deg = std::cos(b) * std::cos(b) * se_slope * 180 / std::numbers::pi;
  std::string stored;
  const auto fs = fields::read_fields((out / "fields.h5").string(), &stored);
  const auto w = wedge::wedge_of_config(stored);
  ASSERT_TRUE(w);
  const auto up = wedge::analyse_shock(fs, *w, -45, -20),
             lo = wedge::analyse_shock(fs, *w, -70, -45);
  const double spread = 0.5 * std::abs(up["ideal_gas_angle_deg"].get<double>() -
                                       lo["ideal_gas_angle_deg"].get<double>());
  const double tol = 3 * se_deg + spread;
  std::printf(
      "elastic shock: %.2f / %.2f deg against %.2f; se %.2f deg, theory spread %.2f deg, "
      "tolerance %.2f deg\n",
      s["shock_angle_left_deg"].get<double>(), s["shock_angle_right_deg"].get<double>(), theory,
      se_deg, spread, tol);
  ASSERT_TRUE(std::isfinite(tol) && tol > 0);
  EXPECT_NEAR(s["shock_angle_right_deg"].get<double>(), theory, tol);
  EXPECT_NEAR(s["shock_angle_left_deg"].get<double>(), theory, tol);
  EXPECT_LT(s["max_overlap"].get<double>(), 1e-9);
}

// The wall meter on an elastic smooth wedge (docs/theory.md 5.3): its faces take neither energy nor
// tangential momentum, so every term of the heat flux q = q_tr - tau u_t vanishes and C_w must be
// zero to round-off. Grains that strike the tip vertex get an impulse along the vertex-to-centre
// line; booked on a face, its tangential projection read as wall friction and this run measured
// C_w = -0.42 +- 0.04. They are the vertices' own now, and the tip must have been struck.
TEST(Wedge, ElasticSmoothWedgeTakesNoHeatAndItsVerticesAreBookedApart) {
  const auto cfg = load("wedge_elastic.toml",
                        {"sample.window=1.5", "run.warmup_time=0.6", "run.progress=false"});
  const auto out = test::scratch("wedge-elastic-cw");
  const auto s = wedge::run_wedge(cfg, {out, true, false, {}}).summary;
  const double cw = s["wall_heat_flux_coefficient"];
  const double se = s["wall_heat_flux_coefficient_stderr"];
  std::printf("elastic smooth wedge: C_w = %.3g +- %.3g, tip collisions %.0f\n", cw, se,
              s["wall"]["vertices"]["tip"]["collisions"].get<double>());
  EXPECT_NEAR(cw, 0.0, 1e-9);  // every face term is round-off (1e-16 per collision)
  EXPECT_LE(std::abs(cw), 3 * se + 1e-12);
  EXPECT_GT(s["wall"]["vertices"]["tip"]["collisions"].get<double>(), 10);
  for (const auto& [name, f] : s["wall"]["faces"].items()) {
    if (!f["pooled"].get<bool>()) continue;
    EXPECT_NEAR(f["shear_stress_Pa"].get<double>(), 0.0, 1e-12) << name;
  }
}
