// SPDX-License-Identifier: MIT
#include "md/run.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/provenance.hpp"
#include "core/run_dir.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/io.hpp"
#include "core/progress.hpp"
#include "granshock/version.hpp"
#include "md/engine.hpp"
#include "md/init.hpp"
#include "md/state_io.hpp"
#include "grains/kinetic_theory.hpp"
#include "md/trajectory.hpp"

namespace granshock::md {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {
// A thermo row audits all pairs for overlaps when the run has passed another this many
// collisions per particle since the previous row (see ThermoLog::sample).
constexpr double kOverlapAuditSpacing = 50.0;

constexpr const char* kThermoHeader =
    "time,collisions_per_particle,T_trans,T_rot,Z_interval,energy_mechanical,energy_dissipated,"
    "energy_balance,max_overlap,virial_cumulative,virial_time";

std::string thermo_csv(const std::vector<ThermoRow>& rows) {
  std::string s = std::string(
                      "# units: time [tau], T [m sigma^2/tau^2], energies [m sigma^2/tau^2], "
                      "overlap [sigma]\n") +
                  kThermoHeader + "\n";
  for (const auto& r : rows)
    s += fmt::format(
        "{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
        r.time, r.cpp, r.T_trans, r.T_rot, r.Z_interval, r.energy, r.dissipated, r.balance,
        r.overlap, r.virial, r.virial_time);
  return s;
}

void write_header(h5::File& f, const Engine& e, const MdConfig& cfg, const std::string& format) {
  f.attr("/", "format", format);
  f.attr("/", "granshock_version", provenance_text());
  f.attr("/", "time", e.time());
  f.attr("/", "time_unit", "tau (reduced; see units.time_s)");
  f.attr("/", "units.time_s", cfg.units.time_unit());
  f.attr("/", "units.sigma_m", cfg.units.sigma_m);
  f.attr("/", "particles", static_cast<std::int64_t>(e.count()));
  f.attr("/", "diameter", e.spec().diameter);
  f.attr("/", "config", cfg.effective_toml);
  const Vec3 lo = e.spec().box_lo, hi = e.spec().box_hi;
  f.write("box/lo", std::vector<double>{lo.x, lo.y, lo.z}, 1, "sigma");
  f.write("box/hi", std::vector<double>{hi.x, hi.y, hi.z}, 1, "sigma");
}

struct Schedule {  // how many times each system event has fired (restored on resume)
  double origin =
      0;  ///< the simulated time the run started from (a snapshot's, or 0): the events' grid
  std::int64_t thermo_k = 0, checkpoint_k = 0,
               progress_k = -1;  ///< progress_k -1: not recorded (older checkpoints)
  std::int64_t trajectory_frames = 0,
               trajectory_step = -1;  ///< frames written; the next frame's step (-1: none yet)
};

void write_checkpoint(const fs::path& path, const Engine& e, const MdConfig& cfg,
                      const std::vector<ThermoRow>& rows, const Schedule& sch) {
  AtomicPath ap(path);
  {
    h5::File f(ap.str(), h5::File::Mode::truncate_digest);
    write_header(f, e, cfg, "granshock-checkpoint-1");
    write_particles(f, e);
    write_engine_stats(f, e.stats());
    f.attr("engine", "thermo_k", sch.thermo_k);
    f.attr("engine", "checkpoint_k", sch.checkpoint_k);
    f.attr("engine", "progress_k", sch.progress_k);
    f.attr("engine", "schedule_origin", sch.origin);
    f.attr("engine", "trajectory_frames", sch.trajectory_frames);
    f.attr("engine", "trajectory_step", sch.trajectory_step);
    std::vector<double> t;
    for (const auto& r : rows)
      for (double x : {r.time, r.cpp, r.T_trans, r.T_rot, r.Z_interval, r.energy, r.dissipated,
                       r.balance, r.overlap, r.virial, r.virial_time})
        t.push_back(x);
    f.write("thermo", t, 11);
    f.attr("thermo", "columns", kThermoHeader);
    f.close();  // checked: a failed final write is an error, not a rename
  }
  ap.commit();
}

struct Loaded : LoadedState {
  std::vector<ThermoRow> rows;
  Schedule sch;
};

// A checkpoint (need_checkpoint: a resume) or a start state: a snapshot, or a checkpoint used as
// one, read with the snapshot rules of load_snapshot (its digest, initial.allow_modified); a
// checkpoint's schedule and thermo rows follow in both cases.
Loaded load_state(const fs::path& path, bool need_checkpoint, bool allow_modified = false) {
  Loaded L;
  static_cast<LoadedState&>(L) =
      need_checkpoint ? read_state(h5::File(path.string(), h5::File::Mode::read), true)
                      : load_snapshot(path.string(), allow_modified);
  if (!L.full) return L;
  // the digest was checked above (or skipped, as the user asked)
  const h5::File f(path.string(), h5::File::Mode::read_unverified);
  L.sch.thermo_k = f.read_attr_int64("engine", "thermo_k");
  L.sch.checkpoint_k = f.read_attr_int64("engine", "checkpoint_k");
  if (f.has_attr(
          "engine",
          "progress_k")) {  // checkpoints from before the schedule's origin was kept have neither
    L.sch.progress_k = f.read_attr_int64("engine", "progress_k");
    L.sch.origin = f.read_attr_double("engine", "schedule_origin");
  }
  if (f.has_attr("engine",
                 "trajectory_frames")) {  // checkpoints from before trajectories have none
    L.sch.trajectory_frames = f.read_attr_int64("engine", "trajectory_frames");
    L.sch.trajectory_step = f.read_attr_int64("engine", "trajectory_step");
  }
  const auto t = f.read_double("thermo", 11);
  for (std::size_t k = 0; k + 11 <= t.size(); k += 11)
    L.rows.push_back({t[k], t[k + 1], t[k + 2], t[k + 3], t[k + 4], t[k + 5], t[k + 6], t[k + 7],
                      t[k + 8], t[k + 9], t[k + 10]});
  return L;
}

double auto_duration(const MdConfig& cfg) {
  if (std::isfinite(cfg.run.end_time)) return cfg.run.end_time;
  // Collision-limited: estimate the duration from the Enskog rate at the initial state.
  const double T = std::max(cfg.initial.temperature, 1e-300);
  const double gamma =
      grains::enskog_rate(cfg.packing_fraction, grains::g0_cs(cfg.packing_fraction), T,
                          cfg.spec.mass, cfg.spec.diameter);
  const double d = cfg.run.collisions_per_particle / gamma;
  return std::isfinite(d) && d > 0 ? d : 1.0;
}

}  // namespace

Temperatures temperatures(const Engine& e) {
  Temperatures t;
  const std::size_t n = e.count();
  if (n == 0) return t;
  Vec3 sum;
  for (std::size_t s = 0; s < e.capacity(); ++s)
    if (e.active(static_cast<std::int32_t>(s)))
      sum += e.velocity_at(static_cast<std::int32_t>(s), e.time());
  t.mean_v = sum / static_cast<double>(n);
  double s2 = 0, w2 = 0;
  for (std::size_t s = 0; s < e.capacity(); ++s) {
    const auto i = static_cast<std::int32_t>(s);
    if (!e.active(i)) continue;
    s2 += norm2(e.velocity_at(i, e.time()) - t.mean_v);
    w2 += norm2(e.state(i).w);
  }
  t.trans = e.spec().mass * s2 / (3.0 * static_cast<double>(n));
  t.rot = e.inertia() * w2 / (3.0 * static_cast<double>(n));
  return t;
}

ZEstimate compressibility(const std::vector<ThermoRow>& rows, std::size_t n, int blocks) {
  struct Interval {
    double dv, tdt;
  };
  std::vector<Interval> iv;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double dt = rows[k].virial_time - rows[k - 1].virial_time;
    if (!(dt > 0)) continue;
    iv.push_back(
        {rows[k].virial - rows[k - 1].virial, 0.5 * (rows[k].T_trans + rows[k - 1].T_trans) * dt});
  }
  ZEstimate z;
  if (iv.empty() || n == 0) return z;
  auto zof = [&](std::size_t a, std::size_t b) {
    double dv = 0, tdt = 0;
    for (std::size_t k = a; k < b; ++k) {
      dv += iv[k].dv;
      tdt += iv[k].tdt;
    }
    return 1.0 + dv / (3.0 * static_cast<double>(n) * tdt);
  };
  z.z = zof(0, iv.size());
  const int B = static_cast<int>(std::min<std::size_t>(blocks, iv.size()));
  z.blocks = B;
  if (B >= 2) {
    std::vector<double> zb;
    for (int b = 0; b < B; ++b) zb.push_back(zof(iv.size() * b / B, iv.size() * (b + 1) / B));
    double m = 0, s2 = 0;
    for (double x : zb) m += x / B;
    for (double x : zb) s2 += (x - m) * (x - m);
    z.stderr_ = std::sqrt(s2 / (B - 1) / B);
  }
  return z;
}

std::vector<ThermoRow> read_thermo(const fs::path& csv) {
  std::istringstream in(read_text(csv));
  std::string line;
  std::vector<ThermoRow> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    ThermoRow r{};
    double* f[] = {&r.time,       &r.cpp,     &r.T_trans, &r.T_rot,  &r.Z_interval, &r.energy,
                   &r.dissipated, &r.balance, &r.overlap, &r.virial, &r.virial_time};
    std::istringstream ls(line);
    std::string cell;
    int k = 0;
    while (std::getline(ls, cell, ',') && k < 11) *f[k++] = std::stod(cell);
    if (k != 11) throw IoError(fmt::format("'{}': malformed row '{}'", csv.string(), line));
    rows.push_back(r);
  }
  return rows;
}

void write_snapshot(const fs::path& path, const Engine& engine, const MdConfig& cfg) {
  AtomicPath ap(path);
  {
    h5::File f(ap.str(), h5::File::Mode::truncate_digest);
    write_header(f, engine, cfg, "granshock-snapshot-1");
    write_particles(f, engine);
    f.close();  // checked: a failed final write is an error, not a rename
  }
  ap.commit();
}

namespace {

// ---- the stages of run_md ------------------------------------------------------------------

// Stage 1: the state to start from: the checkpoint (a resume, whose config may differ only in
// the stopping rule and the bookkeeping), a snapshot, or the config's initial particles.
Loaded start_state(const MdConfig& cfg, const RunOptions& opt, const fs::path& ckpt) {
  Loaded L;
  if (opt.resume) {
    require_checkpoint(ckpt);
    // only the stopping rule and the bookkeeping may change: anything else would continue
    // another system (particles.count = 500 squeezed 4000 particles into 1/8)
    check_resume_config(
        h5::File(ckpt.string(), h5::File::Mode::read).read_attr_string("/", "config"),
        cfg.effective_toml,
        {"meta.*", "run.end_time", "run.collisions_per_particle", "run.checkpoint_interval",
         "run.progress"},
        ckpt.string());
    L = load_state(ckpt, true);
  } else if (cfg.initial.lattice == InitialParams::Lattice::snapshot) {
    L = load_state(cfg.initial.snapshot, false, cfg.initial.allow_modified);
  } else {
    L.particles = initial_particles(cfg);
  }
  return L;
}

// A given start must be a hard-sphere state (positions 0.5 sigma apart, or a
// snapshot of another box, were accepted and ran with overlapping pairs).
void check_hard_sphere_start(const Engine& engine, const MdConfig& cfg, const RunOptions& opt) {
  if (opt.resume || (cfg.initial.lattice != InitialParams::Lattice::listed &&
                     cfg.initial.lattice != InitialParams::Lattice::snapshot))
    return;
  const double overlap = engine.max_overlap();
  if (overlap > 1e-9)
    throw ConfigError(fmt::format(
        "initial.{}: the initial particles overlap (each other or a wall) by up to {:.3g} "
        "sigma; a hard-sphere start needs every pair at least one diameter apart",
        cfg.initial.lattice == InitialParams::Lattice::listed ? "positions" : "snapshot", overlap));
}

// The simulation has reached its end (time or collisions): true for the end-of-run checkpoint.
bool reached_end(const Engine& engine, const MdConfig& cfg) {
  const double N = static_cast<double>(engine.count());
  const bool by_time = std::isfinite(cfg.run.end_time) && engine.time() >= cfg.run.end_time;
  const bool by_collisions = std::isfinite(cfg.run.collisions_per_particle) &&
                             static_cast<double>(engine.stats().pair_collisions) >=
                                 std::ceil(cfg.run.collisions_per_particle * N / 2.0);
  return by_time || by_collisions;
}

// A finished run stays as it is (each resume advanced it by one collision and
// rewrote every output): true when a resume finds the run complete.
bool already_complete(const Engine& engine, const MdConfig& cfg, const RunOptions& opt) {
  if (!opt.resume || !fs::exists(opt.out / "summary.json")) return false;
  const bool done = reached_end(engine, cfg);
  if (done)
    report_complete(opt.quiet, "run", opt.out,
                    fmt::format("t = {:.6g} tau, {} collisions", engine.time(),
                                engine.stats().pair_collisions));
  return done;
}

// Stage 2: the thermo table and the audits over it (energy balance, overlaps); a resume
// continues the rows it restored, so the audits cover the whole run.
struct ThermoLog {
  const MdConfig& cfg;
  std::size_t N;
  std::vector<ThermoRow> rows;
  double E0 = 0, max_overlap = 0, max_balance_error = 0;

  ThermoLog(const MdConfig& c, std::size_t n, std::vector<ThermoRow> restored, double e0)
      : cfg(c), N(n), rows(std::move(restored)), E0(e0) {
    for (const ThermoRow& r : rows) {
      max_overlap = std::max(max_overlap, r.overlap);
      max_balance_error =
          std::max(max_balance_error, std::abs(r.balance - E0) / std::max(std::abs(E0), 1e-300));
    }
  }

  void sample(Engine& e) {
    const EngineStats& st = e.stats();
    const Temperatures T = temperatures(e);
    ThermoRow r{};
    r.time = e.time();
    r.cpp = N ? 2.0 * st.pair_collisions / static_cast<double>(N) : 0.0;
    r.T_trans = T.trans;
    r.T_rot = T.rot;
    r.virial = st.virial_sum;
    r.virial_time = st.virial_on ? e.time() - st.virial_start_time : 0.0;
    r.Z_interval = std::numeric_limits<double>::quiet_NaN();
    if (!rows.empty() && r.virial_time > rows.back().virial_time && N)
      r.Z_interval = 1.0 + (r.virial - rows.back().virial) /
                               (3.0 * N * 0.5 * (r.T_trans + rows.back().T_trans) *
                                (r.virial_time - rows.back().virial_time));
    r.energy = e.mechanical_energy();
    r.dissipated = st.dissipated;
    r.balance = r.energy + st.dissipated - st.wall_work + st.removed_energy - st.inserted_energy;
    // The overlap audit is incremental: every pair and wall collision checks its own contact
    // distance (Engine::take_overlap_seen), and the all-pairs scan, O(N) and as costly as N
    // predictions (it took 15 % of a phi 0.2 box run at every row), runs at the first row, at
    // every checkpoint and whenever the run has passed another kOverlapAuditSpacing collisions
    // per particle since the previous row. A function of the rows and the checkpoint grid alone
    // (the seen value is checkpointed), so a resumed run writes the same table; the summary's
    // max_overlap adds a last full audit at the end.
    const bool audit = rows.empty() || std::floor(r.cpp / kOverlapAuditSpacing) >
                                           std::floor(rows.back().cpp / kOverlapAuditSpacing);
    if (audit) e.audit_overlaps();
    r.overlap = e.take_overlap_seen();
    max_overlap = std::max(max_overlap, r.overlap);
    const double scale = std::max(std::abs(E0), 1e-300);
    max_balance_error = std::max(max_balance_error, std::abs(r.balance - E0) / scale);
    rows.push_back(r);
    // a collision-limited run whose collisions stopped (everything at rest) would add rows forever
    if (rows.size() > 2000000)
      throw SimulationError(
          fmt::format("2e6 thermo rows written by t = {:.6g} tau with {} of the {} pair collisions "
                      "asked for: the run is not approaching its end (particles at rest?)",
                      e.time(), st.pair_collisions, cfg.run.collisions_per_particle * N / 2.0));
  }
};

// The thermo interval, with the limits on the number of rows and checkpoints a run may ask for.
double checked_thermo_interval(const MdConfig& cfg, double duration) {
  const double thermo_dt = cfg.run.thermo_interval > 0 ? cfg.run.thermo_interval : duration / 200.0;
  if (cfg.run.checkpoint_interval > 0 && duration / cfg.run.checkpoint_interval > 1e5)
    throw ConfigError(fmt::format(
        "run.checkpoint_interval: at most 1e5 checkpoints over the run's estimated {:.4g} "
        "tau (0 for none), found {} tau",
        duration, cfg.run.checkpoint_interval));
  if (duration / thermo_dt > 1e6)
    throw ConfigError(fmt::format(
        "run.thermo_interval: at most 1e6 thermo rows over the run's estimated {:.4g} tau "
        "(an interval of at least {:.3g} tau, or 0 for duration / 200), found {} tau",
        duration, duration / 1e6, thermo_dt));
  return thermo_dt;
}

std::uint64_t total_events(const EngineStats& x) {
  return x.events + x.stale_events + x.system_events;
}

// What the loop measured, for the summary.
struct LoopMeasure {
  std::uint64_t events0 = 0, coll0 = 0;  ///< counters when this run (or resume) started
  double loop_seconds = 0, wall_seconds = 0;
};

// Inelastic collapse in a periodic box without gravity: the clock creeps on (so the stall
// watchdog never fires) while clusters collide ever faster with ever smaller relative speeds and
// the collision budget runs out in a tiny time. Its mark is a run-average collision rate per
// particle far above Enskog's at the hottest temperature the run had (the rate at the initial
// kinetic energy per particle, or at the final T if higher): a cooling gas, clustered or not,
// collides more slowly than that. Returns the check for the summary; `warning` is set when the
// ratio exceeds 10 after at least 10 collisions per particle.
ordered_json collapse_check(const Engine& engine, const MdConfig& cfg, const ThermoLog& log,
                            double T_final, double phi, std::string& warning) {
  const SystemSpec& sp = engine.spec();
  const std::size_t N = log.N;
  const double t = engine.time(), per_particle = N ? 2.0 * engine.stats().pair_collisions / N : 0;
  if (!(sp.periodic[0] && sp.periodic[1] && sp.periodic[2]) || norm(sp.gravity) > 0 || N < 2 ||
      !(t > 0) || !(log.E0 > 0))
    return nullptr;  // not a homogeneous box: Enskog's rate is no reference
  const double T_ref = std::max(T_final, 2.0 * log.E0 / (3.0 * double(N)));
  const double rate = per_particle / t;
  const double ref =
      grains::enskog_rate(phi, grains::g0_hg(phi), T_ref, cfg.spec.mass, cfg.spec.diameter);
  const double ratio = rate / ref;
  constexpr double kCollapseRatio = 10.0;
  const bool suspected = per_particle >= 10 && ratio > kCollapseRatio;
  if (suspected)
    warning = fmt::format(
        "inelastic collapse suspected: {:.3g} collisions per particle per tau over the run, {:.3g} "
        "times Enskog's rate at T = {:.3g} (the hottest the run was): the collision budget was "
        "spent on ever faster, ever weaker collisions in {:.3g} tau. Switch on the TC model "
        "(collision.tc_time > 0) or use restitution_law = \"bizon\"",
        rate, ratio, T_ref, t);
  return {{"collision_rate_mean", rate},
          {"enskog_rate_at_hottest_T", ref},
          {"ratio", ratio},
          {"threshold", kCollapseRatio},
          {"suspected", suspected}};
}

// Stage 5: summary.json's content.
ordered_json md_summary(const Engine& engine, const MdConfig& cfg, const RunOptions& opt,
                        const ThermoLog& log, const LoopMeasure& m, const Schedule& sch,
                        bool trajectory) {
  const std::size_t N = log.N;
  const EngineStats& st = engine.stats();
  const Temperatures T = temperatures(engine);
  const ZEstimate z = compressibility(log.rows, N);
  const double phi = cfg.packing_fraction;
  ordered_json s = provenance("md", cfg.description, cfg.run.seed);
  s["resumed"] = opt.resume;
  s["particles"] = N;
  s["packing_fraction"] = phi;
  s["box"] = {engine.spec().box_hi.x - engine.spec().box_lo.x,
              engine.spec().box_hi.y - engine.spec().box_lo.y,
              engine.spec().box_hi.z - engine.spec().box_lo.z};
  s["cells"] = engine.cell_counts();
  const std::uint64_t virtual_events =
      st.cell_crossings + st.stale_events + st.system_events + st.grazing;
  s["events_total"] = total_events(st);
  s["collisions_total"] = st.pair_collisions;
  s["wall_collisions_total"] = st.wall_collisions;
  s["virtual_events_total"] = virtual_events;
  s["cell_crossings_total"] = st.cell_crossings;
  s["stale_events_total"] = st.stale_events;
  s["wall_seconds"] = m.wall_seconds;
  s["loop_seconds"] = m.loop_seconds;
  s["events_per_second"] = double(total_events(st) - m.events0) / std::max(m.loop_seconds, 1e-12);
  s["collisions_per_second"] =
      double(st.pair_collisions - m.coll0) / std::max(m.loop_seconds, 1e-12);
  s["time_final"] = engine.time();
  s["time_unit"] = "tau";
  s["collisions_per_particle"] = N ? 2.0 * st.pair_collisions / double(N) : 0.0;
  s["temperature_translational"] = T.trans;
  s["temperature_rotational"] = T.rot;
  s["mean_velocity"] = {T.mean_v.x, T.mean_v.y, T.mean_v.z};
  if (z.blocks > 0) {
    s["compressibility_factor"] = z.z;
    if (z.blocks >= 2)
      s["compressibility_factor_stderr"] = z.stderr_;
    else
      s["compressibility_factor_stderr"] = nullptr;  // one block: no spread to estimate it from
  } else {
    // not measured is null, not 0: no virial interval was sampled (the run ended
    // before run.equilibration_collisions_per_particle, or had no collisions)
    s["compressibility_factor"] = nullptr;
    s["compressibility_factor_stderr"] = nullptr;
    s["compressibility_not_measured"] =
        "no thermo interval after the equilibration collisions had virial data";
  }
  s["compressibility_blocks"] = z.blocks;
  if (st.virial_on && st.virial_collisions > 0 && T.trans > 0) {
    const double tp = engine.time() - st.virial_start_time;
    const double gamma = 2.0 * st.virial_collisions / (N * tp);
    s["collision_rate"] = gamma;
    // Exact equilibrium identity (docs/validation-cases.md A2): Z - 1 = (sigma Gamma/6) sqrt(pi m /
    // T).
    s["compressibility_factor_from_rate"] =
        1.0 +
        cfg.spec.diameter * gamma / 6.0 * std::sqrt(std::numbers::pi * cfg.spec.mass / T.trans);
  }
  std::string collapse;
  if (auto c = collapse_check(engine, cfg, log, T.trans, phi, collapse); !c.is_null())
    s["collapse"] = std::move(c);
  s["warnings"] = collapse.empty() ? ordered_json::array() : ordered_json::array({collapse});
  s["energy_initial"] = log.E0;
  s["energy_final"] = engine.mechanical_energy();
  s["energy_dissipated"] = st.dissipated;
  s["energy_wall_work"] = st.wall_work;
  s["energy_balance_error_max"] = log.max_balance_error;
  s["max_overlap"] = log.max_overlap;
  s["theory"] = {
      {"note", "homogeneous elastic hard-sphere references at this packing fraction"},
      {"Z_carnahan_starling", grains::z_cs(phi)},
      {"Z_hansen_goos", grains::z_hg(phi)},
      {"Z_jenkins_richman", 1.0 + 2.0 * (1.0 + cfg.spec.pair_law.e) * phi * grains::g0_cs(phi)},
      {"enskog_collision_rate",
       grains::enskog_rate(phi, grains::g0_hg(phi), T.trans, cfg.spec.mass, cfg.spec.diameter)}};
  const double tu = cfg.units.time_unit(), vu = cfg.units.velocity_unit();
  s["units"] = {{"sigma_m", cfg.units.sigma_m},
                {"time_unit_s", tu},
                {"velocity_unit_m_s", vu},
                {"mass_kg", cfg.units.mass_kg}};
  s["si"] = {{"time_final_s", engine.time() * tu},
             {"temperature_translational_m2_s2", T.trans / cfg.spec.mass * vu * vu},
             {"temperature_rotational_J", T.rot * cfg.units.mass_kg * vu * vu / cfg.spec.mass},
             {"box_m",
              {s["box"][0].get<double>() * cfg.units.sigma_m,
               s["box"][1].get<double>() * cfg.units.sigma_m,
               s["box"][2].get<double>() * cfg.units.sigma_m}}};
  s["outputs"] = {"summary.json", "thermo.csv", "config.effective.toml", "snapshot.h5",
                  "checkpoint.h5"};
  if (trajectory) {
    s["outputs"].push_back("trajectory.h5");
    s["trajectory"] = {{"file", "trajectory.h5"},
                       {"format", "H5MD 1.1"},
                       {"frames", sch.trajectory_frames},
                       {"interval_tau", cfg.output.trajectory_interval}};
  }
  return s;
}

}  // namespace

namespace {
// The progress line of an md run: the fraction done of the end time or of the collision budget,
// whichever is nearer, and its value when this process began (a resume starts part-way), so
// that the ETA and events/s are this process's own.
class MdProgress {
 public:
  MdProgress(const MdConfig& cfg, const Engine& e, std::size_t n, bool enabled)
      : cfg_(cfg),
        limit_coll_(std::isfinite(cfg.run.collisions_per_particle)
                        ? cfg.run.collisions_per_particle * double(n) / 2.0
                        : kNever),
        progress_(enabled),
        f_start_(fraction(e)),
        events_start_(double(e.stats().events)) {}
  void report(const Engine& e) {
    const double el = std::max(progress_.elapsed(), 1e-9);
    progress_.update(fraction(e),
                     fmt::format("t = {:.4g} tau, {:.3g} collisions, {:.3g} events/s", e.time(),
                                 double(e.stats().pair_collisions),
                                 (double(e.stats().events) - events_start_) / el),
                     f_start_);
  }
  void finish() { progress_.finish(); }

 private:
  double fraction(const Engine& e) const {
    double f = -1;
    if (std::isfinite(cfg_.run.end_time)) f = e.time() / cfg_.run.end_time;
    if (std::isfinite(limit_coll_))
      f = std::max(f, double(e.stats().pair_collisions) / limit_coll_);
    return f;
  }
  const MdConfig& cfg_;
  const double limit_coll_;
  Progress progress_;
  const double f_start_, events_start_;
};
}  // namespace

namespace {
// a start after the end (a snapshot or checkpoint at t = 1e300) would "finish" with no collision
void require_start_before_end(double t, const MdConfig& cfg, const RunOptions& opt) {
  if (t > cfg.run.end_time && !(opt.resume && fs::exists(opt.out / "summary.json")))
    throw ConfigError(fmt::format(
        "run.end_time = {:g} tau is before the start state's time {:g} tau ({}): the run would "
        "end before it began",
        cfg.run.end_time, t,
        opt.resume ? (opt.out / "checkpoint.h5").string() : cfg.initial.snapshot));
}
}  // namespace

// The MD driver of box, Haff and wall runs, in numbered stages (each a function above).
nlohmann::json run_md(const MdConfig& cfg, const RunOptions& opt) {
  const auto wall_start = std::chrono::steady_clock::now();
  fs::create_directories(opt.out);
  const fs::path ckpt = opt.out / "checkpoint.h5";

  // 1. the start: checkpoint, snapshot or the config's particles; a finished run stays as it is
  Loaded L = start_state(cfg, opt, ckpt);
  require_start_before_end(L.time, cfg, opt);
  write_text_atomic(opt.out / "config.effective.toml", cfg.effective_toml);
  Engine engine(cfg.spec, L.particles, L.time);
  engine.resync();  // predictions depend only on the particle states from here on
  if (L.full) restore_engine(engine, L);  // counters and totals, then predict afresh
  // the start's particles now live in the engine: their ~100 B per particle freed before the run
  std::vector<ParticleState>().swap(L.particles);
  std::vector<std::uint64_t>().swap(L.counters);
  std::vector<double>().swap(L.last_coll);
  const std::size_t N = engine.count();
  check_hard_sphere_start(engine, cfg, opt);
  if (already_complete(engine, cfg, opt))
    return nlohmann::json::parse(read_text(opt.out / "summary.json"));
  Schedule sch = L.sch;

  // 2. the thermo table and its audits; the stopping rule and the virial's start in pair
  //    collisions (2 N_coll / N collisions per particle)
  ThermoLog log(cfg, N, L.rows,
                opt.resume && !L.rows.empty() ? L.rows.front().energy : engine.mechanical_energy());
  if (std::isfinite(cfg.run.collisions_per_particle))
    engine.set_collision_limit(
        static_cast<std::uint64_t>(std::ceil(cfg.run.collisions_per_particle * N / 2.0)));
  const auto eq_collisions = static_cast<std::uint64_t>(std::ceil(cfg.run.equilibration * N / 2.0));
  if (!opt.resume) engine.start_virial_after(eq_collisions);  // exactly at that collision
  const double duration = auto_duration(cfg);
  const double thermo_dt = checked_thermo_interval(cfg, duration);

  // 3. the periodic events: each on the grid origin + k x interval, origin the fresh run's start,
  //    fired counts restored on resume, so that a resumed run fires the same events at the same
  //    times (a snapshot start at t != 0 used to put the resumed rows on a grid from 0; the
  //    progress events, counted in events_total, were one short after each resume when one
  //    shared its time with the checkpoint)
  if (!opt.resume) sch.origin = engine.time();
  const double t_origin = sch.origin;
  engine.add_periodic(
      t_origin, thermo_dt,
      [&](Engine& e) {
        ++sch.thermo_k;
        log.sample(e);
      },
      static_cast<std::uint64_t>(sch.thermo_k));  // fired k times: the next is origin + k dt
  if (cfg.run.checkpoint_interval > 0) {
    const double cdt = cfg.run.checkpoint_interval;
    engine.add_periodic(
        t_origin + cdt, cdt,
        [&](Engine& e) {
          ++sch.checkpoint_k;
          e.compact_and_resync();
          e.audit_overlaps();  // all pairs; the next thermo row reports it
          write_checkpoint(ckpt, e, cfg, log.rows, sch);
          write_csv_atomic(opt.out / "thermo.csv", thermo_csv(log.rows));
        },
        static_cast<std::uint64_t>(sch.checkpoint_k));
  }
  // the trajectory (H5MD, md/trajectory.hpp): a frame every output.trajectory_interval on the grid
  // t = step x interval, continued after a resume where the checkpoint left it
  std::unique_ptr<TrajectoryWriter> traj;
  const double traj_dt = cfg.output.trajectory_interval;
  if (traj_dt > 0)
    traj = attach_trajectory(engine, opt.out,
                             {kVersion, cfg.effective_toml, cfg.units.sigma_m,
                              cfg.units.time_unit(), cfg.units.mass_kg, traj_dt},
                             duration, opt.resume, sch.trajectory_frames, sch.trajectory_step,
                             "output.trajectory_interval");
  // progress in simulated time and, through the heartbeat, in wall time (inelastic collapse or
  // a dense system may advance simulated time slowly)
  MdProgress progress(cfg, engine, N, !opt.quiet && cfg.run.progress);
  const double progress_dt = thermo_dt / 4;
  if (!opt.resume) sch.progress_k = 0;
  if (sch.progress_k < 0)  // a checkpoint from before progress_k was kept: the next grid point
    sch.progress_k =
        static_cast<std::int64_t>(std::floor((engine.time() - t_origin) / progress_dt) + 1);
  auto report = [&progress](Engine& e) { progress.report(e); };
  engine.add_periodic(
      t_origin, progress_dt,
      [&](Engine& e) {
        ++sch.progress_k;
        report(e);
      },
      static_cast<std::uint64_t>(sch.progress_k));
  engine.set_heartbeat(report);

  // 4. the run, then the end state: a last thermo row and audit, snapshot, checkpoint, table
  LoopMeasure m;
  m.events0 = total_events(engine.stats());
  m.coll0 = engine.stats().pair_collisions;
  const auto loop_start = std::chrono::steady_clock::now();
  // a resume from the end-of-run checkpoint (killed while writing the outputs) writes them
  // without simulating further: running on would add a collision beyond the end
  if (!(opt.resume && reached_end(engine, cfg))) engine.run_until(cfg.run.end_time);
  m.loop_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
  progress.finish();
  engine.compact_and_resync();
  if (log.rows.empty() || log.rows.back().time < engine.time()) log.sample(engine);
  log.max_overlap = std::max(log.max_overlap, engine.max_overlap());  // always audited
  if (traj) traj->close();                                            // checked
  write_snapshot(opt.out / "snapshot.h5", engine, cfg);
  write_checkpoint(ckpt, engine, cfg, log.rows, sch);
  write_csv_atomic(opt.out / "thermo.csv", thermo_csv(log.rows));

  // 5. the summary
  m.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const ordered_json s = md_summary(engine, cfg, opt, log, m, sch, traj != nullptr);
  write_summary(opt.out, s.dump(2) + "\n");
  return nlohmann::json::parse(s.dump());
}

}  // namespace granshock::md
