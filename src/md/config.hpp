// SPDX-License-Identifier: MIT
/// @file The `granshock md` configuration: parsed once from TOML into typed values, with
/// defaults filled in and every key documented in docs/config.md.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "md/engine.hpp"

namespace granshock::md {

struct UnitsParams {
  double sigma_m = 1.2e-3;  ///< particle diameter [m]
  double g_m_s2 = 9.8;      ///< gravitational acceleration used for the time unit [m/s^2]
  double time_s = 0.0;      ///< reduced time unit [s]; 0: sqrt(sigma/g)
  double mass_kg = 7.1e-6;  ///< particle mass [kg]
  bool given = false;       ///< the config has a [units] table (else reduced units are reported)
  double time_unit() const;
  double velocity_unit() const { return sigma_m / time_unit(); }
};

struct InitialParams {
  /// initial.lattice: fcc | random | explicit (`listed`: initial.positions) | snapshot
  enum class Lattice { fcc, random, listed, snapshot };
  Lattice lattice = Lattice::fcc;
  double temperature = 1.0;  ///< [m sigma^2/tau^2]
  double rotational_temperature = 0.0;
  std::vector<Vec3> positions, velocities, angular_velocities;
  std::string snapshot;
  /// initial.allow_modified: read a snapshot whose particle data no longer match the checksum
  /// granshock wrote (edited on purpose, e.g. with h5py); checkpoints are never read so
  bool allow_modified = false;
};

struct RunParams {
  std::uint64_t seed = 1;
  double end_time = kNever;                 ///< [tau]
  double collisions_per_particle = kNever;  ///< stop after this many (2 N_coll / N)
  double equilibration = 0.0;        ///< collisions per particle before the virial is accumulated
  double thermo_interval = 0.0;      ///< [tau]; 0: automatic
  double checkpoint_interval = 0.0;  ///< [tau]; 0: none (a final checkpoint is always written)
  bool progress = true;
  /// cells: the cell list; all_pairs: one cell (every pair a candidate: the reference for tests)
  enum class NeighborSearch { cells, all_pairs };
  NeighborSearch neighbor_search = NeighborSearch::cells;
};

struct OutputParams {
  double trajectory_interval = 0.0;  ///< [tau] between trajectory.h5 frames (H5MD); 0: none
};

struct MdConfig {
  std::string description;
  SystemSpec spec;
  std::int64_t count = 0;
  double packing_fraction = 0.0;  ///< of the box volume (reported; drives the box size)
  InitialParams initial;
  RunParams run;
  OutputParams output;
  UnitsParams units;
  std::string effective_toml;
};

/// [meta]: returns the description (the reference is read so that it is a known key).
std::string parse_meta(Config& cfg);
/// [units]: sigma [m], g [m/s^2], mass [kg] and, if `with_time`, an explicit time unit [s]
/// (homogeneous boxes); otherwise tau = sqrt(sigma/g).
UnitsParams parse_units(Config& cfg, bool with_time);
/// `[gravity] g` [m/s^2], at most 1e6 times units.g (the g of the time unit): a larger ratio makes
/// a first step of 1e6 sigma per tau^2, which no run resolves, so it is refused naming both keys.
double parse_gravity_g(Section& grav, const UnitsParams& u);

/// The Walton keys of one contact type (restitution, friction, tangential_restitution,
/// restitution_law, bizon_v0) in `s`, with defaults from `def`.
grains::ContactLaw parse_contact_law(Section& s, const grains::ContactLaw& def);

/// Parse and validate; throws ConfigError naming the key. Calls cfg.check_unknown().
MdConfig parse_md_config(Config& cfg);

}  // namespace granshock::md
