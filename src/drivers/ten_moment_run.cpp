// SPDX-License-Identifier: MIT
/// @file The 10-moment continuum on the wedge (see ten_moment_run.hpp).
#include "drivers/ten_moment_run.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "continuum/ten_moment.hpp"
#include "continuum/thin_cell.hpp"
#include "core/error.hpp"
#include "core/io.hpp"
#include "core/progress.hpp"
#include "core/provenance.hpp"
#include "core/run_dir.hpp"
#include "core/spheres.hpp"
#include "fields/accumulator.hpp"
#include "grains/kinetic_theory.hpp"
#include "fields/knudsen.hpp"
#include "fields/schema.hpp"

namespace granshock::wedge {

namespace cs = granshock::continuum;
namespace tenm = granshock::continuum::ten_moment;

namespace {

// An imposed state of the Navier-Stokes setup as a Gaussian: the in-plane temperature
// (3 T - T_zz) / 2 on both in-plane axes and T_zz across the gap (isotropic without plates)
tenm::Prim gaussian_of(const cs::Primitive& q, bool plates, double mass) {
  const double Tz = plates ? q.Tz : q.T, Tp = plates ? 0.5 * (3.0 * q.T - q.Tz) : q.T;
  return {mass * q.n, q.u, q.v, q.n * Tp, 0.0, q.n * Tp, q.n * Tz};
}

tenm::Spec ten_moment_spec(const ContinuumConfig& c, const cs::SolverSpec& ns) {
  tenm::Spec s;
  s.nx = ns.nx, s.ny = ns.ny;
  s.x0 = ns.x0, s.y0 = ns.y0, s.dx = ns.dx, s.dy = ns.dy;
  s.mass = ns.mass, s.diameter = ns.diameter, s.restitution = ns.restitution;
  s.gx = ns.gx, s.gy = ns.gy;
  s.cfl = ns.cfl;
  s.heat_flux = c.ten_moment_heat_flux;
  // the grains live between the plates: the slab's collision-rate factor h / (2 sigma)
  // (docs/theory.md 3.6) whatever the Navier-Stokes model does with them
  s.rate_factor = cs::SlabGeometry{c.gap, ns.diameter}.moment(0);
  if (c.plates.on) {
    s.plate_gap = c.gap;
    s.plate_restitution = c.plates.law.e;
  }
  s.wall_restitution = c.wall.e;
  auto side = [](cs::Boundary b) {
    switch (b) {
      case cs::Boundary::periodic:
        return tenm::Bc::periodic;
      case cs::Boundary::inflow:
        return tenm::Bc::inflow;
      case cs::Boundary::outflow:
        return tenm::Bc::outflow;
      default:
        return tenm::Bc::wall;
    }
  };
  for (int k = 0; k < 4; ++k) {
    s.bc[k] = side(ns.bc[k]);
    s.inflow[k] = gaussian_of(ns.inflow[k], c.plates.on, ns.mass);
  }
  // the MD's own tensor at the inlet plane where its fields give it (inflow.from_fields): the
  // drifting flux-weighted stream is anisotropic (T_yy < T_xx), which one T cannot carry
  if (std::isfinite(c.T_xx_m2s2) && std::isfinite(c.T_yy_m2s2) && std::isfinite(c.T_zz_m2s2)) {
    const double vu2 = c.units.velocity_unit() * c.units.velocity_unit();
    tenm::Prim& in = s.inflow[3];
    const double n = in.rho / ns.mass;
    in.pxx = n * ns.mass * c.T_xx_m2s2 / vu2;
    in.pyy = n * ns.mass * c.T_yy_m2s2 / vu2;
    in.pzz = n * ns.mass * c.T_zz_m2s2 / vu2;
  }
  // the wake behind the base is vacuum below a millionth of the inlet's density (its tensor
  // made isotropic there, counted in the summary)
  s.vacuum_density = 1e-6 * s.inflow[3].rho;
  // the heat flux's limiter density, as the Navier-Stokes transport's (continuum.vacuum_fraction
  // of the inlet's)
  s.transport_vacuum_density = c.vacuum_fraction * s.inflow[3].rho;
  s.solid_distance = ns.solid_distance;
  s.solid_normal = ns.solid_normal;
  return s;
}

void write_ten_moment_fields(const tenm::Solver& st, const ContinuumConfig& c,
                             const std::filesystem::path& path, const std::string& state) {
  const tenm::Spec& sp = st.spec();
  const double sigma_m = c.units.sigma_m, tau = c.units.time_unit(), vu = c.units.velocity_unit();
  const double p_unit = c.units.mass_kg / (sigma_m * tau * tau), nan = std::nan("");
  fields::FieldSet fs;
  fs.grid = {sp.x0, sp.y0, sp.dx, sp.dy, sp.nx, sp.ny};
  const std::size_t nb = fs.grid.size();
  fs.count.assign(nb, 0.0);
  auto add = [&](std::string_view name) {
    fs.fields.push_back({std::string(name), std::string(fields::field_info(name)->units),
                         std::vector<double>(nb, nan), std::vector<double>(nb, nan)});
  };
  for (int f = 0; f < fields::kAccumulated; ++f) add(fields::kSchema[f].name);
  add("T_xy");
  add("solid");
  static_assert(fields::kAccumulated == 16,
                "v[] below lists the schema's 16 accumulated fields in its order");
  for (int j = 0; j < sp.ny; ++j)
    for (int i = 0; i < sp.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * sp.nx + i;
      fs.fields[17].value[k] = st.solid(i, j) ? 1.0 : 0.0;
      if (st.solid(i, j)) continue;
      const tenm::Prim q = st.get(i, j);
      fs.count[k] = 1.0;
      const double n = q.rho / sp.mass, nu = volume_fraction(n), T = q.tr() / (3 * n);
      const double txx = q.pxx / n, tyy = q.pyy / n, tzz = q.pzz / n, txy = q.pxy / n;
      const double cs_ =
          std::sqrt(T / sp.mass) * grains::sound_speed_factor(std::min(nu, 0.6), sp.restitution);
      const double ci = std::sqrt(5.0 / 3.0 * T / sp.mass), speed = std::hypot(q.u, q.v);
      const double v2 = vu * vu / sp.mass;
      const double v[16] = {nu,
                            nu * 1.5 * c.gap,
                            q.u * vu,
                            q.v * vu,
                            0.0,
                            txx * v2,
                            tyy * v2,
                            tzz * v2,
                            0.5 * (txx + tyy) * v2,
                            T * v2,
                            n * T * p_unit,
                            st.collisional_pressure(q) * p_unit,
                            cs_ * vu,
                            ci * vu,
                            speed / cs_,
                            speed / ci};
      for (int f = 0; f < 16; ++f) fs.fields[f].value[k] = v[f];
      fs.fields[16].value[k] = txy * v2;
    }
  fields::add_knudsen_fields(fs, {sigma_m, sp.restitution});
  fields::WriteExtras extras;
  extras.attrs.push_back({"state", state});
  extras.attrs.push_back({"model", "ten_moment"});
  extras.numbers = {{"sigma_m", sigma_m},
                    {"wedge_height_sigma", c.height},
                    {"wedge_half_angle_deg", c.half_angle_deg},
                    {"wedge_apex_x_sigma", c.apex_x}};
  fields::write_fields(path.string(), fs, c.effective_toml,
                       provenance_text("continuum, ten-moment (anisotropic Gaussian)"), 0.0, 1.0,
                       extras);
}

}  // namespace

nlohmann::ordered_json run_ten_moment(const ContinuumConfig& c, const cs::SolverSpec& ns,
                                      double inflow_speed, const std::filesystem::path& out,
                                      bool quiet, nlohmann::ordered_json summary) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (!c.init_from.empty())
    throw ConfigError(
        "initial.from_fields: not with continuum.model = \"ten_moment\" (it starts "
        "from the uniform inflow)");
  if (c.profile)
    throw ConfigError(
        "inflow.profile: not with continuum.model = \"ten_moment\" (the profile "
        "inlet has no tensor components; use the uniform inlet)");
  const tenm::Spec spec = ten_moment_spec(c, ns);
  if (!tenm::realizable(spec.inflow[3]))
    throw ConfigError(fmt::format(
        "inflow: the inlet's pressure tensor (rho {}, P_xx {}, P_yy {}, P_zz {}) is not positive "
        "definite (inflow.temperature_inplane or temperature_3d, and inflow.alpha)",
        spec.inflow[3].rho, spec.inflow[3].pxx, spec.inflow[3].pyy, spec.inflow[3].pzz));
  tenm::Solver s(spec);
  for (int j = 0; j < spec.ny; ++j)
    for (int i = 0; i < spec.nx; ++i)
      if (!s.solid(i, j)) s.set(i, j, spec.inflow[3]);
  const double tau = c.units.time_unit(), t_max = c.max_time_s / tau;
  const double transit = (c.inlet + c.height + c.outlet) / std::max(inflow_speed, 1e-9);
  std::string residuals =
      "# time [s], residual = max over rows |F(t) - F(t - dt_check)| / mean |F|\n"
      "time_s,residual,steps\n";
  std::vector<double> last = s.row_mass_flux();
  double t_check = c.check_s / tau, residual = INFINITY;
  std::uint64_t steps = 0;
  bool steady = false;
  Progress progress(!quiet && c.progress);
  tenm::Solver last_good = s;
  while (s.time() < t_max) {
    try {
      s.step(t_check - s.time());
    } catch (const SimulationError& err) {
      write_ten_moment_fields(last_good, c, out / "fields.h5", "diverged");
      write_csv_atomic(out / "residuals.csv", residuals);
      summary["model"] = "ten_moment";
      summary["state"] = "diverged";
      summary["error"] = err.what();
      summary["realizability_cuts"] = s.cuts();
      summary["time_final_s"] = last_good.time() * tau;
      write_summary(out, summary.dump(2) + "\n");
      throw;
    }
    ++steps;
    if (s.time() < t_check * (1 - 1e-12)) continue;
    const auto now = s.row_mass_flux();
    double mean = 0, dmax = 0;
    for (std::size_t k = 0; k < now.size(); ++k) mean += std::abs(now[k]) / now.size();
    for (std::size_t k = 0; k < now.size(); ++k) dmax = std::max(dmax, std::abs(now[k] - last[k]));
    residual = mean > 0 ? dmax / mean : INFINITY;
    residuals += fmt::format("{:.6g},{:.6e},{}\n", s.time() * tau, residual, steps);
    last = now;
    last_good = s;
    t_check += c.check_s / tau;
    progress.update(s.time() / t_max,
                    fmt::format("t = {:.3f} s, residual {:.2e}", s.time() * tau, residual));
    if (residual < c.steady_tolerance && s.time() > 2.0 * transit) {
      steady = true;
      break;
    }
  }
  progress.finish();
  write_csv_atomic(out / "residuals.csv", residuals);
  write_ten_moment_fields(s, c, out / "fields.h5", steady ? "steady" : "not_steady");
  summary["model"] = "ten_moment";
  summary["solver"] = "explicit SSP-RK2 (HLL, MUSCL-minmod, exact collisions)";
  summary["state"] = steady ? "steady" : "not_steady";
  summary["residual"] = residual;
  summary["steady_tolerance"] = c.steady_tolerance;
  summary["steps"] = steps;
  summary["time_final_s"] = s.time() * tau;
  summary["cell_sigma"] = spec.dx;
  summary["grid"] = {spec.nx, spec.ny};
  summary["collision_rate_factor"] = spec.rate_factor;
  summary["heat_flux"] = spec.heat_flux;
  summary["realizability_cuts"] = s.cuts();
  summary["vacuum_density"] = spec.vacuum_density;
  summary["vacuum_isotropised_cell_stages"] = s.vacuum_isotropised();
  summary["restitution"] = spec.restitution;
  const auto tot = s.totals();
  summary["totals"] = {{"mass", tot[0]},
                       {"momentum_x", tot[1]},
                       {"momentum_y", tot[2]},
                       {"energy", tot[3]},
                       {"units", "reduced, per unit depth"}};
  summary["wall_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  summary["outputs"] = {"summary.json", "fields.h5", "fields.xdmf", "residuals.csv",
                        "config.effective.toml"};
  write_summary(out, summary.dump(2) + "\n");
  return summary;
}

}  // namespace granshock::wedge
