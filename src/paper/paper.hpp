// SPDX-License-Identifier: MIT
/// @file `granshock paper`: the paper end to end. Runs the MD series (wall friction,
/// no wall friction, elastic, e = 0.90) and the continuum solver (inlet and gravity from the
/// no-wall-friction MD), analyses them, draws the figures and writes report.md, report.html and
/// report.json: one row per claim of Rericha et al., PRL 88, 014302 (2002), beside our number.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace granshock::wedge {

struct PaperOptions {
  std::filesystem::path out = "out/paper";
  std::filesystem::path
      configs;          ///< directory holding paper/*.toml (default: the source tree's configs/)
  bool quick = false;   ///< short averaging and a coarse continuum grid (CI, first look)
  bool resume = false;  ///< reuse finished stages run with the same inputs
  bool quiet = false;
  bool figures = true;
  /// full mode: also the regime map (python/granshock/regime_map.py: theory-matched MD against the
  /// continuum over Mach x volume fraction x e, 18 points, several minutes) into DIR/regime
  bool regime = true;
};

/// One claim of the paper set beside granshock's measurement.
struct Claim {
  std::string id, quantity, paper, granshock;
  std::string
      difference;  ///< granshock - paper in the paper's unit; "—" for bounds and yes/no claims
  std::string verdict;     ///< agrees | disagrees | not_measured
  std::string tolerance;   ///< what "agrees" means for this row (a bound, a band, a criterion)
  std::string definition;  ///< how granshock measures it
  /// the paper's own sentence the row tests (quoted from Rericha et al. 2002), or why the row is
  /// granshock's beyond the paper
  std::string source;
  nlohmann::json paper_value, granshock_value;  ///< numbers where the claim is numeric (else null)
  /// what a row beyond the paper is compared with when that is measured in the same run (the
  /// MD beside the continuum), else null; such a row's paper column says the paper has none
  nlohmann::json reference_value;
};

/// Run everything and write the report; returns report.json's content.
nlohmann::ordered_json run_paper(const PaperOptions& opt);

/// The regime map into `out` (paper/regime_map.hpp, then its figure from
/// python/granshock/regime_map.py --figure-only), run in a forked child process of this one (no
/// shell, no second executable) from construction on, beside whatever this process does
/// meanwhile (the paper's stages: the map shares none of their inputs or outputs). `wait()`
/// returns once it has finished, IoError if it failed; a map nobody waited for (an exception
/// unwinding the paper) is stopped by the destructor. The child also stops if this process dies.
class RegimeMapRun {
 public:
  RegimeMapRun(const std::string& configs, const std::string& out, bool resume);
  ~RegimeMapRun();
  RegimeMapRun(const RegimeMapRun&) = delete;
  RegimeMapRun& operator=(const RegimeMapRun&) = delete;
  void wait();

 private:
  long pid_ = -1;
  std::string out_;
};

/// Draw the figure set (python/granshock/figures.py); returns the files written. IoError with the
/// script's exit code and the end of its output (DIR/figures.log) when it fails.
std::vector<std::string> run_figures(const std::vector<std::string>& run_dirs,
                                     const std::string& out,
                                     const std::vector<std::string>& methods = {});

/// Verdict strings: "agrees", "disagrees", "not_measured".
std::string verdict_within(double ours, double paper, double rel_tol);

}  // namespace granshock::wedge
