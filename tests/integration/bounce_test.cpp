// SPDX-License-Identifier: MIT
// A sphere bouncing on a floor under gravity (docs/validation-cases.md F1): exact flight times,
// rebound heights falling by e^2 per bounce, and rest without an infinite cascade.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "md/engine.hpp"
#include "md/prism.hpp"
#include "test_util.hpp"

using namespace granshock;
using namespace granshock::md;
using namespace granshock::grains;

namespace {
// Centre starts h = 1 above the contact height (z = R = 0.5), at rest, g = 1 along -z.
SystemSpec ball_spec(double e) {
  SystemSpec sp;
  sp.box_hi = {4.0, 4.0, 50.0};
  sp.periodic = {true, true, false};
  sp.gravity = {0, 0, -1.0};
  sp.obstacles = {
      PlaneWall{"floor", {0, 0, 1}, 0.0, {}, {e, 0.0, -1.0, RestitutionLaw::constant, 1.0}}};
  return sp;
}
struct Bounce {
  double t, vz_after;
};
}  // namespace

TEST(Bounce, ImpactTimesAndHeightsAreExact) {
  for (double e : {1.0, 0.9, 0.5}) {
    Engine eng(ball_spec(e), {ParticleState{{2, 2, 1.5}, {}, {}, 0}});
    std::vector<Bounce> b;
    eng.add_collision_observer([&](const Engine& en, const CollisionRecord& r) {
      b.push_back({r.time, en.state(r.i).v.z});
      if (b.size() >= 20) const_cast<Engine&>(en).stop();
    });
    eng.run_until(kNever);
    ASSERT_EQ(b.size(), 20u);
    const double t1 = std::sqrt(2.0);
    double t = t1;
    for (int k = 0; k < 20; ++k) {
      EXPECT_NEAR(b[k].t / t, 1.0, 1e-12) << "e = " << e << ", impact " << k + 1;
      const double v = std::pow(e, k + 1) * t1;  // rebound speed after impact k+1
      // Speeds come from O(1) positions and times, each good to ~1e-16: an absolute bound.
      EXPECT_NEAR(b[k].vz_after, v, 1e-13);
      EXPECT_NEAR(0.5 * b[k].vz_after * b[k].vz_after, std::pow(e, 2 * (k + 1)),
                  2e-13);  // apex h e^2k
      t += 2.0 * std::pow(e, k + 1) * t1;
    }
  }
  const auto ref = test::data("theory_reference.json")["bounce_e09_impact_times"];
  Engine eng(ball_spec(0.9), {ParticleState{{2, 2, 1.5}, {}, {}, 0}});
  std::vector<double> times;
  eng.add_collision_observer(
      [&](const Engine&, const CollisionRecord& r) { times.push_back(r.time); });
  eng.run_until(12.0);
  ASSERT_GE(times.size(), ref.size());
  for (std::size_t k = 0; k < ref.size(); ++k) EXPECT_NEAR(times[k], ref[k].get<double>(), 1e-6);
}

// With constant e < 1 the impacts accumulate before t_inf = sqrt(2h/g)(1+e)/(1-e). The TC model
// (e -> 1 when the previous collision was less than tc ago) ends the cascade: the ball keeps
// bouncing elastically with a flight time ~ tc, i.e. a height below g tc^2/8, and simulated time
// passes t_inf with a bounded number of events.
TEST(Bounce, TcModelComesToRestWithoutCascade) {
  const double e = 0.9, tc = 1e-3;
  SystemSpec sp = ball_spec(e);
  sp.tc_time = tc;
  Engine eng(sp, {ParticleState{{2, 2, 1.5}, {}, {}, 0}});
  const double t_inf = std::sqrt(2.0) * (1 + e) / (1 - e);
  EXPECT_NEAR(t_inf, test::data("theory_reference.json")["bounce_e09_t_inf"].get<double>(), 1e-6);
  eng.run_until(2 * t_inf);
  EXPECT_DOUBLE_EQ(eng.time(), 2 * t_inf);
  EXPECT_LT(eng.stats().wall_collisions, static_cast<std::uint64_t>(1.2 * t_inf / tc + 200));
  const auto s = eng.state(0);
  const double height = s.r.z - 0.5 + 0.5 * s.v.z * s.v.z;  // apex height of the current flight
  EXPECT_LE(height, 1.0 * tc * tc / 8.0 * (1 + 1e-6));
  EXPECT_GE(s.r.z, 0.5 - 1e-12);
}

// The Bizon law alone does not end the cascade (finding recorded in docs/physics-notes.md):
// v_{k+1} = v_k (1 - B v_k^{3/4}) makes v_k ~ k^{-4/3}, so the flight times 2 v_k/g are summable
// and infinitely many impacts still fit before a finite time. Check the algebra's prediction
// that the number of impacts needed to get below speed v grows like v^{-3/4}.
TEST(Bounce, BizonLawSlowsButDoesNotStopCollapse) {
  SystemSpec sp = ball_spec(0.5);
  std::get<PlaneWall>(sp.obstacles[0]).law.law = RestitutionLaw::bizon;
  std::get<PlaneWall>(sp.obstacles[0]).law.v0 = 1.0;
  Engine eng(sp, {ParticleState{{2, 2, 1.5}, {}, {}, 0}});
  std::vector<double> v;
  eng.add_collision_observer([&](const Engine& en, const CollisionRecord& r) {
    v.push_back(en.state(r.i).v.z);
    if (v.size() >= 20000) const_cast<Engine&>(en).stop();
  });
  eng.run_until(kNever);
  ASSERT_EQ(v.size(), 20000u);
  // k^{4/3} v_k tends to the constant (4/(3B))^{4/3} with B = (1 - eps) v0^{-3/4} = 0.5
  const double limit = std::pow(4.0 / (3.0 * 0.5), 4.0 / 3.0);
  EXPECT_NEAR(std::pow(20000.0, 4.0 / 3.0) * v.back() / limit, 1.0, 0.02);
  EXPECT_LT(eng.time(), 30.0);  // 20000 impacts in finite time, and the sum converges
}

// A grain sliding down the paper wedge's right face (15 deg from the vertical, Walton law
// e = 0.97, mu = 0.15, beta0 = 0.35), started in contact with a normal speed below 1e-6
// sqrt(g sigma): its impacts are elastic micro-bounces (Engine::do_wall), whose Coulomb impulses
// add up to the sliding friction mu m g_n. On a face this steep the contact keeps slipping (the
// slip grows at g_t - 3.5 mu g_n > 0 for a solid sphere), so along the face
//   s(t) = s0 + v0 t + (g_t - mu g_n) t^2 / 2,  g_t = g cos 15, g_n = g sin 15,
// and the grain never enters the face (the soak run's grain sank 0.016 sigma into it before the
// prediction fix, and then stopped the run as "at rest" before this rule).
TEST(Bounce, SlidingDownTheWedgeFaceIsCoulombFriction) {
  const double th = 15.0 * M_PI / 180.0, R = 0.5, mu = 0.15;
  SystemSpec sp;
  sp.box_lo = {-80.0, -160.0, 0.0};
  sp.box_hi = {80.0, 40.0, 2.0};
  sp.periodic = {true, true, true};
  sp.gravity = {0, -1.0, 0};
  sp.obstacles = {
      make_wedge({0.0, 0.0}, 100.0, th, {0.97, mu, 0.35, RestitutionLaw::constant, 1.0}, "wedge")};
  const Vec3 n{std::cos(th), std::sin(th), 0.0}, along{std::sin(th), -std::cos(th), 0.0};
  const double s0 = 20.0, v0 = 1.5, T = 8.0;
  Engine eng(sp,
             {ParticleState{along * s0 + n * R + Vec3{0, 0, 1.0}, along * v0 + n * 0.9e-6, {}, 0}});
  double worst_gap = 0.0;
  eng.add_periodic(0.01, 0.01,
                   [&](Engine& e) { worst_gap = std::min(worst_gap, -e.max_overlap()); });
  ASSERT_NO_THROW(eng.run_until(T));
  const auto st = eng.state(0);
  const double gt = std::cos(th), gn = std::sin(th);
  const double s = dot(st.r - Vec3{0, 0, 1.0}, along), d = dot(st.r, n) - R;
  EXPECT_NEAR(s, s0 + v0 * T + 0.5 * (gt - mu * gn) * T * T, 1e-6 * s);
  EXPECT_NEAR(dot(st.v, along), v0 + (gt - mu * gn) * T, 1e-6 * (v0 + gt * T));
  EXPECT_NEAR(d, 0.0, 1e-9);  // still on the face, within the micro-bounces' height
  EXPECT_GE(worst_gap, -1e-9);
  EXPECT_GT(eng.stats().wall_collisions, 100000u);  // the contact was carried by micro-bounces
}
