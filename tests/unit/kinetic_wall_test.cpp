// SPDX-License-Identifier: MIT
// The kinetic wall of the continuum (src/continuum/immersed_wall.hpp kinetic_wall,
// docs/theory.md 5.4): its limits in closed form, and its averages against Walton's operator
// (src/grains/contact_law.hpp collide_wall) applied to grains drawn from the flux-weighted
// Maxwellian.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "continuum/immersed_wall.hpp"
#include "continuum/plates.hpp"
#include "core/rng.hpp"
#include "grains/contact_law.hpp"

using namespace granshock;
using namespace granshock::continuum;
using namespace granshock::grains;

namespace {
Eos eos_for(double e) {
  Eos eos;
  eos.mass = 1.3;
  eos.diameter = 1.0;
  eos.restitution = e;
  return eos;
}
// the contact density n_c = n (1 + 4 nu g0) (the hard-wall contact theorem), written out
// independently
double contact_density(const Eos& eos, const Primitive& q) {
  const double nu = eos.volume_fraction(q.n);
  return q.n * (1.0 + 4.0 * nu * g0(eos.g0_form, nu));
}
}  // namespace

// Elastic and frictionless (mu = 0, or beta0 = -1): no stress, no heat, whatever the slip: a
// specular wall (free slip, adiabatic).
TEST(KineticWall, ElasticFrictionlessLimitIsSpecular) {
  const Eos eos = eos_for(1.0);
  const Primitive q{0.05, 0.3, -1.2, 0.7};
  for (double ut : {-3.0, -0.01, 0.0, 0.2, 5.0}) {
    for (const WallCoefficients w :
         {WallCoefficients{1.0, 0.0, 0.35, 0.4}, WallCoefficients{1.0, 0.5, -1.0, 0.4}}) {
      const KineticWall k = kinetic_wall(w, eos, q, ut);
      EXPECT_EQ(k.stress, 0.0) << ut;
      EXPECT_EQ(k.heat, 0.0) << ut;
    }
  }
}

// A smooth inelastic wall takes (1 - e^2) m theta per collision from Gamma = n_c sqrt(theta/2 pi)
// collisions per area and time (n_c = p/T): heat = (1 - e^2) n_c m theta^{3/2}/sqrt(2 pi), no
// stress.
TEST(KineticWall, SmoothInelasticWallTakesTheNormalLoss) {
  const double e = 0.8;
  const Eos eos = eos_for(e);
  const Primitive q{0.05, 0.0, 0.0, 0.7};
  const KineticWall k = kinetic_wall({e, 0.0, -1.0, 0.4}, eos, q, 2.0);
  const double theta = q.T / eos.mass, nc = contact_density(eos, q);
  EXPECT_EQ(k.stress, 0.0);
  EXPECT_NEAR(k.heat / ((1 - e * e) * nc * eos.mass * std::pow(theta, 1.5) /
                        std::sqrt(2 * std::numbers::pi)),
              1.0, 1e-14);
}

// Sliding (slip far above the thermal speed): every contact slides, the stress is mu times the
// normal momentum flux (1 + e) p/2, and the heat is the normal loss less the kicks' (mu (1+e))^2
// m theta per collision. Sticking (slip -> 0): stress = drag * u_t with drag = Gamma m K.
TEST(KineticWall, SlidingAndStickingLimits) {
  const double e = 0.97, mu = 0.15, beta0 = 0.35, qi = 0.4;
  const Eos eos = eos_for(e);
  const Primitive q{0.05, 0.0, 0.0, 0.7};
  const double theta = q.T / eos.mass,
               p = contact_density(eos, q) * q.T;  // the wall's normal stress / (1+e)/2
  const double flux = p / q.T * std::sqrt(theta / (2 * std::numbers::pi));
  const KineticWall slide = kinetic_wall({e, mu, beta0, qi}, eos, q, -40 * std::sqrt(theta));
  EXPECT_NEAR(slide.stress / (-mu * (1 + e) * p / 2), 1.0, 1e-12);
  const double a = mu * (1 + e);
  EXPECT_NEAR(slide.heat / (flux * eos.mass * ((1 - e * e) * theta - a * a * theta)), 1.0, 1e-12);
  const double K = (1 + beta0) * qi / (1 + qi), u = 1e-7 * std::sqrt(theta);
  const KineticWall stick = kinetic_wall({e, mu, beta0, qi}, eos, q, u);
  EXPECT_NEAR(stick.drag / (flux * eos.mass * K), 1.0, 1e-14);
  EXPECT_NEAR(stick.stress / (stick.drag * u), 1.0, 1e-6);  // a fraction ~ S of contacts slide
}

// The closed-form averages against Walton's operator: grains with normal speed from the
// flux-weighted Maxwellian p(v) = (v/theta) exp(-v^2/2 theta), tangential velocity exactly u_t and
// no spin (the model's assumption), hitting a wall at rest. Mean tangential impulse per collision
// <J_t>/m = stress/(Gamma m) and mean translational energy taken per collision
// = (stress u_t + heat)/Gamma, each within 4 Monte Carlo standard errors (200 000 collisions).
TEST(KineticWall, AveragesMatchWaltonsOperator) {
  const double e = 0.9, mu = 0.2, beta0 = 0.35, qi = 0.4, m = 1.3, R = 0.5;
  const Eos eos = eos_for(e);
  const Primitive q{0.05, 0.0, 0.0, 0.7};
  const double theta = q.T / m, st = std::sqrt(theta);
  const double flux = contact_density(eos, q) * st / std::sqrt(2 * std::numbers::pi);
  const grains::ContactLaw law{e, mu, beta0, grains::RestitutionLaw::constant, 1.0};
  for (double ut : {0.05 * st, 0.5 * st, 3.0 * st}) {
    Rng rng(RngPurpose::bootstrap, 11);
    const int M = 200000;
    double j1 = 0, j2 = 0, d1 = 0, d2 = 0;
    for (int k = 0; k < M; ++k) {
      const double v =
          st * std::sqrt(-2.0 * std::log(1.0 - rng.uniform()));  // flux-weighted normal speed
      Vec3 vel{ut, 0.0, -v}, w{};
      const double before = 0.5 * m * dot(vel, vel);
      const grains::ContactResult c =
          grains::collide_wall(law, e, {0, 0, 1}, {}, vel, w, m, R, qi * m * R * R);
      const double jt = -c.impulse.x / m, dE = before - 0.5 * m * dot(vel, vel);
      j1 += jt, j2 += jt * jt, d1 += dE, d2 += dE * dE;
    }
    const double mj = j1 / M, sj = std::sqrt((j2 / M - mj * mj) / M);
    const double mE = d1 / M, sE = std::sqrt((d2 / M - mE * mE) / M);
    const KineticWall k = kinetic_wall({e, mu, beta0, qi}, eos, q, ut);
    EXPECT_NEAR(k.stress / (flux * m), mj, 4 * sj) << "u_t/sqrt(theta) = " << ut / st;
    EXPECT_NEAR((k.stress * ut + k.heat) / flux, mE, 4 * sE) << "u_t/sqrt(theta) = " << ut / st;
  }
}

// walton_wall.hpp's closed forms of <min(a v, b)> and <min(a v, b)^2> over the flux-weighted
// speeds p(v) = (v/theta) exp(-v^2/2 theta), against the integrals done numerically (Simpson on
// each side of the kink v = b/a, 20 000 panels each, error ~1e-12), on both sides of the S = 9
// switch to the all-sliding form (exp and erf skipped): relative agreement to 1e-11.
TEST(KineticWall, TangentialMomentsMatchTheirIntegrals) {
  const WallCoefficients w{0.97, 0.15, 0.35, 0.4};
  const double theta = 0.8, a = w.sliding();
  for (double S : {0.3, 2.0, 8.99, 9.01, 15.0}) {
    const double slip = S * a * std::sqrt(theta) / w.sticking(), b = w.sticking() * slip;
    auto simpson = [&](double lo, double hi, int power) {
      const int n = 20000;
      const double h = (hi - lo) / n;
      double sum = 0;
      for (int k = 0; k <= n; ++k) {
        const double v = lo + k * h, c = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
        sum +=
            c * (v / theta) * std::exp(-v * v / (2 * theta)) * std::pow(std::min(a * v, b), power);
      }
      return sum * h / 3;
    };
    const double kink = b / a, top = kink + 60 * std::sqrt(theta);
    const double m1 = simpson(0, kink, 1) + simpson(kink, top, 1),
                 m2 = simpson(0, kink, 2) + simpson(kink, top, 2);
    const TangentialMoments t = tangential_moments(w, theta, slip);
    EXPECT_NEAR(t.mean / m1, 1.0, 1e-11) << "S = " << S;
    EXPECT_NEAR(t.square / m2, 1.0, 1e-11) << "S = " << S;
  }
}

// The plates of the thin cell (plates.hpp, docs/theory.md 3.5), far in the sliding regime
// (|u| = 50 >> thermal): drag rho mu (1 + e) theta_z / w (1 - theta_p / 2u^2) along -u (the grains'
// own velocities spread the friction's direction), f = sqrt(2 theta_z / pi)/w collisions per grain,
// and the energy beyond the drag's work: the normal loss (1 - e^2) theta_z less the kicks'
// (mu (1+e))^2 theta_z, plus the friction on the thermal motion, mu (1+e) sqrt(pi theta_z/2)
// theta_p/|u|, per collision (expansions to O(|u|^-2)); smooth plates only take the normal loss.
TEST(Plates, SlidingDragAndEnergyInClosedForm) {
  PlateSpec p;
  p.on = true;
  p.gap = 1.6;
  p.law = {0.97, 0.15, 0.35, 0.4};
  const double m = 1.3, T = 0.4, U = 50.0;
  const Primitive q{0.03, 0.0, -U, T, 0.35};
  const double theta_z = q.Tz / m, theta_p = 0.5 * (3 * T - q.Tz) / m, w = p.gap - 1.0,
               rho = m * q.n;
  const double f = std::sqrt(2 * theta_z / std::numbers::pi) / w, a = p.law.mu * (1 + p.law.e);
  const PlateRates r = plate_rates(p, q, m, 1.0);
  EXPECT_NEAR(r.collision_rate / f, 1.0, 1e-15);
  EXPECT_NEAR(r.fx, 0.0, 1e-15);
  EXPECT_NEAR(r.fy / (rho * a * theta_z / w * (1 - theta_p / (2 * U * U))), 1.0,
              1e-7);                                        // upward: the stream falls
  EXPECT_NEAR(r.drag_work, r.fy * U, 1e-12 * r.drag_work);  // -(f . u), u_y = -U
  const double heat = rho * f *
                      (theta_z * ((1 - p.law.e * p.law.e) - a * a) +
                       a * std::sqrt(0.5 * std::numbers::pi * theta_z) * theta_p / U);
  EXPECT_NEAR((r.energy + r.drag_work) / -heat, 1.0, 1e-4);  // next order: (theta / U^2) relative
  p.law.mu = 0.0;                                            // smooth plates
  const PlateRates s = plate_rates(p, q, m, 1.0);
  EXPECT_EQ(s.fy, 0.0);
  EXPECT_NEAR(s.energy / (-rho * f * (1 - p.law.e * p.law.e) * theta_z), 1.0, 1e-14);
  p.on = false;
  const PlateRates off = plate_rates(p, q, m, 1.0);
  EXPECT_EQ(off.energy, 0.0);
  EXPECT_EQ(off.fy, 0.0);
}

// The plates' averages against Walton's operator: grains with in-plane velocity from the Maxwellian
// of T_inplane about u and normal speed from the flux-weighted Maxwellian of T_zz (no spin) hit a
// plate at rest (grains::collide_wall); mean impulse and translational energy taken per collision
// equal plate_rates / (rho f) within 4 Monte Carlo standard errors (200 000 collisions), at rest
// (friction only cools: no force), at the thermal speed and well above it.
TEST(Plates, AveragesMatchWaltonsOperator) {
  PlateSpec p;
  p.on = true;
  p.law = {0.9, 0.2, 0.35, 0.4};
  const double m = 1.0, R = 0.5;
  const grains::ContactLaw law{0.9, 0.2, 0.35, grains::RestitutionLaw::constant, 1.0};
  for (double U : {0.0, 0.7, 3.0}) {
    const Primitive q{0.03, 0.0, -U, 0.5, 0.4};
    const double theta_z = q.Tz / m, theta_p = 0.5 * (3 * q.T - q.Tz) / m, rho = m * q.n;
    const double f = std::sqrt(2 * theta_z / std::numbers::pi) / (p.gap - 1.0);
    Rng rng(RngPurpose::bootstrap, 5);
    const int M = 200000;
    double jy = 0, jy2 = 0, d = 0, d2 = 0;
    for (int k = 0; k < M; ++k) {
      const double vz = std::sqrt(theta_z) * std::sqrt(-2.0 * std::log(1.0 - rng.uniform()));
      Vec3 v{std::sqrt(theta_p) * rng.normal(), q.v + std::sqrt(theta_p) * rng.normal(), -vz}, wv{};
      const double before = 0.5 * m * dot(v, v);
      const grains::ContactResult c =
          grains::collide_wall(law, law.e, {0, 0, 1}, {}, v, wv, m, R, 0.4 * m * R * R);
      const double dE = before - 0.5 * m * dot(v, v);
      jy += c.impulse.y, jy2 += c.impulse.y * c.impulse.y, d += dE, d2 += dE * dE;
    }
    const double mj = jy / M, sj = std::sqrt((jy2 / M - mj * mj) / M), mE = d / M,
                 sE = std::sqrt((d2 / M - mE * mE) / M);
    const PlateRates r = plate_rates(p, q, m, 1.0);
    EXPECT_NEAR(r.fy / (rho * f), mj, 4 * sj + 1e-12) << "U = " << U;
    EXPECT_NEAR(-r.energy / (rho * f), mE, 4 * sE) << "U = " << U;
  }
}
