// SPDX-License-Identifier: MIT
#include "drivers/md_wedge.hpp"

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
#include "analysis/wedge_analysis.hpp"
#include "setups/wedge/wall_flux.hpp"

namespace granshock::wedge {

namespace {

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
    f.write("driver/wall_meter_vertices", wall.vertex_raw());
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
    // the vertices' sums; a checkpoint written before they existed booked them on the faces
    if (!f.exists("driver/wall_meter_vertices"))
      throw IoError(fmt::format(
          "'{}': a checkpoint of an older granshock, whose wall meter booked the vertices' "
          "contacts on the faces; start the run afresh (--force)",
          f.path()));
    const auto wv = f.read_double("driver/wall_meter_vertices");
    if (wv.size() != wall.vertex_raw().size())
      throw IoError(fmt::format("'{}': the wall meter has {} vertex sums, the wedge needs {}",
                                f.path(), wv.size(), wall.vertex_raw().size()));
    wall.vertex_raw() = wv;
  }
  for (std::size_t b = 0; b < smp.size(); ++b) {
    acc.add_time(static_cast<int>(b), tim[b]);
    for (double k = 0; k < smp[b]; k += 1) acc.add_sample(static_cast<int>(b));
  }
  return d;
}
}  // namespace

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
  write_csv_atomic(out / "profiles.csv", csv);
}

constexpr const char* kMachInletDefinition =
    "the measured free-stream Mach number (|u| / dense sound speed, from fields.h5) 2-8 sigma "
    "below the injection plane, |x - apex| < 0.35 width; inflow.mach is the injected one";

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
  out["mach_inlet_definition"] = kMachInletDefinition;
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
namespace {
WedgeResult wedge_result(nlohmann::json s) {
  WedgeResult r;
  r.averaging_window_s = number_of(s, "averaging_window_s");
  r.steady_state_time_s = number_of(s, "steady_state_time_s");
  r.particles_in_cell_mean = number_of(s, "particles_in_cell_mean");
  r.mach_inlet = number_of(s, "mach_inlet");
  r.mach_tip = number_of(s, "mach_tip");
  r.free_stream_acceleration_ms2 = number_of(s, "free_stream_acceleration_ms2");
  r.max_horizontal_velocity_ms = number_of(s, "max_horizontal_velocity_ms");
  r.inflow_rate = number_of(s, "inflow_rate");
  r.outflow_rate = number_of(s, "outflow_rate");
  r.events_per_second = number_of(s, "events_per_second");
  r.summary = std::move(s);
  return r;
}
}  // namespace

WedgeResult run_wedge(const WedgeConfig& c, const WedgeRunOptions& opt) {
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
    return wedge_result(nlohmann::json::parse(read_text(opt.out / "summary.json")));
  }
  DriverState& d = run.driver();
  std::unique_ptr<md::TrajectoryWriter> traj;
  if (c.trajectory_interval_s > 0)
    traj = md::attach_trajectory(engine, opt.out,
                                 {kVersion, c.effective_toml, c.units.sigma_m, c.tau(),
                                  c.units.mass_kg, c.to_tau(c.trajectory_interval_s)},
                                 run.horizon(), opt.resume, d.trajectory_frames, d.trajectory_step,
                                 "output.trajectory_interval");
  // 3. the run; a resume from the end-of-run checkpoint (killed while writing the outputs) has
  // simulated everything already: running on would add the next sample
  const bool at_end = opt.resume && run.finished();
  const auto loop_start = std::chrono::steady_clock::now();
  if (!at_end) engine.run_until(run.end_time());
  const double loop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
  run.finish_progress();
  if (traj) traj->close();  // checked
  if (!at_end) run.final_checkpoint(engine);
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
  write_csv_atomic(opt.out / "wall_profiles.csv",
                   wall_flux_csv(wall_result, c.vel(), energy_flux_unit));
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const nlohmann::ordered_json out =
      wedge_summary(c, engine, d, fset, wall_result, run.rate(), loop_s, wall_s, traj != nullptr);
  write_summary(opt.out, out.dump(2) + "\n");
  return wedge_result(nlohmann::json::parse(out.dump()));
}

}  // namespace granshock::wedge
