// SPDX-License-Identifier: MIT
// Oblique-shock relation against docs/validation-cases.md D2 (theta-beta-M, gamma = 5/3 and 1.4).
#include <gtest/gtest.h>

#include <cmath>

#include "fields/shock.hpp"

using namespace granshock::fields;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}

TEST(Shock, WeakObliqueShockAnglesMatchTables) {
  struct Row {
    double M, theta, beta;
  } rows[] = {{7, 10, 17.535},  {7, 20, 30.261},  {7, 30, 46.283},  {7, 35, 60.737},
              {8, 10, 16.707},  {8, 20, 29.613},  {10, 15, 21.986}, {10, 25, 36.261},
              {10, 35, 56.517}, {12, 10, 15.023}, {12, 20, 28.396}, {12, 30, 44.249},
              {7, 5, 12.297},   {12, 25, 35.845}};
  for (const auto& r : rows)
    EXPECT_NEAR(oblique_shock_beta(r.M, r.theta * kDeg, 5.0 / 3.0) / kDeg, r.beta, 6e-4)
        << r.M << " " << r.theta;
  // gamma = 1.4 at M = 10 (docs/validation-cases.md D2 sanity values)
  const double t14[] = {10, 20, 30, 35, 40}, b14[] = {14.43, 25.82, 38.52, 45.58, 53.76};
  for (int k = 0; k < 5; ++k)
    EXPECT_NEAR(oblique_shock_beta(10, t14[k] * kDeg, 1.4) / kDeg, b14[k], 6e-3);
}

TEST(Shock, DetachmentAngles) {
  const double M[] = {2, 3, 5, 7, 10, 12, 20},
               th[] = {19.345, 28.140, 33.542, 35.145, 36.017, 36.276, 36.655};
  for (int k = 0; k < 7; ++k)
    EXPECT_NEAR(detachment_angle(M[k], 5.0 / 3.0) / kDeg, th[k], 6e-4) << M[k];
  EXPECT_TRUE(std::isnan(oblique_shock_beta(10, 40 * kDeg, 5.0 / 3.0)));  // detached
}

TEST(Shock, RankineHugoniotTable) {  // docs/validation-cases.md D1, gamma = 5/3
  struct Row {
    double M, rho, p, T, M2;
  } rows[] = {{2, 2.2857, 4.7500, 2.0781, 0.6070},
              {3, 3.0000, 11.0000, 3.6667, 0.5222},
              {7, 3.7692, 61.000, 16.1837, 0.4616},
              {10, 3.8835, 124.75, 32.1231, 0.4543},
              {12, 3.9184, 179.75, 45.8737, 0.4522}};
  for (const auto& r : rows) {
    const auto n = normal_shock(r.M, 5.0 / 3.0);
    EXPECT_NEAR(n.density_ratio, r.rho, 6e-5);
    EXPECT_NEAR(n.pressure_ratio, r.p, 6e-3);
    EXPECT_NEAR(n.temperature_ratio, r.T, 6e-5);
    EXPECT_NEAR(n.mach_downstream, r.M2, 6e-5);
  }
}

TEST(Shock, PrandtlMeyerTable) {  // docs/validation-cases.md D3, gamma = 5/3
  const double M[] = {2, 3, 5, 7, 8, 10, 12},
               nu[] = {21.787, 38.942, 57.122, 66.009, 68.895, 73.008, 75.791};
  for (int k = 0; k < 7; ++k) {
    EXPECT_NEAR(prandtl_meyer(M[k], 5.0 / 3.0) / kDeg, nu[k], 6e-4);
    EXPECT_NEAR(prandtl_meyer_inverse(prandtl_meyer(M[k], 5.0 / 3.0), 5.0 / 3.0), M[k],
                1e-9 * M[k]);
  }
  // M1 = 3 turned by 10 degrees -> M2 = 3.8981; M1 = 7 turned 5 degrees -> 8.9212
  EXPECT_NEAR(prandtl_meyer_inverse(prandtl_meyer(3, 5.0 / 3.0) + 10 * kDeg, 5.0 / 3.0), 3.8981,
              6e-4);
  EXPECT_NEAR(prandtl_meyer_inverse(prandtl_meyer(7, 5.0 / 3.0) + 5 * kDeg, 5.0 / 3.0), 8.9212,
              6e-4);
}
