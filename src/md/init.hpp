// SPDX-License-Identifier: MIT
/// @file Initial states: an fcc lattice filling the box (walls respected) with Maxwellian
/// velocities of zero total momentum, rescaled to the exact requested temperature; or explicit
/// positions and velocities from the config.
#pragma once
#include <vector>

#include "md/config.hpp"

namespace granshock::md {

/// The initial particles described by `cfg.initial` (not for lattice = "snapshot").
std::vector<ParticleState> initial_particles(const MdConfig& cfg);

/// A cubic periodic fcc lattice of 4 k^3 sites in a box of edge L (quarter-cell offset), at rest.
std::vector<ParticleState> fcc_lattice(int k, double L);

/// Draw Maxwellian velocities (and angular velocities) at exactly temperatures T and T_rot,
/// with zero total momentum and zero total spin (when there are at least two particles).
void maxwellian(std::vector<ParticleState>& ps, double T, double T_rot, double mass, double inertia,
                std::uint64_t seed);

}  // namespace granshock::md
