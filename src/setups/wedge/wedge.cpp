// SPDX-License-Identifier: MIT
#include "setups/wedge/wedge.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "core/spheres.hpp"
#include "core/error.hpp"
#include "core/io.hpp"
#include "core/json.hpp"
#include "core/rng.hpp"
#include "fields/accumulator.hpp"
#include "fields/knudsen.hpp"
#include "fields/shock.hpp"
#include "grains/contact_law.hpp"
#include "grains/kinetic_theory.hpp"
#include "setups/wedge/experiment.hpp"
#include "md/prism.hpp"

namespace granshock::wedge {

using grains::ContactLaw;
using md::kNever;

double inflow_flux_speed(double U, double s) {
  if (s <= 0) return U;
  const double x = U / s;
  const double Phi = 0.5 * std::erfc(-x / std::sqrt(2.0));
  const double phi = std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::numbers::pi);
  return U * Phi + s * phi;
}

md::ParticleState InflowSampler::velocity(Rng& rng) const {
  md::ParticleState p;
  double v;
  const double vmax = U + 8 * s;  // rejection from N(U, s^2) with acceptance v / vmax
  for (;;) {
    v = U + s * rng.normal();
    if (v > 0 && rng.uniform() * vmax < v) break;
  }
  p.v = {s * rng.normal(), -v, std::sqrt(alpha) * s * rng.normal()};
  p.w = {s_rot_over_R * rng.normal(), s_rot_over_R * rng.normal(), s_rot_over_R * rng.normal()};
  return p;
}

Vec3 InflowSampler::position(Rng& rng) const {
  return {x_lo + rng.uniform() * (x_hi - x_lo), y, z_lo + rng.uniform() * (z_hi - z_lo)};
}

namespace {

// [inflow]: the injected stream (setups/wedge/experiment.hpp: the state every method shares)
void parse_inflow(Section in, WedgeConfig& c) {
  const InflowState st = parse_inflow_state(in, c.spec.pair_law.e);
  c.inflow_volume_fraction = st.volume_fraction;
  c.inflow_speed_ms = st.speed_ms;
  c.inflow_temperature_m2s2 = st.temperature_inplane_m2s2;
  c.alpha = st.alpha;
  c.inflow_rotational_temperature = in.get_double("rotational_temperature", 0.0, "m^2/s^2", 0.0);
  // A dilute stream is injected one particle at a time into a thin inlet layer; beyond random
  // close packing's reach (~0.3 for sequential insertion) overlaps cannot be avoided.
  if (c.inflow_volume_fraction > 0.25)
    in.fail("volume_fraction", "at most 0.25: denser inflow cannot be injected without overlap",
            fmt::format("{}", c.inflow_volume_fraction));
}

// [sample], [run] and [output]: bins, window, blocks, the wall meter, seed, warm-up, checkpoints
void parse_sampling(Config& cfg, WedgeConfig& c) {
  Section smp = cfg.section("sample");
  c.bin = smp.get_double("bin", 1.0, "sigma", 0.05);
  // a grid needs 2 bins per direction (every reader interpolates): refused before the run, not
  // after it (a one-column grid failed at the end, losing the run)
  // (parsed after [cell]: c.width and the heights are known)
  const double rows = (c.inlet_height + c.wedge_height + c.outlet_depth) / c.bin;
  if (std::floor(c.width / c.bin + 1e-9) < 2 || std::floor(rows + 1e-9) < 2)
    smp.fail("bin",
             fmt::format("at most half the cell width ({} sigma) and half its height: 2 bins "
                         "per direction",
                         c.width),
             fmt::format("{} sigma", c.bin));
  c.sample_interval_s = smp.get_double("interval", 0.001, "s", 1e-9);
  c.window_s = smp.get_double("window", 16.0, "s", 0.0);
  {
    const std::string kernel = smp.get_choice("kernel", "bin", {"bin", "gaussian", "lucy"});
    c.kernel = kernel == "gaussian" ? fields::Kernel::gaussian
               : kernel == "lucy"   ? fields::Kernel::lucy
                                    : fields::Kernel::bin;
  }
  c.kernel_width = smp.get_double("kernel_width", 1.0, "sigma", 1e-6);
  c.blocks = static_cast<int>(smp.get_int("blocks", 10, 2, 1000));
  // the wall meter (docs/theory.md 5.3): layers of centres next to the wedge faces, segments along
  // them
  c.wall_layer = smp.get_double("wall_layer", 1.0, "sigma", 0.05, 20.0);
  c.wall_segment = smp.get_double("wall_segment", 5.0, "sigma", 0.5);

  Section run = cfg.section("run");
  c.seed = static_cast<std::uint64_t>(run.get_int("seed", 1, 0));
  c.warmup_time_s = run.get_double("warmup_time", 3.0, "s", 0.0);
  c.steady_tolerance = run.get_double("steady_tolerance", 0.03, "-", 0.0);
  c.progress = run.get_bool("progress", true);
  c.checkpoint_interval_s = run.get_double("checkpoint_interval", 1.0, "s", 0.0);
  // counts that would make the run endless or its memory unbounded are refused up front
  // (sample.interval = 1e-9 s ran forever)
  const double span_s = c.warmup_time_s + c.window_s;
  if (span_s / c.sample_interval_s > 1e7)
    smp.fail(
        "interval",
        fmt::format(
            "at most 1e7 samples over warmup + window = {} s (an interval of at least {} s)",
            span_s, span_s / 1e7),
        fmt::format("{} s: {:.3g} samples", c.sample_interval_s, span_s / c.sample_interval_s));
  if (c.checkpoint_interval_s > 0 && span_s / c.checkpoint_interval_s > 1e5)
    run.fail("checkpoint_interval",
             fmt::format("at most 1e5 checkpoints over {} s (0 for none)", span_s),
             fmt::format("{} s: {:.3g} checkpoints", c.checkpoint_interval_s,
                         span_s / c.checkpoint_interval_s));
  c.trajectory_interval_s = cfg.section("output").get_double("trajectory_interval", 0.0, "s", 0.0);
}

// the engine's system: box, cells, plates, side walls and the wedge, in reduced units
void engine_geometry(WedgeConfig& c, const ContactLaw& plate_law, const ContactLaw& side_law,
                     const ContactLaw& wedge_law) {
  // Engine geometry, reduced units: tau = sqrt(sigma/g_units).
  md::SystemSpec& sp = c.spec;
  sp.box_lo = {-0.5 * c.width, -(c.wedge_height + c.outlet_depth), 0.0};
  sp.box_hi = {0.5 * c.width, c.inlet_height + c.top_margin, c.gap};
  sp.periodic = {c.periodic_sides, false, false};
  sp.remove_on_exit = {false, true, false};
  sp.gravity = {0.0, -c.g_ms2 / c.units.g_m_s2, 0.0};
  // Cells of about one diameter in the plane and one layer across the gap, fixed here (not from
  // the particle count, which starts at zero and varies) so that a resumed run has the same grid.
  sp.cells = {std::max(1, static_cast<int>(std::floor(c.width / c.grid_cell * (1 - 1e-12)))),
              std::max(1, static_cast<int>(
                              std::floor((sp.box_hi.y - sp.box_lo.y) / c.grid_cell * (1 - 1e-12)))),
              1};
  sp.obstacles.push_back(md::PlaneWall{"front plate", {0, 0, 1}, 0.0, {}, plate_law});
  sp.obstacles.push_back(md::PlaneWall{"back plate", {0, 0, -1}, -c.gap, {}, plate_law});
  if (!c.periodic_sides) {
    sp.obstacles.push_back(md::PlaneWall{"left wall", {1, 0, 0}, -0.5 * c.width, {}, side_law});
    sp.obstacles.push_back(md::PlaneWall{"right wall", {-1, 0, 0}, -0.5 * c.width, {}, side_law});
  }
  sp.obstacles.push_back(md::make_wedge({c.apex_x, 0.0}, c.wedge_height,
                                        c.half_angle_deg * std::numbers::pi / 180.0, wedge_law));
}

}  // namespace

WedgeConfig parse_wedge_config(Config& cfg) {
  WedgeConfig c;
  c.description = md::parse_meta(cfg);
  c.units = md::parse_units(cfg, false);
  // [cell] and the wedge's shape: setups/wedge/experiment.hpp, shared with the continuum
  const CellGeometry geo = parse_cell_geometry(cfg);
  c.width = geo.width;
  c.gap = geo.gap;
  c.inlet_height = geo.inlet_height;
  c.outlet_depth = geo.outlet_depth;
  c.wedge_height = geo.wedge_height;
  c.half_angle_deg = geo.half_angle_deg;
  c.apex_x = geo.apex_x;
  Section cell = cfg.section("cell");
  if (geo.sides == CellGeometry::Sides::outflow)
    cell.fail("sides", "\"periodic\" or \"walls\" for md and dsmc (open sides are the continuum's)",
              "\"outflow\"");
  c.periodic_sides = geo.sides == CellGeometry::Sides::periodic;
  c.top_margin = cell.get_double("top_margin", 1.0, "sigma", 0.5);
  // In-plane edge of the neighbour-search cells. Larger than a diameter in this dilute, fast
  // stream: fewer cell-crossing events for a few more candidate pairs (bench/RESULTS.md).
  c.grid_cell = cell.get_double("grid_cell", 4.0, "sigma", 1.0);

  Section col = cfg.section("collision");
  ContactLaw def{0.97, 0.15, 0.35, grains::RestitutionLaw::constant, 1.0};
  c.spec.pair_law = md::parse_contact_law(col, def);
  c.spec.tc_time = col.get_double("tc_time", 0.0, "tau", 0.0);
  Section plates = cfg.section("plates");
  const ContactLaw plate_law = md::parse_contact_law(plates, c.spec.pair_law);
  Section sides = cfg.section("side_walls");
  const ContactLaw side_law = md::parse_contact_law(sides, c.spec.pair_law);

  Section w = cfg.section("wedge");
  const ContactLaw wedge_law = md::parse_contact_law(w, c.spec.pair_law);

  Section grav = cfg.section("gravity");
  c.g_ms2 = md::parse_gravity_g(grav, c.units);

  parse_inflow(cfg.section("inflow"), c);
  parse_sampling(cfg, c);
  cfg.check_unknown();
  c.effective_toml = cfg.effective_toml();
  engine_geometry(c, plate_law, side_law, wedge_law);
  return c;
}

std::size_t wedge_obstacle_index(const md::SystemSpec& sp) {
  for (std::size_t k = 0; k < sp.obstacles.size(); ++k)
    if (const auto* p = std::get_if<md::Prism2D>(&sp.obstacles[k]); p && p->name == "wedge")
      return k;
  throw SimulationError("wedge run: the system has no prism named 'wedge'");
}

double steady_check_interval(const WedgeConfig& c) {
  const double U = c.inflow_speed_ms / c.vel();
  const double transit =
      (c.inlet_height + c.wedge_height + c.outlet_depth) /
      std::max(U, std::sqrt(2.0 * std::abs(c.spec.gravity.y) * (c.inlet_height + c.wedge_height)));
  return std::max(transit, 1.0);
}

bool flow_settled(double n, double last_count, double out_rate, double last_out_rate,
                  double check_dt, double tol) {
  return last_count > 0 && std::abs(n - last_count) <= tol * last_count && last_out_rate > 0 &&
         std::abs(out_rate - last_out_rate) <=
             3 * tol * last_out_rate + 3 * std::sqrt(out_rate / check_dt);
}

const md::Prism2D& wedge_prism(const md::SystemSpec& sp) {
  return std::get<md::Prism2D>(sp.obstacles[wedge_obstacle_index(sp)]);
}

InflowSampler inflow_sampler(const WedgeConfig& c) {
  const double vu = c.vel(), R = 0.5 * c.spec.diameter;
  const double U = c.inflow_speed_ms / vu, s = std::sqrt(c.inflow_temperature_m2s2) / vu;
  const double s_rot =
      std::sqrt(c.inflow_rotational_temperature) / vu;  // per unit mass, in sigma/tau
  const double x_lo = c.periodic_sides ? -0.5 * c.width : -0.5 * c.width + R;
  const double x_hi = c.periodic_sides ? 0.5 * c.width : 0.5 * c.width - R;
  return {U, s, c.alpha, s_rot / R, x_lo, x_hi, c.inlet_height, R, c.gap - R};
}

double inflow_rate(const WedgeConfig& c) {
  const double vu = c.vel();
  const double n_in = number_density(c.inflow_volume_fraction);
  return n_in *
         inflow_flux_speed(c.inflow_speed_ms / vu, std::sqrt(c.inflow_temperature_m2s2) / vu) *
         c.width * c.gap;
}

fields::Accumulator wedge_accumulator(const WedgeConfig& c) {
  const md::SystemSpec& sp = c.spec;
  fields::Grid2D grid;
  grid.dx = grid.dy = c.bin;
  grid.x0 = sp.box_lo.x;
  grid.nx = std::max(1, static_cast<int>(std::floor(c.width / c.bin + 1e-9)));
  grid.y0 = sp.box_lo.y;
  grid.ny =
      std::max(1, static_cast<int>(std::floor((c.inlet_height - sp.box_lo.y) / c.bin + 1e-9)));
  return fields::Accumulator(grid, c.blocks, c.kernel, c.kernel_width);
}

fields::FinalizeParams wedge_finalize_params(const WedgeConfig& c) {
  fields::FinalizeParams fp;
  fp.gap = c.gap;
  fp.restitution = c.spec.pair_law.e;
  fp.velocity_unit = c.vel();
  fp.sigma_m = c.units.sigma_m;
  fp.pressure_unit = c.units.mass_kg / (c.units.sigma_m * c.tau() * c.tau());
  const md::Prism2D wedge = wedge_prism(c.spec);
  fp.solid = [wedge](double x, double y) { return wedge.signed_distance(x, y) < 0; };
  return fp;
}

std::vector<std::pair<std::string, double>> wedge_geometry_attrs(const WedgeConfig& c) {
  return {{"wedge_height_sigma", c.wedge_height},
          {"wedge_half_angle_deg", c.half_angle_deg},
          {"wedge_apex_x_sigma", c.apex_x}};
}

nlohmann::ordered_json inflow_summary(const WedgeConfig& c) {
  const double T3 = (2.0 + c.alpha) / 3.0 * c.inflow_temperature_m2s2;
  const double cs_in =
      std::sqrt(T3) *
      grains::sound_speed_factor(std::min(c.inflow_volume_fraction, 0.6), c.spec.pair_law.e);
  return {{"volume_fraction", c.inflow_volume_fraction},
          {"speed_ms", c.inflow_speed_ms},
          {"temperature_inplane_m2s2", c.inflow_temperature_m2s2},
          {"alpha", c.alpha},
          {"sound_speed_ms", cs_in},
          {"mach", c.inflow_speed_ms / cs_in},
          {"mach_definition",
           "the injected stream's Mach number: the injection speed over the dense sound speed of "
           "the injected state, at the injection plane (summary's mach_inlet is the measured one "
           "6 sigma below it, after the grains have fallen and cooled)"},
          {"plane_sigma", c.inlet_height}};
}

}  // namespace granshock::wedge
