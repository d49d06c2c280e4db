// SPDX-License-Identifier: MIT
/// @file Where does the kinetic-theory continuum hold for supersonic granular flow? The regime
/// map: the theory-matched MD (configs/paper/wedge_matched.toml) against the Jenkins-Richman
/// continuum (configs/paper/continuum.toml, each point's inlet and g from its own MD run), over
/// inflow Mach x inflow volume fraction x restitution; rms relative differences in the paper's
/// Fig. 2 window, over all its bins and over the bins where both Knudsen numbers are below kn_max.
///
/// Library calls only (no shell, no second executable, no quoting limits on paths):
///   1. the MD sweep (run_sweep) into OUT/md/point-NNN;
///   2. per point, the continuum run (run_continuum) into OUT/continuum/point-NNN;
///   3. per point, the window comparison (compare_files), over all bins and below kn_max;
///   4. OUT/regime.csv and OUT/regime.json (one row per point, the axes, the definition).
/// Steps 2-3 of `jobs` points at a time run in forked child processes of this one (each a point's
/// run, its row left in OUT/rows/), which stop when it stops. The figure, regime_map.png, is
/// python/granshock/regime_map.py's (`granshock.regime_map` draws it from regime.json).
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>
#include <vector>

namespace granshock::wedge {

struct RegimeMapOptions {
  std::filesystem::path
      configs;  ///< the directory holding paper/wedge_matched.toml, continuum.toml
  std::filesystem::path out;
  std::vector<double> mach{2, 4, 7}, volume_fraction{0.018, 0.05, 0.1}, restitution{0.97, 0.90};
  double window_s = 2.0;    ///< the MD's averaging window [s]
  double cell_sigma = 2.0;  ///< the continuum's cells [sigma]
  double kn_max = 0.1;      ///< the Knudsen bound of the *_kn columns
  int jobs = 1;             ///< points whose continuum run and comparison run at a time
  bool resume = false;      ///< keep finished MD points and continuum runs
};

/// Runs the map; returns regime.json's content. ConfigError for bad options (empty axes, jobs < 1,
/// a missing config), IoError when the MD sweep finishes no point.
nlohmann::ordered_json run_regime_map(const RegimeMapOptions& opt);

}  // namespace granshock::wedge
