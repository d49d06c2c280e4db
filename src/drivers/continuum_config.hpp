// SPDX-License-Identifier: MIT
/// @file The continuum config, parsed and checked once (`parse_continuum_config`), beside the
/// MD's `MdConfig`: every key of [meta], [units], [continuum], [cell], [wedge], [plates],
/// [collision], [gravity], [inflow], [initial] and [run], closed option sets as enums, and the
/// inputs the config names read (an MD summary for g, an MD fields file for the inflow). The
/// run (continuum_run.cpp) takes only this struct. Units: as each member says (SI where the
/// config key is SI, sigma for lengths).
#pragma once
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "continuum/implicit.hpp"
#include "continuum/solver.hpp"
#include "core/config.hpp"
#include "md/config.hpp"
#include "grains/effective_restitution.hpp"

namespace granshock::wedge {

/// One MD column at the continuum's inlet plane (inflow.from_fields), SI units.
struct PlaneColumn {
  double x = 0;      ///< column centre [sigma]
  double nu = 0;     ///< volume fraction
  double ux = 0;     ///< [m/s]
  double uy = 0;     ///< [m/s]
  double T = 0;      ///< [m^2/s^2]
  double count = 0;  ///< particle samples: the column's mass weight
};

struct ContinuumConfig {
  std::string description;
  md::UnitsParams units;
  std::string effective_toml;  ///< config.effective.toml: what a resume must match

  // [continuum]: the model and the discretisation
  /// navier_stokes: the Jenkins-Richman granular Navier-Stokes solver (the default);
  /// ten_moment: the anisotropic-Gaussian continuum (src/continuum/ten_moment.hpp), explicit
  enum class Model { navier_stokes, ten_moment };
  Model model = Model::navier_stokes;
  bool ten_moment_heat_flux = false;  ///< continuum.heat_flux: the regularised heat flux
  double cell = 1.0;                  ///< [sigma]
  std::string transport = "A";        ///< A (Jenkins-Richman) or B (Garzo-Dufty)
  grains::RadialDistribution g0 = grains::RadialDistribution::carnahan_starling;
  bool viscous = true;
  continuum::SolverSpec::Scheme scheme = continuum::SolverSpec::Scheme::muscl_hlle;
  continuum::SolverSpec::Riemann riemann = continuum::SolverSpec::Riemann::hlle;
  double cfl = 0.4;
  double vacuum_fraction = 0.2;  ///< the transport limiter's density, of the inlet's
  // [continuum]: the solver
  bool implicit = true;
  std::string solver_name = "implicit";
  continuum::ImplicitOptions implicit_options;  ///< cfl ramp, iterations, tolerances, Jacobian
  std::string jacobian = "matrix_free";         ///< matrix_free | first_order | full
  bool grid_sequence = true;
  double coarse_cell = 4.0;  ///< [sigma] the coarsest grid of the sequence

  // [cell]
  double width = 160.0, gap = 1.6, inlet = 42.0, outlet = 30.0;  ///< [sigma]
  continuum::Boundary sides = continuum::Boundary::periodic;

  // [wedge]
  double height = 100.0, half_angle_deg = 15.0, apex_x = 0.0;  ///< [sigma], [deg]
  double heat_flux_coefficient = 0.2;                          ///< C_w
  continuum::SolverSpec::Slip slip = continuum::SolverSpec::Slip::A;
  double slip_ratio = 1.0, slip_length = 0.0;  ///< readings A/B, C [sigma]
  continuum::WallCoefficients wall;            ///< the kinetic wall's e, mu, beta0

  // [plates]
  continuum::PlateSpec plates;

  // [collision]
  /// smooth spheres with e, or rough grains through their effective restitution
  enum class CollisionModel { smooth, effective_restitution };
  CollisionModel collision_model = CollisionModel::smooth;
  double e_grain = 0.97, mu_grain = 0.0, beta0_grain = -1.0;
  grains::EffectiveRestitution e_eff;  ///< e_eff.e_eff: the restitution the continuum uses

  // [gravity]
  double g_ms2 = 9.8;
  nlohmann::ordered_json gravity_source;  ///< where g came from (summary.json's "gravity")

  // [inflow]
  double nu_in = 0.018, U_ms = 0.63, T_m2s2 = 0.0042;
  std::string from_fields;
  int sample_rows = 4;
  bool profile = false;
  std::vector<PlaneColumn> md_plane;  ///< the MD's columns at the plane (from_fields only)
  /// The MD's T_xx, T_yy, T_zz at the plane [m^2/s^2] (mass-weighted as T; from_fields with the
  /// tensor's components only, else NaN): the ten-moment model's anisotropic inlet
  double T_xx_m2s2 = NAN, T_yy_m2s2 = NAN, T_zz_m2s2 = NAN;
  double md_dx = 0;  ///< their bin width [sigma]
  nlohmann::ordered_json inflow_source;

  // [initial]
  std::string init_from;  ///< a fields.h5 to start from (any grid)

  // [run]
  double max_time_s = 5.0, steady_tolerance = 1e-4, check_s = 0.02;
  bool progress = true;
  int checkpoint_every = 20;

  double restitution() const { return e_eff.e_eff; }
  double half_base() const;  ///< the wedge's base half-width [sigma]
  double y0() const { return -(height + outlet); }
  /// True if cells of `h` sigma tile the cell exactly (width and inlet to outlet).
  bool fits(double h) const;
};

/// Parse and check `cfg` (unknown keys are errors); reads gravity.from_summary and
/// inflow.from_fields. Throws ConfigError or IoError naming the key or file.
ContinuumConfig parse_continuum_config(Config& cfg);

}  // namespace granshock::wedge
