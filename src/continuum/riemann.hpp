// SPDX-License-Identifier: MIT
/// @file The inviscid flux through one face from the reconstructed states on its two sides.
///
/// - HLLE (the default): two waves, speeds sL = min(uL - cL, uR - cR), sR = max(uL + cL, uR + cR)
///   with the granular sound speed c of each side (Einfeldt's estimate); the flux of the single
///   intermediate state. Positive and robust at Mach 10-15, but it smears contact and shear
///   waves: in the Couette test the physical shear stress is uniform only to 1.8e-5.
/// - HLLC: the contact (and shear) wave restored between the two HLL waves, with the star speed
///   sM from both sides' pressures; the equation of state enters only through pL and pR, so the
///   dense granular p is used as it is. The Couette stress is uniform to 2e-13.
/// - central: (F_L + F_R) / 2 with the cell values, the paper's second-order central differences
///   (no upwinding; stable only where viscosity damps the grid scale).
///
/// Directions: dir 0 is x (normal velocity u), dir 1 is y (normal velocity v). The flux is
/// positive toward the right/upper cell.
///
/// REFERENCES
/// - A. Harten, P. D. Lax & B. van Leer, SIAM Rev. 25, 35 (1983); B. Einfeldt, SIAM J. Numer.
///   Anal. 25, 294 (1988): HLL and HLLE.
/// - E. F. Toro, M. Spruce & W. Speares, Shock Waves 4, 25 (1994); E. F. Toro, Riemann Solvers and
///   Numerical Methods for Fluid Dynamics, 3rd ed. (2009), 10.4: HLLC.
#pragma once
#include <tuple>
#include <utility>
#include <algorithm>
#include <cmath>

#include "continuum/eos.hpp"
#include "continuum/state.hpp"

namespace granshock::continuum {

/// One side of a face: its primitive and conservative state, the Euler flux along dir, the
/// normal velocity, sound speed and pressure.
struct FaceSide {
  Primitive q;
  Cons U, F;
  double un, c, p;
};

/// With the state's pressure and sound speed given (the same values `eos` would compute).
inline FaceSide face_side(const Eos& eos, const Primitive& q, int dir,
                          std::pair<double, double> p_c) {
  FaceSide s;
  s.q = q;
  std::tie(s.p, s.c) = p_c;
  const double rho = eos.mass * q.n;
  s.un = dir == 0 ? q.u : q.v;
  const double E = 0.5 * rho * (q.u * q.u + q.v * q.v) + 1.5 * q.n * q.T;
  s.F = {rho * s.un, rho * q.u * s.un + (dir == 0 ? s.p : 0.0),
         rho * q.v * s.un + (dir == 1 ? s.p : 0.0), (E + s.p) * s.un, 0.5 * q.n * q.Tz * s.un};
  s.U = to_cons(q, eos.mass);
  return s;
}

inline FaceSide face_side(const Eos& eos, const Primitive& q, int dir) {
  return face_side(eos, q, dir, eos.pressure_and_sound_speed(q));
}

inline Cons central_flux(const FaceSide& L, const FaceSide& R) {
  Cons F;
  for (int k = 0; k < kVars; ++k) F[k] = 0.5 * (L.F[k] + R.F[k]);
  return F;
}

/// The HLL flux between the waves sL < 0 < sR.
inline Cons hlle_flux(const FaceSide& L, const FaceSide& R, double sL, double sR) {
  Cons F;
  for (int k = 0; k < kVars; ++k)
    F[k] = (sR * L.F[k] - sL * R.F[k] + sL * sR * (R.U[k] - L.U[k])) / (sR - sL);
  return F;
}

/// The HLLC flux between the waves sL < 0 < sR (Toro 2009, eqs. 10.37-10.39).
inline Cons hllc_flux(const FaceSide& L, const FaceSide& R, double sL, double sR, int dir) {
  const double rL = L.U[0], rR = R.U[0];
  const double dL = rL * (sL - L.un), dR = rR * (sR - R.un);
  const double sM = (R.p - L.p + L.un * dL - R.un * dR) / (dL - dR);
  const FaceSide& K = sM >= 0 ? L : R;
  const double sK = sM >= 0 ? sL : sR, rK = K.U[0];
  const double f = rK * (sK - K.un) / (sK - sM);
  Cons Us;
  Us[0] = f;
  Us[1] = f * (dir == 0 ? sM : K.U[1] / rK);
  Us[2] = f * (dir == 1 ? sM : K.U[2] / rK);
  Us[3] = f * (K.U[3] / rK + (sM - K.un) * (sM + K.p / (rK * (sK - K.un))));
  Us[4] = f * K.U[4] / rK;  // a passive quantity per unit mass (Toro 2009, 10.4.4)
  Cons F;
  for (int k = 0; k < kVars; ++k) F[k] = K.F[k] + sK * (Us[k] - K.U[k]);
  return F;
}

enum class FluxKind { hlle, hllc, central };

/// The face flux of the chosen kind; max_speed takes the largest wave speed seen (|sL|, |sR|).
inline Cons riemann_flux(FluxKind kind, const FaceSide& L, const FaceSide& R, int dir,
                         double& max_speed) {
  const double sL = std::min(L.un - L.c, R.un - R.c), sR = std::max(L.un + L.c, R.un + R.c);
  max_speed = std::max({max_speed, std::abs(sL), std::abs(sR)});
  if (kind == FluxKind::central) return central_flux(L, R);
  if (sL >= 0) return L.F;
  if (sR <= 0) return R.F;
  return kind == FluxKind::hllc ? hllc_flux(L, R, sL, sR, dir) : hlle_flux(L, R, sL, sR);
}

}  // namespace granshock::continuum
