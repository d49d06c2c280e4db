// SPDX-License-Identifier: MIT
#include "drivers/continuum_run.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>

#include "continuum/implicit.hpp"
#include "continuum/solver.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/h5_struct.hpp"
#include "core/io.hpp"
#include "core/json.hpp"
#include "core/progress.hpp"
#include "core/resources.hpp"
#include "core/provenance.hpp"
#include "core/run_dir.hpp"
#include "core/spheres.hpp"
#include "fields/accumulator.hpp"
#include "fields/analysis.hpp"
#include "fields/knudsen.hpp"
#include "fields/schema.hpp"
#include "md/prism.hpp"
#include "parallel/parallel.hpp"
#include "analysis/wedge_analysis.hpp"
#include "drivers/continuum_config.hpp"
#include "drivers/ten_moment_run.hpp"

namespace granshock::wedge {

namespace cs = continuum;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---- the discretisation of a config (stage 3 of run_continuum)

/// The run's grid and everything imposed on it, in reduced units (sigma = m = 1, tau =
/// sqrt(sigma/g_units); T per unit mass in (sigma/tau)^2).
struct Setup {
  cs::SolverSpec spec;  ///< the run's grid (cells of ContinuumConfig::cell)
  double n_in = 0, T_in = 0, U = 0;
  cs::Primitive inflow;        ///< the uniform inflow (and the uniform start)
  md::Prism2D wedge;           ///< the immersed wedge
  double supply = 0;           ///< the largest energy per mass a steady flow can hold
  double energy_density = 0;   ///< the energy audit's smallest number density
  std::vector<double> levels;  ///< the grid sequence's coarser cells, coarsest first (implicit)
};

// with the plates, T_zz of every imposed state from the inlet ratio alpha = T_zz / T_inplane
cs::Primitive with_tz(const ContinuumConfig& c, cs::Primitive q) {
  q.Tz = c.plates.on ? cs::closure_Tz(c.plates.alpha, q.T) : 0.0;
  return q;
}

// the profile inflow on a grid of cells hh: each column the mean of the MD columns whose centres
// fall in it (volume fraction by area, velocities and T by mass); empty without inflow.profile
std::vector<cs::Primitive> inflow_profile(const ContinuumConfig& c, double hh) {
  std::vector<cs::Primitive> prof;
  if (!c.profile) return prof;
  const double vu = c.units.velocity_unit(), x0 = -0.5 * c.width;
  const int nxh = static_cast<int>(std::round(c.width / hh));
  for (int i = 0; i < nxh; ++i) {
    const double xl = x0 + i * hh, xr = xl + hh;
    double wc = 0, m = 0, nu = 0, u = 0, v = 0, T = 0;
    for (const auto& col : c.md_plane)
      if (col.x >= xl && col.x < xr) {
        wc += 1;
        m += col.count;  // particle samples: the mass in the column
        nu += col.nu;
        u += col.count * col.ux;
        v += col.count * col.uy;
        T += col.count * col.T;
      }
    if (!(wc > 0) || !(m > 0))
      throw IoError(fmt::format(
          "inflow.profile: '{}' has no MD column with samples at the inlet plane in x = [{}, {}] "
          "sigma (MD bins of {} sigma, continuum cells of {})",
          c.from_fields, xl, xr, c.md_dx, hh));
    prof.push_back(
        with_tz(c, {number_density(nu / wc), u / m / vu, v / m / vu, T / m / (vu * vu)}));
  }
  return prof;
}

/// The cells across and along the cell on a grid of cells hh (doubles: a memory check may count a
/// grid too big for an int).
std::array<double, 2> grid_cells(const ContinuumConfig& c, double hh) {
  return {std::round(c.width / hh), std::round((c.inlet - c.y0()) / hh)};
}

/// The spec of a grid of cells hh (the run's, or one of the sequence's).
cs::SolverSpec spec_on(const cs::SolverSpec& base, const ContinuumConfig& c, double hh) {
  cs::SolverSpec sp = base;
  sp.dx = sp.dy = hh;
  const auto [nx, ny] = grid_cells(c, hh);
  sp.nx = static_cast<int>(nx);
  sp.ny = static_cast<int>(ny);
  sp.inflow_profile[3] = inflow_profile(c, hh);
  return sp;
}

Setup make_setup(const ContinuumConfig& c, int threads = 0) {
  Setup su;
  const double vu = c.units.velocity_unit();
  cs::SolverSpec& sp = su.spec;
  su.n_in = number_density(c.nu_in);
  su.T_in = c.T_m2s2 / (vu * vu);
  sp.restitution = c.restitution();
  sp.transport_b = c.transport == "B";
  sp.g0 = c.g0;
  sp.viscous = c.viscous;
  sp.scheme = c.scheme;
  sp.riemann = c.riemann;
  sp.cooling = c.restitution() < 1.0;
  sp.cfl = c.cfl;
  sp.gy = -c.g_ms2 / c.units.g_m_s2;
  sp.x0 = -0.5 * c.width;
  sp.y0 = c.y0();
  sp.threads = threads;
  sp = spec_on(sp, c, c.cell);
  su.U = c.U_ms / vu;
  sp.bc = {c.sides, c.sides, cs::Boundary::outflow, cs::Boundary::inflow};
  su.inflow = with_tz(c, {su.n_in, 0.0, -su.U, su.T_in});
  sp.inflow[3] = su.inflow;
  su.wedge =
      md::make_wedge({c.apex_x, 0.0}, c.height, c.half_angle_deg * std::numbers::pi / 180.0, {});
  const md::Prism2D wedge = su.wedge;
  sp.solid_distance = [wedge](double x, double y) { return wedge.signed_distance(x, y); };
  sp.solid_normal = [wedge](double x, double y) {
    const Vec3 n = wedge.contact_normal({x, y, 0.0});
    return std::pair{n.x, n.y};
  };
  sp.wall_heat_coefficient = c.heat_flux_coefficient;
  sp.slip = c.slip;
  sp.wall = c.wall;
  sp.plates = c.plates;
  sp.slip_ratio = c.slip_ratio;
  sp.slip_length = c.slip_length;
  sp.vacuum_density = c.vacuum_fraction * su.n_in;
  // the energy the flow can have (docs/theory.md 5.5): walls at rest, cooling and the plates only
  // remove energy, so in a steady state no cell can hold more energy per mass than the inflow's
  // total enthalpy plus gravity's work across the grid (conduction moves some about: the final
  // audit flags 1.5 x, the run stops at 1000 x as run away: the implicit solver's transients reach
  // 100 x in the wake's thinner cells on the way to a steady state)
  const cs::Eos eos{sp.mass, sp.diameter, sp.restitution, sp.g0, false, {}};
  auto enthalpy = [&](const cs::Primitive& q) {
    return 0.5 * (q.u * q.u + q.v * q.v) + (1.5 * q.T + eos.pressure(q.n, q.T) / q.n) / sp.mass;
  };
  su.supply = enthalpy(sp.inflow[3]);
  for (const auto& q : sp.inflow_profile[3]) su.supply = std::max(su.supply, enthalpy(q));
  su.supply += std::abs(sp.gy) * (c.inlet - sp.y0) + std::abs(sp.gx) * c.width;
  sp.energy_limit = 1000.0 * su.supply;
  // where there is mass: the near-vacuum wake (below the transport limiter's density) is left out
  su.energy_density = std::max(sp.vacuum_density, 1e-3 * su.n_in);
  sp.energy_check_density = su.energy_density;
  // grid sequencing (implicit path): the steady state on cells of 2h, 4h, ... (at most
  // coarse_cell sigma, grids that fit the cell and resolve the wedge) is solved first, coarsest
  // first from the uniform inflow, and each starts the next finer solve
  if (c.implicit && c.grid_sequence && c.init_from.empty())
    for (double hh = 2 * c.cell; hh <= c.coarse_cell * (1 + 1e-12) && c.half_base() >= 2 * hh;
         hh *= 2)
      if (c.fits(hh)) su.levels.insert(su.levels.begin(), hh);
  return su;
}

// what the profile inflow imposes, column by column (inflow_profile.csv)
void write_inflow_profile(const ContinuumConfig& c, const Setup& su,
                          const std::filesystem::path& out) {
  const double vu = c.units.velocity_unit();
  const cs::SolverSpec& sp = su.spec;
  std::string csv = fmt::format(
      "# inflow profile at the inlet plane y = {} sigma, from {} ({} MD rows below it)\n"
      "x_sigma,volume_fraction,ux_ms,uy_ms,T_m2s2\n",
      c.inlet, c.from_fields, c.sample_rows);
  for (int i = 0; i < sp.nx; ++i) {
    const auto& q = sp.inflow_profile[3][static_cast<std::size_t>(i)];
    csv += fmt::format("{:.6g},{:.10g},{:.10g},{:.10g},{:.10g}\n", sp.x0 + (i + 0.5) * sp.dx,
                       volume_fraction(q.n), q.u * vu, q.v * vu, q.T * vu * vu);
  }
  std::filesystem::create_directories(out);
  write_csv_atomic(out / "inflow_profile.csv", csv);
}

// the start state: the uniform inflow, then initial.from_fields where that file has gas;
// returns the number of cells taken from the file
int start_state(cs::Solver& s, const ContinuumConfig& c, const Setup& su) {
  const cs::SolverSpec& sp = s.spec();
  for (int j = 0; j < sp.ny; ++j)
    for (int i = 0; i < sp.nx; ++i) s.set(i, j, su.inflow);
  if (c.init_from.empty()) return 0;
  const double vu = c.units.velocity_unit();
  const auto fs = fields::read_fields(c.init_from);
  const fields::Field *fn = fs.find("volume_fraction"), *fu = fs.find("ux"), *fv = fs.find("uy"),
                      *fT = fs.find("T");
  if (!fn || !fu || !fv || !fT)
    throw IoError(
        fmt::format("initial.from_fields: '{}' lacks volume_fraction, ux, uy or T", c.init_from));
  int taken = 0;
  for (int j = 0; j < sp.ny; ++j)
    for (int i = 0; i < sp.nx; ++i) {
      if (s.solid(i, j)) continue;
      const double x = s.xc(i), y = s.yc(j);
      const double nu = fields::sample(fs, *fn, x, y), u = fields::sample(fs, *fu, x, y),
                   v = fields::sample(fs, *fv, x, y), T = fields::sample(fs, *fT, x, y);
      if (!(nu > 0) || !std::isfinite(u) || !std::isfinite(v) || !(T > 0))
        continue;  // outside, solid or empty
      s.set(i, j, with_tz(c, {number_density(nu), u / vu, v / vu, T / (vu * vu)}));
      ++taken;
    }
  // a file that gives no cell (T <= 0 or NaN everywhere, or a grid beside this one) is not a
  // starting state: running from the uniform inflow instead would hide that
  if (taken == 0)
    throw ConfigError(fmt::format(
        "initial.from_fields: '{}' gives no usable state on this grid: at none of its gas cells' "
        "centres is volume_fraction > 0 with finite ux, uy and T > 0 (expected the fields of a "
        "run of this cell)",
        c.init_from));
  return taken;
}

// ---- the implicit path's checkpoint (a resume continues exactly this config's run)

struct Checkpoint {
  double cell = 0;  ///< the grid it was written on (one of the sequence's, or the run's)
  std::vector<double> state, damp, recent;
  cs::ImplicitStatus status;
  std::string residuals, levels;
  double wall_seconds = 0;  ///< wall time of the run up to the checkpoint, over every process
};

// the solver's status in a checkpoint: attributes of /, one table for writing and reading
const std::vector<h5::Field<cs::ImplicitStatus>>& status_fields() {
  using S = cs::ImplicitStatus;
  static const std::vector<h5::Field<S>> map = {
      {"iteration", &S::iteration},
      {"cfl", &S::cfl},
      {"residual0", &S::residual0},
      {"residual", &S::residual},
      {"limited_cells", &S::limited_cells},
      {"linear_iterations_total", &S::linear_iterations_total},
      {"residual_evaluations", &S::residual_evaluations},
      {"jacobians", &S::jacobians}};
  return map;
}

Checkpoint read_checkpoint(const std::filesystem::path& path, const ContinuumConfig& c) {
  if (!c.implicit)
    throw ConfigError(
        "continuum --resume: only the implicit solver checkpoints (continuum.solver = "
        "\"explicit\" found)");
  require_checkpoint(path, "continuum");
  h5::File f(path.string(), h5::File::Mode::read);
  // the state so far was solved with the checkpoint's physics and numerics: only the keys that
  // change neither may differ, and each other change is named
  check_resume_config(f.read_attr_string("/", "config"), c.effective_toml,
                      {"meta.*", "run.progress", "run.checkpoint_every"}, path.string());
  Checkpoint ck;
  ck.cell = f.read_attr_double("/", "cell");
  const auto ck_nx = static_cast<std::size_t>(f.read_attr_int64("/", "nx"));
  ck.state = f.read_double("state", ck_nx * cs::kVars);
  ck.damp = f.read_double("damp", ck_nx);
  ck.recent = f.read_double("recent", 1);
  h5::read_fields(f, "/", ck.status, status_fields());
  ck.residuals = f.read_attr_string("/", "residuals");
  ck.levels = f.read_attr_string("/", "levels");
  // the wall time of the processes before this one (older checkpoints lack it: 0)
  ck.wall_seconds = f.has_attr("/", "wall_seconds") ? f.read_attr_double("/", "wall_seconds") : 0;
  return ck;
}

void write_checkpoint(const std::filesystem::path& path, const cs::Solver& full,
                      const cs::ImplicitStatus& st, const std::string& effective_toml,
                      double level_cell, const std::string& residuals,
                      const nlohmann::json& level_log, double wall_seconds) {
  const auto& fsp = full.spec();
  std::vector<double> state;
  state.reserve(static_cast<std::size_t>(fsp.nx) * fsp.ny * cs::kVars);
  for (int jj = 0; jj < fsp.ny; ++jj)
    for (int ii = 0; ii < fsp.nx; ++ii)
      for (double v : full.cons(ii, jj)) state.push_back(v);
  AtomicPath ap(path);
  {
    h5::File f(ap.str(), h5::File::Mode::truncate_digest);
    f.write("state", state, static_cast<std::size_t>(fsp.nx) * cs::kVars,
            "conservative rho, rho u, rho v, E, E_z (reduced)");
    f.write("damp", st.damp, static_cast<std::size_t>(fsp.nx));
    f.write("recent", st.recent.empty() ? std::vector<double>{} : st.recent);
    f.attr("/", "format", "granshock-continuum-checkpoint-1");
    f.attr("/", "config", effective_toml);
    f.attr("/", "cell", level_cell);
    f.attr("/", "nx", static_cast<std::int64_t>(fsp.nx));
    h5::write_fields(f, "/", st, status_fields());
    f.attr("/", "residuals", residuals);
    f.attr("/", "levels", level_log.dump());
    f.attr("/", "wall_seconds", wall_seconds);
    f.close();  // checked: a failed final write is an error, not a rename
  }
  ap.commit();
}

// a level's state from the checkpoint (the level it was written on); the solver continues from
// the checkpoint's status
void restore_checkpoint(Checkpoint& ck, const std::filesystem::path& path, cs::Solver& target,
                        cs::ImplicitOptions& iopt) {
  const auto& tsp = target.spec();
  if (ck.state.size() != static_cast<std::size_t>(tsp.nx) * tsp.ny * cs::kVars)
    throw IoError(fmt::format(
        "continuum --resume: '{}' holds {} values, the {} sigma grid needs {}", path.string(),
        ck.state.size(), ck.cell, static_cast<std::size_t>(tsp.nx) * tsp.ny * cs::kVars));
  std::size_t k = 0;
  for (int jj = 0; jj < tsp.ny; ++jj)
    for (int ii = 0; ii < tsp.nx; ++ii, k += cs::kVars)
      target.set_cons(
          ii, jj,
          {ck.state[k], ck.state[k + 1], ck.state[k + 2], ck.state[k + 3], ck.state[k + 4]});
  ck.status.damp = ck.damp;
  ck.status.recent = ck.recent;
  iopt.resume = ck.status;
}

// ---- the outputs (stage 6, and a diverged run's record)

// where the explicit scheme's positivity fallbacks happened: the tip (10 sigma), the wedge
// surface (3 sigma), the wake under the base, everywhere else
nlohmann::ordered_json positivity_by_region(const cs::Solver& st, const ContinuumConfig& c,
                                            const md::Prism2D& wedge) {
  std::uint64_t tip = 0, surface = 0, wake = 0, other = 0;
  const double half_base = c.half_base();
  for (int jj = 0; jj < st.spec().ny; ++jj)
    for (int ii = 0; ii < st.spec().nx; ++ii) {
      const std::uint64_t n = st.positivity_fixes_at(ii, jj);
      if (n == 0) continue;
      const double x = st.xc(ii), y = st.yc(jj);
      if (std::hypot(x - c.apex_x, y) < 10)
        tip += n;
      else if (wedge.signed_distance(x, y) < 3)
        surface += n;
      else if (y < -c.height && std::abs(x - c.apex_x) < half_base)
        wake += n;
      else
        other += n;
    }
  return nlohmann::ordered_json{
      {"tip", tip}, {"wedge_surface", surface}, {"wake", wake}, {"elsewhere", other}};
}

/// fields.h5 in the MD schema: the schema's accumulated fields in its order (the MD's), the
/// Knudsen fields, the solid mask; `state` says steady, not_steady or diverged.
void write_continuum_fields(const cs::Solver& st, const ContinuumConfig& c,
                            const std::filesystem::path& path, const std::string& state) {
  const cs::SolverSpec& sp = st.spec();
  const double sigma_m = c.units.sigma_m, tau = c.units.time_unit(), vu = c.units.velocity_unit();
  fields::FieldSet fs;
  fs.grid = {sp.x0, sp.y0, sp.dx, sp.dy, sp.nx, sp.ny};
  const std::size_t nb = fs.grid.size();
  fs.count.assign(nb, 0.0);
  const double nan = std::nan(""), p_unit = c.units.mass_kg / (sigma_m * tau * tau);
  for (int f = 0; f < fields::kAccumulated; ++f)
    fs.fields.push_back({std::string(fields::kSchema[f].name),
                         std::string(fields::kSchema[f].units), std::vector<double>(nb, nan),
                         std::vector<double>(nb, nan)});
  fs.fields.push_back({"solid", std::string(fields::field_info("solid")->units),
                       std::vector<double>(nb, nan), std::vector<double>(nb, nan)});
  static_assert(fields::kAccumulated == 16,
                "v[] below lists the schema's 16 accumulated fields in its order");
  for (int j = 0; j < sp.ny; ++j)
    for (int i = 0; i < sp.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * sp.nx + i;
      fs.fields[16].value[k] = st.solid(i, j) ? 1.0 : 0.0;
      if (st.solid(i, j)) continue;
      const auto p = st.get(i, j);
      fs.count[k] = 1.0;
      const double nu = volume_fraction(p.n);
      const double cs_ = st.sound_speed(p.n, p.T), Z = st.pressure(p.n, p.T) / (p.n * p.T);
      const double speed = std::hypot(p.u, p.v);
      // with the plates' closure T_zz = alpha T_inplane (plates.hpp); isotropic without plates
      const double Tz = sp.plates.on ? p.Tz : p.T;
      const double Tp = sp.plates.on ? 0.5 * (3.0 * p.T - Tz) : p.T;
      const double v[16] = {nu,
                            nu * 1.5 * c.gap,
                            p.u * vu,
                            p.v * vu,
                            0.0,
                            Tp * vu * vu,
                            Tp * vu * vu,
                            Tz * vu * vu,
                            Tp * vu * vu,
                            p.T * vu * vu,
                            p.n * p.T * p_unit,
                            p.n * p.T * (Z - 1) * p_unit,
                            cs_ * vu,
                            std::sqrt(5.0 / 3.0 * p.T) * vu,
                            speed / cs_,
                            speed / std::sqrt(5.0 / 3.0 * p.T)};
      for (int f = 0; f < 16; ++f) fs.fields[f].value[k] = v[f];
    }
  fields::add_knudsen_fields(fs, {sigma_m, c.restitution()});
  fields::WriteExtras extras;
  extras.attrs.push_back({"state", state});
  extras.numbers = {{"sigma_m", sigma_m},
                    {"wedge_height_sigma", c.height},
                    {"wedge_half_angle_deg", c.half_angle_deg},
                    {"wedge_apex_x_sigma", c.apex_x}};
  fields::write_fields(path.string(), fs, c.effective_toml,
                       provenance_text(fmt::format("continuum, transport set {}", c.transport)),
                       0.0, 1.0, extras);
}

/// What a run writes: fields.h5, residuals.csv and summary.json (rank 0 only).
struct Outputs {
  const ContinuumConfig& c;
  const Setup& su;
  std::filesystem::path out;
  bool writer = true;
  nlohmann::ordered_json summary;

  void write_fields(const cs::Solver& st, const std::string& state) const {
    if (writer) write_continuum_fields(st, c, out / "fields.h5", state);
  }
  void write_summary() const {
    if (writer) granshock::write_summary(out, summary.dump(2) + "\n");
  }
  void write_residuals(const std::string& text) const {
    if (writer) write_csv_atomic(out / "residuals.csv", text);
  }
  /// A diverged run: the last finite state marked as such, the summary saying so, and the error.
  [[noreturn]] void diverged(const cs::Solver& last, const std::string& what,
                             const std::string& residuals) {
    write_fields(last, "diverged");
    write_residuals(residuals);
    summary["state"] = "diverged";
    summary["error"] = what;
    summary["time_final_s"] = last.time() * c.units.time_unit();
    summary["positivity_fallbacks"] = last.positivity_fixes();
    summary["positivity_fallbacks_by_region"] = positivity_by_region(last, c, su.wedge);
    summary["outputs"] = {"summary.json", "fields.h5", "fields.xdmf", "residuals.csv",
                          "config.effective.toml"};
    write_summary();
    throw SimulationError(
        fmt::format("{}; the last finite state is in {} (attribute state = \"diverged\")", what,
                    (out / "fields.h5").string()));
  }
};

// ---- to a steady state (stage 5)

struct SolveResult {
  bool steady = false;
  double residual = INFINITY;  ///< the paper's mass-flux criterion at the end
  std::uint64_t steps = 0;
  std::uint64_t evaluations = 0;  ///< residual evaluations (cell-updates / cells)
  std::string residuals;          ///< residuals.csv
  nlohmann::ordered_json implicit;
  double wall_before = 0;  ///< wall seconds of the processes before a resume
};

/// The ETA of an implicit solve from the slope of log10 residual over the last ~20 steps.
struct ResidualTrend {
  std::vector<std::pair<double, double>> points;  // (wall s, log10 residual)
  /// decades per second (negative when falling) after adding (wall, residual)
  double add(double wall, double residual) {
    points.push_back({wall, std::log10(std::max(residual, 1e-300))});
    const std::size_t k0 = points.size() > 20 ? points.size() - 20 : 0;
    const double dt_w = points.back().first - points[k0].first,
                 dl = points.back().second - points[k0].second;
    return dt_w > 0 ? dl / dt_w : 0;
  }
  double eta(double slope, double rtol) const {
    const double need = points.back().second - std::log10(rtol);
    return slope < 0 && need > 0 ? need / -slope : -1;
  }
};

// Pseudo-transient Newton-Krylov (src/continuum/implicit.hpp) on the grid sequence, then on the
// run's grid; its stopping rule is the paper's mass-flux criterion (the change dU/dt would make in
// check_interval) and the residual drop residual_tolerance. `ck`: a resume's checkpoint.
SolveResult solve_implicit(cs::Solver& s, const ContinuumConfig& c, const Setup& su, Checkpoint* ck,
                           const std::filesystem::path& ck_path, bool distributed,
                           Progress& progress, Outputs& o) {
  SolveResult r;
  r.residuals =
      "# the grid's cell [sigma] (coarser grids of the sequence first), iteration, relative "
      "scaled 2-norm of dU/dt, the paper's mass-flux criterion, pseudo-time CFL, GMRES "
      "iterations, cells whose update was limited, wall seconds\n"
      "cell_sigma,iteration,residual,mass_flux_change,cfl,linear_iterations,limited_cells,wall_s\n";
  cs::ImplicitOptions iopt = c.implicit_options;
  iopt.mass_flux_tol = c.steady_tolerance;
  iopt.check_time = c.check_s / c.units.time_unit();
  iopt.distributed = distributed;
  const double n_in = su.n_in, U = su.U, T_in = su.T_in;
  const double mom = n_in * std::max(U, 1e-12);
  // the last: E_z = n T_zz / 2, with the plates
  iopt.scale = {n_in, mom, mom, 0.5 * n_in * U * U + 1.5 * n_in * T_in, 0.5 * n_in * T_in};
  const auto solve_start = Clock::now();
  ResidualTrend trend;
  std::string level_label;  // which grid of the sequence is being solved
  double level_cell = 0;    // the grid being solved (residuals.csv, the checkpoint)
  iopt.on_iteration = [&](const cs::ImplicitStatus& st) {
    const double wall = seconds_since(solve_start);
    r.residuals += fmt::format("{:g},{},{:.6e},{:.6e},{:.4g},{},{},{:.3f}\n", level_cell,
                               st.iteration, st.residual, st.mass_flux_change, st.cfl,
                               st.linear_iterations, st.limited_last, wall);
    const double slope = trend.add(wall, st.residual);
    progress.update_eta(
        fmt::format("{}step {}, residual {:.2e} ({:+.2f} decades/s), mass-flux criterion {:.1e}, "
                    "cfl {:.3g}",
                    level_label, st.iteration, st.residual, slope, st.mass_flux_change, st.cfl),
        trend.eta(slope, iopt.rtol));
    return true;
  };
  nlohmann::json level_log = nlohmann::json::array();
  if (ck) {
    r.residuals = ck->residuals;
    level_log = nlohmann::json::parse(ck->levels);
    r.wall_before = ck->wall_seconds;
  }
  iopt.checkpoint_every = c.checkpoint_every;
  iopt.on_checkpoint = [&](const cs::Solver& full, const cs::ImplicitStatus& cst) {
    write_checkpoint(ck_path, full, cst, c.effective_toml, level_cell, r.residuals, level_log,
                     r.wall_before + seconds_since(solve_start));
  };
  cs::ImplicitStatus st;
  try {
    std::unique_ptr<cs::Solver> prev;
    for (const double hh : su.levels) {
      if (ck && hh < ck->cell * (1 - 1e-12)) continue;  // finer than the checkpoint: not yet
      if (ck && hh > ck->cell * (1 + 1e-12)) continue;  // finished before the checkpoint
      auto lev = std::make_unique<cs::Solver>(spec_on(su.spec, c, hh));
      for (int jj = 0; jj < lev->spec().ny; ++jj)
        for (int ii = 0; ii < lev->spec().nx; ++ii) lev->set(ii, jj, su.inflow);
      iopt.reference_residual = cs::residual_norm(*lev, iopt.scale);  // of the uniform start
      if (prev) cs::interpolate_state(*prev, *lev);
      const auto t0 = Clock::now();
      level_label = fmt::format("[{} sigma first] ", hh);
      level_cell = hh;
      if (ck) {
        restore_checkpoint(*ck, ck_path, *lev, iopt);
        ck = nullptr;
      }
      const cs::ImplicitStatus ls = cs::solve_steady(*lev, iopt);
      iopt.resume = {};
      level_log.push_back({{"cell_sigma", hh},
                           {"iterations", ls.iteration},
                           {"stop_reason", ls.stop_reason},
                           {"wall_seconds", seconds_since(t0)}});
      trend.points.clear();
      prev = std::move(lev);
    }
    iopt.reference_residual = c.init_from.empty() ? cs::residual_norm(s, iopt.scale) : 0.0;
    if (prev) cs::interpolate_state(*prev, s);
    level_label = fmt::format("[{} sigma] ", c.cell);
    level_cell = c.cell;
    if (ck) {
      if (std::abs(ck->cell - c.cell) > 1e-12 * c.cell)
        throw IoError(fmt::format(
            "continuum --resume: '{}' was written on {} sigma cells, not a grid of this run",
            ck_path.string(), ck->cell));
      restore_checkpoint(*ck, ck_path, s, iopt);
    }
    st = cs::solve_steady(s, iopt);
  } catch (const SimulationError& err) {
    o.diverged(s, err.what(), r.residuals);
  }
  r.steady = st.converged;
  r.residual = st.mass_flux_change;
  r.steps = static_cast<std::uint64_t>(st.iteration);
  r.evaluations = st.residual_evaluations;
  r.implicit = {{"iterations", st.iteration},
                {"stop_reason", st.stop_reason},
                {"residual_relative", st.residual},
                {"residual_tolerance", iopt.rtol},
                {"jacobians", st.jacobians},
                {"jacobian", c.jacobian},
                {"jacobian_lag", iopt.jacobian_lag},
                {"linear_iterations", st.linear_iterations_total},
                {"residual_evaluations", st.residual_evaluations},
                {"limited_cell_updates", st.limited_cells},
                {"final_cfl", st.cfl},
                {"failed_linear_solves", st.failed_solves},
                {"nonfinite_probes", st.nonfinite_probes},
                {"grid_sequence", level_log}};
  return r;
}

// Time-accurate stepping (MUSCL-HLLE SSP-RK2 or the paper's forward Euler) until the row mass
// fluxes change by less than steady_tolerance between checks, after two flow-through times
SolveResult solve_explicit(cs::Solver& s, const ContinuumConfig& c, const Setup& su,
                           Progress& progress, Outputs& o) {
  SolveResult r;
  const double tau = c.units.time_unit();
  r.residuals =
      "# time [s], residual = max over rows |F(t) - F(t - dt_check)| / mean "
      "|F|\ntime_s,residual,steps\n";
  std::vector<double> last = s.row_mass_flux();
  double t_check = c.check_s / tau;
  const double t_max = c.max_time_s / tau;
  cs::Solver last_good = s;  // the state at the last residual check, kept for a diverging run
  while (s.time() < t_max) {
    try {
      s.step(t_check - s.time());
    } catch (const SimulationError& err) {
      o.diverged(last_good, err.what(), r.residuals);
    }
    ++r.steps;
    if (s.time() < t_check * (1 - 1e-12)) continue;
    const auto now = s.row_mass_flux();
    double mean = 0, dmax = 0;
    for (std::size_t k = 0; k < now.size(); ++k) mean += std::abs(now[k]) / now.size();
    for (std::size_t k = 0; k < now.size(); ++k) dmax = std::max(dmax, std::abs(now[k] - last[k]));
    r.residual = mean > 0 ? dmax / mean : INFINITY;
    r.residuals += fmt::format("{:.6g},{:.6e},{}\n", s.time() * tau, r.residual, r.steps);
    last = now;
    if (const std::string bad = s.find_runaway(); !bad.empty())  // time-accurate: stop at once
      o.diverged(last_good,
                 fmt::format("continuum diverged at t = {:.6g} s: {}", s.time() * tau, bad),
                 r.residuals);
    last_good = s;
    t_check += c.check_s / tau;
    progress.update(s.time() / t_max,
                    fmt::format("t = {:.3f} s, residual {:.2e}", s.time() * tau, r.residual));
    if (r.residual < c.steady_tolerance &&
        s.time() > 2.0 * (c.inlet + c.height + c.outlet) / std::max(su.U, 1e-9)) {
      r.steady = true;
      break;
    }
  }
  r.evaluations = 2 * r.steps;
  return r;
}

// ---- the summary's physics (stage 6)

// the energy audit: the largest specific energy against what the inflow and gravity supply
nlohmann::ordered_json energy_audit(const cs::Solver& s, const Setup& su, double vu) {
  double worst = 0, wx = NAN, wy = NAN;
  for (int jj = 0; jj < s.spec().ny; ++jj)
    for (int i = 0; i < s.spec().nx; ++i) {
      if (s.solid(i, jj)) continue;
      const cs::Cons q = s.cons(i, jj);
      if (q[0] / s.spec().mass < su.energy_density) continue;  // near vacuum: no mass to hold it
      if (q[3] > worst * q[0]) {
        worst = q[3] / q[0];
        wx = s.xc(i);
        wy = s.yc(jj);
      }
    }
  const double ratio = worst / su.supply;
  return {{"supply_m2s2", su.supply * vu * vu},
          {"max_specific_energy_m2s2", worst * vu * vu},
          {"max_ratio", ratio},
          {"at_sigma", {wx, wy}},
          {"created_energy", ratio > 1.5},
          {"definition",
           "largest E/rho of a fluid cell (number density at least the transport limiter's, "
           "continuum.vacuum_fraction of the inlet's) over the inflow's total specific "
           "enthalpy plus gravity's work across the grid; above 1.5 the wall law has created "
           "energy (docs/theory.md 5.5)"}};
}

nlohmann::ordered_json collision_summary(const ContinuumConfig& c) {
  const bool effective =
      c.collision_model == ContinuumConfig::CollisionModel::effective_restitution;
  nlohmann::ordered_json j = {{"model", effective ? "effective_restitution" : "smooth"},
                              {"restitution", c.e_grain},
                              {"friction", c.mu_grain},
                              {"tangential_restitution", c.beta0_grain},
                              {"restitution_used", c.restitution()}};
  if (effective)
    j["effective"] = {{"e_eff", c.e_eff.e_eff},
                      {"stderr", c.e_eff.stderr_},
                      {"rotational_ratio", c.e_eff.rotational_ratio},
                      {"samples", c.e_eff.samples},
                      {"definition",
                       "Jenkins & Zhang (2002): smooth spheres with e_eff lose translational "
                       "energy per collision as fast as the rough grains do with their rotation "
                       "in balance; evaluated by Monte Carlo on Walton's operator"}};
  return j;
}

// the free stream's acceleration, fitted as the MD's (wedge/analysis.hpp)
double continuum_free_stream_acceleration(const cs::Solver& s, const ContinuumConfig& c) {
  const cs::SolverSpec& sp = s.spec();
  fields::FieldSet fa;
  fa.grid = {sp.x0, sp.y0, sp.dx, sp.dy, sp.nx, sp.ny};
  fa.count.assign(fa.grid.size(), 0.0);
  fa.fields.push_back({"uy", "m/s", std::vector<double>(fa.grid.size(), std::nan("")), {}});
  for (int jj = 0; jj < sp.ny; ++jj)
    for (int i = 0; i < sp.nx; ++i) {
      if (s.solid(i, jj)) continue;
      const std::size_t k = static_cast<std::size_t>(jj) * sp.nx + i;
      fa.count[k] = 1.0;
      fa.fields[0].value[k] = s.get(i, jj).v * c.units.velocity_unit();
    }
  return free_stream_acceleration(fa, c.apex_x, c.width, c.inlet, c.units.sigma_m);
}

nlohmann::ordered_json plates_summary(const cs::Solver& s, const ContinuumConfig& c) {
  if (!c.plates.on) return {{"enabled", false}};
  const cs::PlateRates pt = s.plate_totals();
  const double tau = c.units.time_unit(), sigma_m = c.units.sigma_m;
  // reduced rate per depth -> W over the gap
  const double watt = c.gap * c.units.mass_kg * sigma_m * sigma_m / (tau * tau * tau);
  return {{"enabled", true},
          {"gap_sigma", c.plates.gap},
          {"restitution", c.plates.law.e},
          {"friction", c.plates.law.mu},
          {"tangential_restitution", c.plates.law.beta0},
          {"alpha", c.plates.alpha},
          {"slab_collisions", c.plates.slab_collisions},
          {"T_zz", c.plates.slab_collisions
                       ? "carried (E_z = n T_zz / 2): plate loss, the slab's pair exchange; the "
                         "in-plane pressure from T_inplane; alpha sets the inlet (docs/theory.md "
                         "3.5, 3.6)"
                       : "carried (E_z = n T_zz / 2): plate loss, relaxation at p / eta; alpha "
                         "sets the inlet (docs/theory.md 3.5)"},
          {"energy_rate_W", pt.energy * watt},
          {"drag_work_W", pt.drag_work * watt}};
}

// the summary's keys after the solve: the state reached, cost, audits, what was imposed
void add_results(nlohmann::ordered_json& j, const cs::Solver& s, const ContinuumConfig& c,
                 const Setup& su, const SolveResult& r, double wall_s, int initial_cells) {
  const double tau = c.units.time_unit(), vu = c.units.velocity_unit();
  const cs::SolverSpec& sp = s.spec();
  j["state"] = r.steady ? "steady" : "not_steady";
  j["steady"] = r.steady;
  j["steps"] = r.steps;
  j["time_final_s"] = s.time() * tau;
  j["final_residual"] = r.residual;
  j["steady_tolerance"] = c.steady_tolerance;
  j["cells"] = {sp.nx, sp.ny};
  j["wall_seconds"] = wall_s;
  // one cell-update = one evaluation of the discretisation in one cell
  j["cell_updates_per_second"] =
      static_cast<double>(r.evaluations) * sp.nx * sp.ny / std::max(wall_s, 1e-12);
  j["positivity_fallbacks"] = s.positivity_fixes();
  j["positivity_fallbacks_by_region"] = positivity_by_region(s, c, su.wedge);
  j["energy_audit"] = energy_audit(s, su, vu);
  j["inflow"] = {{"volume_fraction", c.nu_in},
                 {"speed_ms", su.U * vu},
                 {"temperature_m2s2", su.T_in * vu * vu}};
  for (const auto& [k, v] : c.inflow_source.items()) j["inflow"][k] = v;
  j["gravity"] = c.gravity_source;
  j["collision"] = collision_summary(c);
  j["gravity_ms2"] = c.g_ms2;
  j["free_stream_acceleration_ms2"] = continuum_free_stream_acceleration(s, c);
  j["plates"] = plates_summary(s, c);
  if (!c.init_from.empty())
    j["initial"] = {{"from_fields", c.init_from}, {"cells_taken", initial_cells}};
  j["outputs"] = {"summary.json", "fields.h5", "fields.xdmf", "residuals.csv",
                  "config.effective.toml"};
  if (!std::isfinite(r.residual)) j["final_residual"] = nullptr;
}

}  // namespace

// The grid's memory before anything is allocated (issue #37: continuum.cell = 0.05 or
// cell.width = 100000 grew past 8 GB before failing). Measured peak RSS per cell on the paper case
// (2 and 4 sigma): 10.2 kB implicit (PETSc's Jacobian, its ILU factor, the Krylov vectors, the grid
// sequence), 0.37 kB explicit; with margin 12 kB and 1 kB (the 10-moment model carries ten
// variables: 2 kB).
static void require_grid_memory(const ContinuumConfig& c) {
  const auto [nx, ny] = grid_cells(c, c.cell);
  const double per_cell = c.model == ContinuumConfig::Model::ten_moment ? 2e3
                          : c.implicit                                  ? 12e3
                                                                        : 1e3;
  require_memory(
      per_cell * nx * ny,
      fmt::format("continuum.cell = {} sigma on a {} x {} sigma cell ({:.0f} x {:.0f} "
                  "cells, {} solver)",
                  c.cell, c.width, c.inlet - c.y0(), nx, ny,
                  c.model == ContinuumConfig::Model::ten_moment ? "10-moment" : c.solver_name));
}

// The continuum run in six stages: 1. the config, parsed and checked once; 2. a resume's
// checkpoint; 3. the discretisation (grid, inflow, wedge, wall laws, energy bound); 4. the start
// state; 5. to a steady state (implicit, or explicit time stepping); 6. fields, residuals and
// the summary. A diverging run writes its last finite state and stops with the error (Outputs).
ContinuumResult continuum_result(nlohmann::ordered_json s) {
  ContinuumResult r;
  r.ten_moment = s.value("model", "") == "ten_moment";
  r.state = value_of<std::string>(s, "state");
  r.steps = value_of<std::uint64_t>(s, "steps");
  r.wall_seconds = number_of(s, "wall_seconds");
  if (r.ten_moment) {
    r.steady = r.state == "steady";
    r.time_final_s = number_of(s, "time_final_s");
    r.residual = number_of(s, "residual");
    r.realizability_cuts = value_of<std::uint64_t>(s, "realizability_cuts");
  } else {
    r.steady = value_of<bool>(s, "steady");
    r.ranks = value_of<int>(s, "ranks");
    r.residual = number_of(s, "final_residual");
    r.implicit = s.contains("implicit");
    if (r.implicit) {
      r.stop_reason = value_of<std::string>(s["implicit"], "stop_reason");
      r.residual_relative = number_of(s["implicit"], "residual_relative");
    } else {
      r.time_final_s = number_of(s, "time_final_s");
      r.cell_updates_per_second = number_of(s, "cell_updates_per_second");
      r.positivity_fallbacks = value_of<std::uint64_t>(s, "positivity_fallbacks");
    }
    const auto& a = s["energy_audit"];
    auto& e = r.energy_audit;
    e.created_energy = value_of<bool>(a, "created_energy");
    if (e.created_energy) {
      e.x_sigma = a["at_sigma"][0].get<double>(), e.y_sigma = a["at_sigma"][1].get<double>();
      e.max_specific_energy_m2s2 = number_of(a, "max_specific_energy_m2s2");
      e.max_ratio = number_of(a, "max_ratio");
      e.supply_m2s2 = number_of(a, "supply_m2s2");
    }
  }
  r.summary = std::move(s);
  return r;
}

ContinuumResult run_continuum(Config& cfg, const std::filesystem::path& out, bool quiet,
                              bool distributed, bool resume) {
  const auto wall_start = Clock::now();
  // 1. the config
  const ContinuumConfig c = parse_continuum_config(cfg);
  require_grid_memory(c);
  const int ranks = cs::implicit_ranks(distributed);
  if (ranks > 1 && !c.implicit)
    cfg.section("continuum")
        .fail("solver", "solver = \"implicit\" under mpirun (the explicit schemes run on one rank)",
              "\"explicit\"");
  // several ranks (a distributed solve or a sweep): one OpenMP thread each unless told otherwise;
  // passed to the solver, the process's OpenMP state untouched
  const int threads = parallel::openmp_threads_for(ranks);
  // under MPI every rank solves its slab; rank 0 alone writes
  const bool writer = cs::implicit_rank(distributed) == 0;
  if (c.model == ContinuumConfig::Model::ten_moment) {
    // the anisotropic-Gaussian continuum: explicit, one rank, no checkpoints yet
    if (ranks > 1)
      throw ConfigError("continuum.model = \"ten_moment\" runs on one rank (not under mpirun)");
    if (resume)
      throw ConfigError(
          "--resume: the ten-moment continuum writes no checkpoints yet; start it afresh "
          "(--force)");
    if (writer) {
      std::filesystem::create_directories(out);
      write_text_atomic(out / "config.effective.toml", c.effective_toml);
    }
    const Setup su = make_setup(c, threads);
    const auto summary =
        run_ten_moment(c, su.spec, su.U, out, quiet, provenance("continuum", c.description));
    return continuum_result(summary);
  }
  // 2. a resume continues the checkpoint of exactly this config; anything else would change it.
  // A finished run (its summary is written last) is left as it is
  const std::filesystem::path ck_path = out / "checkpoint.h5";
  if (resume && std::filesystem::exists(out / "summary.json")) {
    const auto done = nlohmann::ordered_json::parse(read_text(out / "summary.json"));
    if (writer) report_complete(quiet, "continuum run", out, done.value("state", std::string()));
    return continuum_result(done);
  }
  Checkpoint ck;
  if (resume) ck = read_checkpoint(ck_path, c);
  if (writer) {
    std::filesystem::create_directories(out);
    write_text_atomic(out / "config.effective.toml", c.effective_toml);
  }
  // 3. the discretisation
  const Setup su = make_setup(c, threads);
  if (c.profile && writer) write_inflow_profile(c, su, out);
  // 4. the start state
  cs::Solver s(su.spec);
  const int initial_cells = start_state(s, c, su);
  // 5. to a steady state
  Outputs o{c, su, out, writer, provenance("continuum", c.description)};
  o.summary["solver"] = c.solver_name;
  o.summary["ranks"] = ranks;
  if (ranks > 1 || parallel::size() > 1) o.summary["openmp_threads"] = s.threads();
  Progress progress(!quiet && c.progress && writer);
  const SolveResult r = c.implicit ? solve_implicit(s, c, su, resume ? &ck : nullptr, ck_path,
                                                    distributed, progress, o)
                                   : solve_explicit(s, c, su, progress, o);
  if (c.implicit) o.summary["implicit"] = r.implicit;
  progress.finish();
  // 6. the outputs
  o.write_residuals(r.residuals);
  o.write_fields(s, r.steady ? "steady" : "not_steady");
  // counters and wall time over every process of a resumed run (the solver's status continues)
  add_results(o.summary, s, c, su, r, r.wall_before + seconds_since(wall_start), initial_cells);
  o.write_summary();
  return continuum_result(nlohmann::ordered_json::parse(o.summary.dump()));
}

}  // namespace granshock::wedge
