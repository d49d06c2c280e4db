// SPDX-License-Identifier: MIT
#include "wedge/wedge.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "core/provenance.hpp"
#include "core/run_dir.hpp"
#include "core/spheres.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/h5_struct.hpp"
#include "core/io.hpp"
#include "core/json.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "fields/accumulator.hpp"
#include "fields/knudsen.hpp"
#include "fields/shock.hpp"
#include "granshock/version.hpp"
#include "md/prism.hpp"
#include "md/trajectory.hpp"
#include "md/state_io.hpp"
#include "wedge/analysis.hpp"
#include "wedge/wall_flux.hpp"

namespace granshock::wedge {

using md::ContactLaw;
using md::kNever;

bool is_wedge_config(const Config& cfg) { return cfg.has_table("cell"); }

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

// [inflow]: the injected stream (the temperature from a Mach number when given)
void parse_inflow(Section in, WedgeConfig& c) {
  c.inflow_volume_fraction = in.get_double("volume_fraction", 0.018, "-", 1e-9);
  c.inflow_speed_ms = in.get_double("speed", 0.63, "m/s", 0.0);
  c.inflow_temperature_m2s2 = in.get_double("temperature", 0.0045, "m^2/s^2", 0.0);
  c.alpha = in.get_double("alpha", 0.8, "-", 0.0);
  c.inflow_rotational_temperature = in.get_double("rotational_temperature", 0.0, "m^2/s^2", 0.0);
  // mach > 0: the in-plane temperature that gives this Mach number with the dense sound speed of
  // the 3-D temperature T = (2 + alpha)/3 T_inplane (docs/theory.md 4), replacing `temperature`
  const double mach = in.get_double("mach", 0.0, "-", 0.0);
  if (mach > 0) {
    const double e_pair = c.spec.pair_law.e;
    const double c_over_sqrtT =
        fields::sound_speed_factor(std::min(c.inflow_volume_fraction, 0.6), e_pair);
    const double T3 = std::pow(c.inflow_speed_ms / (mach * c_over_sqrtT), 2);
    c.inflow_temperature_m2s2 = 3.0 * T3 / (2.0 + c.alpha);
  }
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
  Section cell = cfg.section("cell");
  c.width = cell.get_double("width", 160.0, "sigma", 2.0);
  c.gap = cell.get_double("gap", 1.6, "sigma", 0.0);
  c.inlet_height = cell.get_double("inlet_height", 42.0, "sigma", 0.0);
  c.outlet_depth = cell.get_double("outlet_depth", 10.0, "sigma", 0.0);
  c.top_margin = cell.get_double("top_margin", 1.0, "sigma", 0.5);
  c.periodic_sides = cell.get_choice("sides", "periodic", {"periodic", "walls"}) == "periodic";
  // In-plane edge of the neighbour-search cells. Larger than a diameter in this dilute, fast
  // stream: fewer cell-crossing events for a few more candidate pairs (bench/RESULTS.md).
  c.grid_cell = cell.get_double("grid_cell", 4.0, "sigma", 1.0);
  if (c.gap < 1.0 + 1e-9)
    cell.fail("gap",
              "a gap of at least one diameter (1 sigma) so that spheres fit between the plates",
              fmt::format("{}", c.gap));

  Section col = cfg.section("collision");
  ContactLaw def{0.97, 0.15, 0.35, md::RestitutionLaw::constant, 1.0};
  c.spec.pair_law = md::parse_contact_law(col, def);
  c.spec.tc_time = col.get_double("tc_time", 0.0, "tau", 0.0);
  Section plates = cfg.section("plates");
  const ContactLaw plate_law = md::parse_contact_law(plates, c.spec.pair_law);
  Section sides = cfg.section("side_walls");
  const ContactLaw side_law = md::parse_contact_law(sides, c.spec.pair_law);

  Section w = cfg.section("wedge");
  c.wedge_height = w.get_double("height", 100.0, "sigma", 1.0);
  c.half_angle_deg = w.get_double("half_angle_deg", 15.0, "deg", 0.5, 80.0);
  c.apex_x = w.get_double("apex_x", 0.0, "sigma");
  const ContactLaw wedge_law = md::parse_contact_law(w, c.spec.pair_law);
  const double half_base = c.wedge_height * std::tan(c.half_angle_deg * std::numbers::pi / 180.0);
  if (std::abs(c.apex_x) + half_base + 1.0 > 0.5 * c.width)
    w.fail("half_angle_deg",
           fmt::format(
               "a wedge inside the cell: wedge.apex_x ({}) +/- base half-width {:.2f} (from "
               "wedge.height and wedge.half_angle_deg) must stay 1 sigma inside cell.width/2 = {}",
               c.apex_x, half_base, 0.5 * c.width),
           "a wedge wider than the cell");
  if (c.inlet_height < 2.0)
    cell.fail("inlet_height",
              "an inlet at least 2 sigma above the wedge tip (the wedge must not cut the inlet)",
              fmt::format("{}", c.inlet_height));

  Section grav = cfg.section("gravity");
  c.g_ms2 = grav.get_double("g", 9.8, "m/s^2", 0.0);

  parse_inflow(cfg.section("inflow"), c);
  parse_sampling(cfg, c);
  cfg.check_unknown();
  c.effective_toml = cfg.effective_toml();
  engine_geometry(c, plate_law, side_law, wedge_law);
  return c;
}

namespace {
// The obstacle that is the wedge (the prism named "wedge").
std::size_t wedge_obstacle_index(const md::SystemSpec& sp) {
  for (std::size_t k = 0; k < sp.obstacles.size(); ++k)
    if (const auto* p = std::get_if<md::Prism2D>(&sp.obstacles[k]); p && p->name == "wedge")
      return k;
  throw SimulationError("wedge run: the system has no prism named 'wedge'");
}

// Everything the wedge driver adds to the engine state; saved in checkpoints.
struct DriverState {
  std::uint64_t inflow_k = 0, inflow_rejected = 0, check_k = 0, sample_k = 0, checkpoint_k = 0;
  double inflow_next = 0, steady_time = -1, last_count = -1, last_out_rate = -1;
  std::uint64_t last_out = 0, in0 = 0, out0 = 0, coll0 = 0;
  double samples = 0, count_sum = 0, max_overlap = 0;
  std::string max_overlap_where;  ///< where the audit saw the largest overlap (empty: none)
  bool finished = false;          ///< the run's end state (the final checkpoint)
  std::int64_t trajectory_frames = 0,
               trajectory_step = -1;  ///< frames written; the next frame's step
};

// the driver's state in a checkpoint: attributes of /driver, one table for writing and reading
const std::vector<h5::Field<DriverState>>& driver_fields() {
  using D = DriverState;
  static const std::vector<h5::Field<D>> map = {
      {"inflow_k", &D::inflow_k},
      {"inflow_rejected", &D::inflow_rejected},
      {"check_k", &D::check_k},
      {"sample_k", &D::sample_k},
      {"checkpoint_k", &D::checkpoint_k},
      {"last_out", &D::last_out},
      {"in0", &D::in0},
      {"out0", &D::out0},
      {"coll0", &D::coll0},
      {"finished", &D::finished, true},  // optional: checkpoints before the final one existed
      {"inflow_next", &D::inflow_next},
      {"steady_time", &D::steady_time},
      {"last_count", &D::last_count},
      {"last_out_rate", &D::last_out_rate},
      {"samples", &D::samples},
      {"count_sum", &D::count_sum},
      {"max_overlap", &D::max_overlap},
      {"max_overlap_where", &D::max_overlap_where, true},  // written when an overlap was seen
      {"trajectory_frames", &D::trajectory_frames, true},  // checkpoints before trajectories
      {"trajectory_step", &D::trajectory_step, true}};
  return map;
}

void write_wedge_checkpoint(const std::filesystem::path& path, const md::Engine& e,
                            const WedgeConfig& c, const DriverState& d,
                            const fields::Accumulator& acc, const WallFluxMeter& wall) {
  AtomicPath ap(path);
  {
    h5::File f(ap.str(), h5::File::Mode::truncate_digest);
    f.attr("/", "format", "granshock-checkpoint-1");
    f.attr("/", "kind", "wedge");
    f.attr("/", "time", e.time());
    f.attr("/", "config", c.effective_toml);
    md::write_particles(f, e);
    md::write_engine_stats(f, e.stats());
    f.create_group("driver");
    h5::write_fields(f, "driver", d, driver_fields());
    f.write("driver/accumulator", acc.raw());
    f.write("driver/samples", acc.samples());
    f.write("driver/times", acc.times());
    f.write("driver/wall_meter", wall.raw());
    f.write("driver/wall_meter_samples", wall.samples());
    f.write("driver/wall_meter_times", wall.times());
    f.close();  // checked: a failed final write is an error, not a rename
  }
  ap.commit();
}

DriverState read_driver(const h5::File& f, fields::Accumulator& acc, WallFluxMeter& wall) {
  DriverState d;
  h5::read_fields(f, "driver", d, driver_fields());
  const auto raw = f.read_double("driver/accumulator");
  const auto smp = f.read_double("driver/samples"), tim = f.read_double("driver/times");
  if (raw.size() != acc.raw().size() || smp.size() != acc.samples().size())
    throw IoError(
        fmt::format("'{}': the accumulator has {} sums and {} blocks, the config asks for {} and {}"
                    " (sample.bin, sample.blocks and the cell size must not change on --resume)",
                    f.path(), raw.size(), smp.size(), acc.raw().size(), acc.samples().size()));
  acc.raw() = raw;
  // the wall meter's sums (a checkpoint written before the meter existed restarts them)
  if (f.exists("driver/wall_meter")) {
    const auto wr = f.read_double("driver/wall_meter");
    const auto ws = f.read_double("driver/wall_meter_samples"),
               wt = f.read_double("driver/wall_meter_times");
    if (wr.size() != wall.raw().size() || ws.size() != wall.samples().size() ||
        wt.size() != wall.times().size())
      throw IoError(fmt::format(
          "'{}': the wall meter has {} sums, the config asks for {} (sample.wall_layer, "
          "sample.wall_segment and the wedge must not change on --resume)",
          f.path(), wr.size(), wall.raw().size()));
    wall.raw() = wr;
    wall.samples() = ws;
    wall.times() = wt;
  }
  for (std::size_t b = 0; b < smp.size(); ++b) {
    acc.add_time(static_cast<int>(b), tim[b]);
    for (double k = 0; k < smp[b]; k += 1) acc.add_sample(static_cast<int>(b));
  }
  return d;
}
}  // namespace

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
      fields::sound_speed_factor(std::min(c.inflow_volume_fraction, 0.6), c.spec.pair_law.e);
  return {{"volume_fraction", c.inflow_volume_fraction},
          {"speed_ms", c.inflow_speed_ms},
          {"temperature_inplane_m2s2", c.inflow_temperature_m2s2},
          {"alpha", c.alpha},
          {"sound_speed_ms", cs_in},
          {"mach", c.inflow_speed_ms / cs_in},
          {"plane_sigma", c.inlet_height}};
}

namespace {

// The final particle snapshot (the Fig. 1 analogue draws it).
void write_wedge_snapshot(const std::filesystem::path& out, const md::Engine& engine,
                          const WedgeConfig& c) {
  const md::SystemSpec& sp = c.spec;
  AtomicPath ap(out / "snapshot.h5");
  {
    h5::File f(ap.str(), h5::File::Mode::truncate_digest);
    f.attr("/", "format", "granshock-snapshot-1");
    f.attr("/", "time", engine.time());
    f.attr("/", "units.time_s", c.tau());
    f.attr("/", "units.sigma_m", c.units.sigma_m);
    f.attr("/", "config", c.effective_toml);
    md::write_particles(f, engine);
    f.write("box/lo", std::vector<double>{sp.box_lo.x, sp.box_lo.y, sp.box_lo.z}, 1, "sigma");
    f.write("box/hi", std::vector<double>{sp.box_hi.x, sp.box_hi.y, sp.box_hi.z}, 1, "sigma");
    f.close();  // checked: a failed final write is an error, not a rename
  }
  ap.commit();
}

// Profiles along horizontal cuts every 10 sigma below the tip, as CSV.
void write_wedge_profiles(const std::filesystem::path& out, const fields::FieldSet& fset,
                          const WedgeConfig& c) {
  const md::SystemSpec& sp = c.spec;
  std::string csv =
      "# horizontal cuts through the time-averaged fields; x, y in sigma from the wedge tip\n"
      "y,x,count,volume_fraction,ux,uy,T,T_inplane,mach\n";
  const char* cols[] = {"volume_fraction", "ux", "uy", "T", "T_inplane", "mach"};
  for (double ycut = 0.0; ycut >= sp.box_lo.y + 0.5 * c.bin; ycut -= 10.0) {
    const int j = static_cast<int>(std::floor((ycut - fset.grid.y0) / fset.grid.dy));
    if (j < 0 || j >= fset.grid.ny) continue;
    for (int i = 0; i < fset.grid.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * fset.grid.nx + i;
      csv += fmt::format("{:.6g},{:.6g},{:.6g}", fset.grid.yc(j), fset.grid.xc(i), fset.count[k]);
      for (const char* n : cols) csv += fmt::format(",{:.8g}", fset.find(n)->value[k]);
      csv += "\n";
    }
  }
  write_text_atomic(out / "profiles.csv", csv);
}

// What the run measured (summary.json): the fields' free stream, inlet and tip, the shock fit,
// the wall coefficients, the counts and the timings.
nlohmann::ordered_json wedge_summary(const WedgeConfig& c, const md::Engine& engine,
                                     const DriverState& d, const fields::FieldSet& fset,
                                     const WallFluxResult& wall_result, double rate, double loop_s,
                                     double wall_s, bool trajectory) {
  const double vu = c.vel();
  const double energy_flux_unit =
      c.units.mass_kg / (c.tau() * c.tau() * c.tau());  // m/tau^3 in W/m^2
  const double steady_time = d.steady_time, samples = d.samples, count_sum = d.count_sum;
  const std::uint64_t in0 = d.in0, out0 = d.out0, coll0 = d.coll0,
                      inflow_rejected = d.inflow_rejected;
  // ---- summary numbers from the fields
  const auto& g = fset.grid;
  auto field = [&](const char* n) { return fset.find(n)->value; };
  const auto ux = field("ux"), uy = field("uy"), nu = field("volume_fraction"),
             mach = field("mach"), cs = field("sound_speed");
  // Count-weighted mean of a field over rows [ylo, yhi] and columns with |x - apex| in [xmin,
  // xmax].
  auto band_mean = [&](const std::vector<double>& f, double ylo, double yhi, double xmax,
                       double xmin = 0.0) {
    double sum = 0, w = 0;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
        const double ax = std::abs(g.xc(i) - c.apex_x);
        if (g.yc(j) < ylo || g.yc(j) > yhi || ax > xmax || ax < xmin || std::isnan(f[k])) continue;
        sum += f[k] * fset.count[k];
        w += fset.count[k];
      }
    return w > 0 ? sum / w : std::nan("");
  };
  // the largest |u_x| over bins with enough samples; not measured (null, not 0) when
  // no bin has them (a short window)
  double max_ux = std::nan("");
  for (std::size_t k = 0; k < ux.size(); ++k)
    if (!std::isnan(ux[k]) && fset.count[k] >= std::max(50.0, 0.02 * samples))
      max_ux = std::isnan(max_ux) ? std::abs(ux[k]) : std::max(max_ux, std::abs(ux[k]));
  const md::EngineStats& st = engine.stats();
  const double max_overlap = std::max(d.max_overlap, engine.max_overlap());
  const double win_done = steady_time >= 0 ? (engine.time() - steady_time) * c.tau() : 0.0;
  nlohmann::ordered_json out = provenance("md (wedge)", c.description, c.seed);
  out["time_final"] = engine.time();
  out["time_final_s"] = engine.time() * c.tau();
  out["steady_state_time"] = steady_time;
  out["steady_state_time_s"] = steady_time * c.tau();
  out["averaging_window_s"] = win_done;
  out["samples"] = samples;
  out["particles"] = engine.count();
  out["cells"] = engine.cell_counts();
  out["particles_in_cell_mean"] = samples > 0 ? count_sum / samples : 0.0;
  out["inflow_rate"] = win_done > 0 ? (st.inserted - in0) / win_done : 0.0;
  out["outflow_rate"] =
      win_done > 0 ? (st.removed_through(md::Face::y_lower) - out0) / win_done : 0.0;
  out["inflow_rate_expected"] = rate / c.tau();
  out["rate_units"] = "particles/s";
  out["inserted_total"] = st.inserted;
  out["removed_outlet_total"] = st.removed_through(md::Face::y_lower);
  out["removed_other_total"] = st.removed - st.removed_through(md::Face::y_lower);
  out["inflow_rejected_total"] = inflow_rejected;
  out["events_total"] = st.events + st.stale_events + st.system_events;
  out["collisions_total"] = st.pair_collisions;
  out["wall_collisions_total"] = st.wall_collisions;
  out["virtual_events_total"] = st.cell_crossings + st.stale_events + st.system_events + st.grazing;
  out["cell_crossings_total"] = st.cell_crossings;
  out["collisions_in_window"] = st.pair_collisions - coll0;
  out["wall_seconds"] = wall_s;
  out["events_per_second"] =
      (st.events + st.stale_events + st.system_events) / std::max(loop_s, 1e-12);
  out["inflow"] = inflow_summary(c);
  out["gravity_ms2"] = c.g_ms2;  // the true g of the run (what a continuum of this flow takes)
  out["free_stream_acceleration_ms2"] =
      free_stream_acceleration(fset, c.apex_x, c.width, c.inlet_height, c.units.sigma_m);
  out["volume_fraction_inlet"] =
      band_mean(nu, c.inlet_height - 8, c.inlet_height - 2, 0.35 * c.width);
  out["sound_speed_inlet_ms"] =
      band_mean(cs, c.inlet_height - 8, c.inlet_height - 2, 0.35 * c.width);
  out["mach_inlet"] = band_mean(mach, c.inlet_height - 8, c.inlet_height - 2, 0.35 * c.width);
  // The free stream at the height of the tip (the shock starts at the tip: |x| > 5 sigma is
  // upstream).
  out["mach_tip"] = band_mean(mach, -3.0, 3.0, 0.35 * c.width, 5.0);
  out["sound_speed_tip_ms"] = band_mean(cs, -3.0, 3.0, 0.35 * c.width, 5.0);
  out["max_horizontal_velocity_ms"] = max_ux;
  if (std::isnan(max_ux))
    out["max_horizontal_velocity_not_measured"] =
        "no bin has 50 particle samples (and 2 % of the samples) in the window";
  // Shock angles away from the tip (rows 20..70 sigma below it), and the ideal-gas (gamma = 5/3)
  // oblique-shock angle at the upstream Mach number measured with the ideal sound speed.
  const double theta = c.half_angle_deg * std::numbers::pi / 180.0;
  const double y_lo = -std::min(70.0, 0.7 * c.wedge_height),
               y_hi = -std::min(20.0, 0.2 * c.wedge_height);
  const fields::ShockFit right = fields::locate_shock(fset, "mach_ideal", c.apex_x, y_lo, y_hi, +1);
  const fields::ShockFit left = fields::locate_shock(fset, "mach_ideal", c.apex_x, y_lo, y_hi, -1);
  const double m_up = 0.5 * (right.mach_upstream + left.mach_upstream);
  out["shock_angle_right_deg"] = right.angle * 180.0 / std::numbers::pi;
  out["shock_angle_left_deg"] = left.angle * 180.0 / std::numbers::pi;
  out["shock_fit_rows"] = right.rows + left.rows;
  out["shock_fit_rms_sigma"] = 0.5 * (right.rms + left.rms);
  out["shock_mach_upstream_ideal"] = m_up;
  out["shock_angle_ideal_gas_deg"] =
      fields::oblique_shock_beta(m_up, theta, 5.0 / 3.0) * 180.0 / std::numbers::pi;
  out["wall_heat_flux_coefficient"] = wall_result.C_w;
  out["wall_heat_flux_coefficient_stderr"] = wall_result.C_w_stderr;
  out["wall"] = wall_flux_summary(wall_result, vu, energy_flux_unit);
  out["max_overlap"] = max_overlap;
  if (!d.max_overlap_where.empty()) out["max_overlap_where"] = d.max_overlap_where;
  out["units"] = {
      {"sigma_m", c.units.sigma_m}, {"time_unit_s", c.tau()}, {"velocity_unit_m_s", vu}};
  out["outputs"] = {"summary.json",      "fields.h5",   "fields.xdmf",          "profiles.csv",
                    "wall_profiles.csv", "snapshot.h5", "config.effective.toml"};
  if (c.checkpoint_interval_s > 0) out["outputs"].push_back("checkpoint.h5");
  if (trajectory) {
    out["outputs"].push_back("trajectory.h5");
    out["trajectory"] = {{"file", "trajectory.h5"},
                         {"format", "H5MD 1.1"},
                         {"frames", d.trajectory_frames},
                         {"interval_s", c.trajectory_interval_s}};
  }
  null_non_finite(out);  // NaN is not JSON: write null
  return out;
}

// The MD wedge run's driver: the inflow, the steady-state test, the window's samples (particles
// into the fields accumulator and the wedge's wall meter, pair virials and wedge impacts from the
// collision observer), progress and checkpoints, as events of the engine. `d` is what a
// checkpoint keeps beyond the engine's state.
class WedgeRun {
 public:
  WedgeRun(const WedgeConfig& c, const WedgeRunOptions& opt)
      : c_(c),
        opt_(opt),
        rate_(inflow_rate(c)),
        sampler_(inflow_sampler(c)),
        acc_(wedge_accumulator(c)),
        wedge_slot_(static_cast<std::int32_t>(wedge_obstacle_index(c.spec))),
        wall_(make_wall_meter(c, wedge_slot_)),
        check_dt_(steady_check_interval(c)),
        warmup_max_(c.to_tau(c.warmup_time_s)),
        window_(c.to_tau(c.window_s)),
        dt_sample_(c.to_tau(c.sample_interval_s)),
        ckpt_(opt.out / "checkpoint.h5"),
        progress_(!opt.quiet && c.progress) {}
  WedgeRun(const WedgeRun&) = delete;
  WedgeRun& operator=(const WedgeRun&) = delete;

  /// The start: a fresh run's first arrival, or the checkpoint's engine and driver state.
  md::LoadedState start() {
    md::LoadedState L;
    if (opt_.resume) {
      require_checkpoint(ckpt_);
      h5::File f(ckpt_.string(), h5::File::Mode::read);
      L = md::read_state(f, true);
      d_ = read_driver(f, acc_, wall_);
    } else {
      Rng first(RngPurpose::inflow, c_.seed, ~0ULL);
      d_.inflow_next = next_arrival(first);
    }
    return L;
  }

  /// The driver's events on the engine.
  void attach(md::Engine& engine) {
    // Inflow: a Poisson stream, event k drawing from its own keyed stream (restartable from k).
    engine.add_event(d_.inflow_next, [this](md::Engine& e) { return inflow(e); });
    engine.add_collision_observer(
        [this](const md::Engine& e, const md::CollisionRecord& r) { observe(e, r); });
    // Steady state: the particle count and the outflux settle. Checked every transit time.
    engine.add_periodic(
        check_dt_, check_dt_, [this](md::Engine& e) { check(e); }, d_.check_k);
    const double progress_dt = check_dt_ / 8;
    // progress in simulated time and, through the heartbeat, in wall time (slow simulated time)
    engine.add_periodic(
        opt_.resume ? progress_dt * (std::floor(engine.time() / progress_dt) + 1) : 0.0,
        progress_dt, [this](md::Engine& e) { report(e); });
    engine.set_heartbeat([this](md::Engine& e) { report(e); });
    t_start_ = engine.time();
    events_start_ = double(engine.stats().events + engine.stats().stale_events);
    if (c_.checkpoint_interval_s > 0) {
      const double cdt = c_.to_tau(c_.checkpoint_interval_s);
      engine.add_periodic(
          cdt, cdt,
          [this](md::Engine& e) {
            ++d_.checkpoint_k;
            e.compact_and_resync();
            write_wedge_checkpoint(ckpt_, e, c_, d_, acc_, wall_);
          },
          d_.checkpoint_k);
    }
    if (opt_.resume && d_.steady_time >= 0)
      engine.add_periodic(
          d_.steady_time, dt_sample_, [this](md::Engine& e) { sample(e); }, d_.sample_k);
  }

  bool finished() const { return d_.finished; }
  double horizon() const { return warmup_max_ + window_; }
  double end_time() const { return warmup_max_ + window_ + 2 * check_dt_; }
  void finish_progress() { progress_.finish(); }
  /// With checkpoints, the final one: the run's end state, marked finished (a later resume is a
  /// no-op).
  void final_checkpoint(md::Engine& engine) {
    if (!(c_.checkpoint_interval_s > 0)) return;
    d_.finished = true;
    write_wedge_checkpoint(ckpt_, engine, c_, d_, acc_, wall_);
  }
  DriverState& driver() { return d_; }
  const fields::Accumulator& accumulator() const { return acc_; }
  const WallFluxMeter& wall() const { return wall_; }
  double rate() const { return rate_; }

 private:
  // the wedge's faces: vertices tip, lower left, lower right (md::make_wedge)
  static WallFluxMeter make_wall_meter(const WedgeConfig& c, std::int32_t slot) {
    const md::SystemSpec& sp = c.spec;
    WallFluxSpec wspec;
    wspec.segment = c.wall_segment;
    wspec.layer = c.wall_layer;
    wspec.depth = c.gap;
    wspec.radius = 0.5 * sp.diameter;
    wspec.mass = sp.mass;
    wspec.blocks = c.blocks;
    return WallFluxMeter(std::get<md::Prism2D>(sp.obstacles[slot]),
                         {{"left", false, true}, {"base", false, false}, {"right", true, true}},
                         wspec);
  }
  double next_arrival(Rng& rng) const { return -std::log(1.0 - rng.uniform()) / rate_; }
  int block_of(double t) const {
    return std::clamp(static_cast<int>((t - d_.steady_time) / window_ * c_.blocks), 0,
                      c_.blocks - 1);
  }

  double inflow(md::Engine& e) {
    Rng rng(RngPurpose::inflow, c_.seed, d_.inflow_k++);
    md::ParticleState p = sampler_.velocity(rng);
    bool placed = false;
    for (int attempt = 0; attempt < 20 && !placed; ++attempt) {
      p.r = sampler_.position(rng);
      if (e.can_insert(p.r)) placed = true;
    }
    if (placed) {
      p.id = e.stats().inserted;
      e.insert(p);
    } else {
      ++d_.inflow_rejected;
    }
    d_.inflow_next = e.time() + next_arrival(rng);
    return d_.inflow_next;
  }

  // in the window: wedge impacts into the wall meter, pair virials into the accumulator
  void observe(const md::Engine& e, const md::CollisionRecord& r) {
    if (d_.steady_time < 0) return;
    if (r.kind == md::EventKind::wall && r.j == wedge_slot_) {
      const md::ParticleState p = e.state(r.i);  // after the collision
      const Vec3 contact = p.r - r.r_ij;         // r_ij = r_i - contact point for walls
      const Vec3 before = p.v - r.impulse / c_.spec.mass;
      const double translational = 0.5 * c_.spec.mass * (dot(before, before) - dot(p.v, p.v));
      wall_.add_collision(block_of(e.time()), contact.x, contact.y, r.energy_loss, translational,
                          r.impulse);
      return;
    }
    if (r.kind != md::EventKind::pair) return;
    const Vec3 mid = e.state(r.i).r - 0.5 * r.r_ij;
    acc_.add_collision(block_of(e.time()), mid.x, mid.y, dot(r.r_ij, r.impulse));
  }

  void sample(md::Engine& e) {
    ++d_.sample_k;
    if (e.time() >= d_.steady_time + window_) {
      e.stop();
      return;
    }
    const int b = block_of(e.time());
    acc_.add_sample(b);
    acc_.add_time(b, dt_sample_);
    wall_.add_sample(b);
    wall_.add_time(b, dt_sample_);
    d_.samples += 1;
    d_.count_sum += static_cast<double>(e.count());
    for (std::size_t k = 0; k < e.capacity(); ++k) {
      const auto i = static_cast<std::int32_t>(k);
      if (!e.active(i)) continue;
      const Vec3 r = e.position_at(i, e.time()), v = e.velocity_at(i, e.time());
      acc_.add_particle(b, r.x, r.y, v);
      wall_.add_particle(b, r.x, r.y, v);
    }
    if (opt_.on_sample) opt_.on_sample(e, (e.time() - d_.steady_time) * c_.tau());
  }

  // the overlap audit every transit; until steady, the steady-state test, which opens the window
  void check(md::Engine& e) {
    ++d_.check_k;
    const double overlap = e.max_overlap();  // audit: particles, plates, wedge
    if (overlap > d_.max_overlap) {
      d_.max_overlap = overlap;
      d_.max_overlap_where = e.describe_max_overlap();  // where, for whoever debugs it
    }
    if (d_.steady_time >= 0) return;
    const double n = static_cast<double>(e.count());
    const std::uint64_t out = e.stats().removed_through(md::Face::y_lower);
    const double out_rate = (out - d_.last_out) / check_dt_;
    const bool settled =
        flow_settled(n, d_.last_count, out_rate, d_.last_out_rate, check_dt_, c_.steady_tolerance);
    d_.last_count = n;
    d_.last_out = out;
    d_.last_out_rate = out_rate;
    if (settled || e.time() + check_dt_ > warmup_max_) {
      d_.steady_time = e.time();
      d_.in0 = e.stats().inserted;
      d_.out0 = out;
      d_.coll0 = e.stats().pair_collisions;
      e.add_periodic(d_.steady_time, dt_sample_, [this](md::Engine& en) { sample(en); });
    }
  }

  void report(md::Engine& e) {
    // the run ends a window after the steady state; while warming up, at the latest a window
    // after the longest warm-up (the ETA then counts to that latest end)
    const double end = (d_.steady_time < 0 ? warmup_max_ : d_.steady_time) + window_;
    const double f = e.time() / std::max(end, 1e-9);
    progress_.update(
        std::min(f, 1.0),
        fmt::format("t = {:.2f} s, {} particles, {:.3g} events/s{}", e.time() * c_.tau(), e.count(),
                    (double(e.stats().events + e.stats().stale_events) - events_start_) /
                        std::max(progress_.elapsed(), 1e-9),
                    d_.steady_time < 0 ? " (warming up)" : ""),
        t_start_ / std::max(end, 1e-9));
  }

  const WedgeConfig& c_;
  const WedgeRunOptions& opt_;
  const double rate_;  // particles per tau
  const InflowSampler sampler_;
  fields::Accumulator acc_;
  const std::int32_t wedge_slot_;
  WallFluxMeter wall_;
  const double check_dt_, warmup_max_, window_, dt_sample_;
  double t_start_ = 0;       ///< simulated time when this process began (a resume's checkpoint)
  double events_start_ = 0;  ///< the engine's events then
  const std::filesystem::path ckpt_;
  Progress progress_;
  DriverState d_;
};

}  // namespace

// The MD wedge run in four stages: 1. the run directory (a resume must match the checkpoint's
// config); 2. the engine and the driver's events (WedgeRun), fresh or from the checkpoint; 3. the
// run (docs/architecture.md's MD loop); 4. fields.h5, snapshot, profiles, wall profiles and
// summary.json.
nlohmann::json run_wedge(const WedgeConfig& c, const WedgeRunOptions& opt) {
  namespace fs = std::filesystem;
  const auto wall_start = std::chrono::steady_clock::now();
  // 1. the run directory
  fs::create_directories(opt.out);
  const fs::path ckpt = opt.out / "checkpoint.h5";
  if (opt.resume && fs::exists(ckpt))
    // the averages so far were taken with the checkpoint's physics, sampling and window (its
    // blocks are fractions of the window): none of that may change
    check_resume_config(
        h5::File(ckpt.string(), h5::File::Mode::read).read_attr_string("/", "config"),
        c.effective_toml, {"meta.*", "run.checkpoint_interval", "run.progress"}, ckpt.string());
  write_text_atomic(opt.out / "config.effective.toml", c.effective_toml);
  // 2. the engine and the driver
  WedgeRun run(c, opt);
  const md::LoadedState L = run.start();
  md::Engine engine(c.spec, L.particles, L.time);
  if (opt.resume) md::restore_engine(engine, L);
  run.attach(engine);
  if (opt.resume && run.finished() && fs::exists(opt.out / "summary.json")) {
    // a finished run stays as it is: a resume would rewrite its outputs
    report_complete(opt.quiet, "run", opt.out,
                    fmt::format("{:.3g} s averaged", run.driver().samples * c.sample_interval_s));
    return nlohmann::json::parse(read_text(opt.out / "summary.json"));
  }
  DriverState& d = run.driver();
  std::unique_ptr<md::TrajectoryWriter> traj;
  if (c.trajectory_interval_s > 0)
    traj = md::attach_trajectory(engine, opt.out,
                                 {kVersion, c.effective_toml, c.units.sigma_m, c.tau(),
                                  c.units.mass_kg, c.to_tau(c.trajectory_interval_s)},
                                 run.horizon(), opt.resume, d.trajectory_frames, d.trajectory_step,
                                 "output.trajectory_interval");
  // 3. the run
  const auto loop_start = std::chrono::steady_clock::now();
  engine.run_until(run.end_time());
  const double loop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
  run.finish_progress();
  if (traj) traj->close();  // checked
  run.final_checkpoint(engine);
  // 4. the outputs
  const fields::FinalizeParams fp = wedge_finalize_params(c);
  const fields::Accumulator& acc = run.accumulator();
  fields::FieldSet fset = acc.finalize(fp);
  fields::add_knudsen_fields(fset, {c.units.sigma_m, c.spec.pair_law.e});
  fields::write_fields((opt.out / "fields.h5").string(), fset, c.effective_toml,
                       provenance_text(fmt::format("md wedge, seed {}", c.seed)),
                       d.samples * c.sample_interval_s, d.samples,
                       fields::WriteExtras{{}, &acc, &fp, wedge_geometry_attrs(c)});
  write_wedge_snapshot(opt.out, engine, c);
  write_wedge_profiles(opt.out, fset, c);
  // The wall coefficients measured from this run (the paper's C_w = 0.2 came from its MD this way).
  const WallFluxResult wall_result = run.wall().result();
  const double energy_flux_unit =
      c.units.mass_kg / (c.tau() * c.tau() * c.tau());  // m/tau^3 in W/m^2
  write_text_atomic(opt.out / "wall_profiles.csv",
                    wall_flux_csv(wall_result, c.vel(), energy_flux_unit));
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const nlohmann::ordered_json out =
      wedge_summary(c, engine, d, fset, wall_result, run.rate(), loop_s, wall_s, traj != nullptr);
  write_text_atomic(opt.out / "summary.json", out.dump(2) + "\n");
  return nlohmann::json::parse(out.dump());
}

}  // namespace granshock::wedge
