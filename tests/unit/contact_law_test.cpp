// SPDX-License-Identifier: MIT
// Walton's operator: golden outcomes computed independently (tests/data/collision_reference.json,
// made by tests/data/make_collision_reference.py and checked there against docs/validation-cases.md
// C), plus conservation laws and the energy-loss formula of docs/theory.md 2.1 for random states.
#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "grains/contact_law.hpp"
#include "test_util.hpp"

using namespace granshock;
using namespace granshock::grains;

namespace {
Vec3 v3(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}
constexpr double m = 1.0, R = 0.5, I = 0.4 * m * R * R;

void expect_vec(const Vec3& a, const Vec3& b, double tol, const std::string& what) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], tol) << what << " component " << k;
}

ContactLaw law_of(const nlohmann::json& c) {
  ContactLaw l;
  l.e = c["e"];
  l.mu = c["mu"];
  l.beta0 = c["beta0"];
  return l;
}
}  // namespace

TEST(ContactLaw, GoldenReferenceOutcomes) {
  const auto ref = test::data("collision_reference.json");
  int n = 0;
  for (const auto& c : ref["cases"]) {
    const ContactLaw law = law_of(c);
    if (c["kind"] == "wall") {
      Vec3 v = v3(c["v"]), w = v3(c["w"]);
      const auto res = collide_wall(law, law.e, v3(c["normal"]), {}, v, w, m, R, I);
      expect_vec(v, v3(c["v_after"]), 1e-12, "wall v");
      expect_vec(w, v3(c["w_after"]), 1e-12, "wall w");
      EXPECT_NEAR(res.beta_used, c["beta_used"].get<double>(), 1e-12);
      EXPECT_EQ(res.sliding, c["sliding"].get<bool>());
    } else {
      const Vec3 dr = v3(c["r1"]) - v3(c["r2"]);
      const Vec3 nrm = dr / norm(dr);
      Vec3 v1 = v3(c["v1"]), v2 = v3(c["v2"]), w1 = v3(c["w1"]), w2 = v3(c["w2"]);
      const auto res = collide_pair(law, law.e, nrm, v1, w1, v2, w2, m, m, R, R, I, I);
      expect_vec(v1, v3(c["v1_after"]), 1e-12, "pair v1");
      expect_vec(v2, v3(c["v2_after"]), 1e-12, "pair v2");
      expect_vec(w1, v3(c["w1_after"]), 1e-12, "pair w1");
      expect_vec(w2, v3(c["w2_after"]), 1e-12, "pair w2");
      EXPECT_NEAR(res.beta_used, c["beta_used"].get<double>(), 1e-12);
      // mu = 0 is smooth: the reference labels it "sliding" (zero Coulomb cap), the engine skips
      // the tangential step altogether; the outcome (checked above) is the same.
      if (law.mu > 0) {
        EXPECT_EQ(res.sliding, c["sliding"].get<bool>());
      }
    }
    ++n;
  }
  EXPECT_EQ(n, 10);
}

// For random approaching pairs: linear momentum and angular momentum (about the contact point
// and about the origin) are conserved to round-off; the energy change equals
// -(m/4)(1-e^2)|g_n|^2 - (m/14)(1-beta^2)|g_t|^2 with the beta actually used; it is never positive.
TEST(ContactLaw, ConservationAndEnergyLossRandom) {
  Rng rng(RngPurpose::bootstrap, 7);
  int sliding = 0, sticking = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    ContactLaw law;
    law.e = rng.uniform();
    law.mu = trial % 5 == 0 ? 0.0 : 2.0 * rng.uniform();
    law.beta0 = -1.0 + 2.0 * rng.uniform();
    Vec3 n{rng.normal(), rng.normal(), rng.normal()};
    n = n / norm(n);
    const Vec3 ri{rng.normal(), rng.normal(), rng.normal()};
    const Vec3 rj = ri - 2 * R * n;
    Vec3 vi{rng.normal(), rng.normal(), rng.normal()}, vj{rng.normal(), rng.normal(), rng.normal()};
    Vec3 wi{rng.normal(), rng.normal(), rng.normal()}, wj{rng.normal(), rng.normal(), rng.normal()};
    if (dot(vi - vj, n) >= 0) std::swap(vi, vj);
    if (dot(vi - vj, n) >= 0) continue;
    const Vec3 g = (vi - vj) - cross(R * wi + R * wj, n);
    const Vec3 gn = dot(g, n) * n, gt = g - gn;
    const Vec3 contact = ri - R * n;
    auto L = [&](const Vec3& o, const Vec3& a, const Vec3& b, const Vec3& wa, const Vec3& wb) {
      return cross(ri - o, m * a) + cross(rj - o, m * b) + I * wa + I * wb;
    };
    const Vec3 P0 = m * vi + m * vj;
    const Vec3 Lc0 = L(contact, vi, vj, wi, wj), Lo0 = L({}, vi, vj, wi, wj);
    const double E0 = 0.5 * m * (norm2(vi) + norm2(vj)) + 0.5 * I * (norm2(wi) + norm2(wj));
    const auto res = collide_pair(law, law.e, n, vi, wi, vj, wj, m, m, R, R, I, I);
    (res.sliding ? sliding : sticking)++;
    const double E1 = 0.5 * m * (norm2(vi) + norm2(vj)) + 0.5 * I * (norm2(wi) + norm2(wj));
    const double scale = E0 + 1.0;
    expect_vec(m * vi + m * vj, P0, 1e-12 * scale, "momentum");
    expect_vec(L(contact, vi, vj, wi, wj), Lc0, 1e-11 * scale, "L about contact");
    expect_vec(L({}, vi, vj, wi, wj), Lo0, 1e-11 * scale, "L about origin");
    const double beta = law.smooth() ? -1.0 : res.beta_used;
    const double dE =
        -(m / 4) * (1 - law.e * law.e) * norm2(gn) - (m / 14) * (1 - beta * beta) * norm2(gt);
    EXPECT_NEAR(E1 - E0, dE, 1e-11 * scale);
    EXPECT_LE(E1 - E0, 1e-12 * scale);
    // post-collision contact velocity: g_n' = -e g_n, g_t' = -beta g_t
    const Vec3 g1 = (vi - vj) - cross(R * wi + R * wj, n);
    EXPECT_NEAR(dot(g1, n), -law.e * dot(g, n), 1e-12 * scale);
    const Vec3 gt1 = g1 - dot(g1, n) * n;
    expect_vec(gt1, -beta * gt, 1e-11 * scale, "g_t'");
  }
  EXPECT_GT(sliding, 1000);
  EXPECT_GT(sticking, 1000);
}

// The tangential impulse is continuous where sticking switches to sliding (mu = mu_c).
TEST(ContactLaw, ContinuousAtStickSlideSwitch) {
  ContactLaw law;
  law.e = 0.9;
  law.beta0 = 0.35;
  const Vec3 n{-1, 0, 0};
  // For this state |J_t,stick| = (1+beta0)|g_t| m/7 and |J_n| = (1+e)|g_n| m/2: mu_c = ratio.
  const double gt = 1.5, gn = 2.0;
  const double mu_c = ((1 + law.beta0) * gt / 7.0) / ((1 + law.e) * gn / 2.0);
  auto outcome = [&](double mu) {
    ContactLaw l = law;
    l.mu = mu;
    Vec3 v1{1, 0.5, 0}, v2{-1, 0, 0}, w1{0, 0, 2}, w2{};
    collide_pair(l, l.e, n, v1, w1, v2, w2, m, m, R, R, I, I);
    return std::pair{v1, w1};
  };
  for (double eps : {1e-6, 1e-9}) {
    const auto [a, wa] = outcome(mu_c * (1 - eps));
    const auto [b, wb] = outcome(mu_c * (1 + eps));
    expect_vec(a, b, 10 * eps, "v across mu_c");
    expect_vec(wa, wb, 100 * eps, "w across mu_c");
  }
}

// Smooth limit (beta0 = -1 or mu = 0): the textbook rule v_i' = v_i - (1+e)/2 (g.n) n, spins
// untouched.
TEST(ContactLaw, SmoothLimitIsTextbookRule) {
  Rng rng(RngPurpose::bootstrap, 11);
  for (int trial = 0; trial < 1000; ++trial) {
    ContactLaw law;
    law.e = rng.uniform();
    if (trial % 2)
      law.beta0 = -1.0, law.mu = 0.7;
    else
      law.beta0 = 0.4, law.mu = 0.0;
    Vec3 n{rng.normal(), rng.normal(), rng.normal()};
    n = n / norm(n);
    Vec3 vi{rng.normal(), rng.normal(), rng.normal()}, vj{rng.normal(), rng.normal(), rng.normal()};
    Vec3 wi{rng.normal(), rng.normal(), rng.normal()}, wj{};
    const Vec3 vi0 = vi, vj0 = vj, wi0 = wi;
    const double gn = dot(vi - vj, n);
    collide_pair(law, law.e, n, vi, wi, vj, wj, m, m, R, R, I, I);
    expect_vec(vi, vi0 - 0.5 * (1 + law.e) * gn * n, 1e-14, "vi");
    expect_vec(vj, vj0 + 0.5 * (1 + law.e) * gn * n, 1e-14, "vj");
    expect_vec(wi, wi0, 0.0, "wi");
  }
}

// A sphere already rolling on a wall gets no further tangential impulse; a sliding one spins up
// with omega_y > 0 when moving in +x on a floor (docs/theory.md 2.2 sanity check).
TEST(ContactLaw, RollingAndSpinSign) {
  ContactLaw law;
  law.e = 0.8;
  law.mu = 0.5;
  law.beta0 = 0.35;
  const Vec3 n{0, 0, 1};
  Vec3 v{1.0, 0, -0.5},
      w{0, 1.0 / R, 0};  // rolling: v_x = R w_y, contact point at rest tangentially
  collide_wall(law, law.e, n, {}, v, w, m, R, I);
  EXPECT_NEAR(v.x, 1.0, 1e-15);
  EXPECT_NEAR(w.y, 1.0 / R, 1e-15);
  Vec3 v2{1.0, 0, -0.5}, w2{};
  collide_wall(law, law.e, n, {}, v2, w2, m, R, I);
  EXPECT_GT(w2.y, 0.0);
}

TEST(ContactLaw, BizonRestitution) {
  ContactLaw law;
  law.e = 0.7;
  law.law = RestitutionLaw::bizon;
  law.v0 = 2.0;
  EXPECT_DOUBLE_EQ(law.restitution(5.0), 0.7);
  EXPECT_DOUBLE_EQ(law.restitution(2.0), 0.7);  // continuous at v0
  EXPECT_NEAR(law.restitution(1.0), 1 - 0.3 * std::pow(0.5, 0.75), 1e-15);
  EXPECT_DOUBLE_EQ(law.restitution(0.0), 1.0);  // elastic in the limit of slow impacts
}
