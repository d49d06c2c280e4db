// SPDX-License-Identifier: MIT
/// @file The paper's MD experiment (Rericha et al. 2002): grains fall under gravity between two
/// glass plates 1.6 sigma apart and pass a wedge. Flux-weighted inflow at the inlet plane, removal
/// at the outlet below the wedge base, steady-state detection, then time-averaged fields.
///
/// Coordinates: origin at the wedge tip, x across the cell, y up (against gravity), z across the
/// gap (plates at z = 0 and z = gap). Reduced units sigma, m, tau = sqrt(sigma/g).
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "core/config.hpp"
#include "core/rng.hpp"
#include "fields/accumulator.hpp"
#include "md/config.hpp"
#include "md/engine.hpp"
#include "md/prism.hpp"

namespace granshock::wedge {

struct WedgeConfig {
  std::string description;
  md::UnitsParams units;
  double width = 160, gap = 1.6, grid_cell = 4.0, inlet_height = 42, outlet_depth = 30,
         top_margin = 1;
  bool periodic_sides = true;
  double wedge_height = 100, half_angle_deg = 15, apex_x = 0;
  double g_ms2 = 9.8;
  double inflow_volume_fraction = 0.018, inflow_speed_ms = 0.63, inflow_temperature_m2s2 = 0.0045,
         alpha = 0.8, inflow_rotational_temperature = 0;
  double bin = 1.0, sample_interval_s = 0.001, window_s = 16.0, kernel_width = 1.0;
  double wall_layer = 1.0, wall_segment = 5.0;  ///< the wall meter's layer and segment [sigma]
  fields::Kernel kernel = fields::Kernel::bin;
  int blocks = 10;
  std::uint64_t seed = 1;
  double warmup_time_s = 3.0, steady_tolerance = 0.03, checkpoint_interval_s = 0;
  double trajectory_interval_s =
      0;  ///< [output] trajectory_interval: H5MD frames (md/trajectory.hpp); 0: none
  bool progress = true;
  md::SystemSpec spec;  ///< engine geometry and laws, in reduced units
  std::string effective_toml;

  double tau() const { return units.time_unit(); }      ///< [s]
  double vel() const { return units.velocity_unit(); }  ///< sigma/tau in m/s
  double to_tau(double s) const { return s / tau(); }
};

/// Parse and validate (geometry refused before the run, with the keys named).
WedgeConfig parse_wedge_config(Config& cfg);

/// Flux-weighted inflow of a drifting Maxwellian: particles cross the inlet at rate
/// n * (U Phi(U/s) + s phi(U/s)) per unit area, speeds distributed as p(v) ~ v N(v; U, s).
double inflow_flux_speed(double U, double s);

/// Draws inflow particles: x uniform across the inlet, z uniform in the accessible gap,
/// v_x ~ N(0, s^2), v_z ~ N(0, alpha s^2), downward speed flux-weighted p(v) ~ v N(v; U, s).
struct InflowSampler {
  double U, s, alpha, s_rot_over_R, x_lo, x_hi, y, z_lo, z_hi;
  md::ParticleState velocity(Rng& rng) const;
  Vec3 position(Rng& rng) const;
};

/// The wedge flow's steady-state rule, checked once per transit time check_dt: the particle count n
/// changed by at most tol since the last check, and the outflux rate by at most 3 tol plus three
/// standard deviations of its Poisson count (MD and DSMC alike; the first check never settles).
bool flow_settled(double n, double last_count, double out_rate, double last_out_rate,
                  double check_dt, double tol);
/// The interval of those checks [tau]: one transit of the cell at the inflow speed (or free fall),
/// at least 1 tau.
double steady_check_interval(const WedgeConfig& c);
/// The index of the wedge among the system's obstacles (the prism named "wedge").
std::size_t wedge_obstacle_index(const md::SystemSpec& sp);
/// The wedge's prism in the system (the obstacle named "wedge").
const md::Prism2D& wedge_prism(const md::SystemSpec& sp);
/// The inflow of a wedge config, shared by the MD and DSMC drivers: the sampler at the inlet plane
/// and the arrival rate [grains per tau].
InflowSampler inflow_sampler(const WedgeConfig& c);
double inflow_rate(const WedgeConfig& c);
/// The fields accumulator of a wedge config (`sample.bin`, `blocks`, `kernel`) over the cell below
/// the inlet.
fields::Accumulator wedge_accumulator(const WedgeConfig& c);
/// What finalizes a wedge run's sums into fields (cell depth, e, units, the wedge as the solid).
fields::FinalizeParams wedge_finalize_params(const WedgeConfig& c);
/// The wedge geometry as fields.h5's numeric root attributes.
std::vector<std::pair<std::string, double>> wedge_geometry_attrs(const WedgeConfig& c);
/// The injected state as summary.json reports it (the dense sound speed and Mach number).
nlohmann::ordered_json inflow_summary(const WedgeConfig& c);

}  // namespace granshock::wedge
