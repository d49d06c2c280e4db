// SPDX-License-Identifier: MIT
/// @file Analysis of any fields.h5 (MD, continuum or tracked experiment): reading with
/// validation, bilinear sampling, profiles along segments, RMS comparisons between runs and
/// streamlines (RK4 through the velocity field, stopping at solids and empty bins).
#pragma once
#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

#include "fields/accumulator.hpp"

namespace granshock::fields {

/// Read fields.h5; IoError naming the file and dataset if it is not a granshock fields file or
/// its datasets disagree in shape. `config` receives the stored effective config, if any.
FieldSet read_fields(const std::string& path, std::string* config = nullptr);

/// Bilinear interpolation between bin centres; NaN outside the grid or next to a NaN bin.
double sample(const FieldSet& fs, const Field& f, double x, double y);

/// Profile along the segment (x0, y0) -> (x1, y1) with n points, as CSV (s, x, y, every field).
std::string profile_csv(const FieldSet& fs, double x0, double y0, double x1, double y1, int n);

/// Region selector for comparisons: true where a bin centre counts.
using Region = std::function<bool(double x, double y)>;

struct FieldDifference {
  std::string name;
  double rms_relative = 0, max_relative = 0;
  std::size_t bins = 0;
  /// Fraction of compared bins where |B - A| exceeds twice the combined block standard error
  /// sqrt(se_A^2 + se_B^2) (NaN if neither file carries errors).
  double significant_fraction = 0;
  std::vector<double> difference;  ///< B - A on the comparison grid (NaN where not compared)
};
struct Comparison {
  Grid2D grid;  ///< the coarser of the two grids
  std::vector<FieldDifference> fields;
};
/// Compare every field present in both: rms_relative = |B-A|_2/|A|_2 and max_relative =
/// max|B-A|/max|A| over bins inside `region`, finite in both and with samples in both. Grids
/// that differ are interpolated onto the coarser one.
Comparison compare(const FieldSet& a, const FieldSet& b, const Region& region);

/// Streamline from (x, y) with step ds [sigma], RK4 on the (ux, uy) field, both directions
/// optional; stops at NaN (solid or empty bins), outside the grid, or after max_steps.
std::vector<std::pair<double, double>> streamline(const FieldSet& fs, double x, double y, double ds,
                                                  int max_steps);

}  // namespace granshock::fields
