// SPDX-License-Identifier: MIT
/// @file The report of `granshock paper`: the claims table (quantity, the paper's value,
/// granshock's, the difference in the paper's unit, the tolerance, the verdict), how each row is
/// measured, the parameters the paper does not state, the runs and the figures in the paper's
/// order with captions, as report.md and a self-contained report.html (figures inlined). The
/// measurements are paper.cpp's; this file only renders them.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "paper/paper.hpp"

namespace granshock::wedge {

struct Report {
  bool quick = false;
  double wall_seconds = 0;
  std::vector<Claim> claims;
  std::vector<std::string> defaults;  ///< the parameters the paper does not state, one line each
  nlohmann::ordered_json runs;        ///< [{name, config, wall_seconds}]
  std::vector<std::string> figures;   ///< paths relative to the output directory
};

/// The figures in the paper's order (its Figs. 1-4, then granshock's own), and each one's
/// caption (what it shows, which runs, where the paper's values are drawn); "" if unknown.
std::vector<std::string> in_paper_order(std::vector<std::string> figures);
std::string figure_caption(const std::string& path);

/// The claims as report.json's rows.
nlohmann::ordered_json claims_json(const std::vector<Claim>& claims);

/// Write `out`/report.md and `out`/report.html (atomically).
void write_report(const std::filesystem::path& out, const Report& r);

}  // namespace granshock::wedge
