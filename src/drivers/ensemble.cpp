// SPDX-License-Identifier: MIT
/// @file Replicas and sweeps (see ensemble.hpp).
#include "drivers/run_kind.hpp"
#include "drivers/ensemble.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <chrono>
#include <cstring>
#include <cmath>
#include <map>
#include <set>

#include "core/provenance.hpp"
#include "core/run_dir.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/io.hpp"
#include "core/json.hpp"
#include "core/rng.hpp"
#include "fields/merge.hpp"
#include "granshock/version.hpp"
#include "md/config.hpp"
#include "md/run.hpp"
#include "parallel/parallel.hpp"
#include "drivers/continuum_run.hpp"
#include "drivers/dsmc_run.hpp"
#include "drivers/md_wedge.hpp"
#include "setups/wedge/wedge.hpp"

namespace granshock::wedge {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Run any config (wedge MD, DSMC, continuum or homogeneous MD) into `out`.
json run_any(const std::string& config, const std::vector<std::string>& sets, const fs::path& out,
             bool quiet, bool resume) {
  Config cfg = Config::load(config, sets);
  const RunKind kind = classify(cfg);
  if (kind == RunKind::continuum) return run_continuum(cfg, out, quiet).summary;
  if (kind == RunKind::dsmc)
    return run_dsmc(cfg, out, quiet, resume && fs::exists(out / "checkpoint.h5")).summary;
  if (kind == RunKind::wedge_md) {
    const WedgeConfig wc = parse_wedge_config(cfg);
    WedgeRunOptions wo{out, quiet, resume && fs::exists(out / "checkpoint.h5"), {}};
    return json::parse(run_wedge(wc, wo).summary.dump());
  }
  const md::MdConfig mc = md::parse_md_config(cfg);
  md::RunOptions ro;
  ro.out = out;
  ro.quiet = quiet;
  ro.resume = resume && fs::exists(out / "checkpoint.h5");
  return json::parse(md::run_md(mc, ro).dump());
}

// The top-level numbers of a summary (what sweep.json/csv report per point).
json numbers_of(const json& s) {
  json n = json::object();
  for (const auto& [k, v] : s.items())
    if (v.is_number() && k != "seed") n[k] = v;
  return n;
}

// Each replica's run (into `reps`) and the mean and standard error between the replicas of
// their headline numbers (into `out`, and as summary.json's between_replica_statistics).
json replica_statistics(const fs::path& dir0, int K, json& reps,
                        std::map<std::string, ReplicasResult::Stat>& out) {
  std::map<std::string, std::vector<double>> vals;
  for (int k = 0; k < K; ++k) {
    const fs::path dir = dir0 / fmt::format("replica-{}", k);
    const json s = json::parse(read_text(dir / "summary.json"));
    const json rj = json::parse(read_text(dir / "replica.json"));
    reps.push_back({{"replica", k},
                    {"dir", dir.string()},
                    {"seed", rj["seed"]},
                    {"rank", rj["rank"]},
                    {"wall_seconds", rj["wall_seconds"]}});
    for (const char* key :
         {"free_stream_acceleration_ms2", "mach_inlet", "mach_tip", "max_horizontal_velocity_ms",
          "shock_angle_left_deg", "shock_angle_right_deg", "particles_in_cell_mean"})
      if (s.contains(key) && s[key].is_number()) vals[key].push_back(s[key].get<double>());
  }
  json stats = json::object();
  for (const auto& [key, v] : vals) {
    ReplicasResult::Stat& st = out[key];
    for (double x : v) st.mean += x / v.size();
    double s2 = 0;
    for (double x : v) s2 += (x - st.mean) * (x - st.mean);
    st.stderr_ = v.size() > 1 ? std::sqrt(s2 / (v.size() - 1) / v.size()) : NAN;
    st.n = v.size();
    stats[key] = {{"mean", st.mean}, {"stderr", st.stderr_}, {"n", st.n}};
  }
  return stats;
}

}  // namespace

ReplicasResult run_replicas(const EnsembleOptions& opt, int K) {
  const auto t0 = std::chrono::steady_clock::now();
  if (K < 1) throw ConfigError(fmt::format("--replicas: expected at least 1, found {}", K));
  Config probe = Config::load(opt.config, opt.sets);
  if (classify(probe) != RunKind::wedge_md)
    throw ConfigError(
        fmt::format("--replicas: '{}' is {}; replicas merge the time-averaged fields of wedge MD "
                    "runs",
                    opt.config, describe(classify(probe))));
  const WedgeConfig base = parse_wedge_config(probe);
  const int R = parallel::rank(), S = parallel::size();
  if (R == 0) fs::create_directories(opt.out);
  parallel::barrier();
  std::vector<int> mine;
  for (int k = R; k < K; k += S) mine.push_back(k);
  for (int k : mine) {
    const std::uint64_t seed = Rng::replica_seed(base.seed, static_cast<std::uint64_t>(k));
    const fs::path dir = opt.out / fmt::format("replica-{}", k);
    std::vector<std::string> sets = opt.sets;
    sets.push_back(fmt::format("run.seed={}", seed));
    const auto r0 = std::chrono::steady_clock::now();
    if (opt.resume && fs::exists(dir / "summary.json") && fs::exists(dir / "fields.h5")) {
      fmt::print("[replicas] rank {}: replica {} already finished, kept\n", R, k);
    } else {
      run_any(opt.config, sets, dir, opt.quiet || R != 0, opt.resume);
    }
    json rj = {{"replica", k}, {"seed", seed}, {"base_seed", base.seed},
               {"rank", R},    {"ranks", S},   {"wall_seconds", seconds_since(r0)}};
    write_text_atomic(dir / "replica.json", rj.dump(2) + "\n");
    std::fflush(stdout);
  }
  // Reduce: one block per replica, [sums K x per_block | samples K | times K]; each rank fills the
  // slots of its own replicas, zeros elsewhere, so the sum is exact.
  std::string sizes;
  if (R == 0) {
    const auto r = fields::read_raw((opt.out / "replica-0" / "fields.h5").string());
    sizes = fmt::format(
        "{}", static_cast<std::size_t>(fields::Accumulator::kQuantities) * r.acc.grid().size());
  }
  parallel::broadcast(sizes);
  const std::size_t per_block = std::stoull(sizes);
  std::vector<double> buf(static_cast<std::size_t>(K) * per_block + 2 * static_cast<std::size_t>(K),
                          0.0);
  for (int k : mine) {
    const auto r =
        fields::read_raw((opt.out / fmt::format("replica-{}", k) / "fields.h5").string());
    if (r.acc.raw().size() != static_cast<std::size_t>(r.acc.blocks()) * per_block)
      throw IoError(fmt::format("replica {}: its grid differs from replica 0's", k));
    double* dst = buf.data() + static_cast<std::size_t>(k) * per_block;
    for (int b = 0; b < r.acc.blocks(); ++b) {
      const double* src = r.acc.raw().data() + static_cast<std::size_t>(b) * per_block;
      for (std::size_t i = 0; i < per_block; ++i) dst[i] += src[i];
      buf[static_cast<std::size_t>(K) * per_block + k] += r.acc.samples()[b];
      buf[static_cast<std::size_t>(K) * per_block + K + k] += r.acc.times()[b];
    }
  }
  parallel::reduce_sum_to_root(buf);
  if (R != 0) return {};
  ReplicasResult res;
  res.root = true;
  res.replicas = K;
  res.ranks = S;
  const auto like = fields::read_raw((opt.out / "replica-0" / "fields.h5").string());
  fields::Accumulator m(like.acc.grid(), K);
  std::copy(buf.begin(),
            buf.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(K) * per_block),
            m.raw().begin());
  for (int k = 0; k < K; ++k) {
    m.samples()[k] = buf[static_cast<std::size_t>(K) * per_block + k];
    m.times()[k] = buf[static_cast<std::size_t>(K) * per_block + K + k];
  }
  std::vector<std::string> sources;
  for (int k = 0; k < K; ++k)
    sources.push_back((opt.out / fmt::format("replica-{}", k) / "fields.h5").string());
  fields::write_merged((opt.out / "fields.h5").string(), m, like, sources, like.window_s * K);
  // summary: per-replica numbers, their mean and the standard error between replicas
  json reps = json::array();
  const json stats = replica_statistics(opt.out, K, reps, res.between_replicas);
  json j = provenance("md --replicas");
  j["config"] = opt.config;
  j["base_seed"] = base.seed;
  j["replicas"] = K;
  j["ranks"] = S;
  j["mpi"] = parallel::active();
  j["replica_runs"] = reps;
  j["between_replica_statistics"] = stats;
  j["merge"] =
      "fields.h5: exact sum of the replicas' raw moments (MPI_Reduce), one block per replica; "
      "*_stderr from "
      "the spread between replicas";
  res.wall_seconds = seconds_since(t0);
  j["wall_seconds"] = res.wall_seconds;
  j["outputs"] = {"fields.h5", "fields.xdmf", "summary.json", "replica-K/"};
  null_non_finite(j);
  write_summary(opt.out, j.dump(2) + "\n");
  return res;
}

std::vector<std::vector<std::string>> sweep_points(const std::vector<std::string>& params,
                                                   const std::vector<std::string>& sets) {
  if (params.empty()) throw ConfigError("sweep: give at least one --param section.key=v1,v2,...");
  std::vector<std::pair<std::string, std::vector<std::string>>> axes;
  std::set<std::string> seen;
  for (const auto& p : params) {
    const auto eq = p.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == p.size() ||
        p.substr(0, eq).find('.') == std::string::npos)
      throw ConfigError(fmt::format("--param '{}': expected section.key=v1,v2,...", p));
    const std::string key = p.substr(0, eq);
    if (!seen.insert(key).second) throw ConfigError(fmt::format("--param {}: given twice", key));
    std::vector<std::string> vals;
    std::string cur;
    int depth = 0;  // commas inside [...] belong to the value (TOML arrays)
    for (char c : p.substr(eq + 1)) {
      if (c == '[') ++depth;
      if (c == ']') --depth;
      if (c == ',' && depth == 0) {
        vals.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    vals.push_back(cur);
    for (const auto& v : vals)
      if (v.empty()) throw ConfigError(fmt::format("--param '{}': an empty value", p));
    axes.emplace_back(key, vals);
  }
  for (const auto& set : sets) {
    const std::string key = set.substr(0, set.find('='));
    if (seen.count(key))
      throw ConfigError(fmt::format(
          "--set {} and --param {}: the key is given twice (the sweep's --param value would "
          "replace the --set one at every point); give it once",
          set, key));
  }
  double count = 1;  // before any point is built: the product of the axes' lengths
  for (const auto& a : axes) count *= static_cast<double>(a.second.size());
  if (count > static_cast<double>(kMaxSweepPoints))
    throw ConfigError(fmt::format(
        "sweep: the --param lists make {:.0f} points; at most {} in one sweep (split it into "
        "several --out directories)",
        count, kMaxSweepPoints));
  std::vector<std::vector<std::string>> pts{{}};
  for (const auto& [key, vals] : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& pt : pts)
      for (const auto& v : vals) {
        auto q = pt;
        q.push_back(key + "=" + v);
        next.push_back(q);
      }
    pts = std::move(next);
  }
  return pts;
}

namespace {

/// Where the sweep's points live and what state each is in (status.json).
struct SweepDirs {
  fs::path out;
  fs::path dir_of(std::int64_t i) const { return out / fmt::format("point-{:03d}", i); }
  std::string state_of(std::int64_t i) const {
    const fs::path p = dir_of(i) / "status.json";
    if (!fs::exists(p)) return "";
    try {
      return json::parse(read_text(p)).value("state", "");
    } catch (const std::exception&) {
      return "";
    }
  }
};

std::string describe_point(const std::vector<std::string>& point) {
  std::string desc;
  for (const auto& s : point) desc += (desc.empty() ? "" : ", ") + s;
  return desc;
}

// 1. (rank 0) every point's config parses; a resume continues the same plan or nothing; the plan
// written as sweep.plan.json
void plan_sweep(const EnsembleOptions& opt, const std::vector<std::vector<std::string>>& points,
                const SweepDirs& sd) {
  const auto N = static_cast<std::int64_t>(points.size());
  // every point's config must parse before anything runs (TOML syntax; values are checked by the
  // run, and a point whose value is refused is recorded as failed)
  for (const auto& pt : points) {
    auto sets = opt.sets;
    sets.insert(sets.end(), pt.begin(), pt.end());
    Config c = Config::load(opt.config, sets);
    (void)c;
  }
  fs::create_directories(opt.out);
  if (opt.resume) {
    // a point directory belongs to the point it was run for: a different --param list or
    // --set would keep old results under new labels
    for (std::int64_t i = 0; fs::exists(sd.dir_of(i) / "point.json"); ++i) {
      json was;
      try {
        was = json::parse(read_text(sd.dir_of(i) / "point.json"));
      } catch (const std::exception&) {
        throw IoError(fmt::format("sweep --resume: '{}' is not readable JSON",
                                  (sd.dir_of(i) / "point.json").string()));
      }
      const json now_set = i < N ? json(points[i]) : json(nullptr);
      if (i >= N || was.value("set", json()) != now_set ||
          was.value("common_set", json()) != json(opt.sets) ||
          was.value("config", std::string()) != opt.config)
        throw ConfigError(fmt::format(
            "sweep --resume refused: {} was run with {} (config {}, --set {}), the new plan {}; "
            "resume with the same "
            "config, --set and --param list, or choose another --out",
            sd.dir_of(i).string(), was.value("set", json()).dump(),
            was.value("config", std::string("?")), was.value("common_set", json()).dump(),
            i < N ? fmt::format("puts {} there", now_set.dump())
                  : fmt::format("has only {} points", N)));
    }
    for (std::int64_t i = 0; i < N; ++i) {
      const std::string st = sd.state_of(i);
      const std::string desc = describe_point(points[i]);
      if (st == "running") {
        const json sj = json::parse(read_text(sd.dir_of(i) / "status.json"));
        fmt::print(
            "[sweep] point {} ({}) was started by rank {} (pid {} on {}) and never finished "
            "(lost): running it "
            "again\n",
            i, desc, sj.value("rank", -1), sj.value("pid", -1), sj.value("host", "?"));
      } else if (st == "failed")
        fmt::print("[sweep] point {} ({}) failed before: running it again\n", i, desc);
      else if (st == "done")
        fmt::print("[sweep] point {} ({}) finished before: kept\n", i, desc);
    }
  }
  json plan = json::array();
  for (std::int64_t i = 0; i < N; ++i)
    plan.push_back({{"index", i}, {"set", points[i]}, {"dir", sd.dir_of(i).string()}});
  write_text_atomic(opt.out / "sweep.plan.json", plan.dump(2) + "\n");
}

// 2. (every rank) points taken from the shared counter until none is left; each point's
// status.json says running, then done or failed (with the error)
void run_points(const EnsembleOptions& opt, const std::vector<std::vector<std::string>>& points,
                const SweepDirs& sd) {
  const int R = parallel::rank();
  const auto N = static_cast<std::int64_t>(points.size());
  std::string host(256, '\0');
  if (::gethostname(host.data(), host.size()) != 0) host = "unknown";
  host.resize(std::strlen(host.c_str()));
  parallel::SharedCounter next;
  for (std::int64_t i = next.fetch_add(1); i < N; i = next.fetch_add(1)) {
    const fs::path dir = sd.dir_of(i);
    if (opt.resume && sd.state_of(i) == "done") continue;
    fs::create_directories(dir);
    json pj = {{"index", i}, {"set", points[i]}, {"config", opt.config}, {"common_set", opt.sets}};
    write_text_atomic(dir / "point.json", pj.dump(2) + "\n");
    write_text_atomic(
        dir / "status.json",
        json{{"state", "running"}, {"rank", R}, {"pid", ::getpid()}, {"host", host}}.dump(2) +
            "\n");
    auto sets = opt.sets;
    sets.insert(sets.end(), points[i].begin(), points[i].end());
    const auto p0 = std::chrono::steady_clock::now();
    json st;
    try {
      run_any(opt.config, sets, dir, true, opt.resume);
      st = {{"state", "done"},
            {"rank", R},
            {"pid", ::getpid()},
            {"host", host},
            {"wall_seconds", seconds_since(p0)}};
    } catch (const Error& e) {
      st = {{"state", "failed"}, {"rank", R},         {"pid", ::getpid()},
            {"host", host},      {"error", e.what()}, {"wall_seconds", seconds_since(p0)}};
    }
    write_text_atomic(dir / "status.json", st.dump(2) + "\n");
    fmt::print("[sweep] rank {}: point {} ({} of {}: {}) {} in {:.1f} s{}\n", R, i, i + 1, N,
               describe_point(points[i]), st["state"].get<std::string>(),
               st["wall_seconds"].get<double>(),
               st.contains("error") ? ": " + st["error"].get<std::string>() : "");
    std::fflush(stdout);
  }
}

// sweep.csv: one row per point, its parameters and every number of its summary
std::string sweep_csv(const json& rows, const std::vector<std::string>& first_point,
                      const std::vector<std::string>& cols) {
  std::string csv = "index,state";
  std::vector<std::string> pkeys;
  for (const auto& s : first_point) pkeys.push_back(s.substr(0, s.find('=')));
  for (const auto& k : pkeys) csv += "," + k;
  for (const auto& c : cols) csv += "," + c;
  csv += "\n";
  for (const auto& r : rows) {
    csv += fmt::format("{},{}", r["index"].get<std::int64_t>(), r["state"].get<std::string>());
    for (const auto& k : pkeys) csv += "," + r["params"][k].get<std::string>();
    for (const auto& c : cols) {
      csv += ",";
      if (r.contains("results") && r["results"].contains(c) && r["results"][c].is_number())
        csv += fmt::format("{:.10g}", r["results"][c].get<double>());
    }
    csv += "\n";
  }
  return csv;
}

}  // namespace

// The sweep in three stages: 1. the plan (rank 0); 2. the points, dynamically balanced over the
// ranks; 3. (rank 0) sweep.json and sweep.csv from every point's status and summary.
SweepResult run_sweep(const EnsembleOptions& opt, const std::vector<std::string>& params) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto points = sweep_points(params, opt.sets);
  const int R = parallel::rank(), S = parallel::size();
  const auto N = static_cast<std::int64_t>(points.size());
  const SweepDirs sd{opt.out};
  // 1.
  if (R == 0) plan_sweep(opt, points, sd);
  std::fflush(stdout);
  parallel::barrier();
  // 2.
  run_points(opt, points, sd);
  parallel::barrier();
  if (R != 0) return {};
  // 3.
  json rows = json::array();
  std::vector<std::string> cols;
  std::set<std::string> colset;
  int done = 0, failed = 0, lost = 0;
  for (std::int64_t i = 0; i < N; ++i) {
    const fs::path dir = sd.dir_of(i);
    json st = fs::exists(dir / "status.json") ? json::parse(read_text(dir / "status.json"))
                                              : json{{"state", "lost"}};
    json row = {{"index", i}, {"dir", dir.string()}, {"state", st.value("state", "lost")}};
    json ps = json::object();
    for (const auto& s : points[i]) ps[s.substr(0, s.find('='))] = s.substr(s.find('=') + 1);
    row["params"] = ps;
    if (st.contains("error")) row["error"] = st["error"];
    if (row["state"] == "done" && fs::exists(dir / "summary.json")) {
      row["results"] = numbers_of(json::parse(read_text(dir / "summary.json")));
      for (const auto& [k, v] : row["results"].items())
        if (colset.insert(k).second) cols.push_back(k);
      ++done;
    } else if (row["state"] == "failed") {
      ++failed;
    } else {
      row["state"] = "lost";
      ++lost;
    }
    rows.push_back(row);
  }
  json j = provenance("sweep");
  j["config"] = opt.config;
  j["params"] = params;
  j["ranks"] = S;
  j["mpi"] = parallel::active();
  SweepResult res;
  res.root = true;
  res.points = N;
  res.done = done, res.failed = failed, res.lost = lost, res.ranks = S;
  res.wall_seconds = seconds_since(t0);
  j["points"] = res.points;
  j["done"] = res.done;
  j["failed"] = res.failed;
  j["lost"] = res.lost;
  j["wall_seconds"] = res.wall_seconds;
  j["results"] = rows;
  null_non_finite(j);
  // sweep.json marks a finished sweep: written last (a kill between the two left a "finished"
  // sweep without its sweep.csv)
  write_csv_atomic(opt.out / "sweep.csv", sweep_csv(rows, points[0], cols));
  write_text_atomic(opt.out / "sweep.json", j.dump(2) + "\n");
  return res;
}

}  // namespace granshock::wedge
