// SPDX-License-Identifier: MIT
// Jenkins-Richman closures against docs/validation-cases.md G1-G2 and
// docs/theory.md 3.2-3.4.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "grains/kinetic_theory.hpp"

using namespace granshock::grains;
namespace th = granshock::grains;

namespace {
constexpr double kPi = std::numbers::pi;
double n_of(double nu) { return 6.0 * nu / kPi; }
}  // namespace

// G1: at e = 1 set A is the Enskog table (scaled by n sigma sqrt(mT); kappa by n sigma sqrt(T/m)),
// evaluated with the Hansen-Goos g0 the table used. Six printed digits: 1e-5 relative.
TEST(Closure, ElasticLimitMatchesEnskogTable) {
  struct Row {
    double phi, p, mu, bulk, kappa;
  } rows[] = {{0.05, 1.22749, 1.98342, 0.08556, 7.99054},
              {0.10, 1.52165, 1.15183, 0.19620, 4.87056},
              {0.20, 2.40939, 0.95874, 0.53011, 4.14193},
              {0.30, 3.98388, 1.26884, 1.12232, 5.29669},
              {0.40, 6.94503, 2.05042, 2.23608, 8.21234}};
  for (const auto& r : rows) {
    const double n = n_of(r.phi), T = 1.7, m = 1.3;
    const auto t = transport_a(n, T, 1.0, th::g0_hg(r.phi), m, 1.0);
    const double s = n * std::sqrt(m * T);
    EXPECT_NEAR(t.pressure / (n * T) / r.p, 1.0, 1e-5) << r.phi;
    EXPECT_NEAR(t.shear / s / r.mu, 1.0, 1e-5) << r.phi;
    EXPECT_NEAR(t.bulk / s / r.bulk, 1.0, 1e-4) << r.phi;  // 4-5 printed digits
    EXPECT_NEAR(t.conductivity / (n * std::sqrt(T / m)) / r.kappa, 1.0, 1e-5) << r.phi;
    EXPECT_EQ(t.cooling, 0.0);
  }
}

TEST(Closure, DiluteLimitsAreChapmanEnskog) {
  const double nu = 1e-9, n = n_of(nu), T = 2.0, m = 0.5;
  for (int set = 0; set < 2; ++set) {
    const auto t = set == 0 ? transport_a(n, T, 1.0, 1.0, m) : transport_b(n, T, 1.0, 1.0, 2.5, m);
    const double eta0 = (5.0 / 16.0) * std::sqrt(m * T / kPi);
    EXPECT_NEAR(t.shear / eta0, 1.0, 1e-6) << set;
    EXPECT_NEAR(t.conductivity / (15.0 / (4.0 * m) * eta0), 1.0, 1e-6) << set;
  }
}

// docs/theory.md 3.3: set A's brackets are the e = 1 limit of Garzo-Dufty (at nu = 0.018: eta* =
// 1.0173, kappa* = 1.0461 in units of the dilute values, Carnahan-Starling g0).
TEST(Closure, GarzoDuftyReducesToSetAAtElasticLimit) {
  const double nu = 0.018, n = n_of(nu), T = 1.0;
  const RadialDistribution cs = RadialDistribution::carnahan_starling;
  const auto a = transport_a(n, T, 1.0, g0(cs, nu));
  const auto b = transport_b(n, T, 1.0, g0(cs, nu), dg0_dnu(cs, nu));
  const double eta0 = (5.0 / 16.0) * std::sqrt(T / kPi), kappa0 = 15.0 / 4.0 * eta0;
  EXPECT_NEAR(a.shear / eta0, 1.0173, 6e-5);
  EXPECT_NEAR(b.shear / eta0, 1.0173, 6e-5);
  EXPECT_NEAR(a.conductivity / kappa0, 1.0461, 6e-5);
  EXPECT_NEAR(b.conductivity / kappa0, 1.0461, 6e-5);
  EXPECT_NEAR(b.mu_n, 0.0, 1e-12);  // the density-gradient heat flux vanishes at e = 1
}

// docs/theory.md 3.4 table at nu = 0.018 (Carnahan-Starling g0), three printed digits.
TEST(Closure, GarzoDuftyTable) {
  struct Row {
    double e, eta, kappa, mu, c;
  } rows[] = {{0.97, 1.028, 1.058, 0.033, -0.013}, {0.90, 1.054, 1.102, 0.120, -0.029}};
  const double nu = 0.018, n = n_of(nu), T = 1.0;
  const RadialDistribution cs = RadialDistribution::carnahan_starling;
  for (const auto& r : rows) {
    const auto b = transport_b(n, T, r.e, g0(cs, nu), dg0_dnu(cs, nu));
    const double eta0 = (5.0 / 16.0) * std::sqrt(T / kPi), kappa0 = 15.0 / 4.0 * eta0;
    EXPECT_NEAR(b.shear / eta0, r.eta, 6e-4) << r.e;
    EXPECT_NEAR(b.conductivity / kappa0, r.kappa, 6e-4) << r.e;
    EXPECT_NEAR(b.mu_n * n / (T * kappa0), r.mu, 6e-4) << r.e;
    EXPECT_NEAR(garzo_dufty_cstar(r.e), r.c, 6e-4) << r.e;
  }
}

// G2: the cooling term equals the Haff rate (n Gamma_E / 2)(1 - e^2) T exactly (set A), and set B's
// differs from it by the Sonine factor (1 + 3 c*/32).
TEST(Closure, CoolingEqualsHaffRate) {
  for (double nu : {0.01, 0.05, 0.2}) {
    const double n = n_of(nu), T = 0.7, e = 0.9, chi = th::g0_hg(nu);
    const auto a = transport_a(n, T, e, chi);
    const double haff = 0.5 * n * th::enskog_rate(nu, chi, T) * (1 - e * e) * T;
    EXPECT_NEAR(a.cooling / haff, 1.0, 1e-12) << nu;
    const auto b = transport_b(n, T, e, chi, 0.0);
    EXPECT_NEAR(b.cooling / a.cooling, 1.0 + 3.0 * garzo_dufty_cstar(e) / 32.0, 1e-12) << nu;
  }
}

// docs/theory.md 3.2: Carnahan-Starling vs the Bougie form (nu_max = 0.65); derivatives by
// differences.
TEST(Closure, RadialDistributions) {
  const auto cs = RadialDistribution::carnahan_starling, bo = RadialDistribution::bougie;
  EXPECT_NEAR(g0(cs, 0.018), 1.0465, 1e-4);
  EXPECT_NEAR(g0(bo, 0.018), 1.0468, 1e-4);
  EXPECT_NEAR(g0(cs, 0.1), 1.303, 1e-3);
  EXPECT_NEAR(g0(bo, 0.1), 1.246, 1e-3);
  EXPECT_NEAR(g0(cs, 0.3), 2.48, 1e-2);
  EXPECT_NEAR(g0(bo, 0.3), 2.05, 1e-2);
  for (auto rd : {cs, bo, RadialDistribution::lun_savage})
    for (double nu : {0.02, 0.1, 0.3, 0.5}) {
      const double h = 1e-6;
      EXPECT_NEAR(dg0_dnu(rd, nu), (g0(rd, nu + h) - g0(rd, nu - h)) / (2 * h),
                  1e-5 * (1 + dg0_dnu(rd, nu)));
    }
}
