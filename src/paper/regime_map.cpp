// SPDX-License-Identifier: MIT
#include "paper/regime_map.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>

#include "analysis/wedge_analysis.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/io.hpp"
#include "core/run_dir.hpp"
#include "drivers/continuum_run.hpp"
#include "drivers/ensemble.hpp"
#include "fields/analysis.hpp"

namespace granshock::wedge {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;
using json = nlohmann::json;

namespace {

const char* const kFields[] = {"volume_fraction", "ux", "uy", "T"};

std::string list_of(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ",") + fmt::format("{}", x);
  return s;
}

json read_json_or(const fs::path& p, json fallback) {
  return fs::exists(p) ? json::parse(read_text(p)) : fallback;
}

// 2.-3. one point: its continuum run (unless a resumed map has it) and its two comparisons
json point_row(const RegimeMapOptions& o, const fs::path& pd) {
  const std::string p = pd.filename().string();
  std::map<std::string, std::string> params;
  const json point = json::parse(read_text(pd / "point.json"));  // (a range-for over a member
  for (const auto& kv : point["set"]) {                          // of a temporary dangles)
    const std::string s = kv.get<std::string>();
    params[s.substr(0, s.find('='))] = s.substr(s.find('=') + 1);
  }
  json row = {
      {"point", p},
      {"mach", std::stod(params.at("inflow.mach"))},
      {"volume_fraction", std::stod(params.at("inflow.volume_fraction"))},
      {"restitution", std::stod(params.at("collision.restitution"))},
      {"md_state", read_json_or(pd / "status.json", json::object()).value("state", "unknown")}};
  const fs::path md_fields = pd / "fields.h5";
  if (!fs::exists(md_fields)) {
    row["continuum_state"] = "no MD fields";
    return row;
  }
  const fs::path cdir = o.out / "continuum" / p;
  if (!(o.resume && fs::exists(cdir / "summary.json"))) {
    try {
      const RunDirLock lock(cdir, RunDirMode::force);
      Config cfg = Config::load(
          (o.configs / "paper" / "continuum.toml").string(),
          {fmt::format("continuum.cell={}", o.cell_sigma),
           fmt::format("collision.restitution={}", params.at("collision.restitution")),
           "inflow.from_fields=" + md_fields.string(),
           "gravity.from_summary=" + (pd / "summary.json").string(), "run.progress=false"});
      run_continuum(cfg, cdir, true);
    } catch (const std::exception& e) {
      row["continuum_error"] = e.what();
    }
  }
  const json cs = read_json_or(cdir / "summary.json", json::object());
  row["continuum_state"] = cs.value("state", "failed");
  row["continuum_stop"] =
      cs.contains("implicit") ? cs["implicit"].value("stop_reason", "") : std::string();
  const json md_sum = json::parse(read_text(pd / "summary.json"));
  row["mach_inlet_measured"] = md_sum.value("mach_inlet", json());
  row["mach_tip_md"] = md_sum.value("mach_tip", json());
  if (row["continuum_state"] != "steady" && row["continuum_state"] != "not_steady") return row;
  std::string cfg_text;
  const auto a = fields::read_fields(md_fields.string(), &cfg_text);
  const auto b = fields::read_fields((cdir / "fields.h5").string());
  const auto w = wedge_of_config(cfg_text);
  for (const auto& [tag, kn] : {std::pair<std::string, double>{"", 0.0}, {"_kn", o.kn_max}}) {
    const fs::path cmp = o.out / "compare" / fmt::format("{}{}.json", p, tag);
    fs::create_directories(cmp.parent_path());
    try {
      CompareRequest req{
          md_fields.string(), (cdir / "fields.h5").string(), "window", 5.0, 5.0, kn, ""};
      const auto r = compare_files(req, w.get(), a, b);
      write_text_atomic(cmp, r.report.dump(2) + "\n");
      for (const auto& f : r.comparison.fields)
        for (const char* name : kFields)
          if (f.name == name) {
            auto num = [](double v) { return std::isfinite(v) ? json(v) : json(); };
            row[fmt::format("rms_{}{}", name, tag)] = num(f.rms_relative);
            row[fmt::format("noise_{}{}", name, tag)] = num(f.noise_floor);
            row["bins" + tag] = f.bins;
          }
    } catch (const std::exception& e) {
      row["compare_error" + tag] = e.what();
    }
  }
  return row;
}

// A point's row computed in a child process (it stops with this one), left in OUT/rows/.
pid_t start_point(const RegimeMapOptions& o, const fs::path& pd, const fs::path& row_file) {
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw IoError("regime map: fork failed");
  if (pid > 0) return pid;
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(143);
  int rc = 0;
  try {
    write_text_atomic(row_file, point_row(o, pd).dump() + "\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "regime map: point %s: %s\n", pd.filename().c_str(), e.what());
    rc = 1;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  ::_exit(rc);
}

std::vector<json> point_rows(const RegimeMapOptions& o, const std::vector<fs::path>& points) {
  std::vector<json> rows(points.size());
  if (o.jobs <= 1) {
    for (std::size_t i = 0; i < points.size(); ++i) rows[i] = point_row(o, points[i]);
    return rows;
  }
  const fs::path rows_dir = o.out / "rows";
  fs::create_directories(rows_dir);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  auto file_of = [&](std::size_t i) {
    return rows_dir / (points[i].filename().string() + ".json");
  };
  while (next < points.size() || !running.empty()) {
    while (next < points.size() && static_cast<int>(running.size()) < o.jobs) {
      fs::remove(file_of(next));
      running[start_point(o, points[next], file_of(next))] = next;
      ++next;
    }
    int status = 0;
    const pid_t done = ::waitpid(-1, &status, 0);
    if (done < 0) throw IoError("regime map: waitpid failed");
    const auto it = running.find(done);
    if (it == running.end()) continue;
    const std::size_t i = it->second;
    running.erase(it);
    rows[i] = fs::exists(file_of(i))
                  ? json::parse(read_text(file_of(i)))
                  : json{{"point", points[i].filename().string()},
                         {"continuum_state", "failed"},
                         {"continuum_error",
                          fmt::format("the point's process ended with status {}", status)}};
  }
  return rows;
}

// 4. regime.csv: the four axes' columns first, the others in name order
void write_csv(const fs::path& path, const std::vector<json>& rows) {
  const std::vector<std::string> first = {"mach", "point", "restitution", "volume_fraction"};
  std::set<std::string> rest;
  for (const auto& r : rows)
    for (const auto& [k, v] : r.items())
      if (std::find(first.begin(), first.end(), k) == first.end()) rest.insert(k);
  std::vector<std::string> keys = first;
  keys.insert(keys.end(), rest.begin(), rest.end());
  std::string text;
  for (std::size_t k = 0; k < keys.size(); ++k) text += (k ? "," : "") + keys[k];
  text += "\n";
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < keys.size(); ++k) {
      if (k) text += ",";
      if (!r.contains(keys[k]) || r[keys[k]].is_null()) continue;
      const json& v = r[keys[k]];
      std::string cell = v.is_string()         ? v.get<std::string>()
                         : v.is_number_float() ? fmt::format("{}", v.get<double>())
                                               : v.dump();
      std::replace(cell.begin(), cell.end(), ',', ';');
      std::replace(cell.begin(), cell.end(), '\n', ' ');
      text += cell;
    }
    text += "\n";
  }
  write_text_atomic(path, text);
}

}  // namespace

ojson run_regime_map(const RegimeMapOptions& o) {
  for (const auto& [name, v] : {std::pair<const char*, const std::vector<double>*>{"mach", &o.mach},
                                {"volume_fraction", &o.volume_fraction},
                                {"restitution", &o.restitution}})
    if (v->empty()) throw ConfigError(fmt::format("regime map: no {} values given", name));
  if (o.jobs < 1)
    throw ConfigError(
        fmt::format("regime map: jobs expects a positive number of processes, found {}", o.jobs));
  for (const char* f : {"wedge_matched.toml", "continuum.toml"})
    if (!fs::exists(o.configs / "paper" / f))
      throw ConfigError(fmt::format("regime map: '{}' not found (give the configs directory)",
                                    (o.configs / "paper" / f).string()));
  fs::create_directories(o.out);
  // 1. the MD sweep
  const fs::path md_dir = o.out / "md";
  const bool resume_sweep = o.resume && fs::exists(md_dir / "sweep.json");
  const std::vector<std::string> params = {"inflow.mach=" + list_of(o.mach),
                                           "inflow.volume_fraction=" + list_of(o.volume_fraction),
                                           "collision.restitution=" + list_of(o.restitution)};
  const std::vector<std::string> sets = {fmt::format("sample.window={}", o.window_s),
                                         "run.progress=false"};
  write_text_atomic(
      o.out / "sweep.log",
      fmt::format("MD sweep of {} over {}, {}, {} with {}, {}{}\n",
                  (o.configs / "paper" / "wedge_matched.toml").string(), params[0], params[1],
                  params[2], sets[0], sets[1], resume_sweep ? " (resumed)" : ""));
  {
    const RunDirLock lock(md_dir, resume_sweep ? RunDirMode::resume : RunDirMode::force);
    const SweepResult s = run_sweep(
        {(o.configs / "paper" / "wedge_matched.toml").string(), sets, md_dir, true, resume_sweep},
        params);
    if (s.done == 0)
      throw IoError(fmt::format("regime map: the MD sweep finished none of its points; see {}",
                                (md_dir / "sweep.json").string()));
  }
  std::vector<fs::path> points;
  for (const auto& d : fs::directory_iterator(md_dir))
    if (d.is_directory() && d.path().filename().string().rfind("point-", 0) == 0)
      points.push_back(d.path());
  std::sort(points.begin(), points.end());
  // 2.-3. the points' continuum runs and comparisons, `jobs` at a time, rows in point order
  const std::vector<json> rows = point_rows(o, points);
  // 4. the tables
  write_csv(o.out / "regime.csv", rows);
  ojson out;
  out["definition"] = fmt::format(
      "rms relative difference |C - MD|_2 / |MD|_2 in the paper's Fig. 2 window (granshock "
      "compare --region window); *_kn: restricted to bins where kn_gradient and kn_strain of both "
      "are below {}; theory-matched MD, continuum on {} sigma cells, MD window {} s",
      o.kn_max, o.cell_sigma, o.window_s);
  out["axes"] = {{"mach", o.mach},
                 {"volume_fraction", o.volume_fraction},
                 {"restitution", o.restitution},
                 {"kn_max", o.kn_max}};
  out["points"] = rows;
  write_text_atomic(o.out / "regime.json", out.dump(1) + "\n");
  return out;
}

}  // namespace granshock::wedge
