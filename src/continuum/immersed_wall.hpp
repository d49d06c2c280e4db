// SPDX-License-Identifier: MIT
/// @file The immersed solid (the wedge) and its wall laws (docs/theory.md 5.2).
///
/// Cells whose centre lies inside the solid are solid. A face between a fluid and a solid cell
/// is a wall along the solid's true surface normal n (not the grid's staircase): its inviscid
/// flux is that of the fluid state against its mirror image (normal velocity reversed), which
/// makes it exactly impermeable. Three things act at such a face:
/// - the wall heat flux C_w n T^{3/2} / sqrt(m) per unit surface into the solid (the paper's
///   inelastic-wall sink, C_w = 0.2 measured from its MD);
/// - a tangential traction -tau t per unit surface on the fluid (t the downstream tangent), from
///   the slip reading (`WallSlip`), on faces the flow runs along (|n_x| > 0.1; the horizontal
///   base in the lee stays free-slip), with its power tau u_t removed from the fluid's energy;
/// - each face carries |n_dir| of surface per unit face length.
///
/// REFERENCES
/// - Rericha, Bizon, Shattuck & Swinney, PRL 88, 014302 (2002): the strain-rate-ratio slip and
///   the heat-flux law with C_w = 0.2.
/// - docs/theory.md 5.2: readings A, B and C of the paper's slip sentence.
#pragma once
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "grains/kinetic_theory.hpp"
#include "continuum/eos.hpp"
#include "continuum/state.hpp"
#include "continuum/walton_wall.hpp"

namespace granshock::continuum {

/// The tangential condition (docs/theory.md 5.2; see SolverSpec::slip):
/// free: tau = 0; A: tau = eta r u_n / d (strain-rate ratio r); B: tau = r p sign(u_t) (Coulomb
/// stress ratio, smoothed below 1 % of sqrt(T/m)); C: Navier slip tau = eta u_t / l;
/// kinetic: stress and heat flux of a flat Walton wall in a Maxwellian gas (kinetic_wall below).
enum class WallSlip { free, A, B, C, kinetic };

/// What a flat wall of Walton coefficients does to the gas next to it (docs/theory.md 5.4).
struct KineticWall {
  double stress = 0;  ///< tangential stress on the wall along u_t (the gas receives -stress)
  double heat =
      0;  ///< energy flux into the wall beyond the stress's work (negative: the wall heats the gas)
  double drag = 0;  ///< d stress / d u_t at u_t = 0 (the sticking regime's stiffness)
};

/// The kinetic wall. Grains arrive as a Maxwellian at the gas's temperature T, with number flux
/// Gamma = n_c sqrt(T / 2 pi m) per unit area (n_c = n (1 + 4 nu g0), the contact theorem of
/// hard spheres at a hard wall), and slide or
/// stick against the wall with contact velocity u_t (thermal in-plane fluctuations of the
/// contact velocity neglected), receiving per collision the tangential impulse m min(a v, b)
/// whose moments walton_wall.hpp gives. stress = Gamma m <min>; the translational energy the wall
/// takes is stress |u_t| (the work on the slipping gas) plus heat = Gamma m [(1 - e^2) theta -
/// <min^2> / 2]: the normal loss less the fluctuation energy the random tangential kicks give the
/// gas. Elastic and frictionless (e = 1, mu = 0 or beta0 = -1): stress = heat = 0, a specular
/// (free-slip, adiabatic) wall.
inline KineticWall kinetic_wall(const WallCoefficients& w, const Eos& eos, const Primitive& q,
                                double ut) {
  KineticWall r;
  if (!(q.n > 0) || !(q.T > 0)) return r;
  const double theta = q.T / eos.mass, st = std::sqrt(theta);
  Eos elastic =
      eos;  // the contact density is structural: the elastic contact theorem n_c = p_el / T
  elastic.restitution = 1.0;
  const double nc = elastic.pressure(q.n, q.T) / q.T;
  const double flux = nc * st / std::sqrt(2.0 * std::numbers::pi);
  const TangentialMoments m = tangential_moments(w, theta, ut);
  if (w.sliding() > 0) r.drag = flux * eos.mass * w.sticking();
  r.stress = flux * eos.mass * m.mean * (ut < 0 ? -1.0 : 1.0);
  r.heat = flux * eos.mass * ((1.0 - w.e * w.e) * theta - 0.5 * m.square);
  return r;
}

/// The fluid state's mirror image across a surface with unit normal (nx, ny).
inline Primitive mirror_state(const Primitive& q, double nx, double ny) {
  Primitive m = q;
  const double un = q.u * nx + q.v * ny;
  m.u = q.u - 2 * un * nx;
  m.v = q.v - 2 * un * ny;
  return m;
}

/// Heat into the solid through a face carrying `surface` of wall per unit face length.
inline double wall_heat_flux(double coefficient, const Primitive& q, double mass, double surface) {
  const double T = std::max(q.T, 0.0);
  return coefficient * q.n * (T * std::sqrt(T)) / std::sqrt(mass) * surface;
}

/// The slip law's wall shear stress tau at the fluid cell q (normal velocity un, downstream
/// tangential ut, distance d from the surface, cell size h), with shear viscosity eta.
/// max_diff takes the explicit step limit of the drag where the law has one (C).
inline double slip_stress(WallSlip law, double ratio, double length, const Eos& eos,
                          const Primitive& q, double eta, double un, double ut, double d, double h,
                          double& max_diff) {
  switch (law) {
    case WallSlip::A:
      return eta * ratio * un / std::max(d, 0.5 * h);
    case WallSlip::B: {
      const double eps = 0.01 * std::sqrt(std::max(q.T, 0.0) / eos.mass);
      return ratio * eos.pressure(q.n, q.T) * ut / std::max(std::abs(ut), eps);
    }
    case WallSlip::C: {
      const double sig = eos.diameter;
      const double l = length > 0 ? length
                                  : 1.0 / (std::sqrt(2.0) * std::numbers::pi * q.n * sig * sig *
                                           grains::g0(eos.g0_form, eos.volume_fraction(q.n)));
      max_diff = std::max(max_diff, eta * h / (eos.mass * q.n * l));
      return eta * ut / l;
    }
    case WallSlip::free:
    case WallSlip::kinetic:
      break;  // kinetic_wall gives its own stress
  }
  return 0.0;
}

}  // namespace granshock::continuum
