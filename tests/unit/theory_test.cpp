// SPDX-License-Identifier: MIT
// The reference formulas reproduce the independently computed values of
// tests/data/theory_reference.json (cases A1, A2, B1, B2, F1 of docs/validation-cases.md) to their
// printed precision.
#include <gtest/gtest.h>

#include "grains/kinetic_theory.hpp"
#include "test_util.hpp"

using namespace granshock;
using namespace granshock::grains;

TEST(Theory, EquationOfStateTables) {
  // the file held in a variable: a range-for over a member of the temporary dangled
  const nlohmann::json ref_eos = test::data("theory_reference.json");
  for (const auto& r : ref_eos["eos"]) {
    const double phi = r["phi"];
    EXPECT_NEAR(z_hg(phi), r["Z_hg"].get<double>(), 6e-6) << phi;
    EXPECT_NEAR(z_cs(phi), r["Z_cs"].get<double>(), 6e-6) << phi;
    EXPECT_NEAR(g0_hg(phi), r["g0_hg"].get<double>(), 6e-6) << phi;
    EXPECT_NEAR(enskog_rate(phi, g0_hg(phi), 1.0), r["gamma_E"].get<double>(), 6e-5) << phi;
    EXPECT_NEAR(1 + 4 * phi * g0_cs(phi), z_cs(phi), 1e-12);  // CS g0 is consistent with CS Z
  }
}

TEST(Theory, HaffTimes) {
  // the file held in a variable: a range-for over a member of the temporary dangled
  const nlohmann::json ref_haff_t0 = test::data("theory_reference.json");
  for (const auto& r : ref_haff_t0["haff_t0"]) {
    const double phi = r["phi"], e = r["e"];
    const double gamma = enskog_rate(phi, g0_hg(phi), 1.0);
    EXPECT_NEAR(haff_t0(e, gamma, false), r["t0"].get<double>(), 0.006) << phi << " " << e;
    EXPECT_NEAR(haff_t0(e, gamma, true), r["t0_sonine"].get<double>(), 0.006) << phi << " " << e;
  }
}

TEST(Theory, RoughCoolingCoefficients) {
  // the file held in a variable: a range-for over a member of the temporary dangled
  const nlohmann::json ref_rough = test::data("theory_reference.json");
  for (const auto& r : ref_rough["rough"]) {
    const auto c = rough_cooling(r["e"], r["beta"]);
    EXPECT_NEAR(c.A, r["A"].get<double>(), 6e-6);
    EXPECT_NEAR(c.B, r["B"].get<double>(), 6e-6);
    EXPECT_NEAR(c.C, r["C"].get<double>(), 6e-6);
    EXPECT_NEAR(c.r_inf(), r["R_inf"].get<double>(), 6e-5);
    EXPECT_NEAR(c.rate_factor(), r["rate"].get<double>(), 6e-6);
  }
  const auto elastic_rough = rough_cooling(1.0, 1.0);  // energy conserving: A = B = C, R = 1
  EXPECT_NEAR(elastic_rough.A, elastic_rough.B, 1e-15);
  EXPECT_NEAR(elastic_rough.B, elastic_rough.C, 1e-15);
  EXPECT_NEAR(elastic_rough.r_inf(), 1.0, 1e-12);
}
