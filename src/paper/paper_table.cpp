// SPDX-License-Identifier: MIT
/// @file The paper's claims as data (paper_table.hpp). Quantities, the paper's values, bounds and
/// sentences are quoted from Rericha, Bizon, Shattuck & Swinney, PRL 88, 014302 (2002); the
/// tolerances are granshock's, and each row's tolerance text in the report says what it is
/// (docs/paper.md).
#include "paper/paper_table.hpp"

#include <limits>
#include <stdexcept>
#include <string>

namespace granshock::wedge {

namespace {
constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
using K = ClaimSpec::Kind;
}  // namespace

// long function: one table literal, a row per claim in the report's order (data, not logic)
const std::vector<ClaimSpec>& claim_table() {
  // id, quantity, kind, paper column, the paper's value, tolerance, the sentence it tests
  static const std::vector<ClaimSpec> kTable = {
      {"mach_inlet", "Mach number at entry", K::number, "", 7.0, 0.15,
       "the paper: \"The flow enters the cell with a Mach number (ratio of the flow speed to the "
       "sound speed) of 7\""},
      {"mach_tip", "Mach number at the tip", K::number, "", 12.0, 0.15,
       "the paper: \"... and reaches a Mach number of 12 at the tip of the wedge.\""},
      {"sound_speed", "typical sound speed", K::number, "", 0.09, 0.15,
       "the paper: \"The typical sound speed, determined using our measured fields in the "
       "continuum theory expression, is 0.09 m/s.\""},
      {"accel_wall_friction", "free-stream acceleration, wall friction", K::number, "", 8.9, 0.02,
       "the paper: \"the measured average acceleration of the free stream inside the cell is "
       "8.9 m/s²\" (the experiment; granshock's stand-in is the MD with plate friction)"},
      {"accel_no_wall_friction", "free-stream acceleration, no wall friction", K::number, "", 9.8,
       0.02,
       "the paper: \"while a particle outside the cell falls with the expected downward "
       "acceleration of 9.8 m/s²\""},
      // tolerance: standard errors of the measured C_w
      {"wall_heat_flux_coefficient", "the wedge's heat-flux coefficient C_w, measured from the MD",
       K::stated, "0.2", 0.2, 3.0,
       "the paper: \"The proportionality constant is set to 0.2 by measuring the average heat "
       "flux from the molecular dynamics simulations.\""},
      {"shock_forms",
       "supersonic flow; a shock at the tip with denser, hotter, slower flow behind it", K::yes_no,
       "yes", kNone, kNone,
       "the paper: \"As in supersonic gases, a granular flow forms a shock when it encounters an "
       "obstacle\""},
      {"expansion_fan", "an expansion fan forms at the base", K::yes_no, "yes", kNone, kNone,
       "the paper: \"At the bottom of the wedge we observe an expansion fan ... In a fan the "
       "density and temperature decrease and the Mach number increases.\""},
      {"md_vs_continuum_bulk", "MD vs continuum without wall friction, bulk", K::stated,
       "within 1 %", 0.01, 0.01,
       "the paper: \"The two simulations, one based on individual particles and the other based "
       "on a continuous medium, agree to within 1% in the bulk\""},
      {"md_vs_continuum_tip", "MD vs continuum without wall friction, near the tip", K::stated,
       "at most 10 %", 0.10, 0.10,
       "the paper: \"... with a maximum error of 10% in a region a few sigma from the tip of the "
       "wedge.\""},
      // tolerance: a fraction of the MD's value
      {"accel_wall_friction_continuum",
       "free-stream acceleration with wall friction: continuum with the plate model vs the MD",
       K::measured, "", kNone, 0.02,
       "beyond the paper, which says: \"a two-dimensional model for frictional drag does not "
       "exist\""},
      // tolerance: the paper's bound, applied to the model it lacked
      {"md_friction_vs_continuum_drag_bulk",
       "MD with wall friction vs continuum with the plate model, bulk", K::stated, "within 1 %",
       0.01, 0.01,
       "beyond the paper (its continuum had no frictional drag; it compared the experiment with "
       "the continuum only through the frictionless MD)"},
      {"md_vs_continuum_kinetic_wall_bulk",
       "MD vs continuum with the kinetic-theory wedge wall, bulk", K::stated, "within 1 %", 0.01,
       0.01,
       "beyond the paper, which says: \"better boundary conditions should be developed at the "
       "wedge tip\""},
      {"md_vs_continuum_kinetic_wall_tip",
       "MD vs continuum with the kinetic-theory wedge wall, near the tip", K::stated,
       "at most 10 %", 0.10, 0.10,
       "beyond the paper, which says: \"better boundary conditions should be developed at the "
       "wedge tip\""},
      // tolerance: times the MD noise floor, each field
      {"md_vs_dsmc_bulk", "MD vs DSMC without wall friction, bulk (molecular chaos)", K::none,
       "— (not in the paper; target: within 2x the MD noise floor per field)", kNone, 2.0,
       "beyond the paper, which says: \"Monte Carlo simulations of the inelastic Boltzmann "
       "equation should provide physical insight into the flow\""},
      {"dsmc_vs_continuum_bulk",
       "DSMC vs continuum without wall friction, bulk (the Navier-Stokes closure)", K::stated,
       "within 1 % (the paper's MD-continuum claim)", 0.01, 0.01,
       "beyond the paper, which says: \"Monte Carlo simulations of the inelastic Boltzmann "
       "equation should provide physical insight into the flow\""},
      // the anisotropic-Gaussian continuum (docs/theory.md 12): tolerance times the noise floor
      {"md_vs_ten_moment_bulk",
       "MD vs the 10-moment continuum without wall friction, bulk (window)", K::none,
       "— (not in the paper; target: within 2x the MD noise floor per field)", kNone, 2.0,
       "beyond the paper, which says: \"As new versions of kinetic theory emerge to deal with "
       "these issues [13], detailed experimental tests are required\""},
      {"md_vs_ten_moment_tip", "MD vs the 10-moment continuum, near the tip", K::stated,
       "at most 10 % (the paper's figure for its continuum)", 0.10, 0.10,
       "beyond the paper: its own bound near the tip, applied to the next level of theory"},
      {"dsmc_vs_ten_moment_bulk",
       "DSMC vs the 10-moment continuum, bulk (the Gaussian closure against Boltzmann)", K::none,
       "— (not in the paper; target: within 2x the DSMC noise floor per field)", kNone, 2.0,
       "beyond the paper, which says: \"Monte Carlo simulations of the inelastic Boltzmann "
       "equation should provide physical insight into the flow\""},
      // tolerance: a fraction, each tensor component
      {"free_stream_path",
       "T_xx, T_yy, T_zz along the free stream from the inlet to the tip height: each continuum "
       "vs the MD",
       K::none, "— (not in the paper; target: each component within 3 % for the 10-moment model)",
       kNone, 0.03,
       "beyond the paper: the free stream is collisionless at Kn ~ 1, where its temperature is a "
       "tensor (docs/theory.md 12.1)"},
      {"wall_friction_effect",
       "the continuum differs more from the friction MD than from the frictionless MD", K::yes_no,
       "yes", kNone, kNone,
       "the paper: \"The difference between the continuum simulation and the experiment is due "
       "to wall friction\""},
      // tolerance: 5 percentage points
      {"e090_max_ux_drop",
       "lowering e from 0.97 to 0.90: change of the maximum horizontal velocity", K::stated,
       "-27 %", -0.27, 0.05,
       "the paper: \"Reducing the coefficient of restitution from 0.97 to 0.90 reduces the "
       "maximum horizontal velocity by 27%.\""},
      {"elastic_shock",
       "the elastic gas also forms a shock; gravity curves the shocks toward the wedge", K::yes_no,
       "yes", kNone, kNone,
       "the paper: \"The shock does not require inelasticity to form ... Because of gravity, both "
       "the inelastic and elastic gases do not extend out at a constant angle but curve toward "
       "the wedge.\""},
      {"md_vs_continuum_matched_bulk", "theory-matched MD vs continuum, bulk (window)", K::stated,
       "within 1 %", 0.01, 0.01,
       "granshock's fair test of the paper's 1 % claim (the same grains in both methods)"},
      {"md_vs_continuum_effective_restitution",
       "MD without wall friction vs continuum with e_eff, bulk (window)", K::stated, "within 1 %",
       0.01, 0.01,
       "granshock's fair test of the paper's 1 % claim (the grains' friction in the theory)"},
      {"md_vs_continuum_speed_normalised",
       "MD vs continuum, velocity difference relative to the flow speed (a candidate reading of "
       "the paper's 1 %)",
       K::stated, "within 1 %", 0.01, 0.01,
       "granshock's reading of the paper's undefined \"within 1%\" (an inference)"},
      // tolerance: each field's change below its MD noise floor
      {"continuum_grid_change",
       "the continuum is grid-converged (change between the two finest grids below the MD noise "
       "floor)",
       K::yes_no, "converged (the paper: 'second order accurate', grid not stated)", kNone, kNone,
       "the paper: \"The equations are integrated using a second order accurate finite "
       "difference scheme\" (the grid is not stated)"},
      // tolerance: 0.1 is a convention for 'small', not a number of the paper
      {"knudsen_tip", "strain Knudsen number of the free stream at the tip height", K::stated,
       "≪ 1 (implied: a Navier-Stokes continuum)", 0.1, 0.1,
       "implied by the paper's Navier-Stokes continuum; the paper gives no Knudsen number"},
  };
  return kTable;
}

const ClaimSpec& claim_spec(std::string_view id) {
  for (const auto& c : claim_table())
    if (c.id == id) return c;
  throw std::out_of_range("paper claim table: no row '" + std::string(id) + "'");
}

}  // namespace granshock::wedge
