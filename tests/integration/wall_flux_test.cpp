// SPDX-License-Identifier: MIT
// The wall-coefficient meter (src/setups/wedge/wall_flux.hpp, docs/theory.md 5.3): exact on a
// synthetic stream with a known energy flux, its energy bookkeeping equal to the engine's to
// round-off, and the collisionless (Knudsen-layer) C_w of a smooth inelastic wall in a dilute gas
// at rest.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/rng.hpp"
#include "md/engine.hpp"
#include "md/prism.hpp"
#include "setups/wedge/wall_flux.hpp"

using namespace granshock;
using namespace granshock::md;
using namespace granshock::grains;
using granshock::wedge::WallFace;
using granshock::wedge::WallFluxMeter;
using granshock::wedge::WallFluxSpec;

namespace {
// A square prism [x0, x0 + a] x [y0, y0 + a], counter-clockwise from the lower-left corner:
// faces bottom, right, top, left.
Prism2D square(double x0, double y0, double a, ContactLaw law) {
  Prism2D p;
  p.name = "wedge";
  p.vertices = {{x0, y0}, {x0 + a, y0}, {x0 + a, y0 + a}, {x0, y0 + a}};
  p.law = law;
  return p;
}
std::vector<WallFace> square_faces() {
  return {
      {"bottom", false, true}, {"right", false, true}, {"top", false, true}, {"left", false, true}};
}
}  // namespace

// Synthetic input with everything known: on the bottom face (y = 0, outward normal -y) of a
// 10 x 10 square, 4 blocks of 2 samples and 0.5 tau each; in every block 3 collisions on the first
// segment, each taking 0.25 of energy and giving the particle an impulse (-0.1, 0.5, 0) (the wall
// drags the gas back along the tangent +x), and, in each sample, two particles in its first layer
// with velocities (2, -1, 0) and (0, 1, 2): mean (1, 0, 1) (a slip u_t = 1), <|v|^2> = 5, so
// 3 theta = (5 - 2) N/(N - 1) with Bessel's correction over the N particle samples (16 in all, 4
// per block). The heat is the translational loss less the friction work tau u_t.
TEST(WallFlux, SyntheticStreamGivesTheKnownCoefficientExactly) {
  WallFluxSpec spec;
  spec.segment = 5.0;
  spec.layer = 1.0;
  spec.sublayers = 2;
  spec.depth = 2.0;
  spec.radius = 0.5;
  spec.blocks = 4;
  WallFluxMeter m(square(0, 0, 10, {}), square_faces(), spec);
  const Vec3 v1{2, -1, 0}, v2{0, 1, 2};
  for (int b = 0; b < 4; ++b) {
    for (int k = 0; k < 3; ++k)
      m.add_collision(b, 1.0 + k, 0.0, 0.25, 0.25,
                      {-0.1, 0.5, 0});  // contact points on the bottom face
    for (int s = 0; s < 2; ++s) {
      m.add_sample(b);
      m.add_time(b, 0.25);
      m.add_particle(b, 2.0, -0.9,
                     v1);  // surface distance 0.9: the first layer (0.4 beyond contact)
      m.add_particle(b, 3.0, -1.2, v2);
      m.add_particle(b, 20.0, -0.9, v1);  // outside every face's strip: ignored
    }
  }
  const auto r = m.result();
  ASSERT_EQ(r.faces.size(), 4u);
  const auto& seg = r.faces[0].segments[0];
  const double L = 5.0, t = 4 * 0.5, S = 8;
  const double q_tr = 12 * 0.25 / (t * L * spec.depth), tau = 12 * 0.1 / (t * L * spec.depth);
  const double q = q_tr - tau * 1.0;
  const double n = 16 / (S * L * spec.layer * spec.depth);
  const double theta = (4.0 - 1.0) / 3.0 * 16.0 / 15.0, theta_block = (4.0 - 1.0) / 3.0 * 4.0 / 3.0;
  EXPECT_NEAR(seg.q_translational, q_tr, 1e-15);
  EXPECT_NEAR(seg.tau, tau, 1e-15);
  EXPECT_NEAR(seg.q, q, 1e-15);
  EXPECT_NEAR(seg.n, n, 1e-15);
  EXPECT_NEAR(seg.T, theta, 1e-15);
  // C_w from the blocks' own n T^{3/2} (time-weighted), here all equal
  EXPECT_NEAR(seg.C_w, q / (n * std::pow(theta_block, 1.5)), 1e-14);
  EXPECT_NEAR(seg.C_w_stderr, 0.0, 1e-14);  // identical blocks
  EXPECT_NEAR(seg.collisions, 12, 0);
  EXPECT_NEAR(seg.slip, 1.0, 1e-15);
  // the pooled coefficient: only this segment has gas and flux
  EXPECT_NEAR(r.C_w, seg.C_w, 1e-14);
  EXPECT_NEAR(r.faces[1].collisions + r.faces[2].collisions + r.faces[3].collisions, 0, 0);
}

// A dilute elastic gas at rest in a periodic cell between elastic plates around a smooth square
// prism with e_w = 0.8. Incoming particles are a half-Maxwellian; the reflected ones have their
// normal speed scaled by e_w. In the layer next to the wall that gives (docs/theory.md 5.3)
//   n_L = (n_b/2)(1 + 1/e_w),  T_L = T_b (2 + e_w)/3,  q = (1 - e_w^2) n_b T_b^{3/2}/sqrt(2 pi m),
// i.e. C_w = 2 e_w (1 - e_w) (3/(2 + e_w))^{3/2} / sqrt(2 pi) = 0.14158 for e_w = 0.8.
// The meter's energy equals the engine's dissipation (every loss is at the prism) to round-off.
TEST(WallFlux, DiluteGasAtASmoothInelasticWallGivesTheKnudsenLayerCoefficient) {
  const double ew = 0.8, Lbox = 200.0, gap = 1.6, a = 40.0, nu = 0.005;
  SystemSpec sp;
  sp.box_lo = {0, 0, 0};
  sp.box_hi = {Lbox, Lbox, gap};
  sp.periodic = {true, true, false};
  sp.cells = {50, 50, 1};
  const ContactLaw elastic{1.0, 0.0, -1.0, RestitutionLaw::constant, 1.0};
  sp.pair_law = elastic;
  sp.obstacles.push_back(PlaneWall{"front plate", {0, 0, 1}, 0.0, {}, elastic});
  sp.obstacles.push_back(PlaneWall{"back plate", {0, 0, -1}, -gap, {}, elastic});
  const Prism2D prism = square(80, 80, a, {ew, 0.0, -1.0, RestitutionLaw::constant, 1.0});
  sp.obstacles.push_back(prism);
  const int N = static_cast<int>(nu * 6 / std::numbers::pi * (Lbox * Lbox - a * a) * gap);
  Rng rng(RngPurpose::initial_positions, 7);
  std::vector<ParticleState> ps;
  while (static_cast<int>(ps.size()) < N) {
    const Vec3 r{rng.uniform() * Lbox, rng.uniform() * Lbox, 0.5 + rng.uniform() * (gap - 1.0)};
    if (prism.signed_distance(r.x, r.y) < 0.6) continue;
    bool ok = true;
    for (const auto& p : ps) {
      const double dx = std::remainder(r.x - p.r.x, Lbox), dy = std::remainder(r.y - p.r.y, Lbox),
                   dz = r.z - p.r.z;
      if (dx * dx + dy * dy + dz * dz < 1.1 * 1.1) ok = false;
    }
    if (ok) ps.push_back({r, {rng.normal(), rng.normal(), rng.normal()}, {}, ps.size()});
  }
  Engine eng(sp, ps);
  WallFluxSpec spec;
  spec.segment = 10.0;
  spec.layer = 1.0;
  spec.sublayers = 2;
  spec.depth = gap;
  spec.blocks = 40;
  WallFluxMeter m(prism, square_faces(), spec);
  // the gas cools as the wall takes its energy, but C_w is a ratio of simultaneous quantities and
  // hard spheres have no temperature scale: blocks of equal numbers of samples stay comparable
  const double dt = 1.0, t_end = 6000.0;
  double prism_collisions = 0;
  auto block = [&](double t) { return std::min(39, static_cast<int>(t / t_end * 40)); };
  eng.add_collision_observer([&](const Engine& e, const CollisionRecord& r) {
    if (r.kind != EventKind::wall || r.j != 2) return;
    ++prism_collisions;
    const ParticleState p = e.state(r.i);
    const Vec3 c = p.r - r.r_ij, before = p.v - r.impulse;
    m.add_collision(block(e.time()), c.x, c.y, r.energy_loss,
                    0.5 * (dot(before, before) - dot(p.v, p.v)), r.impulse);
  });
  eng.add_periodic(0.5 * dt, dt, [&](Engine& e) {
    const int b = block(e.time());
    m.add_sample(b);
    m.add_time(b, dt);
    for (std::size_t k = 0; k < e.capacity(); ++k) {
      const auto i = static_cast<std::int32_t>(k);
      if (!e.active(i)) continue;
      const Vec3 r = e.position_at(i, e.time());
      m.add_particle(b, r.x, r.y, e.velocity_at(i, e.time()));
    }
  });
  eng.run_until(t_end);
  const auto res = m.result();
  // bookkeeping: sum over faces of q L h t is the energy the collisions dissipated
  // (the faces' and the vertices' own: a contact on a vertex is booked there, never on a face)
  double E = 0, coll = 0, vertex_coll = 0;
  for (const auto& f : res.faces)
    E += f.q_translational * f.length * gap * t_end, coll += f.collisions;
  for (const auto& v : res.vertices)
    E += v.power_translational * gap * t_end, coll += v.collisions, vertex_coll += v.collisions;
  EXPECT_NEAR(E / eng.stats().dissipated, 1.0, 1e-12);
  EXPECT_EQ(coll, prism_collisions);   // every contact point found its face or its vertex
  EXPECT_LT(vertex_coll, 0.1 * coll);  // the vertices are a small share of a wall at rest
  const double theory =
      2 * ew * (1 - ew) * std::pow(3 / (2 + ew), 1.5) / std::sqrt(2 * std::numbers::pi);
  EXPECT_NEAR(theory, 0.14158, 5e-5);
  // Tolerance: 3 block standard errors (statistics, ~4000 wall collisions), plus 12 % for what the
  // collisionless layer leaves out at this density: the contact value of the density (measured in
  // this cell: the wall collision rate is 5 % above the collisionless n sqrt(T/2 pi m) of the
  // layer; between 1.6 sigma plates the centres' local volume fraction is 2.7 nu) and pair
  // collisions inside the 1 sigma layer (layer / mean free path ~ 1/25), which make the loss per
  // collision 4 % above (1 - e_w^2)-weighted collisionless value. Measured here: +9.5 %
  // (docs/theory.md 5.3).
  const double tol = 3 * res.C_w_stderr + 0.12 * theory;
  EXPECT_GT(coll, 2000);
  EXPECT_NEAR(res.C_w, theory, tol) << "stderr " << res.C_w_stderr;
  // the smooth wall exerts no tangential stress on a gas at rest: no slip flow beyond noise
  for (const auto& f : res.faces) EXPECT_NEAR(f.slip, 0.0, 4 * f.slip_stderr + 1e-3) << f.name;
}
