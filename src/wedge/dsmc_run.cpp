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
#include "wedge/dsmc_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/provenance.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/io.hpp"
#include "core/json.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "dsmc/dsmc.hpp"
#include "fields/accumulator.hpp"
#include "fields/knudsen.hpp"
#include "granshock/version.hpp"
#include "md/prism.hpp"
#include "md/trajectory.hpp"
#include "wedge/analysis.hpp"
#include "wedge/wedge.hpp"

namespace granshock::wedge {

bool is_dsmc_config(const Config& cfg) { return cfg.has_table("dsmc"); }

namespace {
constexpr const char* kCheckpointFormat = "granshock-dsmc-checkpoint-1";

// what the driver adds to the DSMC's own state (checkpointed)
struct Driver {
  double t_arrival = 0, steady = -1, next_check = 0, last_count = -1, last_out_rate = -1,
         next_sample = INFINITY, samples = 0, count_sum = 0, next_checkpoint = 0;
  std::uint64_t last_out = 0, in_window0 = 0, out_window0 = 0, coll_window0 = 0, next_id = 0,
                rejected = 0;
  bool finished = false;
  std::int64_t trajectory_frames = 0, trajectory_step = -1;  ///< frames written; the next's step
};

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
    const auto& st = s.stats;
    f.write("stats/counts",
            std::vector<std::uint64_t>{st.steps, st.candidates, st.pair_collisions,
                                       st.wall_collisions, st.removed, st.inserted});
    f.write("stats/sums", std::vector<double>{st.dissipated, st.virial, st.virial_time,
                                              st.removed_energy, st.inserted_energy});
    f.write("driver/values", std::vector<double>{dv.t_arrival, dv.steady, dv.next_check,
                                                 dv.last_count, dv.last_out_rate, dv.next_sample,
                                                 dv.samples, dv.count_sum, dv.next_checkpoint});
    f.write("driver/counts",
            std::vector<std::uint64_t>{dv.last_out, dv.in_window0, dv.out_window0, dv.coll_window0,
                                       dv.next_id, dv.rejected, dv.finished ? 1u : 0u});
    f.write("driver/trajectory",
            std::vector<std::int64_t>{dv.trajectory_frames, dv.trajectory_step});
    f.write("driver/accumulator", acc.raw());
    f.write("driver/samples", acc.samples());
    f.write("driver/times", acc.times());
    f.close();  // checked: a failed final write is an error, not a rename
  }
  ap.commit();
}

void read_checkpoint(const h5::File& f, dsmc::Dsmc& d, Driver& dv, fields::Accumulator& acc) {
  dsmc::DsmcState s;
  s.time = f.read_attr_double("/", "time");
  const auto r = f.read_double("particles/position", 3), v = f.read_double("particles/velocity", 3),
             w = f.read_double("particles/angular_velocity", 3);
  const auto id = f.read_uint64("particles/id");
  if (r.size() != 3 * id.size() || v.size() != r.size() || w.size() != r.size())
    throw IoError(fmt::format("'{}': the particle arrays disagree in length", f.path()));
  for (std::size_t i = 0; i < id.size(); ++i)
    s.particles.push_back({{r[3 * i], r[3 * i + 1], r[3 * i + 2]},
                           {v[3 * i], v[3 * i + 1], v[3 * i + 2]},
                           {w[3 * i], w[3 * i + 1], w[3 * i + 2]},
                           id[i]});
  s.last = f.read_uint64("particles/last_partner");
  s.g_max = f.read_double("cells/g_max");
  s.remainder = f.read_double("cells/remainder");
  const auto c = f.read_uint64("stats/counts");
  const auto m = f.read_double("stats/sums");
  const auto dvv = f.read_double("driver/values");
  const auto dvc = f.read_uint64("driver/counts");
  if (c.size() != 6 || m.size() != 5 || dvv.size() != 9 || dvc.size() != 7)
    throw IoError(fmt::format("'{}': not a DSMC checkpoint of this version", f.path()));
  s.stats = {c[0], c[1], c[2], c[3], c[4], c[5], m[0], m[1], m[2], m[3], m[4]};
  d.restore(s);
  dv = {dvv[0], dvv[1], dvv[2], dvv[3], dvv[4], dvv[5], dvv[6], dvv[7],
        dvv[8], dvc[0], dvc[1], dvc[2], dvc[3], dvc[4], dvc[5], dvc[6] != 0};
  if (f.exists("driver/trajectory")) {  // checkpoints from before DSMC trajectories have none
    const auto tr = f.read_int64("driver/trajectory");
    if (tr.size() != 2)
      throw IoError(fmt::format("'{}': driver/trajectory is not 2 numbers", f.path()));
    dv.trajectory_frames = tr[0], dv.trajectory_step = tr[1];
  }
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
}  // namespace

nlohmann::json run_dsmc(Config& cfg, const std::filesystem::path& out, bool quiet, bool resume) {
  namespace fs = std::filesystem;
  const auto wall_start = std::chrono::steady_clock::now();
  // [dsmc] first: parse_wedge_config refuses keys nobody read
  Section ds = cfg.section("dsmc");
  const double weight = ds.get_double("weight", 1.0, "grains per simulated particle", 1e-3, 1e3);
  const double cell = ds.get_double("cell", 2.0, "sigma", 0.25, 50.0);
  const double dt_s = ds.get_double("dt", 5e-4, "s", 1e-7, 0.1);
  const bool enskog = ds.get_bool("enskog", true);
  const bool position_shift =
      ds.get_bool("position_shift", true);  // the Enskog equation's collisional transfer
  const WedgeConfig c = parse_wedge_config(cfg);
  if (c.checkpoint_interval_s > 0 && c.to_tau(c.checkpoint_interval_s) < 10 * c.to_tau(dt_s))
    throw ConfigError(fmt::format(
        "run.checkpoint_interval: at least 10 DSMC steps ({} s) or 0 for none, found {} s",
        10 * dt_s, c.checkpoint_interval_s));
  std::filesystem::create_directories(out);

  const md::SystemSpec& sp = c.spec;
  const double tau = c.tau(), vu = c.vel();
  dsmc::DsmcSpec spec;
  spec.system = sp;
  spec.weight = weight;
  spec.enskog = enskog;
  spec.position_shift = position_shift;
  if (position_shift && !(c.spec.pair_law.e >= 0.5))
    ds.fail("position_shift",
            "collision.restitution >= 0.5 with the position shift (its displacement sigma (1 + e) "
            "/ (2 e) "
            "grows without bound as e -> 0)",
            fmt::format("{}", c.spec.pair_law.e));
  spec.seed = c.seed;
  spec.dt = c.to_tau(dt_s);
  const Vec3 L = sp.box_hi - sp.box_lo;
  spec.cells = {std::max(1, static_cast<int>(std::round(L.x / cell))),
                std::max(1, static_cast<int>(std::round(L.y / cell))), 1};
  dsmc::Dsmc d(spec, {});

  // the inflow: the MD's sampler, arrivals at the MD's rate over the weight (simulated particles
  // per tau)
  const double rate = inflow_rate(c) / weight;
  const InflowSampler sampler = inflow_sampler(c);
  fields::Accumulator acc = wedge_accumulator(c);

  const double warmup = c.to_tau(c.warmup_time_s), window = c.to_tau(c.window_s),
               dt_sample = c.to_tau(c.sample_interval_s);
  if (dt_sample < spec.dt * (1 - 1e-9))
    throw ConfigError(
        fmt::format("sample.interval: at least dsmc.dt = {} s for a DSMC run, found {} s", dt_s,
                    c.sample_interval_s));
  // steady state by the MD's rule (flow_settled, once per transit), at the latest after
  // run.warmup_time
  const double check_dt = steady_check_interval(c);
  Driver dv;
  dv.next_check = check_dt;
  const fs::path ckpt = out / "checkpoint.h5";
  const double ckpt_dt = c.to_tau(c.checkpoint_interval_s);
  if (resume) {
    if (!fs::exists(ckpt))
      throw IoError(
          fmt::format("dsmc --resume: '{}' does not exist; nothing to resume", ckpt.string()));
    h5::File f(ckpt.string(), h5::File::Mode::read);
    if (f.read_attr_string("/", "format") != kCheckpointFormat)
      throw IoError(fmt::format("dsmc --resume: '{}' is not a DSMC checkpoint", ckpt.string()));
    // the averages so far were taken with the checkpoint's physics and sampling: none of it may
    // change
    check_resume_config(f.read_attr_string("/", "config"), c.effective_toml,
                        {"meta.*", "run.checkpoint_interval", "run.progress"}, ckpt.string());
    read_checkpoint(f, d, dv, acc);
    if (dv.finished && fs::exists(out / "summary.json")) {
      if (!quiet)
        fmt::print(stderr, "[granshock] the DSMC run in {} is complete; nothing to resume\n",
                   out.string());
      return nlohmann::json::parse(read_text(out / "summary.json"));
    }
  } else {
    Rng first(RngPurpose::dsmc_inflow, c.seed, ~0ULL);
    dv.t_arrival = -std::log(1.0 - first.uniform()) / rate;
  }
  if (dv.next_checkpoint == 0) dv.next_checkpoint = ckpt_dt;
  write_text_atomic(out / "config.effective.toml", c.effective_toml);
  auto block_of = [&](double t) {
    return std::clamp(static_cast<int>((t - dv.steady) / window * c.blocks), 0, c.blocks - 1);
  };
  bool sampling = false;
  d.set_pair_observer([&](const Vec3& ri, const Vec3& rj, double virial) {
    if (!sampling) return;
    acc.add_collision(block_of(d.time()), 0.5 * (ri.x + rj.x), 0.5 * (ri.y + rj.y), virial);
  });
  // the trajectory (H5MD, md/trajectory.hpp): a frame at the first step at or after each
  // t = step x interval, at that step's time (the DSMC's state exists at its steps only)
  std::unique_ptr<md::TrajectoryWriter> traj;
  const double traj_dt = c.to_tau(c.trajectory_interval_s);
  if (traj_dt > 0) {
    if (traj_dt < spec.dt * (1 - 1e-9))
      throw ConfigError(fmt::format(
          "output.trajectory_interval: at least dsmc.dt = {} s for a DSMC run, found {} s", dt_s,
          c.trajectory_interval_s));
    md::check_trajectory_budget(warmup + window, traj_dt, d.count(), out,
                                "output.trajectory_interval");
    traj = std::make_unique<md::TrajectoryWriter>(
        out / "trajectory.h5", md::TrajectoryBox{sp.box_lo, sp.box_hi, sp.periodic}, d.count(),
        md::TrajectoryMeta{kVersion, c.effective_toml, c.units.sigma_m, tau, c.units.mass_kg,
                           traj_dt},
        resume ? dv.trajectory_frames : -1);
    if (dv.trajectory_step < 0)
      dv.trajectory_step = static_cast<std::int64_t>(std::ceil(d.time() / traj_dt - 1e-9));
  }
  Progress progress(!quiet && c.progress);
  const auto loop_start = std::chrono::steady_clock::now();
  while (dv.steady < 0 || d.time() < dv.steady + window - 1e-12) {
    sampling = dv.steady >= 0;
    d.step();  // 1.
    // 2. arrivals in (t - dt, t]: each flown from its arrival to now
    Rng rng(RngPurpose::dsmc_inflow, c.seed, d.stats().steps);
    while (dv.t_arrival <= d.time()) {
      md::ParticleState p = sampler.velocity(rng);
      p.r = sampler.position(rng);
      p.id = dv.next_id++;
      if (!d.inject(p, d.time() - dv.t_arrival)) ++dv.rejected;
      dv.t_arrival += -std::log(1.0 - rng.uniform()) / rate;
    }
    if (dv.steady < 0 && d.time() >= dv.next_check - 1e-9) {
      const double n = static_cast<double>(d.count());
      const std::uint64_t out_now = d.stats().removed;
      const double out_rate = static_cast<double>(out_now - dv.last_out) / check_dt;
      const bool settled =
          flow_settled(n, dv.last_count, out_rate, dv.last_out_rate, check_dt, c.steady_tolerance);
      dv.last_count = n, dv.last_out = out_now, dv.last_out_rate = out_rate;
      dv.next_check += check_dt;
      if (settled || d.time() + check_dt > warmup) {
        dv.steady = d.time();
        dv.next_sample = dv.steady;
        dv.in_window0 = d.stats().inserted, dv.out_window0 = d.stats().removed,
        dv.coll_window0 = d.stats().pair_collisions;
      }
    }
    // 3. samples of the window
    while (dv.steady >= 0 && d.time() >= dv.next_sample - 1e-9 * dt_sample &&
           dv.next_sample < dv.steady + window - 1e-9 * dt_sample) {
      const int b = block_of(dv.next_sample);
      acc.add_sample(b);
      acc.add_time(b, dt_sample);
      dv.samples += 1;
      dv.count_sum += static_cast<double>(d.count());
      for (std::size_t i = 0; i < d.count(); ++i)
        acc.add_particle(b, d.positions()[i].x, d.positions()[i].y, d.velocities()[i]);
      dv.next_sample += dt_sample;
    }
    if (traj && d.time() >= static_cast<double>(dv.trajectory_step) * traj_dt - 1e-9 * spec.dt) {
      traj->append(d.time(), dv.trajectory_step, d.ids(), d.positions(), d.velocities(), d.spins());
      dv.trajectory_frames = traj->frames();
      dv.trajectory_step = static_cast<std::int64_t>(std::floor(d.time() / traj_dt + 1e-9)) + 1;
    }
    if (ckpt_dt > 0 &&
        d.time() >= dv.next_checkpoint - 1e-9) {  // between steps: the whole state is here
      dv.next_checkpoint += ckpt_dt;
      write_checkpoint(ckpt, d, dv, acc, c.effective_toml);
    }
    progress.update(dv.steady < 0 ? 0.2 * std::min(1.0, d.time() / std::max(warmup, 1e-9))
                                  : 0.2 + 0.8 * (d.time() - dv.steady) / window,
                    fmt::format("t = {:.3f} s, {} particles{}", d.time() * tau, d.count(),
                                dv.steady < 0 ? " (warming up)" : ""));
  }
  progress.finish();
  if (traj) traj->close();  // checked
  const double loop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();

  // 4. the fields, in the MD's schema
  fields::FinalizeParams fp = wedge_finalize_params(c);
  fp.weight = weight;
  fields::FieldSet fset = acc.finalize(fp);
  fields::add_knudsen_fields(fset, {c.units.sigma_m, sp.pair_law.e});
  fields::write_fields(
      (out / "fields.h5").string(), fset, c.effective_toml,
      provenance_text(fmt::format("dsmc wedge, seed {}", c.seed)), dv.samples * c.sample_interval_s,
      dv.samples, [&] {
        fields::WriteExtras ex{{{"method", "dsmc"}}, &acc, &fp, wedge_geometry_attrs(c)};
        ex.numbers.push_back({"dsmc_weight", weight});
        return ex;
      }());

  // the resolution check: where does the mass sit in cells coarser than its mean free path, or
  // in steps longer than half its collision time?
  double mass = 0, coarse = 0, long_step = 0, mfp_min = INFINITY, tc_min = INFINITY;
  const auto* mfp = fset.find("mean_free_path");
  const auto* tcol = fset.find("collision_time");
  const double cell_x = L.x / spec.cells[0], cell_y = L.y / spec.cells[1];
  for (std::size_t k = 0; mfp && tcol && k < fset.count.size(); ++k) {
    if (!(fset.count[k] > 0) || !std::isfinite(mfp->value[k])) continue;
    mass += fset.count[k];
    if (std::max(cell_x, cell_y) > mfp->value[k]) coarse += fset.count[k];
    if (dt_s > 0.5 * tcol->value[k]) long_step += fset.count[k];
    mfp_min = std::min(mfp_min, mfp->value[k]);
    tc_min = std::min(tc_min, tcol->value[k]);
  }
  const dsmc::DsmcStats& st = d.stats();
  const double win_s = window * tau;
  nlohmann::ordered_json j = provenance("dsmc (wedge)", c.description, c.seed);
  j["method"] = {
      {"equation",
       enskog ? "inelastic Enskog-Boltzmann (chi = g0_CS of the cell)" : "inelastic Boltzmann"},
      {"collision_selection", "Bird's no-time-counter, contact directions uniform on the sphere"},
      {"collision_operator", "Walton's (md::collide_pair), the MD's coefficients"},
      {"position_shift",
       position_shift ? "sigma (1 + e) / (2 e) along the contact direction after each "
                        "collision (the collisional transfer, consistent Boltzmann algorithm)"
                      : "none (collisional transfer not represented)"},
      {"position_shifts_skipped", d.shifts_skipped()},
      {"weight", weight},
      {"cell_sigma", {cell_x, cell_y, L.z}},
      {"dt_s", dt_s}};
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
  j["inflow_rate_expected"] = rate * weight / tau;
  j["rate_units"] = "grains/s";
  j["inflow_rejected_total"] = dv.rejected;
  j["steps"] = st.steps;
  j["collisions_total"] = st.pair_collisions;
  j["collisions_in_window"] = st.pair_collisions - dv.coll_window0;
  j["grain_collision_rate"] =
      win_s > 0 ? weight * static_cast<double>(st.pair_collisions - dv.coll_window0) / win_s : 0.0;
  j["collision_candidates_total"] = st.candidates;
  j["wall_collisions_total"] = st.wall_collisions;
  j["energy_balance_error"] =
      [&] {  // mechanical energy now + dissipated + carried out - brought in
        const double in = st.inserted_energy;
        return in > 0 ? (d.mechanical_energy() + st.dissipated + st.removed_energy - in) / in : 0.0;
      }();
  j["wall_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  j["loop_seconds"] = loop_s;
  j["collisions_per_second"] = static_cast<double>(st.pair_collisions) / std::max(loop_s, 1e-12);
  j["inflow"] = inflow_summary(c);
  j["gravity_ms2"] = c.g_ms2;
  j["free_stream_acceleration_ms2"] =
      free_stream_acceleration(fset, c.apex_x, c.width, c.inlet_height, c.units.sigma_m);
  j["resolution"] = {
      {"mean_free_path_min_sigma", mfp_min},
      {"collision_time_min_s", tc_min},
      {"mass_in_cells_coarser_than_mean_free_path", mass > 0 ? coarse / mass : 0.0},
      {"mass_where_dt_exceeds_half_the_collision_time", mass > 0 ? long_step / mass : 0.0},
      {"note",
       "Bird's rule: collision cells below the local mean free path and steps below the "
       "collision time; the fractions are of the sampled mass"}};
  j["units"] = {{"sigma_m", c.units.sigma_m}, {"time_unit_s", tau}, {"velocity_unit_m_s", vu}};
  j["resumed"] = resume;
  j["outputs"] = {"summary.json", "fields.h5", "fields.xdmf", "config.effective.toml"};
  if (ckpt_dt >
      0) {  // the final checkpoint: the run's end, marked finished (a later resume is a no-op)
    dv.finished = true;
    write_checkpoint(ckpt, d, dv, acc, c.effective_toml);
    j["outputs"].push_back("checkpoint.h5");
  }
  if (traj) j["outputs"].push_back("trajectory.h5");
  null_non_finite(j);
  write_text_atomic(out / "summary.json", j.dump(2) + "\n");
  return nlohmann::json::parse(j.dump());
}

}  // namespace granshock::wedge
