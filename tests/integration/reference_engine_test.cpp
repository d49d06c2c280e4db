// SPDX-License-Identifier: MIT
// The engine (cell lists, cell-crossing events, one event per particle, stale-event counters,
// lazy updates, indexed heap) against a trivially correct reference: every event, every pair
// over all 27 periodic images and every wall is re-predicted from scratch with all particles
// synchronised, and the global minimum is executed. Both must produce the same event sequence.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "core/rng.hpp"
#include "md/engine.hpp"

using namespace granshock;
using namespace granshock::md;
using namespace granshock::grains;

namespace {

struct Ev {
  int kind;  // 0 pair, 1 wall
  int a, b;
  double t;
};

std::vector<Ev> reference_run(const SystemSpec& sp, std::vector<ParticleState> ps, int n_events) {
  const double R = 0.5 * sp.diameter, I = sp.inertia_factor * sp.mass * R * R;
  const Vec3 L = sp.box_hi - sp.box_lo;
  std::vector<Ev> out;
  double now = 0;
  while (static_cast<int>(out.size()) < n_events) {
    Ev best{-1, -1, -1, kNever};
    Vec3 best_shift;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      for (std::size_t j = i + 1; j < ps.size(); ++j)
        for (int sx = -1; sx <= 1; ++sx)
          for (int sy = -1; sy <= 1; ++sy)
            for (int sz = -1; sz <= 1; ++sz) {
              const int s[3] = {sx, sy, sz};
              Vec3 shift;
              bool ok = true;
              for (int k = 0; k < 3; ++k) {
                if (s[k] != 0 && !sp.periodic[k]) ok = false;
                shift[k] = s[k] * L[k];
              }
              if (!ok) continue;
              const double t = pair_time(ps[i].r - ps[j].r - shift, ps[i].v - ps[j].v, sp.diameter);
              if (now + t < best.t) {
                best = {0, int(i), int(j), now + t};
                best_shift = shift;
              }
            }
      for (std::size_t w = 0; w < sp.obstacles.size(); ++w) {
        const double t = std::visit(
            [&](const auto& o) { return o.time_to_contact(ps[i].r, ps[i].v, sp.gravity, R, now); },
            sp.obstacles[w]);
        if (now + t < best.t) best = {1, int(i), int(w), now + t};
      }
    }
    if (!std::isfinite(best.t)) break;
    const double dt = best.t - now;
    for (auto& p : ps) {
      p.r += dt * p.v + (0.5 * dt * dt) * sp.gravity;
      p.v += dt * sp.gravity;
      for (int k = 0; k < 3; ++k)  // wrapping does not change the physics
        if (sp.periodic[k]) {
          if (p.r[k] < sp.box_lo[k]) p.r[k] += L[k];
          if (p.r[k] >= sp.box_hi[k]) p.r[k] -= L[k];
        }
    }
    now = best.t;
    auto& pi = ps[best.a];
    if (best.kind == 0) {
      auto& pj = ps[best.b];
      Vec3 dr = pi.r - pj.r - best_shift;
      for (int k = 0; k < 3; ++k)
        if (sp.periodic[k]) dr[k] -= L[k] * std::round(dr[k] / L[k]);
      const Vec3 n = dr / norm(dr);
      collide_pair(sp.pair_law, sp.pair_law.restitution(-dot(pi.v - pj.v, n)), n, pi.v, pi.w, pj.v,
                   pj.w, sp.mass, sp.mass, R, R, I, I);
    } else {
      const auto& obs = sp.obstacles[best.b];
      const Vec3 n = std::visit([&](const auto& o) { return o.contact_normal(pi.r); }, obs);
      const Vec3 vw = std::visit([](const auto& o) { return o.velocity; }, obs);
      const ContactLaw& law = law_of(obs);
      collide_wall(law, law.restitution(-dot(pi.v - vw, n)), n, vw, pi.v, pi.w, sp.mass, R, I);
    }
    out.push_back(best);
  }
  return out;
}

std::vector<ParticleState> random_gas(const SystemSpec& sp, int n, std::uint64_t seed) {
  Rng rng(RngPurpose::initial_positions, seed);
  std::vector<ParticleState> ps;
  const Vec3 L = sp.box_hi - sp.box_lo;
  while (static_cast<int>(ps.size()) < n) {
    ParticleState p;
    for (int k = 0; k < 3; ++k) {
      const double m = sp.periodic[k] ? 0.0 : 0.5 * sp.diameter + 0.01;
      p.r[k] = sp.box_lo[k] + m + rng.uniform() * (L[k] - 2 * m);
    }
    bool ok = true;
    for (const auto& q : ps) {
      Vec3 d = p.r - q.r;
      for (int k = 0; k < 3; ++k)
        if (sp.periodic[k]) d[k] -= L[k] * std::round(d[k] / L[k]);
      if (norm(d) < sp.diameter * 1.01) ok = false;
    }
    if (!ok) continue;
    p.v = {rng.normal(), rng.normal(), rng.normal()};
    p.w = {rng.normal(), rng.normal(), rng.normal()};
    p.id = ps.size();
    ps.push_back(p);
  }
  return ps;
}

std::vector<Ev> engine_run(const SystemSpec& sp, const std::vector<ParticleState>& ps,
                           int n_events) {
  std::vector<Ev> out;
  Engine e(sp, ps);
  e.add_collision_observer([&](const Engine& eng, const CollisionRecord& r) {
    out.push_back(
        {r.kind == EventKind::pair ? 0 : 1, std::min(r.i, r.j), std::max(r.i, r.j), r.time});
    if (r.kind == EventKind::wall) out.back().a = r.i, out.back().b = r.j;
    if (static_cast<int>(out.size()) >= n_events) const_cast<Engine&>(eng).stop();
  });
  e.run_until(kNever);
  return out;
}

void compare(const std::vector<Ev>& ref, const std::vector<Ev>& got) {
  ASSERT_EQ(ref.size(), got.size());
  for (std::size_t k = 0; k < ref.size(); ++k) {
    ASSERT_EQ(ref[k].kind, got[k].kind) << "event " << k;
    ASSERT_EQ(ref[k].a, got[k].a) << "event " << k;
    ASSERT_EQ(ref[k].b, got[k].b) << "event " << k;
    // Round-off differs between lazy and synchronised updates and grows through the chaotic
    // dynamics (by ~1e-7 after 12 collisions per particle); 1e-6 relative leaves room for that,
    // while the identical sequence of partners catches any missed or spurious event.
    ASSERT_NEAR(ref[k].t, got[k].t, 1e-6 * (1 + ref[k].t)) << "event " << k;
  }
}

}  // namespace

TEST(ReferenceEngine, PeriodicElasticGas) {
  SystemSpec sp;
  sp.box_hi = {8.0, 7.0, 6.5};
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto ps = random_gas(sp, 60, seed);
    compare(reference_run(sp, ps, 250), engine_run(sp, ps, 250));
  }
}

TEST(ReferenceEngine, RoughInelasticWithGravityWallsAndPiston) {
  SystemSpec sp;
  sp.box_hi = {6.0, 5.0, 8.0};
  sp.periodic = {true, true, false};
  sp.gravity = {0.1, 0.0, -1.0};
  sp.pair_law = {0.9, 0.3, 0.35, RestitutionLaw::bizon, 1.0};
  PlaneWall floor{"floor", {0, 0, 1}, 0.0, {}, {0.8, 0.2, 0.0, RestitutionLaw::constant, 1.0}};
  PlaneWall lid{
      "lid", {0, 0, -1}, -8.0, {0, 0, -0.05}, {1.0, 0.0, -1.0, RestitutionLaw::constant, 1.0}};
  sp.obstacles = {floor, lid};
  for (std::uint64_t seed : {4u, 5u}) {
    const auto ps = random_gas(sp, 60, seed);
    compare(reference_run(sp, ps, 250), engine_run(sp, ps, 250));
  }
}

// A gas falling past a wedge in a thin cell: faces, apex and base corners under gravity.
TEST(ReferenceEngine, WedgeInThinCell) {
  SystemSpec sp;
  sp.box_lo = {-10.0, -14.0, 0.0};
  sp.box_hi = {10.0, 6.0, 1.6};
  sp.periodic = {true, true, false};
  sp.gravity = {0.0, -1.0, 0.0};
  const ContactLaw law{0.9, 0.15, 0.35, RestitutionLaw::constant, 1.0};
  sp.pair_law = law;
  sp.obstacles = {PlaneWall{"front", {0, 0, 1}, 0.0, {}, law},
                  PlaneWall{"back", {0, 0, -1}, -1.6, {}, law},
                  make_wedge({0.0, 0.0}, 8.0, 0.3, law)};
  auto ps = random_gas(sp, 80, 17);
  std::vector<ParticleState> outside;
  for (auto& p : ps) {
    const auto& w = std::get<Prism2D>(sp.obstacles[2]);
    if (w.signed_distance(p.r.x, p.r.y) > 0.6) outside.push_back(p);
  }
  for (std::size_t k = 0; k < outside.size(); ++k) outside[k].id = k;
  const auto ref = reference_run(sp, outside, 250);
  int wedge_hits = 0;
  for (const auto& e : ref) wedge_hits += (e.kind == 1 && e.b == 2);
  EXPECT_GT(wedge_hits, 5);
  compare(ref, engine_run(sp, outside, 250));
}

// A thin gap: one cell layer across z between two plates 1.6 sigma apart (the paper's cell).
TEST(ReferenceEngine, ThinCellSingleLayer) {
  SystemSpec sp;
  sp.box_hi = {12.0, 12.0, 1.6};
  sp.periodic = {true, true, false};
  sp.gravity = {0.0, -1.0, 0.0};
  sp.pair_law = {0.97, 0.15, 0.35, RestitutionLaw::constant, 1.0};
  PlaneWall front{"front", {0, 0, 1}, 0.0, {}, {0.97, 0.15, 0.35, RestitutionLaw::constant, 1.0}};
  PlaneWall back{"back", {0, 0, -1}, -1.6, {}, {0.97, 0.15, 0.35, RestitutionLaw::constant, 1.0}};
  sp.obstacles = {front, back};
  const auto ps = random_gas(sp, 40, 9);
  Engine probe(sp, ps);
  EXPECT_EQ(probe.cell_counts()[2], 1);
  compare(reference_run(sp, ps, 250), engine_run(sp, ps, 250));
}
