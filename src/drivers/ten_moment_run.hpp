// SPDX-License-Identifier: MIT
/// @file `granshock continuum` with `continuum.model = "ten_moment"`: the anisotropic-Gaussian
/// continuum (src/continuum/ten_moment.hpp, docs/theory.md 12) on the wedge, explicit SSP-RK2
/// to the paper's mass-flux steady state, fields.h5 in the MD schema with the tensor's
/// components (T_xx, T_yy, T_zz and T_xy), residuals.csv and summary.json.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>

#include "continuum/solver.hpp"
#include "drivers/continuum_config.hpp"

namespace granshock::wedge {

/// The run on the grid, inflow, gravity and wedge of the Navier-Stokes spec `ns` that
/// make_setup built from `c` (the same experiment; `inflow_speed` the inlet's speed [sigma/tau]),
/// into `out`; `summary` holds the run's provenance and is returned completed (also written).
/// SimulationError when the tensor cannot be kept realizable (its last state is written first,
/// marked diverged).
nlohmann::ordered_json run_ten_moment(const ContinuumConfig& c, const continuum::SolverSpec& ns,
                                      double inflow_speed, const std::filesystem::path& out,
                                      bool quiet, nlohmann::ordered_json summary);

}  // namespace granshock::wedge
