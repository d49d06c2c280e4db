// SPDX-License-Identifier: MIT
#include "wedge/continuum_run.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "continuum/solver.hpp"
#include "core/error.hpp"
#include "core/io.hpp"
#include "core/progress.hpp"
#include "fields/accumulator.hpp"
#include "fields/analysis.hpp"
#include "granshock/version.hpp"
#include "md/config.hpp"
#include "md/prism.hpp"

namespace granshock::wedge {

bool is_continuum_config(const Config& cfg) { return cfg.has_table("continuum"); }

nlohmann::json run_continuum(Config& cfg, const std::filesystem::path& out, bool quiet) {
  namespace cs = continuum;
  const auto wall_start = std::chrono::steady_clock::now();
  const std::string description = md::parse_meta(cfg);
  const md::UnitsParams units = md::parse_units(cfg, false);
  const double sigma_m = units.sigma_m, g_units = units.g_m_s2, mass_kg = units.mass_kg;
  const double tau = units.time_unit(), vu = units.velocity_unit();

  Section cont = cfg.section("continuum");
  const double h = cont.get_double("cell", 1.0, "sigma", 0.05);
  const std::string transport = cont.get_choice("transport", "A", {"A", "B"});
  const std::string g0s = cont.get_choice("g0", "carnahan_starling", {"carnahan_starling", "bougie", "lun_savage"});
  const bool viscous = cont.get_bool("viscous", true);
  const std::string scheme = cont.get_choice("scheme", "muscl_hlle", {"muscl_hlle", "paper"});
  const double cfl = cont.get_double("cfl", 0.4, "-", 0.01, 1.0);
  const double vacuum = cont.get_double("vacuum_fraction", 0.2, "-", 0.0, 1.0);

  Section cell = cfg.section("cell");
  const double width = cell.get_double("width", 160.0, "sigma", 2.0);
  const double gap = cell.get_double("gap", 1.6, "sigma", 1.0);
  const double inlet = cell.get_double("inlet_height", 42.0, "sigma", 2.0);
  const double outlet = cell.get_double("outlet_depth", 30.0, "sigma", 0.0);
  const std::string sides = cell.get_choice("sides", "periodic", {"periodic", "walls", "outflow"});

  Section w = cfg.section("wedge");
  const double H = w.get_double("height", 100.0, "sigma", 1.0);
  const double angle = w.get_double("half_angle_deg", 15.0, "deg", 0.5, 80.0);
  const double apex_x = w.get_double("apex_x", 0.0, "sigma");
  const double C_w = w.get_double("heat_flux_coefficient", 0.2, "-", 0.0);
  // physics.md 5.2: the paper's "ratio of tangential to normal strain rate = 1" (reading A) by
  // default; B (Coulomb stress ratio) and C (Navier slip) as checks; free = free slip
  const std::string slip = w.get_choice("slip", "A", {"free", "A", "B", "C"});
  const double slip_ratio = w.get_double("slip_ratio", 1.0, "-", 0.0);
  const double slip_length = w.get_double("slip_length", 0.0, "sigma", 0.0);
  const double half_base = H * std::tan(angle * std::numbers::pi / 180.0);
  if (std::abs(apex_x) + half_base + h > 0.5 * width)
    w.fail("half_angle_deg", fmt::format("a wedge inside the cell (base half-width {:.2f} + |apex_x| < cell.width/2 = {})",
                                         half_base, 0.5 * width), "a wedge wider than the cell");
  if (half_base < 2 * h)
    cont.fail("cell", fmt::format("cells small enough to resolve the wedge (base half-width {:.2f} sigma needs "
                                  "cells below {:.2f})", half_base, 0.5 * half_base), fmt::format("{}", h));

  Section col = cfg.section("collision");
  const double e = col.get_double("restitution", 0.97, "-", 0.0, 1.0);

  Section grav = cfg.section("gravity");
  double g_ms2 = grav.get_double("g", 9.8, "m/s^2", 0.0);
  const std::string g_from = grav.get_string("from_summary", "");
  if (!g_from.empty()) {
    const auto s = nlohmann::json::parse(read_text(g_from));
    if (!s.contains("free_stream_acceleration_ms2") || !s["free_stream_acceleration_ms2"].is_number())
      throw IoError(fmt::format("gravity.from_summary: '{}' has no number 'free_stream_acceleration_ms2'", g_from));
    g_ms2 = s["free_stream_acceleration_ms2"];
  }

  Section in = cfg.section("inflow");
  double nu_in = in.get_double("volume_fraction", 0.018, "-", 0.0, 0.6);
  double U_ms = in.get_double("speed", 0.63, "m/s", 0.0);
  double T_m2s2 = in.get_double("temperature", 0.0042, "m^2/s^2", 0.0);
  const double mach_in = in.get_double("mach", 0.0, "-", 0.0);
  const std::string from_fields = in.get_string("from_fields", "");
  if (!from_fields.empty()) {  // the MD's inlet row: averages 2-8 sigma below the inlet
    const auto fs = fields::read_fields(from_fields);
    const fields::Field *fn = fs.find("volume_fraction"), *fu = fs.find("uy"), *fT = fs.find("T");
    if (!fn || !fu || !fT) throw IoError(fmt::format("inflow.from_fields: '{}' lacks volume_fraction, uy or T", from_fields));
    double sn = 0, su = 0, sT = 0, c = 0;
    for (int j = 0; j < fs.grid.ny; ++j)
      for (int i = 0; i < fs.grid.nx; ++i) {
        const double y = fs.grid.yc(j), x = fs.grid.xc(i);
        const std::size_t k = static_cast<std::size_t>(j) * fs.grid.nx + i;
        if (y < inlet - 8 || y > inlet - 2 || std::abs(x) > 0.35 * width || !(fs.count[k] > 0)) continue;
        sn += fn->value[k] * fs.count[k]; su += fu->value[k] * fs.count[k]; sT += fT->value[k] * fs.count[k]; c += fs.count[k];
      }
    if (!(c > 0)) throw IoError(fmt::format("inflow.from_fields: '{}' has no samples near the inlet", from_fields));
    nu_in = sn / c;
    U_ms = -su / c;
    T_m2s2 = sT / c;
  }
  if (!(nu_in > 0)) in.fail("volume_fraction", "a positive volume fraction", fmt::format("{}", nu_in));
  if (!(T_m2s2 > 0)) in.fail("temperature", "a positive temperature [m^2/s^2]", fmt::format("{}", T_m2s2));
  if (nu_in >= 0.64) in.fail("volume_fraction", "below random close packing (0.64)", fmt::format("{}", nu_in));

  Section run = cfg.section("run");
  const double max_time_s = run.get_double("max_time", 5.0, "s", 0.0);
  const double tol = run.get_double("steady_tolerance", 1e-4, "-", 0.0);
  const double check_s = run.get_double("check_interval", 0.02, "s", 1e-6);
  const bool progress_on = run.get_bool("progress", true);
  cfg.check_unknown();
  const std::string effective = cfg.effective_toml();
  std::filesystem::create_directories(out);
  write_text_atomic(out / "config.effective.toml", effective);

  // reduced units: sigma = m = 1, tau = sqrt(sigma/g_units); T per unit mass in (sigma/tau)^2
  const double n_in = 6.0 * nu_in / std::numbers::pi;
  const double T_in = T_m2s2 / (vu * vu);
  cs::SolverSpec sp;
  sp.restitution = e;
  sp.transport_b = transport == "B";
  sp.g0 = g0s == "bougie" ? cs::RadialDistribution::bougie
        : g0s == "lun_savage" ? cs::RadialDistribution::lun_savage : cs::RadialDistribution::carnahan_starling;
  sp.viscous = viscous;
  sp.scheme = scheme == "paper" ? cs::SolverSpec::Scheme::paper : cs::SolverSpec::Scheme::muscl_hlle;
  sp.cooling = e < 1.0;
  sp.cfl = cfl;
  sp.gy = -g_ms2 / g_units;
  sp.dx = sp.dy = h;
  sp.x0 = -0.5 * width;
  sp.y0 = -(H + outlet);
  sp.nx = static_cast<int>(std::round(width / h));
  sp.ny = static_cast<int>(std::round((inlet - sp.y0) / h));
  double U = U_ms / vu;
  if (mach_in > 0) {  // the speed from the Mach number, with the inlet's dense sound speed
    cs::SolverSpec one = sp;
    one.nx = one.ny = 1;
    U = mach_in * cs::Solver(one).sound_speed(n_in, T_in);
  }
  const cs::Boundary side_bc = sides == "periodic" ? cs::Boundary::periodic : sides == "walls" ? cs::Boundary::wall : cs::Boundary::outflow;
  sp.bc = {side_bc, side_bc, cs::Boundary::outflow, cs::Boundary::inflow};
  sp.inflow[3] = {n_in, 0.0, -U, T_in};
  const md::Prism2D wedge = md::make_wedge({apex_x, 0.0}, H, angle * std::numbers::pi / 180.0, {});
  sp.solid_distance = [wedge](double x, double y) { return wedge.signed_distance(x, y); };
  sp.solid_normal = [wedge](double x, double y) {
    const Vec3 n = wedge.contact_normal({x, y, 0.0});
    return std::pair{n.x, n.y};
  };
  sp.wall_heat_coefficient = C_w;
  sp.slip = slip == "A" ? cs::SolverSpec::Slip::A : slip == "B" ? cs::SolverSpec::Slip::B
          : slip == "C" ? cs::SolverSpec::Slip::C : cs::SolverSpec::Slip::free;
  sp.slip_ratio = slip_ratio;
  sp.slip_length = slip_length;
  sp.vacuum_density = vacuum * n_in;
  cs::Solver s(sp);
  for (int j = 0; j < sp.ny; ++j)
    for (int i = 0; i < sp.nx; ++i) s.set(i, j, {n_in, 0.0, -U, T_in});

  // ---- fields in the MD schema (also for the last good state of a diverging run)
  auto write_fields_of = [&](const cs::Solver& st, const std::filesystem::path& path) {
  fields::FieldSet fs;
  fs.grid = {sp.x0, sp.y0, sp.dx, sp.dy, sp.nx, sp.ny};
  const std::size_t nb = fs.grid.size();
  fs.count.assign(nb, 0.0);
  const char* names[] = {"volume_fraction", "area_fraction", "ux", "uy", "uz", "T_xx", "T_yy", "T_zz", "T_inplane",
                         "T", "pressure_kinetic", "pressure_collisional", "sound_speed", "sound_speed_ideal",
                         "mach", "mach_ideal", "solid"};
  const char* unit[] = {"1", "1", "m/s", "m/s", "m/s", "m^2/s^2", "m^2/s^2", "m^2/s^2", "m^2/s^2", "m^2/s^2",
                        "Pa", "Pa", "m/s", "m/s", "1", "1", "1"};
  const double nan = std::nan(""), p_unit = mass_kg / (sigma_m * tau * tau);
  for (int f = 0; f < 17; ++f) fs.fields.push_back({names[f], unit[f], std::vector<double>(nb, nan), std::vector<double>(nb, nan)});
  for (int j = 0; j < sp.ny; ++j)
    for (int i = 0; i < sp.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * sp.nx + i;
      fs.fields[16].value[k] = st.solid(i, j) ? 1.0 : 0.0;
      if (st.solid(i, j)) continue;
      const auto p = st.get(i, j);
      fs.count[k] = 1.0;
      const double nu = p.n * std::numbers::pi / 6.0;
      const double c = st.sound_speed(p.n, p.T), Z = st.pressure(p.n, p.T) / (p.n * p.T);
      const double speed = std::hypot(p.u, p.v);
      const double v[16] = {nu, nu * 1.5 * gap, p.u * vu, p.v * vu, 0.0, p.T * vu * vu, p.T * vu * vu, p.T * vu * vu,
                            p.T * vu * vu, p.T * vu * vu, p.n * p.T * p_unit, p.n * p.T * (Z - 1) * p_unit, c * vu,
                            std::sqrt(5.0 / 3.0 * p.T) * vu, speed / c, speed / std::sqrt(5.0 / 3.0 * p.T)};
      for (int f = 0; f < 16; ++f) fs.fields[f].value[k] = v[f];
    }
  fields::write_fields(path.string(), fs, effective,
                       fmt::format("granshock {} ({}) continuum, transport set {}", kVersion, kGitDescribe, transport),
                       0.0, 1.0);
  };

  // ---- to steady state
  Progress progress(!quiet && progress_on);
  std::string residuals = "# time [s], residual = max over rows |F(t) - F(t - dt_check)| / mean |F|\ntime_s,residual,steps\n";
  std::vector<double> last = s.row_mass_flux();
  double residual = INFINITY, t_check = check_s / tau;
  std::uint64_t steps = 0;
  const double t_max = max_time_s / tau;
  bool steady = false;
  cs::Solver last_good = s;  // the state at the last residual check, kept for a diverging run
  while (s.time() < t_max) {
    try {
      s.step(t_check - s.time());
    } catch (const SimulationError& err) {
      write_fields_of(last_good, out / "fields.h5");
      write_text_atomic(out / "residuals.csv", residuals);
      throw SimulationError(fmt::format("{}; the last good state (t = {:.6g} s) is in {}", err.what(),
                                        last_good.time() * tau, (out / "fields.h5").string()));
    }
    ++steps;
    if (s.time() >= t_check * (1 - 1e-12)) {
      const auto now = s.row_mass_flux();
      double mean = 0, dmax = 0;
      for (std::size_t j = 0; j < now.size(); ++j) mean += std::abs(now[j]) / now.size();
      for (std::size_t j = 0; j < now.size(); ++j) dmax = std::max(dmax, std::abs(now[j] - last[j]));
      residual = mean > 0 ? dmax / mean : INFINITY;
      residuals += fmt::format("{:.6g},{:.6e},{}\n", s.time() * tau, residual, steps);
      last = now;
      last_good = s;
      t_check += check_s / tau;
      progress.update(s.time() / t_max, fmt::format("t = {:.3f} s, residual {:.2e}", s.time() * tau, residual));
      if (residual < tol && s.time() > 2.0 * (inlet + H + outlet) / std::max(U, 1e-9)) {
        steady = true;
        break;
      }
    }
  }
  progress.finish();
  write_text_atomic(out / "residuals.csv", residuals);

  write_fields_of(s, out / "fields.h5");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  nlohmann::ordered_json j;
  j["granshock_version"] = kVersion;
  j["git"] = kGitDescribe;
  j["command"] = "continuum";
  j["description"] = description;
  j["steady"] = steady;
  j["steps"] = steps;
  j["time_final_s"] = s.time() * tau;
  j["final_residual"] = residual;
  j["steady_tolerance"] = tol;
  j["cells"] = {sp.nx, sp.ny};
  j["wall_seconds"] = wall_s;
  j["cell_updates_per_second"] = 2.0 * steps * sp.nx * sp.ny / std::max(wall_s, 1e-12);
  j["positivity_fallbacks"] = s.positivity_fixes();
  j["inflow"] = {{"volume_fraction", nu_in}, {"speed_ms", U * vu}, {"temperature_m2s2", T_in * vu * vu}};
  j["gravity_ms2"] = g_ms2;
  j["outputs"] = {"summary.json", "fields.h5", "fields.xdmf", "residuals.csv", "config.effective.toml"};
  if (!std::isfinite(residual)) j["final_residual"] = nullptr;
  write_text_atomic(out / "summary.json", j.dump(2) + "\n");
  return nlohmann::json::parse(j.dump());
}

}  // namespace granshock::wedge
