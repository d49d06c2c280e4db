// SPDX-License-Identifier: MIT
// The Knudsen fields on cases with known answers (docs/theory.md 8): a uniform
// gas at rest has kn_gradient = kn_strain = ns_stress_ratio = 0; a prescribed linear shear
// u_x = gamma y has kn_strain = collision time x gamma exactly (central differences are exact on
// linear fields) and |tau| / p = sqrt(2) eta gamma / p; the mean free path is the Enskog one.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "grains/kinetic_theory.hpp"
#include "fields/knudsen.hpp"

using namespace granshock;
using namespace granshock::fields;

namespace {
FieldSet uniform(double nu, double T, double gamma_per_s, double sigma_m) {
  FieldSet fs;
  fs.grid = {0, 0, 1, 1, 8, 6};
  const std::size_t n = fs.grid.size();
  fs.count.assign(n, 1.0);
  Field fnu{"volume_fraction", "1", std::vector<double>(n, nu), {}},
      fT{"T", "m^2/s^2", std::vector<double>(n, T), {}};
  Field fux{"ux", "m/s", std::vector<double>(n), {}},
      fuy{"uy", "m/s", std::vector<double>(n, 0.0), {}};
  for (int j = 0; j < fs.grid.ny; ++j)
    for (int i = 0; i < fs.grid.nx; ++i)
      fux.value[static_cast<std::size_t>(j) * fs.grid.nx + i] =
          gamma_per_s * fs.grid.yc(j) * sigma_m;
  fs.fields = {fnu, fux, fuy, fT};
  return fs;
}
}  // namespace

TEST(Knudsen, UniformGasAtRestHasZeroKnudsenNumbers) {
  auto fs = uniform(0.05, 0.004, 0.0, 1.2e-3);
  ASSERT_TRUE(add_knudsen_fields(fs, {1.2e-3, 0.97}));
  for (const char* n : {"kn_gradient", "kn_strain", "ns_stress_ratio"})
    for (double v : fs.find(n)->value) EXPECT_EQ(v, 0.0) << n;
  const double nu = 0.05, pi = std::numbers::pi;
  const double g0 = (1 - 0.5 * nu) / std::pow(1 - nu, 3);  // Carnahan-Starling
  const double lambda = 1.0 / (std::sqrt(2.0) * pi * (6 * nu / pi) * g0);
  EXPECT_NEAR(fs.find("mean_free_path")->value[0], lambda, 1e-12 * lambda);
  // lambda = mean speed x collision time: sqrt(8 T / pi) tau_c, in sigma
  const double tc = fs.find("collision_time")->value[0];
  EXPECT_NEAR(std::sqrt(8 * 0.004 / pi) * tc / 1.2e-3, lambda, 1e-12 * lambda);
}

TEST(Knudsen, LinearShearGivesCollisionTimeTimesShearRate) {
  const double gamma = 3.0, sigma = 1.2e-3, e = 0.9;  // [1/s]
  auto fs = uniform(0.1, 0.004, gamma, sigma);
  ASSERT_TRUE(add_knudsen_fields(fs, {sigma, e}));
  const auto& tc = fs.find("collision_time")->value;
  const auto& ks = fs.find("kn_strain")->value;
  const auto& ns = fs.find("ns_stress_ratio")->value;
  const double nu = 0.1, n = 6 * nu / std::numbers::pi / (sigma * sigma * sigma);
  const double g0 = (1 - 0.5 * nu) / std::pow(1 - nu, 3);
  const auto tr = grains::transport_a(n, 0.004, e, g0, 1.0, sigma);
  for (std::size_t k = 0; k < ks.size(); ++k) {
    EXPECT_NEAR(ks[k], tc[k] * gamma,
                1e-12 * tc[k] * gamma);  // one-sided at the edges: still exact
    EXPECT_NEAR(ns[k], std::sqrt(2.0) * tr.shear * gamma / tr.pressure,
                1e-10 * ns[k]);  // tau_xy = tau_yx
    EXPECT_EQ(fs.find("kn_gradient")->value[k], 0.0);
  }
}

TEST(Knudsen, MissingFieldsAddNothing) {
  FieldSet fs;
  fs.grid = {0, 0, 1, 1, 2, 2};
  fs.count.assign(4, 1.0);
  EXPECT_FALSE(add_knudsen_fields(fs, {1e-3, 1.0}));
  EXPECT_TRUE(fs.fields.empty());
}
