// SPDX-License-Identifier: MIT
// Exact conservation (docs/validation-cases.md F3): event-driven dynamics has no integration error, so any
// drift beyond round-off signals a bug.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "md/engine.hpp"
#include "md/init.hpp"

using namespace granshock;
using namespace granshock::md;

namespace {
std::vector<ParticleState> fcc(int k, double L, double T, double Trot, std::uint64_t seed) {
  auto ps = fcc_lattice(k, L);
  maxwellian(ps, T, Trot, 1.0, 0.1, seed);
  return ps;
}

struct Totals {
  double E;
  Vec3 P, spin;
};
Totals totals(const Engine& e) {
  Totals t{e.mechanical_energy(), {}, {}};
  for (std::size_t s = 0; s < e.capacity(); ++s) {
    const auto st = e.state(static_cast<std::int32_t>(s));
    t.P += st.v;
    t.spin += st.w;
  }
  return t;
}
}  // namespace

TEST(Conservation, ElasticSmoothSpheres) {
  SystemSpec sp;
  const double L = 12.0;  // 500 spheres, phi ~ 0.15
  sp.box_hi = {L, L, L};
  Engine e(sp, fcc(5, L, 1.0, 1.0, 1));
  const Totals t0 = totals(e);
  e.set_collision_limit(100000);
  e.run_until(kNever);
  EXPECT_EQ(e.stats().pair_collisions, 100000u);
  const Totals t1 = totals(e);
  EXPECT_NEAR(t1.E / t0.E, 1.0, 1e-9);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(t1.P[k], t0.P[k], 1e-9);
    EXPECT_EQ(t1.spin[k], t0.spin[k]);  // smooth: spins never change
  }
  EXPECT_LT(e.max_overlap(), 1e-10);
}

// e = 1, beta0 = 1 with sticking contacts (mu large): translational + rotational energy and
// total angular momentum are conserved, while energy flows between the two.
TEST(Conservation, ElasticPerfectlyRoughSpheres) {
  SystemSpec sp;
  const double L = 12.0;
  sp.box_hi = {L, L, L};
  sp.pair_law = {1.0, 1e12, 1.0, RestitutionLaw::constant, 1.0};
  Engine e(sp, fcc(5, L, 1.0, 0.2, 2));
  const Totals t0 = totals(e);
  e.set_collision_limit(100000);
  e.run_until(kNever);
  const Totals t1 = totals(e);
  EXPECT_NEAR(t1.E / t0.E, 1.0, 1e-9);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(t1.P[k], t0.P[k], 1e-9);
  EXPECT_EQ(e.stats().dissipated == e.stats().dissipated, true);
  EXPECT_NEAR(e.stats().dissipated / t0.E, 0.0, 1e-9);
}

// Gravity, a smooth elastic floor and lid, periodic sides: kinetic + potential energy conserved.
TEST(Conservation, GravityWithElasticWalls) {
  SystemSpec sp;
  sp.box_hi = {10.0, 10.0, 20.0};
  sp.periodic = {true, true, false};
  sp.gravity = {0.0, 0.0, -1.0};
  sp.obstacles = {PlaneWall{"floor", {0, 0, 1}, 0.0, {}, {}},
                  PlaneWall{"lid", {0, 0, -1}, -20.0, {}, {}}};
  std::vector<ParticleState> ps;
  for (auto& p : fcc(4, 10.0, 2.0, 0.0, 3)) {
    p.r.z = p.r.z * 1.8 + 0.6;
    ps.push_back(p);
  }
  Engine e(sp, ps);
  const Totals t0 = totals(e);
  e.set_collision_limit(50000);
  e.run_until(kNever);
  EXPECT_GT(e.stats().wall_collisions, 1000u);
  const Totals t1 = totals(e);
  EXPECT_NEAR(t1.E / t0.E, 1.0, 1e-10);
  EXPECT_NEAR(t1.P.x, t0.P.x, 1e-9);  // horizontal momentum
  EXPECT_NEAR(t1.P.y, t0.P.y, 1e-9);
  EXPECT_LT(e.max_overlap(), 1e-10);
}

// Gravity along a periodic direction: the wrap bookkeeping keeps the energy balance exact.
TEST(Conservation, GravityAcrossPeriodicBoundary) {
  SystemSpec sp;
  sp.box_hi = {10.0, 10.0, 10.0};
  sp.gravity = {0.0, -0.5, 0.0};
  Engine e(sp, fcc(4, 10.0, 1.0, 0.0, 4));
  const Totals t0 = totals(e);
  e.run_until(30.0);
  EXPECT_NE(e.stats().wrap_correction, 0.0);
  EXPECT_NEAR(totals(e).E / t0.E, 1.0, 1e-10);
}

// Inelastic rough gas: the energy lost equals the dissipation the engine books, to round-off.
TEST(Conservation, DissipationBookkeeping) {
  SystemSpec sp;
  sp.box_hi = {12.0, 12.0, 12.0};
  sp.pair_law = {0.9, 0.5, 0.35, RestitutionLaw::bizon, 1.0};
  Engine e(sp, fcc(5, 12.0, 1.0, 1.0, 5));
  const double E0 = e.mechanical_energy();
  e.set_collision_limit(50000);
  e.run_until(kNever);
  EXPECT_GT(e.stats().dissipated, 0.1 * E0);
  EXPECT_NEAR((e.mechanical_energy() + e.stats().dissipated) / E0, 1.0, 1e-11);
}

// A moving piston does work: energy + dissipation - wall work is constant.
TEST(Conservation, PistonWork) {
  SystemSpec sp;
  sp.box_hi = {8.0, 8.0, 16.0};
  sp.periodic = {true, true, false};
  sp.obstacles = {PlaneWall{"piston", {0, 0, 1}, 0.0, {0, 0, 0.3}, {0.95, 0, -1, RestitutionLaw::constant, 1}},
                  PlaneWall{"end", {0, 0, -1}, -16.0, {}, {}}};
  std::vector<ParticleState> ps;
  for (auto& p : fcc(4, 8.0, 1.0, 0.0, 6)) {
    p.r.z = p.r.z * 1.5 + 3.0;
    ps.push_back(p);
  }
  Engine e(sp, ps);
  const double E0 = e.mechanical_energy();
  e.run_until(15.0);
  EXPECT_GT(e.stats().wall_work, 0.05 * E0);
  EXPECT_NEAR((e.mechanical_energy() + e.stats().dissipated - e.stats().wall_work) / E0, 1.0, 1e-11);
  EXPECT_LT(e.max_overlap(), 1e-10);
}

// The overlap audit names where it found the largest overlap (the soak run of bench/RESULTS.md
// saw 0.016 sigma and could not say where): two particles 0.7 sigma apart are named with the
// overlap 0.3 sigma; none gives an empty description.
TEST(Conservation, OverlapAuditNamesThePair) {
  SystemSpec sp;
  sp.box_hi = {10.0, 10.0, 10.0};
  std::vector<ParticleState> ps(2);
  ps[0].r = {5.0, 5.0, 5.0};
  ps[0].id = 7;
  ps[1].r = {5.7, 5.0, 5.0};
  ps[1].id = 9;
  Engine e(sp, ps);
  EXPECT_NEAR(e.max_overlap(), 0.3, 1e-12);
  const std::string where = e.describe_max_overlap();
  EXPECT_NE(where.find("0.3 sigma between particle id 7 and particle id 9"), std::string::npos) << where;
  ps[1].r = {7.0, 5.0, 5.0};
  Engine apart(sp, ps);
  EXPECT_EQ(apart.describe_max_overlap(), "");
}
