// SPDX-License-Identifier: MIT
/// @file MUSCL reconstruction: the state at a face from the cell and its two neighbours along the
/// face normal, piecewise linear in the primitive variables with the minmod limiter (second
/// order where the solution is smooth, first order at extrema, so no new extrema are created).
/// A face state with n <= 0 or T <= 0 falls back to the cell value (first order), which keeps
/// every face state physical. Next to the immersed wall and in the implicit solver's Jacobian
/// the solver uses the cell values directly.
///
/// REFERENCES
/// - B. van Leer, J. Comput. Phys. 32, 101 (1979): MUSCL.
/// - E. F. Toro, Riemann Solvers and Numerical Methods for Fluid Dynamics, 3rd ed. (2009), 13.4:
///   slope limiters, minmod.
#pragma once
#include <cmath>

#include "continuum/state.hpp"

namespace granshock::continuum {

inline double minmod(double a, double b) {
  return a * b <= 0 ? 0.0 : (std::abs(a) < std::abs(b) ? a : b);
}

/// The state of cell c at its face toward r (sgn = +1) or toward l (sgn = -1).
inline Primitive muscl_face(const Primitive& l, const Primitive& c, const Primitive& r,
                            double sgn) {
  Primitive q;
  q.n = c.n + 0.5 * sgn * minmod(c.n - l.n, r.n - c.n);
  q.u = c.u + 0.5 * sgn * minmod(c.u - l.u, r.u - c.u);
  q.v = c.v + 0.5 * sgn * minmod(c.v - l.v, r.v - c.v);
  q.T = c.T + 0.5 * sgn * minmod(c.T - l.T, r.T - c.T);
  q.Tz = c.Tz + 0.5 * sgn * minmod(c.Tz - l.Tz, r.Tz - c.Tz);
  if (!(q.n > 0) || !(q.T > 0) || !(q.Tz >= 0)) q = c;  // keep the face state physical
  return q;
}

}  // namespace granshock::continuum
