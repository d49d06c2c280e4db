// SPDX-License-Identifier: MIT
// Equation of state of elastic hard spheres (docs/validation-cases.md A1, A2) through the full `md`
// driver. Tolerances: |Z/Z_ref - 1| <= max(0.15 %, 3 block standard errors) against Hansen-Goos
// (the reference is good to 1e-4), and max(0.3 %, 3 SE) against Carnahan-Starling (which itself is
// off by up to 0.3 %). The collision-rate estimate of Z must agree with the virial one within 3
// combined standard errors (two estimators of one number).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/config.hpp"
#include "md/config.hpp"
#include "md/run.hpp"
#include "grains/kinetic_theory.hpp"
#include "test_util.hpp"

using namespace granshock;

class Eos : public ::testing::TestWithParam<double> {};

TEST_P(Eos, VirialMatchesHansenGoosAndCarnahanStarling) {
  const double phi = GetParam();
  Config cfg =
      Config::load(std::string(GRANSHOCK_SOURCE_DIR) + "/configs/box.toml",
                   {fmt::format("particles.packing_fraction={}", phi),
                    "run.collisions_per_particle=550", "run.progress=false", "run.seed=424242"});
  const auto mc = md::parse_md_config(cfg);
  md::RunOptions ro;
  ro.out = test::scratch(fmt::format("eos-{}", phi));
  ro.quiet = true;
  const auto s = md::run_md(mc, ro);
  const double z = s["compressibility_factor"], se = s["compressibility_factor_stderr"];
  const double z_rate = s["compressibility_factor_from_rate"];
  ASSERT_GT(se, 0.0);
  EXPECT_LT(se / z, 0.002) << "run too short for a meaningful test";
  const double z_hg = grains::z_hg(phi), z_cs = grains::z_cs(phi);
  EXPECT_LE(std::abs(z / z_hg - 1), std::max(0.0015, 3 * se / z))
      << "Z = " << z << " +/- " << se << ", HG " << z_hg;
  EXPECT_LE(std::abs(z / z_cs - 1), std::max(0.003, 3 * se / z)) << "Z = " << z << ", CS " << z_cs;
  // Both estimators fluctuate together (same collisions); 3 SE of one is a conservative bound.
  EXPECT_LE(std::abs(z - z_rate), 3 * std::sqrt(2.0) * se) << z << " vs " << z_rate;
  EXPECT_NEAR(s["temperature_translational"].get<double>(), 1.0, 1e-9);  // elastic: T exact
  EXPECT_LT(s["energy_balance_error_max"].get<double>(), 1e-9);
  EXPECT_LT(s["max_overlap"].get<double>(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(PackingFractions, Eos, ::testing::Values(0.1, 0.2, 0.3));
