// SPDX-License-Identifier: MIT
// Homogeneous cooling (docs/validation-cases.md B1, B2).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <numeric>

#include "core/config.hpp"
#include "md/config.hpp"
#include "md/run.hpp"
#include "grains/kinetic_theory.hpp"
#include "test_util.hpp"

using namespace granshock;
namespace th = granshock::grains;

namespace {
nlohmann::json& last_summary() {
  static nlohmann::json s;
  return s;
}
std::vector<md::ThermoRow> run(const std::string& name, const std::string& toml) {
  Config cfg = Config::parse(toml, name + ".toml");
  const auto mc = md::parse_md_config(cfg);
  md::RunOptions ro;
  ro.out = test::scratch(name);
  ro.quiet = true;
  last_summary() = md::run_md(mc, ro);
  return md::read_thermo(ro.out / "thermo.csv");
}

// Least squares y = a + b x; returns {a, b}.
std::pair<double, double> linfit(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = x.size();
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n;
  const double my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sxy += (x[k] - mx) * (y[k] - my);
    sxx += (x[k] - mx) * (x[k] - mx);
  }
  return {my - sxy / sxx * mx, sxy / sxx};
}
}  // namespace

// B1. Smooth spheres, e = 0.95, phi = 0.05, N = 4000: L = 34.7 sigma is below L_c/2 = 35.7 sigma
// (docs/validation-cases.md B: L_c = 34.5 lambda, lambda = 2.07 sigma), so the gas stays
// homogeneous. T^(-1/2) is fitted as T0^(-1/2)(1 + t/t0) over 2 collisions per particle .. 3 t0; t0
// must be within 3 % of the Sonine-corrected Enskog value (the tolerance docs/validation-cases.md
// gives for phi <= 0.1).
TEST(Cooling, HaffLawSmoothSpheres) {
  const double phi = 0.05, e = 0.95;
  const double t0_theory = th::haff_t0(e, th::enskog_rate(phi, th::g0_hg(phi), 1.0), true);
  const auto rows = run("haff", fmt::format(R"(
[particles]
count = 4000
packing_fraction = {}
[collision]
restitution = {}
[run]
seed = 1983
end_time = {}
thermo_interval = 2.0
progress = false
)",
                                            phi, e, 3 * t0_theory));
  std::vector<double> t, y;
  for (const auto& r : rows) {
    if (r.cpp < 2.0) continue;
    t.push_back(r.time);
    y.push_back(1.0 / std::sqrt(r.T_trans));
  }
  ASSERT_GT(t.size(), 50u);
  const auto [a, b] = linfit(t, y);
  const double t0 = a / b;
  EXPECT_NEAR(t0 / t0_theory, 1.0, 0.03) << "t0 = " << t0 << ", Enskog+Sonine " << t0_theory;
  // Linearity of T^(-1/2) in t is itself the check of the t^-2 law: residuals stay small.
  double worst = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    worst = std::max(worst, std::abs(y[k] - (a + b * t[k])) / y[k]);
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(rows.front().T_trans, 1.0, 1e-12);
  // B4: the inelastic virial pressure follows the Jenkins-Richman EOS Z = 1 + 2(1+e) phi g0
  // within 2 % (docs/validation-cases.md B4; g0 of the cooling state differs slightly from
  // equilibrium).
  const double z = last_summary()["compressibility_factor"];
  EXPECT_NEAR(z / (1 + 2 * (1 + e) * phi * th::g0_hg(phi)), 1.0, 0.02) << "Z = " << z;
}

// B2. Rough spheres with constant tangential restitution beta = 0.35 (mu huge, so every contact
// sticks), e = 0.9. At phi = 0.02, N = 2916 (fcc 4 * 9^3) gives L = 42.4 sigma, about L_c/2 =
// 41.8 sigma for this dissipation (lambda = 5.6 sigma, L_c = 14.9 lambda; docs/validation-cases.md
// B).
TEST(Cooling, RoughSpheresAsymptoticRatioAndDecay) {
  const double phi = 0.02, e = 0.9, beta = 0.35;
  const auto c = th::rough_cooling(e, beta);
  const double g1 = th::enskog_rate(phi, th::g0_hg(phi), 1.0);
  const double t0_est = 1.0 / (c.rate_factor() * g1);
  const auto rows = run("rough", fmt::format(R"(
[particles]
count = 2916
packing_fraction = {}
[initial]
temperature = 1.0
rotational_temperature = 1.0
[collision]
restitution = {}
friction = 1e12
tangential_restitution = {}
[run]
seed = 1997
end_time = {}
thermo_interval = 0.5
progress = false
)",
                                             phi, e, beta, 4 * t0_est));
  // R(t) settles to R_inf (5 % tolerance, docs/validation-cases.md B2): mean over t in [1, 4] t0.
  double rsum = 0;
  int rn = 0;
  std::vector<double> t, y;
  double T1 = -1, t1 = 0;
  for (const auto& r : rows) {
    if (r.time < t0_est) continue;
    rsum += r.T_rot / r.T_trans;
    ++rn;
    if (T1 < 0) T1 = r.T_trans, t1 = r.time;
    t.push_back(r.time - t1);
    y.push_back(1.0 / std::sqrt(r.T_trans));
  }
  ASSERT_GT(rn, 100);
  EXPECT_NEAR(rsum / rn / c.r_inf(), 1.0, 0.05) << "R = " << rsum / rn << " vs " << c.r_inf();
  // Late-time Haff decay with 1/t0 = (2/3) Gamma_E(T_tr1) (A - B R_inf), within 5 %.
  const auto [a, b] = linfit(t, y);
  const double rate = b / a,
               rate_theory = c.rate_factor() * th::enskog_rate(phi, th::g0_hg(phi), T1);
  EXPECT_NEAR(rate / rate_theory, 1.0, 0.05) << rate << " vs " << rate_theory;
}

// B2 early-time slopes from an equipartitioned Maxwellian start, where the closure is exact up
// to statistics (random positions: a lattice start has no pairs near contact, and too few
// collisions at first): dT_tr/dt = (4/3) Gamma_E (B - A), dT_rot/dt = (4/3) Gamma_E (B - C) at t =
// 0. Four independent replicas (different seeds); the tolerance is max(3 %, 3 standard errors of
// the replica mean).
TEST(Cooling, RoughSpheresEarlySlopes) {
  const double phi = 0.02, e = 0.9, beta = 0.35;
  const auto c = th::rough_cooling(e, beta);
  const double g = th::enskog_rate(phi, th::g0_hg(phi), 1.0);
  const double s_tr = (4.0 / 3.0) * g * (c.B - c.A), s_rot = (4.0 / 3.0) * g * (c.B - c.C);
  std::vector<double> tr, rot;
  for (int rep = 0; rep < 4; ++rep) {
    const auto rows = run(fmt::format("rough-early-{}", rep), fmt::format(R"(
[particles]
count = 16384
packing_fraction = {}
[initial]
lattice = "random"
rotational_temperature = 1.0
[collision]
restitution = {}
friction = 1e12
tangential_restitution = {}
[run]
seed = {}
end_time = 2.0
thermo_interval = 0.1
progress = false
)",
                                                                          phi, e, beta, 100 + rep));
    // quadratic fit T = 1 + s t + q t^2 (T(0) = 1 exactly): linear least squares in (t, t^2)
    auto slope = [&](auto get) {
      double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
      for (const auto& r : rows) {
        const double x = r.time, d = get(r) - 1.0;
        a11 += x * x;
        a12 += x * x * x;
        a22 += x * x * x * x;
        b1 += x * d;
        b2 += x * x * d;
      }
      return (b1 * a22 - b2 * a12) / (a11 * a22 - a12 * a12);
    };
    tr.push_back(slope([](const md::ThermoRow& r) { return r.T_trans; }));
    rot.push_back(slope([](const md::ThermoRow& r) { return r.T_rot; }));
  }
  auto check = [](const std::vector<double>& v, double theory, const char* what) {
    const double m = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    double s2 = 0;
    for (double x : v) s2 += (x - m) * (x - m);
    const double se = std::sqrt(s2 / (v.size() - 1) / v.size());
    EXPECT_LE(std::abs(m - theory), std::max(0.03 * std::abs(theory), 3 * se))
        << what << ": " << m << " +/- " << se << " vs " << theory;
  };
  check(tr, s_tr, "dT_tr/dt");
  check(rot, s_rot, "dT_rot/dt");
}
