// SPDX-License-Identifier: MIT
/// @file Exact merging of fields (see merge.hpp).
#include "fields/merge.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "fields/knudsen.hpp"

namespace granshock::fields {

RawFields read_raw(const std::string& path) {
  if (!std::filesystem::exists(path))
    throw IoError(fmt::format("fields file '{}': no such file", path));
  h5::File f(path, h5::File::Mode::read);
  if (!f.exists("raw/sums"))
    throw IoError(
        fmt::format("'{}': no raw sums (group 'raw'); only fields that keep their raw sums (as MD "
                    "runs write them) can be merged exactly",
                    path));
  RawFields r;
  r.path = path;
  const auto blocks = f.read_attr_int64("raw", "blocks");
  Grid2D g;
  g.x0 = f.read_attr_double("raw", "grid_x0");
  g.y0 = f.read_attr_double("raw", "grid_y0");
  g.dx = f.read_attr_double("raw", "grid_dx");
  g.dy = f.read_attr_double("raw", "grid_dy");
  const auto x = f.read_double("x"), y = f.read_double("y");
  g.nx = static_cast<int>(x.size());
  g.ny = static_cast<int>(y.size());
  if (blocks < 1 || g.nx < 1 || g.ny < 1)
    throw IoError(
        fmt::format("'{}': raw group with {} blocks, {} x {} bins", path, blocks, g.nx, g.ny));
  r.acc = Accumulator(g, static_cast<int>(blocks));
  const auto sums = f.read_double("raw/sums", g.size());
  if (sums.size() != r.acc.raw().size())
    throw IoError(fmt::format(
        "'{}': raw/sums has {} values, expected {} ({} blocks x {} quantities x {} bins)", path,
        sums.size(), r.acc.raw().size(), blocks, Accumulator::kQuantities, g.size()));
  r.acc.raw() = sums;
  const auto samples = f.read_double("raw/samples"), times = f.read_double("raw/times");
  if (samples.size() != static_cast<std::size_t>(blocks) ||
      times.size() != static_cast<std::size_t>(blocks))
    throw IoError(
        fmt::format("'{}': raw/samples or raw/times does not have {} blocks", path, blocks));
  r.acc.samples() = samples;
  r.acc.times() = times;
  r.solid = f.read_double("raw/solid", static_cast<std::size_t>(g.nx));
  if (r.solid.size() != g.size())
    throw IoError(fmt::format("'{}': raw/solid does not match the grid", path));
  r.params.gap = f.read_attr_double("raw", "gap");
  r.params.diameter = f.read_attr_double("raw", "diameter");
  r.params.mass = f.read_attr_double("raw", "mass");
  r.params.restitution = f.read_attr_double("raw", "restitution");
  r.params.velocity_unit = f.read_attr_double("raw", "velocity_unit");
  r.params.pressure_unit = f.read_attr_double("raw", "pressure_unit");
  try {
    r.params.sigma_m = f.read_attr_double("raw", "sigma_m");
  } catch (const Error&) {  // written before the Knudsen fields: the merge has none
  }
  if (f.has_attr("raw", "weight"))
    r.params.weight = f.read_attr_double("raw", "weight");  // DSMC's F_N
  r.config = f.read_attr_string("/", "config");
  r.source = f.read_attr_string("/", "source");
  r.window_s = f.read_attr_double("/", "averaging_window_s");
  r.samples = f.read_attr_double("/", "samples");
  try {
    r.lacks = f.read_attr_string("/", "lacks");
  } catch (const Error&) {
  }
  return r;
}

namespace {
// The inputs' configs may differ only where the physics is the same: the seed, the length of the
// run and its sampling window, and bookkeeping. Fields of g = 0 and g = 9.8 merged silently under
// the first input's config. Configs that are not TOML (tracked experiments) are not compared.
void require_same_physics(const RawFields& a, const RawFields& b) {
  static const std::vector<std::string> kMayDiffer = {
      "run.seed",        "meta.*",
      "run.progress",    "run.checkpoint_interval",
      "run.warmup_time", "sample.window",
      "output.*",        "run.checkpoint_every",
      "run.end_time",    "run.collisions_per_particle"};
  std::vector<ConfigChange> changes;
  try {
    changes = config_changes(a.config, b.config);
  } catch (const ConfigError&) {
    return;
  }
  std::string differ;
  for (const auto& c : changes) {
    const bool ok = std::any_of(kMayDiffer.begin(), kMayDiffer.end(), [&](const std::string& k) {
      return k.back() == '*' ? c.key.rfind(k.substr(0, k.size() - 1), 0) == 0 : c.key == k;
    });
    if (!ok)
      differ += fmt::format("{}{} = {} in '{}', {} in '{}'", differ.empty() ? "" : "; ", c.key,
                            c.before, a.path, c.after, b.path);
  }
  if (!differ.empty())
    throw IoError(fmt::format(
        "fields --merge: the inputs were run with other physics ({}); inputs may differ only in "
        "the seed, the run's length and window, meta.* and output.*",
        differ));
}
}  // namespace

Accumulator merge_by_input(const std::vector<RawFields>& in) {
  if (in.empty()) throw IoError("fields --merge: no inputs");
  const Grid2D& g = in[0].acc.grid();
  Accumulator m(g, static_cast<int>(in.size()));
  const std::size_t per_block = static_cast<std::size_t>(Accumulator::kQuantities) * g.size();
  for (std::size_t k = 0; k < in.size(); ++k) {
    const auto& r = in[k];
    const Grid2D& h = r.acc.grid();
    if (h.nx != g.nx || h.ny != g.ny || h.x0 != g.x0 || h.y0 != g.y0 || h.dx != g.dx ||
        h.dy != g.dy)
      throw IoError(fmt::format(
          "fields --merge: '{}' has a {} x {} grid at ({}, {}) with {} sigma bins, '{}' {} x {} at "
          "({}, {}) with {}: only identical grids merge",
          r.path, h.nx, h.ny, h.x0, h.y0, h.dx, in[0].path, g.nx, g.ny, g.x0, g.y0, g.dx));
    const auto& p = r.params;
    const auto& q = in[0].params;
    if (p.gap != q.gap || p.diameter != q.diameter || p.mass != q.mass ||
        p.restitution != q.restitution || p.velocity_unit != q.velocity_unit ||
        p.pressure_unit != q.pressure_unit || p.weight != q.weight || r.solid != in[0].solid)
      throw IoError(fmt::format(
          "fields --merge: '{}' was made with other cell parameters or another solid than '{}' "
          "(gap, diameter, mass, restitution, units, DSMC weight, wedge must agree)",
          r.path, in[0].path));
    require_same_physics(in[0], r);
    for (std::size_t j = 0; j < k; ++j)
      if (in[j].acc.raw() == r.acc.raw())
        throw IoError(fmt::format(
            "fields --merge: '{}' holds exactly the samples of '{}' (the same run twice?); the "
            "merged standard errors come from the spread between independent inputs",
            r.path, in[j].path));
    double* dst = m.raw().data() + k * per_block;
    for (int b = 0; b < r.acc.blocks(); ++b) {
      const double* src = r.acc.raw().data() + static_cast<std::size_t>(b) * per_block;
      for (std::size_t i = 0; i < per_block; ++i) dst[i] += src[i];
      m.samples()[k] += r.acc.samples()[b];
      m.times()[k] += r.acc.times()[b];
    }
  }
  return m;
}

void write_merged(const std::string& h5_path, const Accumulator& acc, const RawFields& like,
                  const std::vector<std::string>& sources, double window_s) {
  FinalizeParams p = like.params;
  const Grid2D g = acc.grid();
  const std::vector<double> solid = like.solid;
  p.solid = [g, solid](double x, double y) {
    const int i = static_cast<int>(std::floor((x - g.x0) / g.dx)),
              j = static_cast<int>(std::floor((y - g.y0) / g.dy));
    if (i < 0 || j < 0 || i >= g.nx || j >= g.ny) return false;
    return solid[static_cast<std::size_t>(j) * g.nx + i] != 0;
  };
  FieldSet fs = acc.finalize(p);
  if (!like.lacks.empty())
    std::erase_if(fs.fields, [&](const Field& fl) {
      return (", " + like.lacks + ",").find(", " + fl.name + ",") != std::string::npos;
    });
  if (p.sigma_m > 0) add_knudsen_fields(fs, {p.sigma_m, p.restitution});
  double samples = 0;
  for (double s : acc.samples()) samples += s;
  std::string list;
  for (const auto& s : sources) list += (list.empty() ? "" : "\n") + s;
  WriteExtras ex;
  ex.attrs = {
      {"merged_from", list},
      {"lacks", like.lacks},
      {"merge",
       fmt::format(
           "exact sum of raw moments of {} inputs; one block per input (standard errors from "
           "the spread between them)",
           sources.size())}};
  ex.raw = &acc;
  ex.params = &p;
  write_fields(h5_path, fs, like.config,
               fmt::format("granshock merge of {} inputs", sources.size()), window_s, samples, ex);
}

}  // namespace granshock::fields
