// SPDX-License-Identifier: MIT
/// @file Pair collisions of spheres confined between two plates less than two diameters apart, for
/// the depth-averaged continuum with the plates on (docs/theory.md 3.6): the in-plane pressure
/// and sound speed, and the pair collisions' cooling and exchange of energy with the out-of-plane
/// motion, in the two-temperature Gaussian approximation.
///
/// METHOD. The centres of grains between plates a gap h apart lie in a slab w = h - sigma deep.
/// Two grains touch with contact normal k only if their heights differ by sigma |k_z| <= w; with
/// the centres spread uniformly over the slab (the dilute limit) a partner sits at that offset
/// with probability W(mu) = max(0, 1 - sigma mu / w), mu = |k_z|, and the slab's density is h / w
/// times the density over the gap n that the fields report. Every Enskog average over the
/// directions of the 3-D gas, int dOmega / (4 pi) ..., becomes int_0^1 dmu (h / w) W(mu) ... . For
/// an isotropic gas the collision rate is then h / (2 sigma) times the 3-D one (h < 2 sigma):
/// 0.80 in the paper's 1.6 sigma cell (the MD: 0.81, test `Dsmc.ThinSlabCollisionRate...`).
/// With the velocities a Gaussian of temperatures T_in (in the plane, per component) and T_zz the
/// relative velocity g along k has variance 2 k.T.k / m, k.T.k = T_in (1 - mu^2) + T_zz mu^2, and
/// per unit volume and time (Enskog, g0 at contact):
///   pressure in the plane  p = n T_in + 2 (1 + e) nu g0 n (3/2) [T_in (M0 - 2 M2 + M4)
///                                                               + T_zz (M2 - M4)],
///   energy, all components  dE/dt   = -2 sqrt(pi) (1 - e^2) n^2 sigma^2 g0 m^-1/2 I[(k.T.k)^3/2],
///   out-of-plane energy     dE_z/dt = 8 sqrt(pi) n^2 sigma^2 g0 m^-1/2
///                               I[mu^2 (k.T.k)^1/2 ((1 + e)^2 k.T.k / 4 - (1 + e) T_zz / 2)],
/// with I[f] = int_0^1 (h / w) W(mu) f(mu) dmu and M_k = I[mu^k]. In a wide gap (W -> 1, h / w ->
/// 1) these are the 3-D Enskog pressure, Haff's cooling, and for e = 1 a relaxation of T_zz
/// toward the mean at the Maxwell rate p / eta of the dilute gas (tests). Between the paper's
/// plates mu <= 0.6: the pair collisions act mostly in the plane, and take from and give to the
/// out-of-plane motion far less than in 3-D (M2 / M0 = 0.06 against 1/3).
///
/// REFERENCES
/// - J. J. Brey, P. Maynar & M. I. Garcia de Soria, Phys. Rev. E 94, 040103(R) (2016): the
///   Boltzmann-like equation of hard spheres between plates closer than two diameters (the same
///   geometric weight of the contact directions); J. J. Brey, V. Buzon, P. Maynar & M. I. Garcia
///   de Soria, Phys. Rev. E 91, 052201 (2015): its two-temperature Gaussian approximation.
/// - J. T. Jenkins & M. W. Richman, Arch. Ration. Mech. Anal. 87, 355 (1985): the collisional
///   transfer of an anisotropic Gaussian (in 3-D: p_ij = 2 (1 + e) nu g0 n (delta_ij tr T + 2 T_ij)
///   / 5, the wide-gap limit of the pressure above).
#pragma once
#include <algorithm>
#include <cmath>
#include <numbers>

namespace granshock::continuum {

/// The slab the centres live in: the plates' gap h and the grains' diameter sigma.
struct SlabGeometry {
  double gap = 1.6, diameter = 1.0;

  double depth() const { return gap - diameter; }  ///< w = h - sigma
  double mu_max() const { return std::min(1.0, depth() / diameter); }
  /// (h / w) W(mu): a partner's chance to lie at the height offset sigma mu, times the slab's
  /// density over the gap's
  double weight(double mu) const {
    return gap / depth() * std::max(0.0, 1.0 - mu * diameter / depth());
  }
  /// M_k = I[mu^k] in closed form: (h / sigma) a^k / ((k + 1)(k + 2)) for a = w / sigma <= 1, and
  /// (h / w) (1 / (k + 1) - 1 / (a (k + 2))) for a wider gap.
  double moment(int k) const {
    const double a = depth() / diameter;
    double ak = 1.0;  // a^k by products: std::pow here was most of the slab's pressure cost
    for (int i = 0; i < k; ++i) ak *= a;
    if (a <= 1.0) return gap / diameter * ak / ((k + 1.0) * (k + 2.0));
    return gap / depth() * (1.0 / (k + 1.0) - 1.0 / (a * (k + 2.0)));
  }
  /// The in-plane collisional pressure's weights: p_c = 2 (1 + e) nu g0 n (a_in T_in + a_z T_zz)
  double pressure_weight_in() const { return 1.5 * (moment(0) - 2.0 * moment(2) + moment(4)); }
  double pressure_weight_z() const { return 1.5 * (moment(2) - moment(4)); }

  /// I[f] by 8-point Gauss-Legendre quadrature over [0, mu_max] (the integrands are smooth there;
  /// the weight's kink lies at mu_max, and a wider gap's integrands are smooth on [0, 1])
  template <class F>
  double integral(F f) const {
    static constexpr double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                    0.9602898564975363};
    static constexpr double wq[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                     0.1012285362903763};
    const double h = 0.5 * mu_max();
    double s = 0;
    for (int i = 0; i < 4; ++i)
      for (double sign : {-1.0, 1.0}) {
        const double mu = h * (1.0 + sign * x[i]);
        s += wq[i] * weight(mu) * f(mu);
      }
    return h * s;
  }
};

/// The pair collisions' energy rates per unit volume in the slab (reduced units).
struct SlabPairRates {
  double energy = 0;  ///< dE/dt of all components: the inelastic loss (<= 0)
  double z = 0;       ///< dE_z/dt: the out-of-plane share of the loss plus the exchange
  double relax = 0;   ///< -d(dE_z/dt)/dE_z at fixed T_in: an upper estimate of the exchange rate
  /// pair collisions per grain and unit time: 4 n sigma^2 g0 (pi / m)^1/2 I[(k.T.k)^1/2] (the 3-D
  /// Enskog rate 4 n sigma^2 g0 (pi T / m)^1/2 in a wide gap)
  double collision_rate = 0;
};

/// k.T.k = T_in (1 - mu^2) + T_zz mu^2: the variance of the relative velocity along k, m / 2
inline double normal_temperature(double T_in, double T_z, double mu) {
  return T_in * (1.0 - mu * mu) + T_z * mu * mu;
}

/// The pair cooling's factor over the 3-D isotropic gas's at T = (2 T_in + T_zz) / 3:
/// I[(k.T.k / T)^3/2] (h / (2 sigma) for an isotropic gas between close plates). The solver
/// multiplies the closure's cooling by it.
inline double slab_cooling_factor(const SlabGeometry& s, double T_in, double T_z) {
  T_in = std::max(T_in, 0.0), T_z = std::max(T_z, 0.0);
  const double T = (2.0 * T_in + T_z) / 3.0;
  if (!(T > 0)) return s.moment(0);
  const double loss = s.integral([&](double mu) {
    const double kTk = normal_temperature(T_in, T_z, mu);
    return kTk * std::sqrt(kTk);
  });
  return loss / (T * std::sqrt(T));
}

/// At number density n, temperatures T_in (per in-plane component) and T_zz, restitution e and
/// contact value g0 (docs/theory.md 3.6).
inline SlabPairRates slab_pair_rates(const SlabGeometry& s, double n, double T_in, double T_z,
                                     double e, double g0v, double mass) {
  SlabPairRates r;
  if (!(n > 0)) return r;
  T_in = std::max(T_in, 0.0), T_z = std::max(T_z, 0.0);
  const double c =
      2.0 * std::sqrt(std::numbers::pi) * n * n * s.diameter * s.diameter * g0v / std::sqrt(mass);
  const double a = 1.0 + e;
  const double loss = s.integral([&](double mu) {
    const double kTk = normal_temperature(T_in, T_z, mu);
    return kTk * std::sqrt(kTk);
  });
  const double z = s.integral([&](double mu) {
    const double kTk = normal_temperature(T_in, T_z, mu);
    return mu * mu * std::sqrt(kTk) * (0.25 * a * a * kTk - 0.5 * a * T_z);
  });
  const double zr =
      s.integral([&](double mu) { return mu * mu * std::sqrt(normal_temperature(T_in, T_z, mu)); });
  const double rate =
      s.integral([&](double mu) { return std::sqrt(normal_temperature(T_in, T_z, mu)); });
  r.energy = -c * (1.0 - e * e) * loss;
  r.z = 4.0 * c * z;
  // dE_z = n dT_z / 2: the exchange's linear part -4 c (a / 2) T_z I[mu^2 (k.T.k)^1/2] over E_z
  r.relax = 4.0 * c * a * zr / n;
  r.collision_rate = 2.0 * c * rate / n;
  return r;
}

}  // namespace granshock::continuum
