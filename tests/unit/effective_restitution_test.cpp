// SPDX-License-Identifier: MIT
// The effective restitution of rough frictional spheres (docs/theory.md 10):
// exact for smooth spheres; for small friction the first-order term derived in docs/theory.md 10
// for sliding contacts, 1 - e_eff = (1 - e) + (pi/2) mu sqrt(1 + 5 r/2), r = T_rot/T_trans at the
// balance (r = O(mu): the rotation is nearly cold, and the term is Jenkins & Zhang's (pi/2) mu);
// monotone in mu; deterministic for a seed.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "grains/effective_restitution.hpp"

using namespace granshock::grains;

TEST(EffectiveRestitution, SmoothSpheresKeepTheirRestitution) {
  for (double e : {0.5, 0.9, 0.97, 1.0}) {
    EXPECT_EQ(effective_restitution({e, 0.0, 0.35}).e_eff, e);
    EXPECT_EQ(effective_restitution({e, 0.3, -1.0}).e_eff, e);
  }
}

TEST(EffectiveRestitution, SmallFrictionFollowsTheSlidingExpansion) {
  const double mu = 0.01, e = 1.0;
  const auto r = effective_restitution({e, mu, 0.35}, 400000);
  const double first = std::numbers::pi / 2 * mu * std::sqrt(1 + 2.5 * r.rotational_ratio);
  // the O(mu^2) remainder (7 mu^2 for sliding contacts, docs/theory.md 10) plus 4 standard errors
  EXPECT_NEAR(1 - r.e_eff, first, 7 * mu * mu + 4 * r.stderr_)
      << "e_eff " << r.e_eff << " r " << r.rotational_ratio;
  std::printf("mu = %g: 1 - e_eff = %.6f +- %.6f, first order %.6f, T_rot/T = %.4f\n", mu,
              1 - r.e_eff, r.stderr_, first, r.rotational_ratio);
}

TEST(EffectiveRestitution, PaperGrainsAndMonotoneInFriction) {
  const auto a = effective_restitution({0.97, 0.15, 0.35});
  const auto b = effective_restitution({0.97, 0.15, 0.35});
  EXPECT_EQ(a.e_eff, b.e_eff);  // deterministic
  EXPECT_LT(a.e_eff, 0.97);
  double prev = 0.97;
  for (double mu : {0.05, 0.1, 0.2, 0.4}) {
    const double ee = effective_restitution({0.97, mu, 0.35}).e_eff;
    EXPECT_LT(ee, prev) << mu;
    prev = ee;
  }
  std::printf("e_eff(0.97, 0.15, 0.35) = %.4f +- %.4f, T_rot/T = %.4f\n", a.e_eff, a.stderr_,
              a.rotational_ratio);
}
