// SPDX-License-Identifier: MIT
/// @file The claims of `granshock paper`, measured from its stage runs: one function per row
/// (paper_claims.cpp), in the report's order. run_paper (paper.cpp) runs the stages and loads
/// them into `PaperRuns`; report.* renders the rows.
#pragma once
#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fields/accumulator.hpp"
#include "md/prism.hpp"
#include "paper/paper.hpp"

namespace granshock::wedge {

/// A number of a summary: NaN where the summary is absent (a stage that did not run) or the value
/// is not a number (null: not measured). A summary that exists but lacks the key is a renamed or
/// misspelt quantity, not a measurement: std::logic_error naming it (paper --quick runs every
/// claim in the tests, so a rename fails there instead of reading "not_measured").
inline double num(const nlohmann::ordered_json& j, const char* k) {
  if (!j.is_object()) return std::nan("");
  if (!j.contains(k))
    throw std::logic_error(std::string("paper: a summary has no '") + k +
                           "' (renamed? the claims read it by this name)");
  return j[k].is_number() ? j[k].get<double>() : std::nan("");
}

/// The stage runs of one reproduction, by stage name (md_wall_friction, continuum, ...).
struct PaperRuns {
  double cell = 2.0, coarse_cell = 4.0;  ///< the continuum's two grids [sigma]
  std::map<std::string, nlohmann::ordered_json> summary;
  std::map<std::string, fields::FieldSet> fields;
  std::unique_ptr<md::Prism2D> wedge;                   ///< from the wall-friction MD's fields
  std::map<std::string, nlohmann::ordered_json> shock;  ///< analyse_shock of each stage's fields
};

/// Every row of the report, measured.
std::vector<Claim> measure_claims(PaperRuns& runs);

}  // namespace granshock::wedge
