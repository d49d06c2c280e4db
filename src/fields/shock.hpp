// SPDX-License-Identifier: MIT
/// @file Gas-dynamics relations for the analysis (docs/validation-cases.md D1-D3) and a shock
/// locator for wedge fields: along each row, the shock is where ux, coming in from the free stream,
/// first reaches half of the row's post-shock maximum; a straight-line fit of those positions gives
/// the shock angle to the flow direction (y).
#pragma once
#include <cmath>
#include <vector>

#include "fields/accumulator.hpp"

namespace granshock::fields {

/// Weak-branch shock angle beta [rad] of an attached oblique shock on a wedge of half-angle
/// theta [rad] at upstream Mach M, ideal gas gamma (NaN beyond detachment).
double oblique_shock_beta(double mach, double theta, double gamma);
/// Largest half-angle with an attached shock at Mach M [rad].
double detachment_angle(double mach, double gamma);

/// Rankine-Hugoniot normal-shock ratios at upstream Mach M (docs/validation-cases.md D1).
struct NormalShock {
  double density_ratio, pressure_ratio, temperature_ratio, mach_downstream;
};
NormalShock normal_shock(double mach, double gamma);
/// Prandtl-Meyer function nu(M) [rad] (docs/validation-cases.md D3) and its inverse.
double prandtl_meyer(double mach, double gamma);
double prandtl_meyer_inverse(double nu, double gamma);

/// NaN (null in JSON) where not measured: fewer than 3 rows with a front.
struct ShockFit {
  double angle = std::nan("");      ///< shock angle to the flow direction (vertical) [rad], >= 0
  double intercept = std::nan("");  ///< x of the fitted line at y = 0 relative to the apex [sigma]
  double rms = std::nan("");        ///< rms residual of the fitted positions [sigma]
  int rows = 0;                     ///< rows used
  double mach_upstream =
      std::nan("");  ///< mean free-stream Mach just outside the shock on those rows
  /// Mean ratios across the front (bins 3-7 behind over bins 3-7 ahead, along each row).
  double density_ratio = std::nan(""), temperature_ratio = std::nan(""), speed_ratio = std::nan(""),
         mach_ratio = std::nan("");
};

/// Locate the shock on one side (+1 right, -1 left) of a wedge with apex at x_apex, using rows
/// with y in [y0, y1] (below the tip, y < 0). `mach` is the field used for the upstream Mach.
ShockFit locate_shock(const FieldSet& fs, const std::string& mach_field, double x_apex, double y0,
                      double y1, int side);

}  // namespace granshock::fields
