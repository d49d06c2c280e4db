// SPDX-License-Identifier: MIT
// Exact conservation (docs/validation-cases.md F3): event-driven dynamics has no integration error,
// so any drift beyond round-off signals a bug.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "md/engine.hpp"
#include "md/init.hpp"

using namespace granshock;
using namespace granshock::md;
using namespace granshock::grains;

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
  sp.obstacles = {
      PlaneWall{"piston", {0, 0, 1}, 0.0, {0, 0, 0.3}, {0.95, 0, -1, RestitutionLaw::constant, 1}},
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
  EXPECT_NEAR((e.mechanical_energy() + e.stats().dissipated - e.stats().wall_work) / E0, 1.0,
              1e-11);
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
  EXPECT_NE(where.find("0.3 sigma between particle id 7 and particle id 9"), std::string::npos)
      << where;
  ps[1].r = {7.0, 5.0, 5.0};
  Engine apart(sp, ps);
  EXPECT_EQ(apart.describe_max_overlap(), "");
}

// Every pair collision happens at contact, |r_ij| = sigma to round-off, in a dense box (phi =
// 0.26) and with rough grains under gravity between walls. A collision applied at a distance (a
// stale prediction taken for a current one) conserves energy and momentum and passes the overlap
// audits; one applied too late (a cached second candidate that was not the second earliest: the
// mutant gave 0.69 sigma here) overlaps.
TEST(Conservation, EveryPairCollisionHappensAtContact) {
  for (const bool rough : {false, true}) {
    SystemSpec sp;
    const double L = 12.0;  // 864 spheres
    sp.box_hi = {L, L, L};
    std::vector<ParticleState> ps = fcc(6, L, 1.0, rough ? 1.0 : 0.0, 7);
    if (rough) {
      sp.pair_law = {0.9, 0.2, 0.4, RestitutionLaw::constant, 1.0};
      sp.gravity = {0.0, 0.0, -0.5};
      sp.periodic = {true, true, false};
      sp.obstacles = {PlaneWall{"floor", {0, 0, 1}, -0.01, {}, {}},
                      PlaneWall{"lid", {0, 0, -1}, -L - 0.01, {}, {}}};
    }
    Engine e(sp, ps);
    double worst = 0.0;
    std::uint64_t seen = 0;
    e.add_collision_observer([&](const Engine& en, const CollisionRecord& c) {
      if (c.kind != EventKind::pair) return;
      ++seen;
      worst = std::max(worst, std::abs(norm(c.r_ij) - en.spec().diameter));
    });
    e.set_collision_limit(60000);
    e.run_until(kNever);
    ASSERT_EQ(seen, 60000u);
    EXPECT_GT(e.stats().stale_events, 2000u);  // the stale path was exercised many times
    EXPECT_LT(worst, 1e-10) << (rough ? "rough, gravity, walls" : "smooth");
  }
}

// The incremental audit of the thermo rows: a pair that collides 0.2 sigma inside contact is seen
// at its contact (no all-pairs scan), a wall contact adds its round-off, a grain started 5e-10
// sigma into the floor (inside the start's 1e-9 tolerance) is seen at its wall contact, an
// all-pairs audit joins the value, and each take resets it.
TEST(Conservation, IncrementalAuditSeesOverlapsAtContacts) {
  SystemSpec sp;
  sp.box_hi = {10.0, 10.0, 10.0};
  sp.periodic = {true, true, false};
  sp.obstacles = {PlaneWall{"floor", {0, 0, 1}, 0.0, {}, {}},
                  PlaneWall{"lid", {0, 0, -1}, -10.0, {}, {}}};
  std::vector<ParticleState> ps(3);
  ps[0].r = {5.0, 5.0, 5.0};
  ps[0].v = {1.0, 0.0, 0.0};
  ps[1].r = {5.8, 5.0, 5.0};  // 0.2 sigma inside contact, approaching: they collide at once
  ps[1].v = {-1.0, 0.0, 0.0};
  ps[1].id = 1;
  ps[2].r = {2.0, 2.0, 0.6};  // reaches the floor at t = 0.1
  ps[2].v = {0.0, 0.0, -1.0};
  ps[2].id = 2;
  Engine e(sp, ps);
  EXPECT_EQ(e.take_overlap_seen(), 0.0);  // nothing collided yet
  e.run_until(0.05);
  ASSERT_EQ(e.stats().pair_collisions, 1u);
  EXPECT_NEAR(e.take_overlap_seen(), 0.2, 1e-12);
  EXPECT_EQ(e.take_overlap_seen(), 0.0);  // reset by the take
  e.run_until(0.2);
  ASSERT_EQ(e.stats().wall_collisions, 1u);
  const double wall = e.take_overlap_seen();
  EXPECT_GE(wall, 0.0);
  EXPECT_LT(wall, 1e-14);  // the wall's contact is exact to round-off
  {
    std::vector<ParticleState> one(1);
    one[0].r = {2.0, 2.0, 0.5 - 5e-10};
    one[0].v = {0.0, 0.0, -1.0};
    Engine floor(sp, one);
    floor.run_until(0.05);
    ASSERT_EQ(floor.stats().wall_collisions, 1u);
    EXPECT_NEAR(floor.take_overlap_seen(), 5e-10, 1e-15);
  }
  ps[1].r = {5.7, 5.0, 5.0};  // at rest, 0.3 sigma inside: never a contact, only the audit
  ps[0].v = ps[1].v = ps[2].v = {};
  Engine still(sp, ps);
  still.run_until(1.0);
  EXPECT_EQ(still.take_overlap_seen(), 0.0);
  EXPECT_NEAR(still.audit_overlaps(), 0.3, 1e-12);
  EXPECT_NEAR(still.take_overlap_seen(), 0.3, 1e-12);
  EXPECT_EQ(still.take_overlap_seen(), 0.0);
}

// The audit's cell-sorted half-shell search against all pairs (minimum image): random overlapping
// positions in boxes whose periodic dimensions have 1, 2, 3 and many cells (where the half shell
// wraps onto itself), with and without a wall; the largest overlap must be the same number.
TEST(Conservation, OverlapAuditEqualsAllPairs) {
  struct Case {
    Vec3 box;
    std::array<bool, 3> periodic;
    std::array<int, 3> cells;
  };
  const Case cases[] = {{{7.0, 6.0, 9.0}, {true, true, true}, {0, 0, 0}},
                        {{7.0, 2.5, 3.2}, {true, true, true}, {0, 0, 0}},    // 2 and 3 cells
                        {{7.0, 6.0, 9.0}, {true, true, true}, {1, 1, 1}},    // one cell: all pairs
                        {{7.0, 6.0, 1.6}, {true, true, false}, {0, 0, 0}}};  // a thin bounded gap
  std::uint64_t seed = 11;
  for (const auto& c : cases) {
    SystemSpec sp;
    sp.box_hi = c.box;
    sp.periodic = c.periodic;
    sp.cells = c.cells;
    Rng rng(RngPurpose::initial_positions, seed++);
    std::vector<ParticleState> ps(120);
    for (std::size_t k = 0; k < ps.size(); ++k) {
      for (int d = 0; d < 3; ++d) {
        const double lo = c.periodic[d] ? 0.0 : 0.5, hi = c.periodic[d] ? c.box[d] : c.box[d] - 0.5;
        ps[k].r[d] = lo + (hi - lo) * rng.uniform();
      }
      ps[k].id = k;
    }
    if (!c.periodic[2]) sp.obstacles = {PlaneWall{"floor", {0, 0, 1}, 0.0, {}, {}}};
    Engine e(sp, ps);
    double worst = 0.0;
    for (std::size_t a = 0; a < ps.size(); ++a) {
      for (std::size_t b = a + 1; b < ps.size(); ++b) {
        Vec3 d = ps[a].r - ps[b].r;
        for (int k = 0; k < 3; ++k)
          if (c.periodic[k]) d[k] -= c.box[k] * std::round(d[k] / c.box[k]);
        worst = std::max(worst, 1.0 - std::sqrt(norm2(d)));
      }
      if (!c.periodic[2]) worst = std::max(worst, 0.5 - ps[a].r.z);
    }
    EXPECT_GT(worst, 0.1);  // the random start does overlap
    EXPECT_NEAR(e.max_overlap(), worst, 1e-12)
        << "box " << c.box.x << " x " << c.box.y << " x " << c.box.z;
    // one overlapping pair (0.1 sigma) in every direction and across every periodic face: a
    // neighbour cell the search missed would show as 0
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<ParticleState> two(2);
      const double ct = 2.0 * rng.uniform() - 1.0, ph = 2.0 * M_PI * rng.uniform();
      const Vec3 u{std::sqrt(1 - ct * ct) * std::cos(ph), std::sqrt(1 - ct * ct) * std::sin(ph),
                   ct};
      bool inside = true;
      for (int d = 0; d < 3; ++d) {
        const double lo = c.periodic[d] ? 0.0 : 0.5, hi = c.periodic[d] ? c.box[d] : c.box[d] - 0.5;
        two[0].r[d] = lo + (hi - lo) * rng.uniform();
        two[1].r[d] = two[0].r[d] + 0.9 * u[d];
        if (c.periodic[d])
          two[1].r[d] -= c.box[d] * std::floor(two[1].r[d] / c.box[d]);
        else
          inside = inside && two[1].r[d] >= lo && two[1].r[d] <= hi;
      }
      if (!inside) continue;
      two[1].id = 1;
      Engine pair(sp, two);
      ASSERT_NEAR(pair.max_overlap(), 0.1, 1e-12)
          << "trial " << trial << ": (" << two[0].r.x << ", " << two[0].r.y << ", " << two[0].r.z
          << ") and direction (" << u.x << ", " << u.y << ", " << u.z << ")";
    }
  }
}
