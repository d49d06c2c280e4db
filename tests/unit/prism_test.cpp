// SPDX-License-Identifier: MIT
// The wedge prism: contact times with faces, the apex edge and the base corners (a quartic
// under in-plane gravity) against brute-force small-step integration of the exact distance.
#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "md/prism.hpp"

using namespace granshock;
using namespace granshock::md;
using namespace granshock::grains;

namespace {
// First time the centre comes within R of the polygon, by fine stepping and bisection.
double brute_force(const Prism2D& p, Vec3 r, Vec3 v, Vec3 g, double R, double tmax) {
  auto f = [&](double t) {
    return p.signed_distance(r.x + v.x * t + 0.5 * g.x * t * t, r.y + v.y * t + 0.5 * g.y * t * t) -
           R;
  };
  if (f(0) <= 0) return 0;
  const int steps = 100000;
  double a = 0;
  for (int k = 1; k <= steps; ++k) {
    double b = tmax * k / steps;
    if (f(b) <= 0) {
      for (int it = 0; it < 200; ++it) {
        const double m = 0.5 * (a + b);
        (f(m) > 0 ? a : b) = m;
      }
      return b;
    }
    a = b;
  }
  return kNever;
}
}  // namespace

TEST(Prism, QuarticRootFinder) {
  // (t-1)(t-2)(t-3)(t-4): downward crossings at 1 and 3 (p > 0 before 1)
  EXPECT_NEAR(first_downward_root({24, -50, 35, -10, 1}), 1.0, 1e-12);
  // p = (t-2)^2 (t^2 + 1) - 0.01: first crossing just before 2
  const double root = 2.0 - 0.1 / std::sqrt(5.0);
  EXPECT_NEAR(first_downward_root({4 - 0.01, -4, 5, -4, 1}), root, 1e-3);
  EXPECT_TRUE(std::isinf(first_downward_root({1, 0, 1, 0, 1})));  // never zero
  EXPECT_EQ(first_downward_root({-1e-15, -1, 0, 0, 1}), 0.0);     // overlapping, approaching
}

TEST(Prism, ContactTimesMatchBruteForce) {
  const Prism2D w = make_wedge({0, 0}, 10.0, 15.0 * std::acos(-1.0) / 180.0, {});
  Rng rng(RngPurpose::bootstrap, 21);
  const double R = 0.5;
  int faces = 0, apex = 0, corners = 0, misses = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    Vec3 r{rng.uniform() * 16 - 8, rng.uniform() * 16 - 12, 0.8};
    if (w.signed_distance(r.x, r.y) < R + 0.05) continue;
    const Vec3 v{rng.normal() * 2, rng.normal() * 2 - 1, rng.normal()};
    const Vec3 g = (trial % 4 == 0) ? Vec3{} : Vec3{0.2 * rng.normal(), -1.0, 0.0};
    const double t = w.time_to_contact(r, v, g, R, 0.0);
    const double ref = brute_force(w, r, v, g, R, 8.0);
    if (std::isinf(ref)) {
      EXPECT_TRUE(std::isinf(t) || t > 8.0 - 1e-6) << trial;
      ++misses;
      continue;
    }
    ASSERT_NEAR(t, ref, 1e-7 * (1 + ref)) << "trial " << trial;
    const Vec3 p = r + t * v + 0.5 * t * t * g;
    const Vec3 n = w.contact_normal(p);
    EXPECT_NEAR(std::abs(w.gap(p, R, t)), 0.0, 1e-9);
    EXPECT_LT(dot(v + t * g, n), 0.0) << "approaching along the normal";
    // classify by the nearest feature
    const double dn = std::hypot(p.x, p.y);
    if (dn < R + 1e-6)
      ++apex;
    else if (std::abs(p.y + 10) < R + 1e-6 &&
             std::abs(std::abs(p.x) - 10 * std::tan(15 * std::acos(-1.0) / 180)) < R + 1e-6)
      ++corners;
    else
      ++faces;
  }
  EXPECT_GT(faces, 100);
  EXPECT_GT(apex, 5);
  EXPECT_GT(corners, 5);
  EXPECT_GT(misses, 50);
}

// A horizon (the engine's next pair event or cell crossing) changes nothing before it: every
// contact earlier than the horizon is the one found without it, bit for bit; later ones may be
// dropped. Edges and faces, with and without gravity, horizons from 0.001 to 10 time units.
TEST(Prism, HorizonKeepsEveryEarlierContactExactly) {
  const Prism2D w = make_wedge({0, 0}, 10.0, 15.0 * std::acos(-1.0) / 180.0, {});
  Rng rng(RngPurpose::bootstrap, 22);
  const double R = 0.5;
  int kept = 0, dropped = 0, pruned = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    Vec3 r{rng.uniform() * 16 - 8, rng.uniform() * 16 - 12, 0.8};
    if (w.signed_distance(r.x, r.y) < R + 0.05) continue;
    const Vec3 v{rng.normal() * 2, rng.normal() * 2 - 1, rng.normal()};
    const Vec3 g = (trial % 4 == 0) ? Vec3{} : Vec3{0.2 * rng.normal(), -1.0, 0.0};
    const double h = std::pow(10.0, -3.0 + 4.0 * rng.uniform());
    const double full = w.time_to_contact(r, v, g, R, 0.0);
    const double cut = w.time_to_contact(r, v, g, R, 0.0, h);
    if (full <= h) {
      ASSERT_EQ(cut, full) << "trial " << trial << ": a contact before the horizon changed";
      ++kept;
    } else {
      EXPECT_GT(cut, h) << "trial " << trial << ": a contact appeared before the horizon";
      ++dropped;
      pruned += cut != full;
    }
  }
  EXPECT_GT(kept, 200);
  EXPECT_GT(dropped, 200);
  EXPECT_GT(pruned, 50);  // the horizon did skip edges (else this tests nothing)
}

// The soak run's grain (docs in md/predict.hpp): on the paper wedge's right face, 1.07e-3 sigma
// inside after a bounce, leaving at 0.012 sigma/tau along the normal under gravity (0, -1, 0).
// The face must be hit again, when the grain is back at this depth; so must an edge (the apex),
// left from an overlap as slowly. Both used to give +inf, and the grain sank into the wedge.
TEST(Prism, SlowSeparationFromAFaceOrEdgeComesBack) {
  const Prism2D p = make_wedge({0.0, 0.0}, 100.0, 15.0 * M_PI / 180.0, ContactLaw{}, "wedge");
  const double th = 15.0 * M_PI / 180.0, R = 0.5;
  const Vec3 n{std::cos(th), std::sin(th), 0.0}, along{std::sin(th), -std::cos(th), 0.0};
  const Vec3 g{0.0, -1.0, 0.0};
  const double depth = 1.07e-3, vn = 0.012;
  const Vec3 r = along * 30.0 + n * (R - depth), v = n * vn + along * 1.5;
  ASSERT_NEAR(p.gap(r, R, 0.0), -depth, 1e-12);
  const double a = dot(n, g);
  ASSERT_LT(vn * vn, 2.0 * a * -depth) << "the case must have no root of gap = 0";
  EXPECT_NEAR(p.time_to_contact(r, v, g, R, 0.0), -2.0 * vn / a, 1e-9);
  // the apex edge: the centre R - depth from the tip, straight above it, rising slowly
  const Vec3 ra{0.0, R - depth, 0.5}, va{0.0, 0.01, 0.0};
  const double ta = p.time_to_contact(ra, va, g, R, 0.0);
  EXPECT_NEAR(ta, 0.02, 1e-9);  // back at the same height after 2 v / g
}

TEST(Prism, NormalsAndDistance) {
  const Prism2D w = make_wedge({0, 0}, 10.0, std::atan(0.5), {});
  EXPECT_NEAR(w.signed_distance(0, 1), 1.0, 1e-15);    // above the apex
  EXPECT_NEAR(w.signed_distance(0, -11), 1.0, 1e-15);  // below the base
  EXPECT_LT(w.signed_distance(0, -5), 0.0);            // inside
  const Vec3 n = w.contact_normal({0, 2, 0});
  EXPECT_NEAR(n.y, 1.0, 1e-15);
  const Vec3 nb = w.contact_normal({0, -12, 0});
  EXPECT_NEAR(nb.y, -1.0, 1e-15);
  const Vec3 nf = w.contact_normal({-3, -4, 0});  // left face: normal (-2, 1)/sqrt(5)
  EXPECT_NEAR(nf.x, -2 / std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(nf.y, 1 / std::sqrt(5.0), 1e-12);
}
