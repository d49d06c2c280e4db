// SPDX-License-Identifier: MIT
/// @file Time-averaged fields on a 2-D grid in the cell plane, the one schema shared by the MD,
/// the continuum solver and particle tracking. The accumulator keeps raw sums (counts and raw
/// moments, per block of samples) so that runs merge exactly and block averaging gives standard
/// errors. The kernel is a policy: plain bins, or a normalised Gaussian or Lucy kernel
/// (MercuryCG-style coarse graining).
///
/// REFERENCES
/// - T. Weinhart et al., Granular Matter 14, 289 (2012): coarse-graining kernels (MercuryCG).
/// - docs/theory.md 4 (sound speed of the Jenkins-Richman equation of state), 6.4
///   (thin-cell measurement definitions).
#pragma once
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/vec3.hpp"

namespace granshock::fields {

/// Uniform grid of bins; (x0, y0) is the lower-left corner of bin (0, 0) [sigma].
struct Grid2D {
  double x0 = 0, y0 = 0, dx = 1, dy = 1;
  int nx = 1, ny = 1;
  double xc(int i) const { return x0 + (i + 0.5) * dx; }
  double yc(int j) const { return y0 + (j + 0.5) * dy; }
  std::size_t size() const { return static_cast<std::size_t>(nx) * ny; }
};

enum class Kernel { bin, gaussian, lucy };

/// One named 2-D field [iy, ix], with its unit and block-averaging standard error.
struct Field {
  std::string name, units;
  std::vector<double> value, stderr_;
};

struct FieldSet {
  Grid2D grid;
  std::vector<double> count;  ///< particle samples per bin (0: empty or solid)
  std::vector<Field> fields;
  const Field* find(const std::string& name) const;
};

/// What `finalize` needs to turn sums into physical fields.
struct FinalizeParams {
  double gap = 1.6;            ///< cell depth h [sigma]: bin volume is dx dy h
  double diameter = 1.0;       ///< [sigma]
  double mass = 1.0;           ///< [m]
  double restitution = 1.0;    ///< e in the Jenkins-Richman equation of state (sound speed)
  double velocity_unit = 1.0;  ///< sigma/tau in m/s: velocities are reported in SI
  double pressure_unit = 1.0;  ///< m/(sigma tau^2) in Pa
  double sigma_m = 0.0;  ///< diameter in metres, for the Knudsen fields of a merge (0: unknown)
  double weight = 1.0;   ///< grains per sampled particle (DSMC's F_N; the MD samples grains)
  std::function<bool(double, double)> solid;  ///< true inside obstacles: reported as NaN
};

class Accumulator {
 public:
  Accumulator(Grid2D grid, int blocks, Kernel kernel = Kernel::bin, double width = 0.0);
  /// One sample (frame) was taken in `block`.
  void add_sample(int block);
  /// Simulated time covered by `block` (for collisional fluxes) [tau].
  void add_time(int block, double dt);
  /// A particle at (x, y) with velocity v, seen in a sample of `block`.
  void add_particle(int block, double x, double y, const Vec3& v);
  /// A collision's virial r_ij . J (trace of the collisional stress times volume) at (x, y).
  void add_collision(int block, double x, double y, double virial);
  FieldSet finalize(const FinalizeParams& p) const;
  const Grid2D& grid() const { return grid_; }
  int blocks() const { return blocks_; }
  /// Raw sums, block-major: [block][quantity][bin]. Exact to merge by addition.
  const std::vector<double>& raw() const { return sums_; }
  std::vector<double>& raw() { return sums_; }
  const std::vector<double>& samples() const { return samples_; }
  const std::vector<double>& times() const { return times_; }
  std::vector<double>& samples() { return samples_; }
  std::vector<double>& times() { return times_; }
  Kernel kernel() const { return kernel_; }
  double kernel_width() const { return width_; }
  static constexpr int kQuantities = 8;  // n, vx, vy, vz, vxx, vyy, vzz, virial

 private:
  template <class F>
  void spread(double x, double y, F&& f) const;
  double* at(int block, int q) {
    return &sums_[(static_cast<std::size_t>(block) * kQuantities + q) * grid_.size()];
  }
  const double* at(int block, int q) const {
    return &sums_[(static_cast<std::size_t>(block) * kQuantities + q) * grid_.size()];
  }
  Grid2D grid_;
  int blocks_;
  Kernel kernel_;
  double width_;
  std::vector<double> sums_, samples_, times_;
};

/// Write `fields.h5` (datasets at the root, [iy, ix], units attributes, provenance) and the
/// XDMF description beside it for ParaView. Both are written atomically.
/// What write_fields stores beside the fields: extra root attributes, and the accumulator's raw
/// sums with the finalize parameters (group `raw`), from which `granshock fields --merge` rebuilds
/// the fields exactly.
struct WriteExtras {
  std::vector<std::pair<std::string, std::string>> attrs;
  const Accumulator* raw = nullptr;
  const FinalizeParams* params = nullptr;  ///< required with raw
  std::vector<std::pair<std::string, double>>
      numbers;  ///< numeric root attributes (the wedge's geometry)
};
/// A FieldSet finalized with velocity_unit = pressure_unit = 1 (a system without [units])
/// relabelled in reduced units: m/s -> sigma/tau, m^2/s^2 -> sigma^2/tau^2, Pa -> m/(sigma tau^2)
/// (m the grain's mass), s -> tau.
void relabel_reduced(FieldSet& fs);

void write_fields(const std::string& h5_path, const FieldSet& fs,
                  const std::string& provenance_toml, const std::string& source, double window_s,
                  double samples, const WriteExtras& extras = {});

}  // namespace granshock::fields
