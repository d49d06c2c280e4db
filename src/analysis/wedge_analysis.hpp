// SPDX-License-Identifier: MIT
/// @file Wedge-flow analysis shared by `granshock shock`, `compare` and `paper`: the wedge a
/// fields file was made for (from its stored config), comparison regions (bulk, tip) and the
/// shock/fan analysis (angles, jumps, stand-off, fans), all on any fields.h5 (MD, continuum or
/// a tracked experiment).
#pragma once
#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fields/accumulator.hpp"
#include "fields/analysis.hpp"
#include "md/prism.hpp"

namespace granshock::wedge {

/// The wedge recorded in the [wedge] table of a stored config (MD or continuum); null when the
/// text has none or does not parse.
std::unique_ptr<md::Prism2D> wedge_of_config(const std::string& config_toml);

/// The wedge a caller gives for a file that records none (the CLI's --wedge H,ANGLE,APEX_X, the
/// Python wedge=(H, angle, apex_x)): height > 0 [sigma], half-angle in (0.5, 80) degrees, apex x
/// [sigma]; a ConfigError naming `option` otherwise. With `given` empty: the config's wedge.
std::unique_ptr<md::Prism2D> wedge_given_or_recorded(const std::vector<double>& given,
                                                     const std::string& config_toml,
                                                     const std::string& option);
inline constexpr const char* kWedgeExpected =
    "HEIGHT,HALF_ANGLE_DEG,APEX_X (sigma, degrees in (0.5, 80), sigma; e.g. 100,15,0)";

/// Comparison regions: "all" (empty selector), "bulk" (more than `distance` sigma from the wedge
/// surface and more than 2 `distance` from the tip) and "tip" (within `tip_radius` of the tip,
/// outside the solid) and "window": the bulk inside the paper's Fig. 2 window (130 x 104 sigma:
/// |x - x_tip| <= 65, -94 <= y - y_tip <= 10; the near-vacuum wake below the base lies outside).
fields::Region region(const md::Prism2D& w, const std::string& name, double distance = 5.0,
                      double tip_radius = 5.0);

/// The parts of a wedge flow in which `compare` reports where the squared difference lives, in
/// order (a bin counts in the first that holds it): "tip" (within `tip_radius` of the tip),
/// "shock_band" (within `band` sigma, perpendicular, of the straight fronts from the tip at
/// the fitted angles `angle_left_deg` / `angle_right_deg` to the flow), "post_shock" (below
/// the tip between the fronts and the wedge), "upstream_4_30" (outside the fronts or above the
/// tip, within 30 sigma of the fronts' lines), "far_upstream" (beyond 30 sigma), the rest (below
/// the base) left over. Angles that are not finite give no shock parts.
struct FlowPart {
  std::string name;
  fields::Region region;
};
std::vector<FlowPart> flow_parts(const md::Prism2D& w, double angle_left_deg,
                                 double angle_right_deg, double band = 4.0,
                                 double tip_radius = 20.0);
/// The same, around the fronts `analyse_shock` fits on `reference` (what `compare` uses: A's
/// fronts).
std::vector<FlowPart> flow_parts(const fields::FieldSet& reference, const md::Prism2D& w);

/// What `compare` and `paper` report of a comparison, per field: rms_relative, max_relative,
/// bins, significant_fraction, noise_floor, speed_normalised (velocity components) and, with
/// `parts`, `squared_difference_share` per part (and "other"); `definitions` says what each is.
nlohmann::ordered_json comparison_json(const fields::Comparison& c,
                                       const std::vector<FlowPart>& parts);
extern const char* const kComparisonDefinitions;

/// A region restricted to bins where every Knudsen number (kn_gradient, kn_strain) of both
/// field sets, where present, is below `kn_max`.
fields::Region below_knudsen(const fields::Region& base, const fields::FieldSet& a,
                             const fields::FieldSet& b, double kn_max);

/// The shock analysis of wedge fields: angles left/right fitted on rows y in [y0, y1] below the
/// tip (clamped to [-0.7 H, -0.2 H]), fit rms, stand-off, upstream Mach, density/temperature/
/// speed/Mach ratios across the front, the ideal-gas (gamma) angle and detachment angle at the
/// measured Mach, and the expansion fans at the base corners. Non-finite numbers become null.
nlohmann::ordered_json analyse_shock(const fields::FieldSet& fs, const md::Prism2D& w,
                                     double y0 = -70, double y1 = -20, double gamma = 5.0 / 3.0);

/// The free stream's acceleration [m/s^2] from v^2 = v0^2 + 2 a (y0 - y) fitted to the
/// count-weighted mean u_y of the outer columns (W/4 < |x - x_apex| <= W/2: the centreline above
/// the tip also holds grains scattered back up from the shock) on rows 4 sigma above the tip to 4
/// sigma below the inlet; y in sigma, sigma_m in metres. NaN with fewer than three rows.
double free_stream_acceleration(const fields::FieldSet& fs, double apex_x, double width,
                                double inlet_height, double sigma_m);

/// A straight cut through a fields file, from (x0, y0) to (x1, y1) [sigma from the wedge tip].
struct Cut {
  double x0, y0, x1, y1;
};
/// The cut `name` of `profile --cut`: built in, across the whole grid, row10 ... row100
/// (horizontal, every 10 sigma below the tip), fig4a (y = -40, the paper's Fig. 4) and, when the
/// wedge `w` is known, fan (15 sigma below its base); or the entry `name` of the [cuts] table of
/// the TOML file `cuts_toml` (name = [[x0, y0], [x1, y1]]), which takes precedence. ConfigError
/// naming the known cuts when there is none of that name.
Cut named_cut(const fields::FieldSet& fs, const md::Prism2D* w, const std::string& name,
              const std::string& cuts_toml = "");

/// What `granshock compare` writes: compare.json's content (the files, region, grid, definitions,
/// parts and per-field results of comparison_json) and the per-bin difference maps
/// (`difference_maps`, an HDF5 file with x, y and one FIELD_difference per field, written
/// atomically). `w` may be null (region "all" only); `kn_max` > 0 keeps bins below it.
struct CompareRequest {
  std::string a, b;  ///< reference and compared fields.h5
  std::string region = "all";
  double distance = 5.0, tip_radius = 5.0, kn_max = 0.0;
  std::string difference_maps;  ///< path of the .h5 to write ("": none)
};
struct CompareResult {
  fields::Comparison comparison;
  nlohmann::ordered_json report;
};
CompareResult compare_files(const CompareRequest& req, const md::Prism2D* w,
                            const fields::FieldSet& a, const fields::FieldSet& b);

/// `granshock shock` (and granshock.shock): the shock and fan analysis of the fields file `path`
/// on the wedge `w` (the given or recorded one; a clear error when null), fitting rows y0..y1
/// [sigma below the tip], which must overlap the grid.
nlohmann::ordered_json shock_report(const std::string& path, const fields::FieldSet& fs,
                                    const md::Prism2D* w, double y0, double y1, double gamma);

/// Maximum |ux| along the horizontal row y (sigma below the tip, negative), over the fluid.
double max_abs_ux_on_row(const fields::FieldSet& fs, double y, int points = 400);

}  // namespace granshock::wedge
