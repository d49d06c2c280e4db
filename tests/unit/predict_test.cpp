// SPDX-License-Identifier: MIT
// Event-time prediction against brute force and against exact relations (docs/validation-cases.md
// F2).
#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "md/geometry.hpp"
#include "md/predict.hpp"

using namespace granshock;
using namespace granshock::md;

namespace {
// First downward zero crossing of f(t) = c + b t + a t^2/2 by fine stepping, refined by bisection.
double brute_force_root(double c, double b, double a, double tmax) {
  auto f = [&](double t) { return c + b * t + 0.5 * a * t * t; };
  const int steps = 200000;
  double t0 = 0;
  for (int k = 1; k <= steps; ++k) {
    double t1 = tmax * k / steps;
    if (f(t0) > 0 && f(t1) <= 0) {
      for (int it = 0; it < 200; ++it) {
        const double tm = 0.5 * (t0 + t1);
        (f(tm) > 0 ? t0 : t1) = tm;
      }
      return 0.5 * (t0 + t1);
    }
    t0 = t1;
  }
  return kNever;
}
}  // namespace

TEST(Predict, DownwardRootMatchesBruteForce) {
  Rng rng(RngPurpose::bootstrap, 3);
  int found = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double c = rng.uniform() * 2.0;
    const double b = rng.normal();
    const double a = (trial % 3 == 0) ? 0.0 : rng.normal();
    const double t = downward_root(c, b, a);
    const double ref = brute_force_root(c, b, a, 20.0);
    if (std::isinf(ref)) {
      EXPECT_TRUE(std::isinf(t) || t > 20.0 - 1e-9) << c << " " << b << " " << a;
    } else {
      ++found;
      EXPECT_NEAR(t, ref, 1e-9 * (1 + ref)) << c << " " << b << " " << a;
    }
  }
  EXPECT_GT(found, 50);
}

TEST(Predict, OverlapResolvedAtOnceButSeparatingIgnored) {
  EXPECT_EQ(downward_root(-1e-14, -1.0, 0.0), 0.0);          // overlapping and approaching: now
  EXPECT_TRUE(std::isinf(downward_root(-1e-14, 1.0, 0.0)));  // overlapping but separating
  EXPECT_TRUE(std::isinf(downward_root(1.0, 1.0, 0.0)));
  EXPECT_NEAR(downward_root(0.0, 1.0, -2.0), 1.0, 1e-15);  // thrown up from the face, falls back
}

// A grain separating slowly from a (round-off or small) overlap against gravity must come back:
// the next contact is when f returns to its present value, tau = -2b/a. Solving f = 0 has no
// root when the rise b^2/(2|a|) is below the overlap, and the grain used to sink through the
// wall unseen (the soak run: 0.016 sigma into the wedge face after 1.15e9 events; these are
// the numbers of the grain that did it, from a trace of that run).
TEST(Predict, SlowSeparationFromAnOverlapComesBack) {
  const double a = -std::sin(15.0 * M_PI / 180.0);  // gravity along the wedge face's normal
  for (const auto& [c, b] : {std::pair{-7e-15, 5e-8}, {-1.07e-3, 0.012}, {-2e-15, 1e-9}}) {
    ASSERT_LT(b * b, 2.0 * a * c) << "the case must have no root of f = 0";
    const double t = downward_root(c, b, a);
    EXPECT_NEAR(t, -2.0 * b / a, 1e-12 * (-2.0 * b / a)) << c << " " << b;
  }
  // a separating overlap with nothing to pull it back still never returns
  EXPECT_TRUE(std::isinf(downward_root(-1e-3, 0.01, 0.0)));
  EXPECT_TRUE(std::isinf(downward_root(-1e-3, 0.01, 0.5)));
}

// Gravity cancels in the relative motion: predicting with both particles under gravity, using
// their positions at a common time, equals the force-free prediction (F2), to round-off.
TEST(Predict, PairTimeIndependentOfGravity) {
  Rng rng(RngPurpose::bootstrap, 5);
  int hits = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 ri{rng.normal() * 2, rng.normal() * 2, rng.normal() * 2}, rj{};
    const Vec3 vi{rng.normal(), rng.normal(), rng.normal()},
        vj{rng.normal(), rng.normal(), rng.normal()};
    if (norm(ri - rj) <= 1.0) continue;
    const double t = pair_time(ri - rj, vi - vj, 1.0);
    const Vec3 g{0.3, -1.0, 0.7};
    // integrate both particles exactly to the predicted time under gravity and check contact
    if (std::isfinite(t)) {
      ++hits;
      const Vec3 pi = ri + t * vi + 0.5 * t * t * g, pj = rj + t * vj + 0.5 * t * t * g;
      EXPECT_NEAR(norm(pi - pj), 1.0, 1e-12 * (1 + t));
      EXPECT_LT(dot(pi - pj, (vi + t * g) - (vj + t * g)), 0.0);
    }
  }
  EXPECT_GT(hits, 50);
}

TEST(Predict, PlaneWallWithGravityAndPiston) {
  PlaneWall floor;
  floor.normal = {0, 0, 1};
  floor.offset = 0.0;
  // sphere of radius 0.5 at height 1.5 (gap 1), at rest, g = -1: t = sqrt(2)
  EXPECT_NEAR(floor.time_to_contact({0, 0, 1.5}, {0, 0, 0}, {0, 0, -1}, 0.5, 0.0), std::sqrt(2.0),
              1e-15);
  // piston moving up at speed 1 toward a resting sphere with gap 2: t = 2
  PlaneWall piston = floor;
  piston.velocity = {0, 0, 1};
  EXPECT_NEAR(piston.time_to_contact({0, 0, 2.5}, {}, {}, 0.5, 0.0), 2.0, 1e-15);
  // same at a later absolute time: the wall has moved
  EXPECT_NEAR(piston.time_to_contact({0, 0, 3.5}, {}, {}, 0.5, 1.0), 2.0, 1e-15);
}
