// SPDX-License-Identifier: MIT
// DSMC of the inelastic Enskog-Boltzmann equation (docs/theory.md 11): the homogeneous
// gas, where the equation's answers are known: Haff cooling with the Sonine-corrected Enskog rate
// at two densities, the equation of state of the elastic gas, rough-sphere cooling, the collision
// rate, and the collisionless limit between plates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <tuple>
#include <utility>

#include "core/rng.hpp"
#include "core/spheres.hpp"
#include "dsmc/dsmc.hpp"
#include "md/engine.hpp"
#include "grains/kinetic_theory.hpp"
#include "test_util.hpp"
#include "thin_slab.hpp"

using namespace granshock;
namespace th = granshock::grains;

namespace {
struct Box {
  dsmc::DsmcSpec spec;
  std::vector<md::ParticleState> particles;
};

// N particles in a periodic cube at volume fraction phi, Maxwellian at T (and T_rot), cells per
// side
Box periodic_gas(int N, double phi, double T, double T_rot, int cells, double dt,
                 std::uint64_t seed) {
  Box b;
  const double L = std::cbrt(N * std::numbers::pi / 6.0 / phi);
  b.spec.system.box_lo = {0, 0, 0};
  b.spec.system.box_hi = {L, L, L};
  b.spec.cells = {cells, cells, cells};
  b.spec.dt = dt;
  b.spec.seed = seed;
  Rng rng(RngPurpose::initial_positions, seed, 0);
  const double I = 0.1;  // q m R^2, q = 2/5, R = 1/2
  for (int i = 0; i < N; ++i) {
    md::ParticleState p;
    p.r = {rng.uniform() * L, rng.uniform() * L, rng.uniform() * L};
    p.v = {rng.normal() * std::sqrt(T), rng.normal() * std::sqrt(T), rng.normal() * std::sqrt(T)};
    p.w = {rng.normal() * std::sqrt(T_rot / I), rng.normal() * std::sqrt(T_rot / I),
           rng.normal() * std::sqrt(T_rot / I)};
    p.id = static_cast<std::uint64_t>(i);
    b.particles.push_back(p);
  }
  return b;
}

struct Temps {
  double trans, rot;
};
Temps temperatures(const dsmc::Dsmc& d) {
  Vec3 mean;
  for (const auto& v : d.velocities()) mean += v;
  mean = mean / static_cast<double>(d.count());
  double s = 0, w = 0;
  for (std::size_t i = 0; i < d.count(); ++i)
    s += norm2(d.velocities()[i] - mean), w += norm2(d.spins()[i]);
  return {s / (3.0 * d.count()), 0.1 * w / (3.0 * d.count())};
}
}  // namespace

// Haff's law of the Enskog-Boltzmann equation: T(t) = T0 / (1 + t/t0)^2 with 1/t0 = (1 - e^2)
// Gamma_E (1 + 3 a2 / 16) / 6 (grains/kinetic_theory.hpp, Carnahan-Starling g0: the chi of the
// simulation). N = 20 000 in 4^3 cells (the state is homogeneous, so the cell size does not bias
// the rate), dt = 1/60 of a collision time. T is measured with a relative noise sqrt(2/(3N)) = 0.6
// %; the fitted t0 scatters by 0.4-0.5 % rms from seed to seed (measured on seeds 11-15: -0.5..+0.5
// % at phi 0.05, -0.3..+1.2 % at 0.2); the start from a Maxwellian instead of the Sonine state
// shifts t0 by at most 3 |a2| / 16 = 0.3 % (e = 0.9). Tolerance on the fitted t0: 1.5 % (3 sd of
// the scatter); on each T(t), 2 % (3 noise sigmas and the rest).
class DsmcHaff : public ::testing::TestWithParam<double> {};

TEST_P(DsmcHaff, CoolsAtTheSonineCorrectedEnskogRate) {
  const double phi = GetParam(), e = 0.9;
  const double gamma0 = th::enskog_rate(phi, th::g0_cs(phi), 1.0);
  const double t0 = th::haff_t0(e, gamma0, true);
  Box b = periodic_gas(20000, phi, 1.0, 0.0, 4, 1.0 / (60.0 * gamma0), 11);
  b.spec.system.pair_law.e = e;
  dsmc::Dsmc d(b.spec, b.particles);
  const double E0 = d.mechanical_energy();
  std::vector<double> t, y;
  double worst = 0;
  while (d.time() < t0) {
    d.step();
    const double T = temperatures(d).trans, Th = 1.0 / std::pow(1.0 + d.time() / t0, 2);
    worst = std::max(worst, std::abs(T / Th - 1.0));
    t.push_back(d.time());
    y.push_back(1.0 / std::sqrt(T));
  }
  // T^(-1/2) = T0^(-1/2) (1 + t/t0): a straight line whose intercept over slope is t0
  const double n = t.size(), mx = std::accumulate(t.begin(), t.end(), 0.0) / n,
               my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    sxy += (t[k] - mx) * (y[k] - my), sxx += (t[k] - mx) * (t[k] - mx);
  const double slope = sxy / sxx, fitted_t0 = (my - slope * mx) / slope;
  std::printf("DSMC Haff phi %.2f: t0 %.4f vs %.4f (%+.2f %%), worst T deviation %.2f %%\n", phi,
              fitted_t0, t0, 100 * (fitted_t0 / t0 - 1), 100 * worst);
  EXPECT_NEAR(fitted_t0 / t0, 1.0, 0.015) << "phi " << phi << ": t0 " << fitted_t0 << " vs " << t0;
  EXPECT_LT(worst, 0.02) << "phi " << phi;
  // energy: what the collisions dissipated is what the gas lost, to round-off
  EXPECT_NEAR(d.mechanical_energy() + d.stats().dissipated, E0, 1e-9 * E0);
  EXPECT_EQ(d.stats().wall_collisions, 0u);
}

INSTANTIATE_TEST_SUITE_P(TwoDensities, DsmcHaff, ::testing::Values(0.05, 0.2));

// The elastic gas: the collision rate per particle is Enskog's, 4 n sigma^2 g0 (pi T/m)^(1/2),
// and the collisional virial gives Z = 1 + 4 phi g0, which for the Carnahan-Starling g0 is the
// Carnahan-Starling equation of state exactly. Energy is conserved to round-off. 10 blocks give
// the standard error; tolerance 4 standard errors.
class DsmcEquilibrium : public ::testing::TestWithParam<double> {};

TEST_P(DsmcEquilibrium, CollisionRateAndPressureAreEnskogs) {
  const double phi = GetParam();
  const double gamma = th::enskog_rate(phi, th::g0_cs(phi), 1.0);
  Box b = periodic_gas(10000, phi, 1.0, 0.0, 3, 1.0 / (40.0 * gamma), 23);
  dsmc::Dsmc d(b.spec, b.particles);
  const double E0 = d.mechanical_energy();
  for (int k = 0; k < 200; ++k) d.step();  // 5 collision times to forget the start
  std::vector<double> z, rate;
  for (int block = 0; block < 10; ++block) {
    const auto s0 = d.stats();
    const double t_start = d.time();
    double Tsum = 0;
    int n = 0;
    while (d.time() < t_start + 4.0 / gamma) {
      d.step();
      Tsum += temperatures(d).trans;
      ++n;
    }
    const double T = Tsum / n, dt = d.time() - t_start;
    z.push_back(1.0 + (d.stats().virial - s0.virial) / (3.0 * d.count() * T * dt));
    rate.push_back(2.0 * static_cast<double>(d.stats().pair_collisions - s0.pair_collisions) /
                   (d.count() * dt) / th::enskog_rate(phi, th::g0_cs(phi), T));
  }
  auto mean_err = [](const std::vector<double>& v) {
    const double m = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    double s2 = 0;
    for (double x : v) s2 += (x - m) * (x - m);
    return std::pair{m, std::sqrt(s2 / (v.size() - 1) / v.size())};
  };
  const auto [zm, ze] = mean_err(z);
  const auto [rm, re] = mean_err(rate);
  std::printf("DSMC equilibrium phi %.2f: Z %.4f +- %.4f (CS %.4f), rate/Enskog %.4f +- %.4f\n",
              phi, zm, ze, th::z_cs(phi), rm, re);
  EXPECT_NEAR(zm, th::z_cs(phi), 4 * ze)
      << "phi " << phi << ": Z " << zm << " +- " << ze << " vs CS " << th::z_cs(phi);
  EXPECT_NEAR(rm, 1.0, 4 * re) << "phi " << phi << ": rate / Enskog " << rm << " +- " << re;
  EXPECT_LT(ze, 0.01 * zm);  // the test has the power to see a 1 % error
  EXPECT_NEAR(d.mechanical_energy(), E0, 1e-9 * E0);
}

INSTANTIATE_TEST_SUITE_P(TwoDensities, DsmcEquilibrium, ::testing::Values(0.1, 0.2));

// Rough spheres with a constant tangential restitution (mu huge: every contact sticks), e = 0.9,
// beta = 0.35: T_rot / T_tr settles to the Huthmann-Zippelius / Luding ratio R_inf, which the
// Boltzmann-Enskog equation with these collisions predicts exactly for a Maxwellian (the same
// reference as the MD's test Cooling.RoughSpheresAsymptoticRatioAndDecay). Mean of R over
// t in [1, 4] t0; N = 10 000: the ratio's noise is ~1 %; tolerance 3 %.
TEST(Dsmc, RoughSpheresSettleToTheHomogeneousCoolingRatio) {
  const double phi = 0.05, e = 0.9, beta = 0.35;
  const auto c = th::rough_cooling(e, beta);
  const double g1 = th::enskog_rate(phi, th::g0_cs(phi), 1.0), t0 = 1.0 / (c.rate_factor() * g1);
  Box b = periodic_gas(10000, phi, 1.0, 1.0, 3, 1.0 / (40.0 * g1), 31);
  b.spec.system.pair_law = {e, 1e12, beta};
  dsmc::Dsmc d(b.spec, b.particles);
  double rsum = 0;
  int rn = 0;
  while (d.time() < 4 * t0) {
    d.step();
    if (d.time() < t0) continue;
    const Temps T = temperatures(d);
    rsum += T.rot / T.trans;
    ++rn;
  }
  std::printf("DSMC rough: R %.4f vs R_inf %.4f\n", rsum / rn, c.r_inf());
  EXPECT_NEAR(rsum / rn / c.r_inf(), 1.0, 0.03) << "R = " << rsum / rn << " vs " << c.r_inf();
}

namespace {
struct ShockRun {
  double V = 0, a = 0;    ///< fitted shock position y_s(t) = a + V t [sigma, sigma/tau]
  double n1 = 0, n2 = 0;  ///< upstream and downstream density
  /// steepest density gradient of the shock-frame profile: the mean over the four quarters of
  /// the snapshots, each aligned on its own line (one line through all smears the profile by the
  /// shock's wander)
  double max_slope = 0;
  std::vector<double> block_slopes;  ///< the quarters' values
};

// The shock in snapshots of the density (particles per bin of `bin` sigma along y, cross-section
// `area`): the shock in each snapshot is the highest point where the 2-lambda running mean
// exceeds the mid density (n1 (1 + r) / 2), fitted by a line in time; the profile is averaged in
// the frame of the line.
ShockRun analyse_shock(const std::vector<std::vector<std::uint16_t>>& hist,
                       const std::vector<double>& times, double n1, double r, double lambda,
                       double area, double bin) {
  // the shock's position in each snapshot, then a line through them
  const double cross_area = area * bin, mid = 0.5 * (1 + r) * n1;
  const int nb = static_cast<int>(hist.front().size());
  const int w = static_cast<int>(2 * lambda / bin);
  std::vector<double> ys;
  for (const auto& h : hist) {
    double run = 0;
    int k = nb - 1;
    for (int j = nb - 1; j >= nb - w; --j) run += h[j];
    for (; k - w >= 0 && run / (w * cross_area) <= mid; --k) run += h[k - w] - h[k];
    ys.push_back((k - 0.5 * w) * bin);
  }
  // least-squares line y_s = a + V t through the snapshots [k0, k1)
  auto line = [&](std::size_t k0, std::size_t k1) {
    const double n = static_cast<double>(k1 - k0);
    const double mt = std::accumulate(times.begin() + k0, times.begin() + k1, 0.0) / n,
                 my = std::accumulate(ys.begin() + k0, ys.begin() + k1, 0.0) / n;
    double stt = 0, sty = 0;
    for (std::size_t k = k0; k < k1; ++k)
      stt += (times[k] - mt) * (times[k] - mt), sty += (times[k] - mt) * (ys[k] - my);
    return std::pair{my - sty / stt * mt, sty / stt};
  };
  ShockRun out;
  std::tie(out.a, out.V) = line(0, times.size());
  // the mean profile in the shock's frame (0.25 sigma bins, y' from -half to +half), over the
  // snapshots [k0, k1)
  const int half = static_cast<int>(10 * lambda / bin);
  auto profile = [&](std::size_t k0, std::size_t k1) {
    std::vector<double> prof(2 * half + 1, 0.0), seen(2 * half + 1, 0.0);
    const auto [a, V] = line(k0, k1);  // the shock wanders: each block aligned on its own line
    for (std::size_t k = k0; k < k1; ++k) {
      const int shift = static_cast<int>(std::lround((a + V * times[k]) / bin));
      for (int j = -half; j <= half; ++j)
        if (shift + j >= 0 && shift + j < nb)
          prof[j + half] += hist[k][shift + j], seen[j + half] += 1;
    }
    for (int j = 0; j <= 2 * half; ++j) prof[j] /= seen[j] * cross_area;
    return prof;
  };
  auto mean_over = [&](const std::vector<double>& prof, double y0, double y1) {
    double s = 0, c = 0;
    for (int j = 0; j <= 2 * half; ++j) {
      const double y = (j - half) * bin;
      if (y >= y0 && y < y1) s += prof[j], c += 1;
    }
    return s / c;
  };
  // the steepest slope of a cubic least-squares fit over +-0.75 lambda about the mid-density point
  // (a fit, not the steepest of many noisy local slopes, which is biased upward by the noise)
  auto steepest = [&](const std::vector<double>& prof, double lo, double hi) {
    int jc = 2 * half;
    for (int j = 0; j <= 2 * half; ++j)
      if (prof[j] < 0.5 * (lo + hi)) {
        jc = j;
        break;
      }
    const int hw = static_cast<int>(0.75 * lambda / bin);
    double A[4][5] = {};
    for (int q = -hw; q <= hw; ++q) {
      if (jc + q < 0 || jc + q > 2 * half) continue;
      const double x = q * bin / lambda, f = (prof[jc + q] - lo) / (hi - lo);
      const double p[4] = {1, x, x * x, x * x * x};
      for (int u = 0; u < 4; ++u) {
        for (int v = 0; v < 4; ++v) A[u][v] += p[u] * p[v];
        A[u][4] += p[u] * f;
      }
    }
    for (int c = 0; c < 4; ++c)  // Gauss-Jordan (the matrix is small and well conditioned)
      for (int r2 = 0; r2 < 4; ++r2)
        if (r2 != c) {
          const double m = A[r2][c] / A[c][c];
          for (int k = c; k < 5; ++k) A[r2][k] -= m * A[c][k];
        }
    double best = 0;  // -f'(x) = -(c1 + 2 c2 x + 3 c3 x^2) over the window [1 / lambda]
    for (int q = -hw; q <= hw; ++q) {
      const double x = q * bin / lambda;
      best = std::max(
          best, -(A[1][4] / A[1][1] + 2 * A[2][4] / A[2][2] * x + 3 * A[3][4] / A[3][3] * x * x));
    }
    return best * (hi - lo) / lambda;  // [density / sigma]
  };
  const auto prof = profile(0, hist.size());
  out.n1 = mean_over(prof, 5 * lambda, 9 * lambda);
  out.n2 = mean_over(prof, -9 * lambda, -5 * lambda);
  for (int blk = 0; blk < 4; ++blk) {
    const auto p = profile(hist.size() * blk / 4, hist.size() * (blk + 1) / 4);
    out.block_slopes.push_back(steepest(p, out.n1, out.n2));
    out.max_slope += out.block_slopes.back() / 4;
  }
  return out;
}

// The reflected shock: the dilute elastic gas (Boltzmann's equation: no Enskog factor, no
// position shift) flows at -U onto a specular wall at y = 0; the shock that stops it moves up at
// V. Inflow through the top (flux-weighted, the particles that crossed within the step), 1 sigma
// collision slabs across a 42 x 42 sigma periodic cross-section. After t_form the density is
// histogrammed in 0.25 sigma bins every other step (analyse_shock).
ShockRun reflected_shock(double M, double lambda, double t_form, double t_end, std::uint64_t seed) {
  const double T1 = 1.0, c1 = std::sqrt(5.0 / 3.0 * T1);
  const double U = 0.75 * c1 * (M - 1.0 / M);  // wall-frame gas speed: 2 c (M - 1/M) / (gamma + 1)
  const double n1 = 1.0 / (std::sqrt(2.0) * std::numbers::pi * lambda);
  const double r = 4 * M * M / (M * M + 3);
  const double Lx = 42, Lz = 42, Ly = 500, bin = 0.25;
  dsmc::DsmcSpec sp;
  sp.system.box_lo = {0, 0, 0};
  sp.system.box_hi = {Lx, Ly, Lz};
  sp.system.periodic = {true, false, true};
  sp.system.remove_on_exit = {false, true, false};
  md::PlaneWall floor;  // specular: the default law is elastic and smooth
  floor.normal = {0, 1, 0};
  floor.offset = 0;
  sp.system.obstacles = {floor};
  sp.cells = {1, static_cast<int>(Ly), 1};
  sp.dt = 0.1;
  sp.enskog = false;
  sp.position_shift = false;
  sp.seed = seed;
  Rng rng(RngPurpose::initial_positions, seed, 0);
  std::uint64_t id = 0;
  auto particle = [&](double y, double vy) {
    md::ParticleState p;
    p.r = {rng.uniform() * Lx, y, rng.uniform() * Lz};
    p.v = {rng.normal() * std::sqrt(T1), vy, rng.normal() * std::sqrt(T1)};
    p.id = id++;
    return p;
  };
  std::vector<md::ParticleState> ps;
  const auto n_start = static_cast<std::size_t>(n1 * Lx * (Ly - 0.5) * Lz);
  for (std::size_t i = 0; i < n_start; ++i)
    ps.push_back(particle(0.5 + rng.uniform() * (Ly - 0.5 - 1e-9), -U + rng.normal()));
  dsmc::Dsmc d(sp, ps);
  // particles crossing the top per unit time: n A <(-v_y)+> for v_y ~ N(-U, T1)
  const double flux = n1 * Lx * Lz *
                      (U * 0.5 * std::erfc(-U / std::sqrt(2.0)) +
                       std::exp(-0.5 * U * U) / std::sqrt(2.0 * std::numbers::pi));
  const int nb = static_cast<int>(Ly / bin);
  std::vector<std::vector<std::uint16_t>> hist;
  std::vector<double> times;
  double due = 0;
  for (int step = 0; d.time() < t_end; ++step) {
    d.step();
    due += flux * sp.dt;
    for (; due >= 1; due -= 1) {
      double vy;
      do vy = -U + rng.normal();
      while (!(vy < 0) || rng.uniform() * (U + 8) >= -vy);
      d.inject(particle(Ly - 1e-9, vy), rng.uniform() * sp.dt);
    }
    if (d.time() < t_form || step % 2) continue;
    hist.emplace_back(nb, 0);
    for (const auto& q : d.positions())
      ++hist.back()[std::min(nb - 1, static_cast<int>(q.y / bin))];
    times.push_back(d.time());
  }
  return analyse_shock(hist, times, n1, r, lambda, Lx * Lz, bin);
}

// The same shock without inflow, by the MD and by the DSMC from one initial state: the gas column
// (a jittered cubic lattice at the upstream density, Maxwellian, moving at -U) between the
// specular floor and a specular piston that comes down with it at -U (no expansion from the top),
// 1 000 sigma long; measured while the shock is more than 10 lambda from both. The DSMC solves
// Enskog's equation with the collisional transfer (the MD's gas at phi = 0.012 has g0 = 1.03).
ShockRun piston_shock(bool by_md, double M, double lambda, double t_form, double t_end,
                      std::uint64_t seed) {
  const double T1 = 1.0, c1 = std::sqrt(5.0 / 3.0 * T1);
  const double U = 0.75 * c1 * (M - 1.0 / M);
  const double n1 = 1.0 / (std::sqrt(2.0) * std::numbers::pi * lambda);
  const double r = 4 * M * M / (M * M + 3);
  const double Lx = 42, Lz = 42, Ly = 1000, bin = 0.25;
  md::SystemSpec sys;
  sys.box_lo = {0, 0, 0};
  sys.box_hi = {Lx, Ly, Lz};
  sys.periodic = {true, false, true};
  sys.obstacles = {md::PlaneWall{"floor", {0, 1, 0}, 0.0, {}, {}},
                   md::PlaneWall{"piston", {0, -1, 0}, -Ly, {0, -U, 0}, {}}};
  // the lattice: spacing a = n1^(-1/3) (3.5 sigma), each site jittered within (a - 1) / 2
  Rng rng(RngPurpose::initial_positions, seed, 0);
  const double a = std::cbrt(1.0 / n1);
  const int nx = static_cast<int>(Lx / a), ny = static_cast<int>((Ly - 2) / a),
            nz = static_cast<int>(Lz / a);
  const double ax = Lx / nx, ay = (Ly - 2) / ny, az = Lz / nz,
               jit = 0.5 * (std::min({ax, ay, az}) - 1.0);
  std::vector<md::ParticleState> ps;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        md::ParticleState p;
        p.r = {(i + 0.5) * ax + jit * (2 * rng.uniform() - 1),
               1 + (j + 0.5) * ay + jit * (2 * rng.uniform() - 1),
               (k + 0.5) * az + jit * (2 * rng.uniform() - 1)};
        p.v = {rng.normal(), -U + rng.normal(), rng.normal()};
        p.id = ps.size();
        ps.push_back(p);
      }
  const double n_lattice = ps.size() / (Lx * (Ly - 2) * Lz);
  const int nb = static_cast<int>(Ly / bin);
  std::vector<std::vector<std::uint16_t>> hist;
  std::vector<double> times;
  auto snapshot = [&](double t, const auto& position_of, std::size_t count) {
    hist.emplace_back(nb, 0);
    for (std::size_t q = 0; q < count; ++q)
      ++hist.back()[std::clamp(static_cast<int>(position_of(q).y / bin), 0, nb - 1)];
    times.push_back(t);
  };
  const double every = 0.2;  // tau: as the inflow test's every other DSMC step
  if (by_md) {
    md::Engine e(sys, ps);
    for (double t = t_form; t < t_end; t += every) {
      e.run_until(t);
      snapshot(
          t, [&](std::size_t q) { return e.position_at(static_cast<std::int32_t>(q), t); },
          e.count());
    }
  } else {
    dsmc::DsmcSpec sp;
    sp.system = sys;
    sp.cells = {1, static_cast<int>(Ly), 1};
    sp.dt = 0.1;
    sp.enskog = true;
    sp.position_shift = true;
    sp.seed = seed;
    dsmc::Dsmc d(sp, ps);
    for (int step = 0; d.time() < t_end; ++step) {
      d.step();
      if (d.time() < t_form - 1e-9 || step % 2) continue;
      snapshot(
          d.time(), [&](std::size_t q) { return d.positions()[q]; }, d.count());
    }
  }
  return analyse_shock(hist, times, n_lattice, r, lambda, Lx * Lz, bin);
}
}  // namespace

namespace {
// The reflected shock's Hugoniot with the hard-sphere gas's dense equation of state (p = n T Z,
// Z = 1 + 4 nu g0 of Carnahan-Starling, internal energy 3/2 T per particle), solved here by
// bisection on the shocked density: gas at n1, T1 arriving at U onto a wall, at rest behind the
// shock, which moves at V = n1 U / (n2 - n1) (mass); p2 from momentum, T2 from the equation of
// state, the energy balance the residual.
struct Hugoniot {
  double n2, V;
};
Hugoniot dense_reflected_shock(double n1, double T1, double U) {
  auto Z = [](double n) { return 1 + 4 * volume_fraction(n) * th::g0_cs(volume_fraction(n)); };
  const double p1 = n1 * T1 * Z(n1);
  auto residual = [&](double n2) {
    const double V = n1 * U / (n2 - n1), p2 = p1 + n1 * (U + V) * (U + V) - n2 * V * V;
    const double T2 = p2 / (n2 * Z(n2));
    return 1.5 * T1 + p1 / n1 + 0.5 * (U + V) * (U + V) - (1.5 * T2 + p2 / n2 + 0.5 * V * V);
  };
  double lo = 1.01 * n1, hi = 4.0 * n1;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (residual(lo) * residual(mid) <= 0 ? hi : lo) = mid;
  }
  return {lo, n1 * U / (lo - n1)};
}
}  // namespace

// Molecular chaos in a normal shock (issue #15): the MD (exact hard-sphere dynamics) and the DSMC
// (Enskog's equation with the collisional transfer) of the same piston-confined shock at Mach 3
// (the piston's speed U of the ideal gas's M = 3), one initial state, the same analysis. At this
// density (phi 0.012 ahead, 0.033 behind) the gas is not ideal: the dense Hugoniot gives a shock
// 12 % faster and a density ratio 7 % lower than the ideal gas's. Measured (seeds 3 / 4): MD speed
// -0.8 / -1.1 % and n2/n1 -1.1 / -0.8 % from the dense Hugoniot, DSMC -2.5 / -3.2 % and -0.8 /
// -0.0 %; lambda1/delta MD 0.389 / 0.461, DSMC 0.429 / 0.561 (each run's quarters scatter by
// 0.02-0.35: the window is 100 tau; seed 4's DSMC has a quarter at 0.80). Asserted for seed 3: the
// speed within 4 % and the density ratio within 3 % of the dense Hugoniot for both (the ideal one
// is 11 % off), and the two methods' lambda1/delta within 30 % of each other (the scatter: seed 4's
// ratio is 0.82; a loose check, the speed and the jump are the strong ones).
TEST(Dsmc, NormalShockAgainstTheMdAndTheDenseHugoniot) {
  const double M = 3.0, lambda = 10.0;
  const double c1 = std::sqrt(5.0 / 3.0), U = 0.75 * c1 * (M - 1.0 / M);
  double recip[2] = {0, 0};
  for (bool by_md : {true, false}) {
    const ShockRun s = piston_shock(by_md, M, lambda, 100.0, 200.0, 3);
    const Hugoniot h = dense_reflected_shock(s.n1, 1.0, U);
    const double lam1 = 1.0 / (std::sqrt(2.0) * std::numbers::pi * s.n1);
    recip[by_md ? 0 : 1] = lam1 * s.max_slope / (s.n2 - s.n1);
    std::printf(
        "piston shock M %.1f, %s: speed %.4f (dense Hugoniot %.4f), n2/n1 %.4f (%.4f), n1 %.5f, "
        "lambda1/delta %.4f (quarters",
        M, by_md ? "MD  " : "DSMC", s.V, h.V, s.n2 / s.n1, h.n2 / s.n1, s.n1, recip[by_md ? 0 : 1]);
    for (double b : s.block_slopes) std::printf(" %.4f", lam1 * b / (s.n2 - s.n1));
    std::printf(")\n");
    EXPECT_NEAR(s.V / h.V, 1.0, 0.04) << (by_md ? "MD" : "DSMC");
    EXPECT_NEAR(s.n2 / h.n2, 1.0, 0.03) << (by_md ? "MD" : "DSMC");
  }
  EXPECT_NEAR(recip[0] / recip[1], 1.0, 0.30);
}

// The normal shock of the elastic dilute gas at Mach 3 (issue #15): its speed and density jump
// against Rankine-Hugoniot, and its maximum-slope density thickness delta against Mott-Smith's
// u^2 bimodal shock for hard spheres (tests/data/mott_smith_reference.json, computed by
// make_mott_smith_reference.py: lambda1/delta = 0.3456 at M = 3), which Hicks, Yen & Reilly
// ("The internal structure of shock waves", J. Fluid Mech. 1972) found to agree with the
// Boltzmann equation's thickness from M = 2.5 to 8 (they give no number for "agree").
// Three runs (seeds 5, 7, 9; 42 x 42 sigma cross-section, 1 sigma cells, dt = 0.1 tau, 9 s each):
// speed +0.2 / -0.3 / +0.1 % from RH, n2/n1 +0.7 / -0.1 / +0.9 %, lambda1/delta 0.373 / 0.367
// / 0.394 (+8 / +6 / +14 % from Mott-Smith; the quarters of one run scatter by 0.02-0.04; before
// the generous first g_max estimate: 0.412 / 0.366 / 0.378). Halving dt or the cells moved a 30 x
// 30 run by less than its scatter. Tolerances on the mean of the three: speed 1 % and density
// ratio 2 % (3-4 sd of the scatter); the thickness 20 % (the measured +9 % excess over the
// approximate theory and 3 sd of the mean: a check that catches a wrong
// cross-section or collision rate, which scale delta, not a few-percent error of the kernel;
// Ohwada's 1993 Boltzmann table, the tighter reference, was not available here).
TEST(Dsmc, NormalShockAgainstRankineHugoniotAndMottSmith) {
  const double M = 3.0, lambda = 10.0;
  const double c1 = std::sqrt(5.0 / 3.0), U = 0.75 * c1 * (M - 1.0 / M), V = M * c1 - U;
  const double r = 4 * M * M / (M * M + 3);
  const double ms = test::data("mott_smith_reference.json")["lambda1_over_delta"]["3"];
  double speed = 0, jump = 0, recip = 0;
  for (std::uint64_t seed : {5u, 7u, 9u}) {
    const ShockRun s = reflected_shock(M, lambda, 100.0, 320.0, seed);
    const double lam1 = 1.0 / (std::sqrt(2.0) * std::numbers::pi * s.n1);
    const double rc = lam1 * s.max_slope / (s.n2 - s.n1);
    std::printf(
        "normal shock M %.1f, seed %d: speed %.4f (RH %.4f), n2/n1 %.4f (RH %.4f), n1 %.5f "
        "(inflow %.5f), lambda1/delta %.4f (Mott-Smith u^2 %.4f; quarters",
        M, static_cast<int>(seed), s.V, V, s.n2 / s.n1, r, s.n1,
        1.0 / (std::sqrt(2.0) * std::numbers::pi * lambda), rc, ms);
    for (double b : s.block_slopes) std::printf(" %.4f", lam1 * b / (s.n2 - s.n1));
    std::printf(")\n");
    EXPECT_NEAR(s.n1 * std::sqrt(2.0) * std::numbers::pi * lambda, 1.0, 0.01);  // the inflow
    speed += s.V / V / 3, jump += s.n2 / s.n1 / r / 3, recip += rc / 3;
  }
  std::printf("mean of 3: speed / RH %.4f, jump / RH %.4f, lambda1/delta / Mott-Smith %.4f\n",
              speed, jump, recip / ms);
  EXPECT_NEAR(speed, 1.0, 0.01);
  EXPECT_NEAR(jump, 1.0, 0.02);
  EXPECT_NEAR(recip / ms, 1.0, 0.20);
}

// The collisionless limit between plates: with no pair collisions (a gas of one simulated
// particle per cell never collides) a particle falling under gravity between elastic smooth plates
// keeps its in-plane velocity components exactly (v_x constant, v_y = v_y0 - g t) and |v_z|; the
// plates' contacts are resolved inside the step, so the result does not depend on dt.
TEST(Dsmc, FreeFallBetweenPlatesIsExact) {
  for (double dt : {0.3, 0.0137}) {
    dsmc::DsmcSpec sp;
    sp.system.box_lo = {0, -1000, 0};
    sp.system.box_hi = {10, 10, 1.6};
    sp.system.periodic = {true, false, false};
    sp.system.remove_on_exit = {false, true, false};
    sp.system.gravity = {0, -1, 0};
    md::PlaneWall lo, hi;
    lo.normal = {0, 0, 1};
    lo.offset = 0;
    hi.normal = {0, 0, -1};
    hi.offset = -1.6;
    sp.system.obstacles = {lo, hi};
    sp.dt = dt;
    md::ParticleState p;
    p.r = {5, 0, 0.8};
    p.v = {0.3, -0.5, 0.7};
    dsmc::Dsmc d(sp, {p});
    while (d.time() < 10.0 - 1e-12) d.step();
    const double t = d.time();
    ASSERT_EQ(d.count(), 1u);
    EXPECT_NEAR(d.velocities()[0].x, 0.3, 1e-12);
    EXPECT_NEAR(d.velocities()[0].y, -0.5 - t, 1e-12);
    EXPECT_NEAR(std::abs(d.velocities()[0].z), 0.7, 1e-12);
    EXPECT_NEAR(d.positions()[0].y, -0.5 * t - 0.5 * t * t, 1e-9);
    EXPECT_GT(d.stats().wall_collisions, 3u);
    EXPECT_GE(d.positions()[0].z, 0.5 - 1e-12);
    EXPECT_LE(d.positions()[0].z, 1.1 + 1e-12);
  }
}

// The thin cell's collision geometry: an elastic gas between two smooth plates 1.6 sigma apart
// (periodic in x and y) at the paper's inflow volume fraction over the gap, nu = 0.018. The
// DSMC's collision rate (partners over the slab of centres, contact directions that would put a
// partner in a plate rejected) against the MD engine's for the same slab, N = 2000, 180 tau
// (~19 000 MD collisions: 0.7 % noise): measured 0.981 (0.993 without the rule against repeated
// collisions, which costs ~1/N per cell); the 3-D Enskog rate of the same nu is 1.235 x the MD's.
// Tolerance 3 %. (At nu = 0.1 the DSMC is 11 % below the MD: the centres layer
// against the plates, which a uniform slab density does not know; docs/theory.md 11.)
TEST(Dsmc, ThinSlabCollisionRateAgainstTheMd) {
  for (double nu : {0.018}) {
    const int N = 2000;
    const test::ThinSlab slab = test::thin_slab(N, nu, 1.6, 5);
    const md::SystemSpec& sp = slab.spec;
    const std::vector<md::ParticleState>& ps = slab.particles;
    md::Engine e(sp, ps);
    e.resync();
    const double t_end = 200.0;
    e.run_until(20.0);
    const auto c0 = e.stats().pair_collisions;
    e.run_until(t_end);
    const double md_rate =
        2.0 * static_cast<double>(e.stats().pair_collisions - c0) / (N * (t_end - 20.0));
    // four DSMC runs (seeds 1-4) against the one MD run: their collisions pooled
    double n_ds = 0, ds_time = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      dsmc::DsmcSpec ds;
      ds.system = sp;
      ds.seed = seed;
      ds.cells = {8, 8, 1};  // 13 sigma cells, ~30 particles each
      ds.dt = 0.02 / std::max(md_rate, 1e-3);
      dsmc::Dsmc d(ds, ps);
      while (d.time() < 20.0) d.step();
      const auto k0 = d.stats().pair_collisions;
      const double t0 = d.time();
      while (d.time() < t_end) d.step();
      n_ds += static_cast<double>(d.stats().pair_collisions - k0) * ds.weight;
      ds_time += d.time() - t0;
    }
    const double ds_rate = 2.0 * n_ds / (N * ds_time);
    const double enskog3d = th::enskog_rate(nu, th::g0_cs(nu), 1.0);
    std::printf("thin slab nu %.3f: MD rate %.4f, DSMC %.4f (ratio %.3f), 3-D Enskog %.4f\n", nu,
                md_rate, ds_rate, ds_rate / md_rate, enskog3d);
    // tolerance: 3 standard errors of the ratio from the collision counts (Poisson), plus 4 % for
    // the DSMC's own discretisation (time step and 13-sigma cells): over seeds 1-8 the ratio was
    // 0.967 +- 0.006 with one random stream per step and chunk of 128 cells (the 64 cells here are
    // one chunk), 0.964 +- 0.006 with one per cell and step: the same within the noise; seed 1
    // alone gave 0.978 and 0.952, hence the pooled seeds
    const double n_md = static_cast<double>(e.stats().pair_collisions - c0);
    const double tol = 0.04 + 3.0 * std::sqrt(1.0 / n_md + 1.0 / std::max(n_ds, 1.0));
    EXPECT_NEAR(ds_rate / md_rate, 1.0, tol)
        << "nu " << nu << ", " << n_md << " MD and " << n_ds << " DSMC collisions";
    EXPECT_GT(enskog3d / md_rate, 1.15);  // the restriction matters: without it the test would fail
  }
}

// The collisional transfer (dsmc.hpp, position_shift): an elastic gas between two smooth walls
// 12 sigma apart (periodic in x and y). The momentum flux is uniform in a gas at rest, so the
// pressure on the walls is the bulk pressure n_b T Z: Carnahan-Starling's Z with the shift (the
// displaced particles carry the collisional virial across space; the gas piles up against the
// walls until their contact density is n_b Z, the hard-wall contact theorem), the ideal gas's 1
// without (point particles transfer momentum only by moving). n_b from the central 4 sigma, T of
// all particles (elastic: the gas stays at its start temperature); Z_CS at the bulk's own volume
// fraction (0.096: the walls' layers hold the rest). Blocks give the standard error. Tolerance 4
// standard errors plus 0.5 % (1 sigma cells against a mean free path of 0.9 sigma; measured: 1.4984
// +- 0.0049 against 1.4969 with the shift, 1.0116 +- 0.0058 without). With each interior cell's
// partner density taken over the whole slab's centre fraction (the one-cell-across-the-gap rule
// applied to every cell) the shift gave 1.532 against 1.485, which this test refuses.
TEST(Dsmc, PositionShiftGivesTheWallTheEnskogPressure) {
  const double phi = 0.1, gap = 12.0, z_lo = 0.5, z_hi = gap - 0.5;
  const int N = 6000;
  const double area = N * std::numbers::pi / 6.0 / phi / (z_hi - z_lo), L = std::sqrt(area);
  const double gamma = th::enskog_rate(phi, th::g0_cs(phi), 1.0);
  for (bool shift : {false, true}) {
    dsmc::DsmcSpec sp;
    sp.system.box_lo = {0, 0, 0};
    sp.system.box_hi = {L, L, gap};
    sp.system.periodic = {true, true, false};
    md::PlaneWall lo, hi;
    lo.normal = {0, 0, 1};
    lo.offset = 0;
    hi.normal = {0, 0, -1};
    hi.offset = -gap;
    sp.system.obstacles = {lo, hi};
    sp.cells = {1, 1, 12};
    sp.dt = 1.0 / (40.0 * gamma);
    sp.seed = 41;
    sp.position_shift = shift;
    Rng rng(RngPurpose::initial_positions, 41, 0);
    std::vector<md::ParticleState> ps;
    for (int i = 0; i < N; ++i) {
      md::ParticleState p;
      p.r = {rng.uniform() * L, rng.uniform() * L, z_lo + rng.uniform() * (z_hi - z_lo)};
      p.v = {rng.normal(), rng.normal(), rng.normal()};
      p.id = static_cast<std::uint64_t>(i);
      ps.push_back(p);
    }
    dsmc::Dsmc d(sp, ps);
    const double E0 = d.mechanical_energy();
    while (d.time() < 20.0 / gamma) d.step();  // 20 collision times: the wall layers form
    std::vector<double> zs;
    double nb_all = 0;
    for (int block = 0; block < 8; ++block) {
      const double J0 = d.wall_normal_impulse(), t0 = d.time();
      double nb = 0, T = 0;
      int n = 0;
      while (d.time() < t0 + 10.0 / gamma) {
        d.step();
        int mid = 0;
        for (const auto& r : d.positions()) mid += std::abs(r.z - 0.5 * gap) < 2.0;
        nb += mid / (4.0 * area);
        T += temperatures(d).trans;
        ++n;
      }
      nb /= n, T /= n;
      nb_all += nb / 8;
      const double p_wall = (d.wall_normal_impulse() - J0) / (2.0 * area * (d.time() - t0));
      zs.push_back(p_wall / (nb * T));
    }
    const double zm = std::accumulate(zs.begin(), zs.end(), 0.0) / zs.size();
    double s2 = 0;
    for (double z : zs) s2 += (z - zm) * (z - zm);
    const double ze = std::sqrt(s2 / (zs.size() - 1) / zs.size());
    const double nu_b = nb_all * std::numbers::pi / 6.0;  // the bulk's volume fraction
    std::printf(
        "DSMC walls, position shift %s: p_wall / (n_b T) = %.4f +- %.4f (CS at the bulk's phi "
        "%.4f: %.4f), "
        "%llu shifts skipped\n",
        shift ? "on" : "off", zm, ze, nu_b, th::z_cs(nu_b),
        static_cast<unsigned long long>(d.shifts_skipped()));
    const double expect = shift ? th::z_cs(nu_b) : 1.0;
    EXPECT_NEAR(zm, expect, 4 * ze + 0.005 * expect) << "position shift " << shift;
    EXPECT_NEAR(d.mechanical_energy(), E0, 1e-9 * E0);
  }
}
