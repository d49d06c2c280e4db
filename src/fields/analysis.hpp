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
  /// The rms relative difference that noise alone would give: sqrt(Sum(se_A^2 + se_B^2) / Sum A^2)
  /// over the compared bins (NaN if neither file carries errors).
  double noise_floor = 0;
  /// Velocity components only: |B-A|_2 / |u_A|_2, the difference relative to the local flow
  /// speed |u_A| = sqrt(ux_A^2 + uy_A^2) rather than to the component itself (NaN otherwise).
  double speed_normalised = 0;
  double sum_squared = 0;          ///< Sum (B-A)^2 over the compared bins
  std::vector<double> difference;  ///< B - A on the comparison grid (NaN where not compared)
};
struct Comparison {
  Grid2D grid;                 ///< the coarser of the two grids
  std::string coarse_grained;  ///< "a" or "b": the file coarse-grained onto the other's grid; "" if
                               ///< the grids agree
  std::vector<FieldDifference> fields;
};
/// Compare every field present in both: rms_relative = |B-A|_2/|A|_2 and max_relative =
/// max|B-A|/max|A| over bins inside `region`, finite in both and with samples in both (NaN
/// when no bin qualifies). Grids
/// that differ: the finer file is conservatively coarse-grained onto the coarser grid
/// (`coarse_grain`), never interpolated. A field whose `units` differ between the files is an
/// IoError naming both.
Comparison compare(const FieldSet& a, const FieldSet& b, const Region& region);

/// Where a field's squared difference lives: the share of Sum (B-A)^2 in each of `parts` (a bin
/// counts in the first part that contains it) and, last, in none of them; NaN if the sum is 0.
std::vector<double> squared_difference_shares(const FieldDifference& d, const Grid2D& g,
                                              const std::vector<Region>& parts);

/// A field's value on the horizontal plane y = `y_plane` in every column of the grid: the
/// `rows` bin rows just below the plane (the plane must be a row face of the grid, within 1e-6
/// of a bin) fitted by a least-squares line in y and evaluated at the plane (rows = 1: the top
/// row's value as it is). `stderr_` carries the propagated block standard error (NaN where the
/// field has none); columns with an empty or non-finite bin among the rows are NaN.
/// IoError if the plane is not a row face with `rows` rows below it.
struct PlaneValues {
  std::vector<double> value, stderr_, count;  ///< per column; count: samples over the rows
};
PlaneValues values_at_plane(const FieldSet& fs, const Field& f, double y_plane, int rows);

/// Conservative coarse-graining of `fine` onto `coarse`: every coarse bin takes the
/// overlap-weighted mean of the fine bins it covers (partial overlaps pro rata). Densities
/// (volume fraction, area fraction, pressures) are weighted by the overlap area, so that their
/// integral over the area the fine bins cover is kept to round-off; velocities, temperatures
/// and the derived sound speeds and Mach numbers are weighted by the mass in the overlap (area
/// x volume fraction: for MD fields the raw particle sums, Sum count u / Sum count). `count` is
/// summed pro rata. Fine bins with a NaN (solid) value do not contribute; a coarse bin with no
/// contribution is NaN. Standard errors combine as independent: sqrt(Sum w^2 se^2) / Sum w.
FieldSet coarse_grain(const FieldSet& fine, const Grid2D& coarse);

/// Streamline from (x, y) with step ds [sigma], RK4 on the (ux, uy) field, both directions
/// optional; stops at NaN (solid or empty bins), outside the grid, or after max_steps.
std::vector<std::pair<double, double>> streamline(const FieldSet& fs, double x, double y, double ds,
                                                  int max_steps);

/// `granshock streamlines`: `count` streamlines (at most 100 000 steps each) seeded evenly across
/// the second row from the top, as CSV (line, x, y in sigma). ConfigError when `step` is not a
/// positive number.
std::string streamlines_csv(const FieldSet& fs, int count, double step);

}  // namespace granshock::fields
