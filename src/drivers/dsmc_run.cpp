// SPDX-License-Identifier: MIT
/// @file The wedge by DSMC (see dsmc_run.hpp). The loop (docs/architecture.md, "DSMC loop"):
/// 1. a DSMC step (src/dsmc: free flight with the plates and the wedge, then collisions);
/// 2. the inflow of the step: Poisson arrivals at the inlet plane (the MD's flux-weighted
///    sampler, one keyed random stream per step), each flown from its arrival time to the end of
///    the step;
/// 3. once the flow is steady (the MD's rule, wedge::flow_settled, checked once per transit; at
///    the latest after run.warmup_time), every sample.interval: the particles into the MD's
///    accumulator, and every pair collision's virial at the pair's midpoint, in blocks of the
///    window;
/// 4. at the end of the window: fields.h5 in the MD's schema, the resolution check (collision
///    cells against the local mean free path, the step against the collision time), summary.json.
#include "drivers/dsmc_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/provenance.hpp"
#include "core/run_dir.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/h5_struct.hpp"
#include "core/io.hpp"
#include "core/json.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "continuum/solver.hpp"
#include "dsmc/dsmc.hpp"
#include "fields/accumulator.hpp"
#include "fields/knudsen.hpp"
#include "granshock/version.hpp"
#include "md/prism.hpp"
#include "md/trajectory.hpp"
#include "parallel/parallel.hpp"
#include "analysis/wedge_analysis.hpp"
#include "setups/wedge/wedge.hpp"

namespace granshock::wedge {

namespace {
// format 2: the driver's state and the DSMC's counters as named attributes (one mapping each,
// below); format 1 kept them as positional vectors and is still read
constexpr const char* kCheckpointFormat = "granshock-dsmc-checkpoint-2";
constexpr const char* kCheckpointFormat1 = "granshock-dsmc-checkpoint-1";

// what the driver adds to the DSMC's own state (checkpointed)
struct Driver {
  double t_arrival = 0, steady = -1, next_check = 0, last_count = -1, last_out_rate = -1,
         next_sample = INFINITY, samples = 0, count_sum = 0, next_checkpoint = 0;
  std::uint64_t last_out = 0, in_window0 = 0, out_window0 = 0, coll_window0 = 0, next_id = 0,
                rejected = 0;
  bool finished = false;
  std::int64_t trajectory_frames = 0, trajectory_step = -1;  ///< frames written; the next's step
  double wall_seconds = 0, loop_seconds = 0;  ///< over every process, up to the checkpoint
};

// the driver's state in a checkpoint: attributes of /driver, one table for writing and reading
const std::vector<h5::Field<Driver>>& driver_fields() {
  using D = Driver;
  static const std::vector<h5::Field<D>> map = {{"t_arrival", &D::t_arrival},
                                                {"steady", &D::steady},
                                                {"next_check", &D::next_check},
                                                {"last_count", &D::last_count},
                                                {"last_out_rate", &D::last_out_rate},
                                                {"next_sample", &D::next_sample},
                                                {"samples", &D::samples},
                                                {"count_sum", &D::count_sum},
                                                {"next_checkpoint", &D::next_checkpoint},
                                                {"last_out", &D::last_out},
                                                {"in_window0", &D::in_window0},
                                                {"out_window0", &D::out_window0},
                                                {"coll_window0", &D::coll_window0},
                                                {"next_id", &D::next_id},
                                                {"rejected", &D::rejected},
                                                {"finished", &D::finished},
                                                {"trajectory_frames", &D::trajectory_frames},
                                                {"trajectory_step", &D::trajectory_step},
                                                // optional: older checkpoints lack them
                                                {"wall_seconds", &D::wall_seconds, true},
                                                {"loop_seconds", &D::loop_seconds, true}};
  return map;
}

// the DSMC's counters and sums: attributes of /stats
const std::vector<h5::Field<dsmc::DsmcStats>>& stats_fields() {
  using S = dsmc::DsmcStats;
  static const std::vector<h5::Field<S>> map = {{"steps", &S::steps},
                                                {"candidates", &S::candidates},
                                                {"pair_collisions", &S::pair_collisions},
                                                {"wall_collisions", &S::wall_collisions},
                                                {"removed", &S::removed},
                                                {"inserted", &S::inserted},
                                                {"dissipated", &S::dissipated},
                                                {"virial", &S::virial},
                                                {"virial_time", &S::virial_time},
                                                {"removed_energy", &S::removed_energy},
                                                {"inserted_energy", &S::inserted_energy},
                                                // optional: checkpoints before it was kept (a
                                                // resume from the end reported 0)
                                                {"mean_per_cell", &S::mean_per_cell, true}};
  return map;
}

void write_checkpoint(const std::filesystem::path& path, const dsmc::Dsmc& d, const Driver& dv,
                      const fields::Accumulator& acc, const std::string& config) {
  const dsmc::DsmcState s = d.state();
  std::vector<double> r, v, w;
  std::vector<std::uint64_t> id;
  for (const auto& p : s.particles) {
    for (int k = 0; k < 3; ++k) r.push_back(p.r[k]), v.push_back(p.v[k]), w.push_back(p.w[k]);
    id.push_back(p.id);
  }
  AtomicPath ap(path);
  {
    h5::File f(ap.str(), h5::File::Mode::truncate_digest);
    f.attr("/", "format", kCheckpointFormat);
    f.attr("/", "config", config);
    f.attr("/", "time", s.time);
    f.write("particles/position", r, 3, "sigma");
    f.write("particles/velocity", v, 3, "sigma/tau");
    f.write("particles/angular_velocity", w, 3, "1/tau");
    f.write("particles/id", id);
    f.write("particles/last_partner", s.last);
    f.write("cells/g_max", s.g_max);
    f.write("cells/remainder", s.remainder);
    f.create_group("stats");
    h5::write_fields(f, "stats", s.stats, stats_fields());
    f.attr("stats", "wall_impulse", s.wall_impulse);
    f.attr("stats", "shifts_skipped", static_cast<std::int64_t>(s.shifts_skipped));
    f.attr("stats", "steps_on_threads", static_cast<std::int64_t>(s.steps_on_threads));
    f.create_group("driver");
    h5::write_fields(f, "driver", dv, driver_fields());
    f.write("driver/accumulator", acc.raw());
    f.write("driver/samples", acc.samples());
    f.write("driver/times", acc.times());
    f.close();  // checked: a failed final write is an error, not a rename
  }
  ap.commit();
}

// format 1's positional vectors (checkpoints written before format 2)
void read_format1_counters(const h5::File& f, dsmc::DsmcStats& st, Driver& dv) {
  const auto c = f.read_uint64("stats/counts");
  const auto m = f.read_double("stats/sums");
  const auto dvv = f.read_double("driver/values");
  const auto dvc = f.read_uint64("driver/counts");
  if (c.size() != 6 || m.size() != 5 || dvv.size() != 9 || dvc.size() != 7)
    throw IoError(fmt::format("'{}': not a DSMC checkpoint of this version", f.path()));
  st = {c[0], c[1], c[2], c[3], c[4], c[5], m[0], m[1], m[2], m[3], m[4]};
  dv = {dvv[0], dvv[1], dvv[2], dvv[3], dvv[4], dvv[5], dvv[6], dvv[7],
        dvv[8], dvc[0], dvc[1], dvc[2], dvc[3], dvc[4], dvc[5], dvc[6] != 0};
  if (f.exists("driver/trajectory")) {  // checkpoints from before DSMC trajectories have none
    const auto tr = f.read_int64("driver/trajectory");
    if (tr.size() != 2)
      throw IoError(fmt::format("'{}': driver/trajectory is not 2 numbers", f.path()));
    dv.trajectory_frames = tr[0], dv.trajectory_step = tr[1];
  }
}

void read_checkpoint(const h5::File& f, dsmc::Dsmc& d, Driver& dv, fields::Accumulator& acc) {
  dsmc::DsmcState s;
  s.time = f.read_attr_double("/", "time");
  const auto r = f.read_double("particles/position", 3), v = f.read_double("particles/velocity", 3),
             w = f.read_double("particles/angular_velocity", 3);
  const auto id = f.read_uint64("particles/id");
  if (r.size() != 3 * id.size() || v.size() != r.size() || w.size() != r.size())
    throw IoError(fmt::format("'{}': the particle arrays disagree in length", f.path()));
  // a checkpoint made by hand carries no digest: its state is checked as granshock writes it
  if (!std::isfinite(s.time) || s.time < 0)
    throw IoError(
        fmt::format("'{}': attribute 'time' is {}, expected a finite time >= 0", f.path(), s.time));
  for (const auto* a : {&r, &v, &w})
    if (!std::all_of(a->begin(), a->end(), [](double x) { return std::isfinite(x); }))
      throw IoError(fmt::format("'{}': a particle's position or velocity is not finite", f.path()));
  {
    std::vector<std::uint64_t> sorted(id);
    std::sort(sorted.begin(), sorted.end());
    if (const auto dup = std::adjacent_find(sorted.begin(), sorted.end()); dup != sorted.end())
      throw IoError(fmt::format("'{}': particle id {} appears more than once", f.path(), *dup));
  }
  for (std::size_t i = 0; i < id.size(); ++i)
    s.particles.push_back({{r[3 * i], r[3 * i + 1], r[3 * i + 2]},
                           {v[3 * i], v[3 * i + 1], v[3 * i + 2]},
                           {w[3 * i], w[3 * i + 1], w[3 * i + 2]},
                           id[i]});
  s.last = f.read_uint64("particles/last_partner");
  s.g_max = f.read_double("cells/g_max");
  s.remainder = f.read_double("cells/remainder");
  if (f.read_attr_string("/", "format") == kCheckpointFormat1) {
    read_format1_counters(f, s.stats, dv);
  } else {
    h5::read_fields(f, "stats", s.stats, stats_fields());
    h5::read_fields(f, "driver", dv, driver_fields());
    if (f.has_attr("stats", "shifts_skipped")) {  // checkpoints before they were kept lack them
      s.wall_impulse = f.read_attr_double("stats", "wall_impulse");
      s.shifts_skipped = static_cast<std::uint64_t>(f.read_attr_int64("stats", "shifts_skipped"));
      s.steps_on_threads =
          static_cast<std::uint64_t>(f.read_attr_int64("stats", "steps_on_threads"));
    }
  }
  d.restore(s);
  const auto raw = f.read_double("driver/accumulator"), smp = f.read_double("driver/samples"),
             tim = f.read_double("driver/times");
  if (raw.size() != acc.raw().size() || smp.size() != acc.samples().size() ||
      tim.size() != acc.times().size())
    throw IoError(fmt::format(
        "'{}': the accumulator has another grid or block count than the config's", f.path()));
  acc.raw() = raw;
  acc.samples() = smp;
  acc.times() = tim;
}

// ---- 1. the config: [dsmc] and the wedge config it extends

struct DsmcRunConfig {
  double weight = 1.0;  ///< grains per simulated particle
  double cell = 2.0;    ///< collision cells [sigma]
  double dt_s = 5e-4;   ///< [s]
  bool enskog = true;
  bool position_shift = true;  ///< the Enskog equation's collisional transfer
  WedgeConfig c;
};

DsmcRunConfig parse_dsmc_run_config(Config& cfg) {
  DsmcRunConfig rc;
  // [dsmc] first: parse_wedge_config refuses keys nobody read
  Section ds = cfg.section("dsmc");
  rc.weight = ds.get_double("weight", 1.0, "grains per simulated particle", 1e-3, 1e3);
  rc.cell = ds.get_double("cell", 2.0, "sigma", 0.25, 50.0);
  rc.dt_s = ds.get_double("dt", 5e-4, "s", 1e-7, 0.1);
  rc.enskog = ds.get_bool("enskog", true);
  rc.position_shift = ds.get_bool("position_shift", true);
  rc.c = parse_wedge_config(cfg);
  const WedgeConfig& c = rc.c;
  if (c.checkpoint_interval_s > 0 && c.to_tau(c.checkpoint_interval_s) < 10 * c.to_tau(rc.dt_s))
    throw ConfigError(fmt::format(
        "run.checkpoint_interval: at least 10 DSMC steps ({} s) or 0 for none, found {} s",
        10 * rc.dt_s, c.checkpoint_interval_s));
  if (rc.position_shift && !(c.spec.pair_law.e >= 0.5))
    ds.fail("position_shift",
            "collision.restitution >= 0.5 with the position shift (its displacement sigma (1 + e) "
            "/ (2 e) "
            "grows without bound as e -> 0)",
            fmt::format("{}", c.spec.pair_law.e));
  if (c.sample_interval_s < rc.dt_s * (1 - 1e-9))
    throw ConfigError(
        fmt::format("sample.interval: at least dsmc.dt = {} s for a DSMC run, found {} s", rc.dt_s,
                    c.sample_interval_s));
  if (c.trajectory_interval_s > 0 && c.trajectory_interval_s < rc.dt_s * (1 - 1e-9))
    throw ConfigError(fmt::format(
        "output.trajectory_interval: at least dsmc.dt = {} s for a DSMC run, found {} s", rc.dt_s,
        c.trajectory_interval_s));
  return rc;
}

dsmc::DsmcSpec make_dsmc_spec(const DsmcRunConfig& rc) {
  const WedgeConfig& c = rc.c;
  dsmc::DsmcSpec spec;
  spec.system = c.spec;
  spec.weight = rc.weight;
  spec.enskog = rc.enskog;
  spec.threads = parallel::openmp_threads_for(1);  // one per rank of a sweep, unless told
  spec.position_shift = rc.position_shift;
  spec.seed = c.seed;
  spec.dt = c.to_tau(rc.dt_s);
  const Vec3 L = c.spec.box_hi - c.spec.box_lo;
  const double nx = std::round(L.x / rc.cell), ny = std::round(L.y / rc.cell);
  if (!(nx * ny < 2e9))  // not even the memory check below could count them in an int
    throw ConfigError(fmt::format(
        "dsmc.cell = {} sigma on a {} x {} sigma cell makes {:.3g} collision cells; at most 2e9",
        rc.cell, L.x, L.y, nx * ny));
  spec.cells = {std::max(1, static_cast<int>(nx)), std::max(1, static_cast<int>(ny)), 1};
  return spec;
}

// ---- 2.-3. the run: the DSMC, its driver state, the accumulator, the inflow, the trajectory

class WedgeDsmc {
 public:
  WedgeDsmc(const DsmcRunConfig& rc, const std::filesystem::path& out)
      : rc_(rc),
        c_(rc.c),
        acc_(wedge_accumulator(rc.c)),
        d_(make_dsmc_spec(rc), {}),
        // the inflow: the MD's sampler, arrivals at the MD's rate over the weight (simulated
        // particles per tau)
        rate_(inflow_rate(rc.c) / rc.weight),
        sampler_(inflow_sampler(rc.c)),
        warmup_(c_.to_tau(c_.warmup_time_s)),
        window_(c_.to_tau(c_.window_s)),
        dt_sample_(c_.to_tau(c_.sample_interval_s)),
        // steady state by the MD's rule (flow_settled, once per transit), at the latest after
        // run.warmup_time
        check_dt_(steady_check_interval(rc.c)),
        ckpt_dt_(c_.to_tau(c_.checkpoint_interval_s)),
        traj_dt_(c_.to_tau(c_.trajectory_interval_s)),
        ckpt_(out / "checkpoint.h5") {
    dv_.next_check = check_dt_;
    d_.set_pair_observer([this](const Vec3& ri, const Vec3& rj, double virial) {
      if (!sampling_) return;
      acc_.add_collision(block_of(d_.time()), 0.5 * (ri.x + rj.x), 0.5 * (ri.y + rj.y), virial);
    });
  }
  WedgeDsmc(const WedgeDsmc&) = delete;
  WedgeDsmc& operator=(const WedgeDsmc&) = delete;

  /// Continue the checkpoint of exactly this run; true when that run had finished.
  bool resume_from_checkpoint() {
    namespace fs = std::filesystem;
    require_checkpoint(ckpt_, "dsmc");
    h5::File f(ckpt_.string(), h5::File::Mode::read);
    if (const std::string fm = f.read_attr_string("/", "format");
        fm != kCheckpointFormat && fm != kCheckpointFormat1)
      throw IoError(fmt::format("dsmc --resume: '{}' is not a DSMC checkpoint", ckpt_.string()));
    // the averages so far were taken with the checkpoint's physics and sampling: none of it may
    // change
    check_resume_config(f.read_attr_string("/", "config"), c_.effective_toml,
                        {"meta.*", "run.checkpoint_interval", "run.progress"}, ckpt_.string());
    read_checkpoint(f, d_, dv_, acc_);
    wall_before_ = dv_.wall_seconds, loop_before_ = dv_.loop_seconds;
    return dv_.finished;
  }
  /// A fresh run: the first arrival.
  void start() {
    Rng first(RngPurpose::dsmc_inflow, c_.seed, ~0ULL);
    dv_.t_arrival = -std::log(1.0 - first.uniform()) / rate_;
  }
  /// The trajectory (H5MD, md/trajectory.hpp): a frame at the first step at or after each
  /// t = step x interval, at that step's time (the DSMC's state exists at its steps only).
  void open_trajectory(const std::filesystem::path& out, bool resume) {
    if (dv_.next_checkpoint == 0) dv_.next_checkpoint = ckpt_dt_;
    if (!(traj_dt_ > 0)) return;
    md::check_trajectory_budget(warmup_ + window_, traj_dt_, d_.count(), out,
                                "output.trajectory_interval");
    const md::SystemSpec& sp = c_.spec;
    traj_ = std::make_unique<md::TrajectoryWriter>(
        out / "trajectory.h5", md::TrajectoryBox{sp.box_lo, sp.box_hi, sp.periodic}, d_.count(),
        md::TrajectoryMeta{kVersion, c_.effective_toml, c_.units.sigma_m, c_.tau(),
                           c_.units.mass_kg, traj_dt_},
        resume ? dv_.trajectory_frames : -1);
    if (dv_.trajectory_step < 0)
      dv_.trajectory_step = static_cast<std::int64_t>(std::ceil(d_.time() / traj_dt_ - 1e-9));
  }

  bool running() const { return dv_.steady < 0 || d_.time() < dv_.steady + window_ - 1e-12; }

  /// One step of the loop (dsmc_run.cpp's banner): 1. the DSMC step, 2. the inflow, the steady
  /// test, 3. the window's samples, the trajectory frame and the checkpoint when due.
  void step() {
    if (!looping_) loop_start_ = std::chrono::steady_clock::now(), looping_ = true;
    sampling_ = dv_.steady >= 0;
    d_.step();
    inflow();
    if (dv_.steady < 0 && d_.time() >= dv_.next_check - 1e-9) check_steady();
    sample();
    if (traj_ &&
        d_.time() >= static_cast<double>(dv_.trajectory_step) * traj_dt_ - 1e-9 * d_.spec().dt) {
      traj_->append(d_.time(), dv_.trajectory_step, d_.ids(), d_.positions(), d_.velocities(),
                    d_.spins());
      dv_.trajectory_frames = traj_->frames();
      dv_.trajectory_step = static_cast<std::int64_t>(std::floor(d_.time() / traj_dt_ + 1e-9)) + 1;
    }
    if (ckpt_dt_ > 0 && d_.time() >= dv_.next_checkpoint - 1e-9) {  // between steps: all here
      dv_.next_checkpoint += ckpt_dt_;
      stamp_times();
      write_checkpoint(ckpt_, d_, dv_, acc_, c_.effective_toml);
    }
  }
  /// The fraction of the run done at simulated time t: it ends a window after the steady state;
  /// while warming up, at the latest a window after the longest warm-up (counted to that end).
  double progress_fraction(double t) const {
    const double end = (dv_.steady < 0 ? warmup_ : dv_.steady) + window_;
    return std::min(t / std::max(end, 1e-9), 1.0);
  }
  double time() const { return d_.time(); }
  std::string progress_text() const {
    return fmt::format("t = {:.3f} s, {} particles{}", d_.time() * c_.tau(), d_.count(),
                       dv_.steady < 0 ? " (warming up)" : "");
  }
  /// After the loop: the trajectory closed (checked).
  void close_trajectory() {
    if (traj_) traj_->close();
  }
  /// With checkpoints, the final one: the run's end, marked finished (a later resume is a
  /// no-op). True if one was written.
  bool final_checkpoint() {
    if (!(ckpt_dt_ > 0)) return false;
    dv_.finished = true;
    stamp_times();
    write_checkpoint(ckpt_, d_, dv_, acc_, c_.effective_toml);
    return true;
  }

  const dsmc::Dsmc& dsmc() const { return d_; }
  const Driver& driver() const { return dv_; }
  const fields::Accumulator& accumulator() const { return acc_; }
  double window() const { return window_; }
  double rate() const { return rate_; }
  bool has_trajectory() const { return traj_ != nullptr; }

 private:
  int block_of(double t) const {
    return std::clamp(static_cast<int>((t - dv_.steady) / window_ * c_.blocks), 0, c_.blocks - 1);
  }
  // 2. arrivals in (t - dt, t]: each flown from its arrival to now
  void inflow() {
    Rng rng(RngPurpose::dsmc_inflow, c_.seed, d_.stats().steps);
    while (dv_.t_arrival <= d_.time()) {
      md::ParticleState p = sampler_.velocity(rng);
      p.r = sampler_.position(rng);
      p.id = dv_.next_id++;
      if (!d_.inject(p, d_.time() - dv_.t_arrival)) ++dv_.rejected;
      dv_.t_arrival += -std::log(1.0 - rng.uniform()) / rate_;
    }
  }
  // the MD's steady-state rule, once per transit; the window opens when it holds (or at the
  // end of the warm-up)
  void check_steady() {
    const double n = static_cast<double>(d_.count());
    const std::uint64_t out_now = d_.stats().removed;
    const double out_rate = static_cast<double>(out_now - dv_.last_out) / check_dt_;
    const bool settled = flow_settled(n, dv_.last_count, out_rate, dv_.last_out_rate, check_dt_,
                                      c_.steady_tolerance);
    dv_.last_count = n, dv_.last_out = out_now, dv_.last_out_rate = out_rate;
    dv_.next_check += check_dt_;
    if (settled || d_.time() + check_dt_ > warmup_) {
      dv_.steady = d_.time();
      dv_.next_sample = dv_.steady;
      dv_.in_window0 = d_.stats().inserted, dv_.out_window0 = d_.stats().removed,
      dv_.coll_window0 = d_.stats().pair_collisions;
    }
  }
  // 3. samples of the window
  void sample() {
    while (dv_.steady >= 0 && d_.time() >= dv_.next_sample - 1e-9 * dt_sample_ &&
           dv_.next_sample < dv_.steady + window_ - 1e-9 * dt_sample_) {
      const int b = block_of(dv_.next_sample);
      acc_.add_sample(b);
      acc_.add_time(b, dt_sample_);
      dv_.samples += 1;
      dv_.count_sum += static_cast<double>(d_.count());
      for (std::size_t i = 0; i < d_.count(); ++i)
        acc_.add_particle(b, d_.positions()[i].x, d_.positions()[i].y, d_.velocities()[i]);
      dv_.next_sample += dt_sample_;
    }
  }

  const DsmcRunConfig& rc_;
  const WedgeConfig& c_;
  // before the DSMC: its memory check refuses an impossible fields grid before the collision
  // cells are allocated and classified (cell.width = 1e7 sat minutes in the DSMC's constructor)
  fields::Accumulator acc_;
  dsmc::Dsmc d_;
  Driver dv_;
  const double rate_;
  const InflowSampler sampler_;
  const double warmup_, window_, dt_sample_, check_dt_, ckpt_dt_, traj_dt_;
  const std::filesystem::path ckpt_;
  // wall and loop seconds: this process's from these, the earlier processes' from a resume
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point loop_start_;
  bool looping_ = false;
  double wall_before_ = 0, loop_before_ = 0;
  void stamp_times() {
    using D = std::chrono::duration<double>;
    const auto now = std::chrono::steady_clock::now();
    dv_.wall_seconds = wall_before_ + D(now - start_).count();
    dv_.loop_seconds = loop_before_ + (looping_ ? D(now - loop_start_).count() : 0.0);
  }

 public:
  /// The wall and loop seconds of the processes before this one (0 for a fresh run).
  double wall_before() const { return wall_before_; }
  double loop_before() const { return loop_before_; }

 private:
  std::unique_ptr<md::TrajectoryWriter> traj_;
  bool sampling_ = false;
};

// ---- 4. the outputs

// the resolution check: where does the mass sit in cells coarser than its mean free path, or in
// steps longer than half its collision time?
nlohmann::ordered_json resolution_summary(const fields::FieldSet& fset, double cell_x,
                                          double cell_y, double dt_s) {
  double mass = 0, coarse = 0, long_step = 0, mfp_min = INFINITY, tc_min = INFINITY;
  const auto* mfp = fset.find("mean_free_path");
  const auto* tcol = fset.find("collision_time");
  for (std::size_t k = 0; mfp && tcol && k < fset.count.size(); ++k) {
    if (!(fset.count[k] > 0) || !std::isfinite(mfp->value[k])) continue;
    mass += fset.count[k];
    if (std::max(cell_x, cell_y) > mfp->value[k]) coarse += fset.count[k];
    if (dt_s > 0.5 * tcol->value[k]) long_step += fset.count[k];
    mfp_min = std::min(mfp_min, mfp->value[k]);
    tc_min = std::min(tc_min, tcol->value[k]);
  }
  return {{"mean_free_path_min_sigma", mfp_min},
          {"collision_time_min_s", tc_min},
          {"mass_in_cells_coarser_than_mean_free_path", mass > 0 ? coarse / mass : 0.0},
          {"mass_where_dt_exceeds_half_the_collision_time", mass > 0 ? long_step / mass : 0.0},
          {"note",
           "Bird's rule: collision cells below the local mean free path and steps below the "
           "collision time; the fractions are of the sampled mass"}};
}

nlohmann::ordered_json dsmc_summary(const WedgeDsmc& run, const DsmcRunConfig& rc,
                                    const fields::FieldSet& fset, bool resume, double wall_s,
                                    double loop_s) {
  const WedgeConfig& c = rc.c;
  const dsmc::Dsmc& d = run.dsmc();
  const Driver& dv = run.driver();
  const dsmc::DsmcStats& st = d.stats();
  const double tau = c.tau(), win_s = run.window() * tau, weight = rc.weight;
  const Vec3 L = c.spec.box_hi - c.spec.box_lo;
  const double cell_x = L.x / d.spec().cells[0], cell_y = L.y / d.spec().cells[1];
  nlohmann::ordered_json j = provenance("dsmc (wedge)", c.description, c.seed);
  j["method"] = {
      {"equation",
       rc.enskog ? "inelastic Enskog-Boltzmann (chi = g0_CS of the cell)" : "inelastic Boltzmann"},
      {"collision_selection", "Bird's no-time-counter, contact directions uniform on the sphere"},
      {"collision_operator", "Walton's (grains::collide_pair), the MD's coefficients"},
      {"position_shift",
       rc.position_shift ? "sigma (1 + e) / (2 e) along the contact direction after each "
                           "collision (the collisional transfer, consistent Boltzmann algorithm)"
                         : "none (collisional transfer not represented)"},
      {"position_shifts_skipped", d.shifts_skipped()},
      {"weight", weight},
      {"cell_sigma", {cell_x, cell_y, L.z}},
      {"dt_s", rc.dt_s},
      {"openmp_threads", d.threads()},
      {"steps_on_threads", d.steps_on_threads()},
      {"parallel",
       "flight and collisions over OpenMP threads in fixed chunks, a random stream "
       "per step and chunk of cells: the same result on any number of threads"}};
  j["time_final_s"] = d.time() * tau;
  j["steady_state_time_s"] = dv.steady * tau;
  j["averaging_window_s"] = dv.samples * c.sample_interval_s;
  j["samples"] = dv.samples;
  j["particles"] = d.count();
  j["particles_in_cell_mean"] = dv.samples > 0 ? dv.count_sum / dv.samples : 0.0;
  j["particles_per_collision_cell_mean"] = d.mean_per_cell();
  j["grains_in_cell_mean"] = dv.samples > 0 ? weight * dv.count_sum / dv.samples : 0.0;
  j["inflow_rate"] =
      win_s > 0 ? weight * static_cast<double>(st.inserted - dv.in_window0) / win_s : 0.0;
  j["outflow_rate"] =
      win_s > 0 ? weight * static_cast<double>(st.removed - dv.out_window0) / win_s : 0.0;
  j["inflow_rate_expected"] = run.rate() * weight / tau;
  j["rate_units"] = "grains/s";
  j["inflow_rejected_total"] = dv.rejected;
  j["steps"] = st.steps;
  j["collisions_total"] = st.pair_collisions;
  j["collisions_in_window"] = st.pair_collisions - dv.coll_window0;
  j["grain_collision_rate"] =
      win_s > 0 ? weight * static_cast<double>(st.pair_collisions - dv.coll_window0) / win_s : 0.0;
  j["collision_candidates_total"] = st.candidates;
  j["wall_collisions_total"] = st.wall_collisions;
  // mechanical energy now + dissipated + carried out - brought in
  const double in = st.inserted_energy;
  j["energy_balance_error"] =
      in > 0 ? (d.mechanical_energy() + st.dissipated + st.removed_energy - in) / in : 0.0;
  j["wall_seconds"] = wall_s;
  j["loop_seconds"] = loop_s;
  j["collisions_per_second"] = static_cast<double>(st.pair_collisions) / std::max(loop_s, 1e-12);
  j["inflow"] = inflow_summary(c);
  j["gravity_ms2"] = c.g_ms2;
  j["free_stream_acceleration_ms2"] =
      free_stream_acceleration(fset, c.apex_x, c.width, c.inlet_height, c.units.sigma_m);
  j["resolution"] = resolution_summary(fset, cell_x, cell_y, rc.dt_s);
  j["units"] = {{"sigma_m", c.units.sigma_m}, {"time_unit_s", tau}, {"velocity_unit_m_s", c.vel()}};
  j["resumed"] = resume;
  j["outputs"] = {"summary.json", "fields.h5", "fields.xdmf", "config.effective.toml"};
  return j;
}

}  // namespace

// The DSMC run in four stages: 1. the config; 2. the run's state, fresh or from the checkpoint;
// 3. the loop (the file banner's steps); 4. fields.h5 in the MD's schema and summary.json.
namespace {
DsmcResult dsmc_result(nlohmann::ordered_json s) {
  DsmcResult r;
  r.averaging_window_s = number_of(s, "averaging_window_s");
  r.steady_state_time_s = number_of(s, "steady_state_time_s");
  r.grains_in_cell_mean = number_of(s, "grains_in_cell_mean");
  r.collisions_total = value_of<std::uint64_t>(s, "collisions_total");
  r.collisions_per_second = number_of(s, "collisions_per_second");
  r.free_stream_acceleration_ms2 = number_of(s, "free_stream_acceleration_ms2");
  r.resolution_warning = dsmc_resolution_warning(nlohmann::json::parse(s.dump()));
  r.summary = std::move(s);
  return r;
}
}  // namespace

DsmcResult run_dsmc(Config& cfg, const std::filesystem::path& out, bool quiet, bool resume) {
  namespace fs = std::filesystem;
  const auto wall_start = std::chrono::steady_clock::now();
  // 1. the config
  const DsmcRunConfig rc = parse_dsmc_run_config(cfg);
  const WedgeConfig& c = rc.c;
  fs::create_directories(out);
  // 2. the run's state
  WedgeDsmc run(rc, out);
  if (resume) {
    if (run.resume_from_checkpoint() && fs::exists(out / "summary.json")) {
      report_complete(quiet, "DSMC run", out);
      return dsmc_result(nlohmann::ordered_json::parse(read_text(out / "summary.json")));
    }
  } else {
    run.start();
  }
  write_text_atomic(out / "config.effective.toml", c.effective_toml);
  run.open_trajectory(out, resume);
  // 3. the loop
  Progress progress(!quiet && c.progress);
  const auto loop_start = std::chrono::steady_clock::now();
  const double t_start =
      run.time();  // a resume's checkpoint time: the ETA from this process's rate
  while (run.running()) {
    run.step();
    progress.update(run.progress_fraction(run.time()), run.progress_text(),
                    run.progress_fraction(t_start));
  }
  progress.finish();
  run.close_trajectory();
  const double loop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
  // 4. the fields, in the MD's schema, and the summary
  fields::FinalizeParams fp = wedge_finalize_params(c);
  fp.weight = rc.weight;
  const fields::Accumulator& acc = run.accumulator();
  fields::FieldSet fset = acc.finalize(fp);
  fields::add_knudsen_fields(fset, {c.units.sigma_m, c.spec.pair_law.e});
  const double samples = run.driver().samples;
  fields::WriteExtras ex{{{"method", "dsmc"}}, &acc, &fp, wedge_geometry_attrs(c)};
  ex.numbers.push_back({"dsmc_weight", rc.weight});
  fields::write_fields((out / "fields.h5").string(), fset, c.effective_toml,
                       provenance_text(fmt::format("dsmc wedge, seed {}", c.seed)),
                       samples * c.sample_interval_s, samples, ex);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  // over every process of a resumed run, as the counters
  nlohmann::ordered_json j =
      dsmc_summary(run, rc, fset, resume, run.wall_before() + wall_s, run.loop_before() + loop_s);
  if (run.final_checkpoint()) j["outputs"].push_back("checkpoint.h5");
  if (run.has_trajectory()) j["outputs"].push_back("trajectory.h5");
  null_non_finite(j);
  write_summary(out, j.dump(2) + "\n");
  return dsmc_result(nlohmann::ordered_json::parse(j.dump()));
}

std::string dsmc_resolution_warning(const nlohmann::json& s) {
  const auto& r = s["resolution"];
  const double coarse = r["mass_in_cells_coarser_than_mean_free_path"].get<double>();
  const double slow = r["mass_where_dt_exceeds_half_the_collision_time"].get<double>();
  if (!(coarse > 0.05 || slow > 0.05)) return "";
  const auto number = [&](const char* k) { return r[k].is_number() ? r[k].get<double>() : NAN; };
  return fmt::format(
      "dsmc resolution: {:.0f} % of the mass sits in collision cells coarser than its mean free "
      "path (smallest {:.3g} sigma; dsmc.cell), {:.0f} % where dsmc.dt exceeds half the "
      "collision time (shortest {:.3g} s)",
      100 * coarse, number("mean_free_path_min_sigma"), 100 * slow, number("collision_time_min_s"));
}

}  // namespace granshock::wedge
