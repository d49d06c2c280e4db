// SPDX-License-Identifier: MIT
/// @file Number density and volume fraction of hard spheres, the one conversion every module
/// makes between the paper's volume fraction nu and the number density n = 6 nu / (pi sigma^3).
#pragma once
#include <numbers>

namespace granshock {

/// Number density of spheres of diameter sigma at volume fraction phi: n = 6 phi / (pi sigma^3).
inline double number_density(double phi, double sigma = 1.0) {
  return 6.0 * phi / (std::numbers::pi * sigma * sigma * sigma);
}
/// Volume fraction of spheres of diameter sigma at number density n: nu = n pi sigma^3 / 6.
inline double volume_fraction(double n, double sigma = 1.0) {
  return n * std::numbers::pi * sigma * sigma * sigma / 6.0;
}

}  // namespace granshock
