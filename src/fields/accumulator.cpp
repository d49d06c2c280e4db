// SPDX-License-Identifier: MIT
#include "fields/accumulator.hpp"
#include "fields/schema.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "core/resources.hpp"
#include "core/h5.hpp"
#include "core/io.hpp"
#include "grains/kinetic_theory.hpp"

namespace granshock::fields {

const Field* FieldSet::find(const std::string& name) const {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

Accumulator::Accumulator(Grid2D grid, int blocks, Kernel kernel, double width)
    : grid_(grid), blocks_(blocks), kernel_(kernel), width_(width) {
  if (grid.nx < 1 || grid.ny < 1 || !(grid.dx > 0) || !(grid.dy > 0))
    throw ConfigError(fmt::format("fields grid: {} x {} bins of {} x {} sigma is not a grid",
                                  grid.nx, grid.ny, grid.dx, grid.dy));
  if (blocks < 1) throw ConfigError("fields: at least one averaging block is needed");
  if (kernel != Kernel::bin && !(width > 0))
    throw ConfigError("fields: a Gaussian or Lucy kernel needs a positive width [sigma]");
  // the sums, their per-block copies and the finished fields: about 4x the sums, measured (2.3 kB
  // per bin with 10 blocks at sample.bin = 0.25); refuse what cannot fit
  require_memory(4.0 * 8.0 * blocks * kQuantities * static_cast<double>(grid.nx) * grid.ny,
                 fmt::format("a fields grid of {} x {} bins ({} x {} sigma) with {} blocks",
                             grid.nx, grid.ny, grid.dx, grid.dy, blocks));
  sums_.assign(static_cast<std::size_t>(blocks) * kQuantities * grid.size(), 0.0);
  samples_.assign(blocks, 0.0);
  times_.assign(blocks, 0.0);
}

void Accumulator::add_sample(int block) { samples_[block] += 1.0; }
void Accumulator::add_time(int block, double dt) { times_[block] += dt; }

template <class F>
void Accumulator::spread(double x, double y, F&& f) const {
  const Grid2D& g = grid_;
  if (kernel_ == Kernel::bin) {
    const double fx = (x - g.x0) / g.dx, fy = (y - g.y0) / g.dy;
    if (fx < 0 || fy < 0 || fx >= g.nx || fy >= g.ny) return;
    f(static_cast<std::size_t>(static_cast<int>(fy)) * g.nx + static_cast<int>(fx), 1.0);
    return;
  }
  // Normalised smooth kernels: weights sum to one over the bins they touch, so mass is conserved.
  const double reach = kernel_ == Kernel::gaussian ? 3.0 * width_ : width_;
  const int i0 = std::max(0, static_cast<int>(std::floor((x - reach - g.x0) / g.dx)));
  const int i1 = std::min(g.nx - 1, static_cast<int>(std::floor((x + reach - g.x0) / g.dx)));
  const int j0 = std::max(0, static_cast<int>(std::floor((y - reach - g.y0) / g.dy)));
  const int j1 = std::min(g.ny - 1, static_cast<int>(std::floor((y + reach - g.y0) / g.dy)));
  double wsum = 0;
  auto weight = [&](int i, int j) {
    const double r = std::hypot(g.xc(i) - x, g.yc(j) - y);
    if (kernel_ == Kernel::gaussian) return std::exp(-0.5 * r * r / (width_ * width_));
    if (r >= width_) return 0.0;
    const double q = r / width_;
    return (1 + 3 * q) * std::pow(1 - q, 3);  // Lucy
  };
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) wsum += weight(i, j);
  if (!(wsum > 0)) return;
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double w = weight(i, j);
      if (w > 0) f(static_cast<std::size_t>(j) * g.nx + i, w / wsum);
    }
}

void Accumulator::add_particle(int block, double x, double y, const Vec3& v) {
  double* s[7];
  for (int q = 0; q < 7; ++q) s[q] = at(block, q);
  spread(x, y, [&](std::size_t b, double w) {
    s[0][b] += w;
    s[1][b] += w * v.x;
    s[2][b] += w * v.y;
    s[3][b] += w * v.z;
    s[4][b] += w * v.x * v.x;
    s[5][b] += w * v.y * v.y;
    s[6][b] += w * v.z * v.z;
  });
}

void Accumulator::add_collision(int block, double x, double y, double virial) {
  double* s = at(block, 7);
  spread(x, y, [&](std::size_t b, double w) { s[b] += w * virial; });
}

FieldSet Accumulator::finalize(const FinalizeParams& p) const {
  const std::size_t nb = grid_.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double A = grid_.dx * grid_.dy, V = A * p.gap;
  const double vu = p.velocity_unit, vu2 = vu * vu;
  const double sphere_v = std::numbers::pi * std::pow(p.diameter, 3) / 6.0;
  const double sphere_a = std::numbers::pi * p.diameter * p.diameter / 4.0;
  constexpr int NF = kAccumulated;  // the schema's first NF fields, in its order
  // Fields from sums over a set of blocks [b0, b1).
  auto compute = [&](int b0, int b1, std::vector<std::vector<double>>& out,
                     std::vector<double>& count) {
    out.assign(NF, std::vector<double>(nb, nan));
    count.assign(nb, 0.0);
    double K = 0, T = 0;
    for (int b = b0; b < b1; ++b) K += samples_[b], T += times_[b];
    for (std::size_t i = 0; i < nb; ++i) {
      double s[kQuantities] = {};
      for (int b = b0; b < b1; ++b)
        for (int q = 0; q < kQuantities; ++q) s[q] += at(b, q)[i];
      const int ix = static_cast<int>(i % grid_.nx), iy = static_cast<int>(i / grid_.nx);
      const bool solid = p.solid && p.solid(grid_.xc(ix), grid_.yc(iy));
      if (solid || !(s[0] > 0) || !(K > 0)) continue;
      count[i] = s[0];
      const double nbar = p.weight * s[0] / K;  // grains in the bin, on average
      const double ux = s[1] / s[0], uy = s[2] / s[0], uz = s[3] / s[0];
      const double txx = std::max(0.0, s[4] / s[0] - ux * ux),
                   tyy = std::max(0.0, s[5] / s[0] - uy * uy),
                   tzz = std::max(0.0, s[6] / s[0] - uz * uz);
      const double T3 = (txx + tyy + tzz) / 3.0;
      const double nu = nbar * sphere_v / V;
      const double c =
          std::sqrt(T3 / p.mass) * grains::sound_speed_factor(std::min(nu, 0.6), p.restitution);
      const double v[NF] = {
          nu,
          nbar * sphere_a / A,
          ux * vu,
          uy * vu,
          uz * vu,
          txx * vu2,
          tyy * vu2,
          tzz * vu2,
          0.5 * (txx + tyy) * vu2,
          T3 * vu2,
          nbar / V * p.mass * T3 * p.pressure_unit,
          T > 0 ? s[7] / (3.0 * V * T) * p.pressure_unit : nan,
          c * vu,
          std::sqrt(5.0 * T3 / (3.0 * p.mass)) * vu,
          c > 0 ? std::sqrt(ux * ux + uy * uy + uz * uz) / c : nan,
          T3 > 0 ? std::sqrt(ux * ux + uy * uy + uz * uz) / std::sqrt(5.0 * T3 / (3.0 * p.mass))
                 : nan};
      for (int f = 0; f < NF; ++f) out[f][i] = v[f];
    }
  };
  FieldSet fs;
  fs.grid = grid_;
  std::vector<std::vector<double>> all;
  compute(0, blocks_, all, fs.count);
  std::vector<std::vector<std::vector<double>>> per(blocks_);
  std::vector<double> dummy;
  for (int b = 0; b < blocks_; ++b) compute(b, b + 1, per[b], dummy);
  for (int f = 0; f < NF; ++f) {
    Field fl{std::string(kSchema[f].name), std::string(kSchema[f].units), all[f],
             std::vector<double>(nb, nan)};
    for (std::size_t i = 0; i < nb; ++i) {
      double m = 0, s2 = 0;
      int n = 0;
      for (int b = 0; b < blocks_; ++b)
        if (!std::isnan(per[b][f][i])) m += per[b][f][i], ++n;
      if (n < 2 || std::isnan(all[f][i])) continue;
      m /= n;
      for (int b = 0; b < blocks_; ++b)
        if (!std::isnan(per[b][f][i])) s2 += (per[b][f][i] - m) * (per[b][f][i] - m);
      fl.stderr_[i] = std::sqrt(s2 / (n - 1) / n);
    }
    fs.fields.push_back(std::move(fl));
  }
  return fs;
}

namespace {

// the [iy, ix] datasets: x and y (the dimension scales of all the others), count, every field with
// its block standard error, the solid mask; units and long names on each
void write_field_datasets(h5::File& f, const FieldSet& fs, const WriteExtras& extras) {
  const Grid2D& g = fs.grid;
  f.set_compression(4);  // the [iy, ix] arrays: about a third smaller, shuffled and deflated
  std::vector<double> x(g.nx), y(g.ny);
  for (int i = 0; i < g.nx; ++i) x[i] = g.xc(i);
  for (int j = 0; j < g.ny; ++j) y[j] = g.yc(j);
  // short long_names (xarray and ParaView print them on axes) with the definition in
  // `description`; `axis` marks the coordinates for CF-aware readers
  f.write("x", x, 1, "sigma");
  f.attr("x", "long_name", "x");
  f.attr("x", "description", "bin centre across the cell, from the wedge tip [sigma_m metres]");
  f.attr("x", "axis", "X");
  f.write("y", y, 1, "sigma");
  f.attr("y", "long_name", "y");
  f.attr("y", "description", "bin centre along the cell (up), from the wedge tip [sigma_m metres]");
  f.attr("y", "axis", "Y");
  f.write("count", fs.count, static_cast<std::size_t>(g.nx), "1");
  f.attr("count", "long_name", "particle samples");
  f.attr("count", "description",
         "particle samples in the bin over the window (continuum: 1 per fluid cell)");
  auto long_name = [&](const std::string& n) {
    const FieldInfo* info = field_info(n);
    return info ? std::string(info->long_name) : n;
  };
  auto description = [&](const std::string& n) {
    const FieldInfo* info = field_info(n);
    return info ? std::string(info->description) : n;
  };
  std::vector<std::string> gridded{"count"}, with_stderr;
  for (const auto& fl : fs.fields) {
    f.write(fl.name, fl.value, static_cast<std::size_t>(g.nx));
    f.attr(fl.name, "units", fl.units);
    f.attr(fl.name, "long_name", long_name(fl.name));
    f.attr(fl.name, "description", description(fl.name));
    gridded.push_back(fl.name);
    if (fl.stderr_.empty()) continue;  // derived fields (the Knudsen numbers) carry no block errors
    f.write(fl.name + "_stderr", fl.stderr_, static_cast<std::size_t>(g.nx));
    f.attr(fl.name + "_stderr", "units", fl.units);
    f.attr(fl.name + "_stderr", "long_name", "std. error of " + long_name(fl.name));
    f.attr(fl.name + "_stderr", "description",
           "standard error (block averages) of the " + description(fl.name));
    gridded.push_back(fl.name + "_stderr");
    with_stderr.push_back(fl.name);
  }
  // every method's file marks the solid (the continuum's carries it as a field)
  const bool add_solid = extras.params && extras.params->solid && !fs.find("solid");
  if (add_solid) {
    std::vector<double> solid(g.size(), 0.0);
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        solid[static_cast<std::size_t>(j) * g.nx + i] =
            extras.params->solid(g.xc(i), g.yc(j)) ? 1 : 0;
    f.write("solid", solid, static_cast<std::size_t>(g.nx), "1");
    f.attr("solid", "long_name", long_name("solid"));
    f.attr("solid", "description", description("solid"));
    gridded.push_back("solid");
  }
  // the velocity as one vector dataset [iy, ix, 3] (ParaView's default XDMF reader ignores a
  // vector joined from components)
  const Field *fx = fs.find("ux"), *fy = fs.find("uy"), *fz = fs.find("uz");
  if (fx && fy) {
    std::vector<double> vel(3 * g.size());
    for (std::size_t k = 0; k < g.size(); ++k) {
      vel[3 * k] = fx->value[k], vel[3 * k + 1] = fy->value[k];
      vel[3 * k + 2] = fz ? fz->value[k] : 0.0;
    }
    f.write_shaped("velocity", vel,
                   {static_cast<std::size_t>(g.ny), static_cast<std::size_t>(g.nx), 3}, fx->units);
    f.attr("velocity", "long_name", "velocity");
    f.attr("velocity", "description", "mean velocity (ux, uy, uz) as one vector");
    // its third dimension labelled too (netCDF readers refuse a mix of labelled and unlabelled)
    f.write("component", std::vector<double>{0, 1, 2}, 1, "1");
    f.attr("component", "long_name", "component");
    f.attr("component", "description", "vector component: 0 x, 1 y, 2 z");
    gridded.push_back("velocity");
  }
  // x and y are the dimension scales of every [iy, ix] field: xarray (engine "h5netcdf") and
  // netCDF-4 tools then read named dimensions with coordinates instead of phony ones
  f.make_dimension_scale("x", "x");
  f.make_dimension_scale("y", "y");
  for (const auto& name : gridded) {
    f.attach_dimension_scale(name, "y", 0);
    f.attach_dimension_scale(name, "x", 1);
  }
  if (fx && fy) {
    f.make_dimension_scale("component", "component");
    f.attach_dimension_scale("velocity", "component", 2);
  }
}

// the file's attributes: format, provenance, averaging, bin size, sigma in metres and the extras
void write_field_attributes(h5::File& f, const FieldSet& fs, const std::string& provenance_toml,
                            const std::string& source, double window_s, double samples,
                            const WriteExtras& extras) {
  const Grid2D& g = fs.grid;
  f.attr("/", "format", "granshock-fields-1");
  f.attr("/", "source", source);
  f.attr("/", "layout", "datasets [iy, ix]; x, y bin centres in sigma from the wedge tip, y up");
  f.attr("/", "averaging_window_s", window_s);
  f.attr("/", "samples", samples);
  f.attr("/", "config", provenance_toml);
  f.attr("/", "bin_dx_sigma", g.dx);
  f.attr("/", "bin_dy_sigma", g.dy);
  if (extras.params && extras.params->sigma_m > 0) f.attr("/", "sigma_m", extras.params->sigma_m);
  for (const auto& [k, v] : extras.attrs) f.attr("/", k, v);
  for (const auto& [k, v] : extras.numbers) f.attr("/", k, v);
}

// the raw sums (group "raw") from which fields --merge recomputes everything exactly
void write_raw_sums(h5::File& f, const Grid2D& g, const WriteExtras& extras) {
  const Accumulator& a = *extras.raw;
  const FinalizeParams& p = *extras.params;
  f.create_group("raw");
  f.write("raw/sums", a.raw(), g.size());
  f.write("raw/samples", a.samples());
  f.write("raw/times", a.times(), 1, "tau");
  std::vector<double> solid(g.size(), 0.0);
  if (p.solid)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        solid[static_cast<std::size_t>(j) * g.nx + i] = p.solid(g.xc(i), g.yc(j)) ? 1 : 0;
  f.write("raw/solid", solid, static_cast<std::size_t>(g.nx));
  f.attr("raw", "blocks", static_cast<std::int64_t>(a.blocks()));
  f.attr("raw", "quantities",
         "rows: block-major [block][q][bin], q = n, vx, vy, vz, vxx, vyy, vzz, virial; "
         "kernel weights applied");
  f.attr("raw", "grid_x0", g.x0);
  f.attr("raw", "grid_y0", g.y0);
  f.attr("raw", "grid_dx", g.dx);
  f.attr("raw", "grid_dy", g.dy);
  f.attr("raw", "gap", p.gap);
  f.attr("raw", "diameter", p.diameter);
  f.attr("raw", "mass", p.mass);
  f.attr("raw", "restitution", p.restitution);
  f.attr("raw", "velocity_unit", p.velocity_unit);
  f.attr("raw", "pressure_unit", p.pressure_unit);
  if (p.sigma_m > 0) f.attr("raw", "sigma_m", p.sigma_m);
  if (p.weight != 1.0) f.attr("raw", "weight", p.weight);
}

// fields.xdmf, for ParaView: the bins as the cells of a uniform grid one cell deep (the thin
// cell's slab, z from 0 to the gap), every field a cell attribute (a bin average belongs to the
// bin), the velocity a real vector dataset. Xdmf3ReaderS, ParaView's default, lays a 2-D mesh in
// the y-z plane (the plot came out edge-on) and drops a vector joined by an XDMF function; the
// 3-D mesh with cell data reads whole (test cli_paraview).
std::string xdmf_text(const std::string& h5name, const FieldSet& fs, const WriteExtras& extras) {
  const Grid2D& g = fs.grid;
  const double depth =
      extras.params && extras.params->gap > 0 ? extras.params->gap : std::min(g.dx, g.dy);
  std::string x = fmt::format(
      "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n  <Grid Name=\"fields\" "
      "GridType=\"Uniform\">\n   <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"2 {} {}\"/>\n"
      "   <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
      "    <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" "
      "Format=\"XML\">0 {:.17g} {:.17g}</DataItem>\n"
      "    <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" "
      "Format=\"XML\">{:.17g} {:.17g} {:.17g}</DataItem>\n"
      "   </Geometry>\n",
      g.ny + 1, g.nx + 1, g.y0, g.x0, depth, g.dy, g.dx);
  auto attr = [&](const std::string& n) {
    x += fmt::format(
        "   <Attribute Name=\"{0}\" AttributeType=\"Scalar\" Center=\"Cell\">\n    <DataItem "
        "Dimensions=\"1 {1} {2}\" NumberType=\"Float\" Precision=\"8\" "
        "Format=\"HDF\">{3}:/{0}</DataItem>\n"
        "   </Attribute>\n",
        n, g.ny, g.nx, h5name);
  };
  attr("count");
  for (const auto& fl : fs.fields) {
    attr(fl.name);
    if (!fl.stderr_.empty()) attr(fl.name + "_stderr");
  }
  if (extras.params && extras.params->solid && !fs.find("solid")) attr("solid");
  if (fs.find("ux") && fs.find("uy"))  // ParaView's glyphs and stream tracers want a vector
    x += fmt::format(
        "   <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Cell\">\n    "
        "<DataItem Dimensions=\"1 {} {} 3\" NumberType=\"Float\" Precision=\"8\" "
        "Format=\"HDF\">{}:/velocity</DataItem>\n   </Attribute>\n",
        g.ny, g.nx, h5name);
  x += "  </Grid>\n </Domain>\n</Xdmf>\n";
  return x;
}

}  // namespace

void write_fields(const std::string& h5_path, const FieldSet& fs,
                  const std::string& provenance_toml, const std::string& source, double window_s,
                  double samples, const WriteExtras& extras) {
  {
    AtomicPath ap(h5_path);
    {
      h5::File f(ap.str(), h5::File::Mode::truncate);
      write_field_datasets(f, fs, extras);
      write_field_attributes(f, fs, provenance_toml, source, window_s, samples, extras);
      if (extras.raw) write_raw_sums(f, fs.grid, extras);
      f.close();  // checked: a failed final write is an error, not a rename
    }
    ap.commit();
  }
  std::filesystem::path xp(h5_path);
  xp.replace_extension(".xdmf");
  write_text_atomic(xp, xdmf_text(std::filesystem::path(h5_path).filename().string(), fs, extras));
}

void relabel_reduced(FieldSet& fs) {
  for (Field& f : fs.fields) {
    if (f.units == "m/s")
      f.units = "sigma/tau";
    else if (f.units == "m^2/s^2")
      f.units = "sigma^2/tau^2";
    else if (f.units == "Pa")
      f.units = "m/(sigma tau^2)";
    else if (f.units == "s")
      f.units = "tau";
  }
}

}  // namespace granshock::fields
