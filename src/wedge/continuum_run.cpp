// SPDX-License-Identifier: MIT
#include "wedge/continuum_run.hpp"
#include "wedge/analysis.hpp"

#include <fmt/format.h>

#include <chrono>
#include <memory>
#include <sstream>
#include <cmath>
#include <numbers>

#include "continuum/implicit.hpp"
#include "continuum/solver.hpp"
#include "core/error.hpp"
#include "core/io.hpp"
#include "core/h5.hpp"
#include "core/progress.hpp"
#include "fields/accumulator.hpp"
#include "fields/analysis.hpp"
#include "fields/knudsen.hpp"
#include "fields/schema.hpp"
#include "granshock/version.hpp"
#include "md/config.hpp"
#include "md/effective_restitution.hpp"
#include "md/prism.hpp"
#include "parallel/parallel.hpp"

namespace granshock::wedge {

bool is_continuum_config(const Config& cfg) { return cfg.has_table("continuum"); }

nlohmann::json run_continuum(Config& cfg, const std::filesystem::path& out, bool quiet,
                             bool distributed, bool resume) {
  namespace cs = continuum;
  const auto wall_start = std::chrono::steady_clock::now();
  const std::string description = md::parse_meta(cfg);
  const md::UnitsParams units = md::parse_units(cfg, false);
  const double sigma_m = units.sigma_m, g_units = units.g_m_s2, mass_kg = units.mass_kg;
  const double tau = units.time_unit(), vu = units.velocity_unit();

  Section cont = cfg.section("continuum");
  const double h = cont.get_double("cell", 1.0, "sigma", 0.05);
  const std::string transport = cont.get_choice("transport", "A", {"A", "B"});
  const std::string g0s =
      cont.get_choice("g0", "carnahan_starling", {"carnahan_starling", "bougie", "lun_savage"});
  const bool viscous = cont.get_bool("viscous", true);
  const std::string scheme = cont.get_choice("scheme", "muscl_hlle", {"muscl_hlle", "paper"});
  // the Riemann flux of muscl_hlle: hlle (two waves) or hllc (the contact and shear wave kept)
  const std::string riemann = cont.get_choice("riemann", "hlle", {"hlle", "hllc"});
  const double cfl = cont.get_double("cfl", 0.4, "-", 0.01, 1.0);
  const double vacuum = cont.get_double("vacuum_fraction", 0.2, "-", 0.0, 1.0);
  // the steady-state path (src/continuum/implicit.hpp): pseudo-transient Newton-Krylov on PETSc
  const std::string solver_kind = cont.get_choice("solver", "implicit", {"implicit", "explicit"});
  continuum::ImplicitOptions iopt;
  iopt.cfl_start = cont.get_double("cfl_start", iopt.cfl_start, "-", 1e-3, 1e6);
  iopt.cfl_max = cont.get_double("cfl_max", iopt.cfl_max, "-", 1e-3, 1e12);
  iopt.max_iterations =
      static_cast<int>(cont.get_int("max_iterations", iopt.max_iterations, 1, 10000000));
  iopt.rtol = cont.get_double("residual_tolerance", iopt.rtol, "-", 1e-16, 1.0);
  // matrix_free: Jacobian-free Newton-Krylov preconditioned by the first-order coloured Jacobian;
  // first_order / full: the coloured Jacobian of that residual is the operator
  const std::string jac =
      cont.get_choice("jacobian", "matrix_free", {"matrix_free", "first_order", "full"});
  iopt.full_jacobian = jac == "full";
  iopt.matrix_free = jac == "matrix_free";
  iopt.jacobian_lag =
      static_cast<int>(cont.get_int("jacobian_lag", iopt.matrix_free ? 5 : 1, 1, 1000));
  iopt.linear_rtol = cont.get_double("linear_tolerance", iopt.linear_rtol, "-", 1e-12, 0.9);
  const bool implicit = solver_kind == "implicit";
  const bool sequence = cont.get_bool("grid_sequence", true);
  const double coarse_cell = cont.get_double("coarse_cell", 4.0, "sigma", 0.05);
  if (implicit && scheme == "paper")
    cont.fail("scheme",
              "scheme = \"muscl_hlle\" with solver = \"implicit\" (the paper's scheme is explicit "
              "forward Euler)",
              "\"paper\"");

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
  // negative: the wall heats the gas (friction work beyond its dissipation, as the MD measures on
  // a frictional wedge: docs/theory.md 5.3)
  const double C_w = w.get_double("heat_flux_coefficient", 0.2, "-", -10.0, 10.0);
  // docs/theory.md 5.2: the paper's "ratio of tangential to normal strain rate = 1" (reading A) by
  // default; B (Coulomb stress ratio) and C (Navier slip) as checks; free = free slip
  const std::string slip = w.get_choice("slip", "A", {"free", "A", "B", "C", "kinetic"});
  const double slip_ratio = w.get_double("slip_ratio", 1.0, "-", 0.0);
  const double slip_length = w.get_double("slip_length", 0.0, "sigma", 0.0);
  // the wedge's Walton coefficients, for slip = "kinetic" (docs/theory.md 5.4); default smooth
  // and elastic (the kinetic wall is then specular)
  cs::WallCoefficients wall_law;
  wall_law.e = w.get_double("restitution", 1.0, "-", 0.0, 1.0);
  wall_law.mu = w.get_double("friction", 0.0, "-", 0.0, 10.0);
  wall_law.beta0 = w.get_double("tangential_restitution", -1.0, "-", -1.0, 1.0);
  // the thin cell's glass plates (docs/theory.md 3.5): off by default, the paper's 2-D model
  Section plates = cfg.section("plates");
  cs::PlateSpec plate_spec;
  plate_spec.on = plates.get_bool("enabled", false);
  plate_spec.gap = plates.get_double("gap", gap, "sigma", 1.0 + 1e-6);
  plate_spec.law.e = plates.get_double("restitution", 0.97, "-", 0.0, 1.0);
  plate_spec.law.mu = plates.get_double("friction", 0.15, "-", 0.0, 10.0);
  plate_spec.law.beta0 = plates.get_double("tangential_restitution", 0.35, "-", -1.0, 1.0);
  plate_spec.alpha = plates.get_double("alpha", 0.8, "-", 0.0, 10.0);
  const double half_base = H * std::tan(angle * std::numbers::pi / 180.0);
  if (std::abs(apex_x) + half_base + h > 0.5 * width)
    w.fail("half_angle_deg",
           fmt::format(
               "a wedge inside the cell (base half-width {:.2f} + |apex_x| < cell.width/2 = {})",
               half_base, 0.5 * width),
           "a wedge wider than the cell");
  if (half_base < 2 * h)
    cont.fail(
        "cell",
        fmt::format("cells small enough to resolve the wedge (base half-width {:.2f} sigma needs "
                    "cells below {:.2f})",
                    half_base, 0.5 * half_base),
        fmt::format("{}", h));

  Section col = cfg.section("collision");
  const double e_grain = col.get_double("restitution", 0.97, "-", 0.0, 1.0);
  // smooth: the theory's smooth spheres with e; effective_restitution: rough frictional grains
  // (friction, tangential_restitution as in the MD) through the e_eff of Jenkins & Zhang's
  // definition, evaluated on the MD's collision operator (src/md/effective_restitution.hpp)
  const std::string col_model =
      col.get_choice("model", "smooth", {"smooth", "effective_restitution"});
  const double mu_grain = col.get_double("friction", 0.0, "-", 0.0);
  const double beta0_grain = col.get_double("tangential_restitution", -1.0, "-", -1.0, 1.0);
  if (col_model == "smooth" && (mu_grain > 0 && beta0_grain > -1.0))
    col.fail("model",
             "model = \"effective_restitution\" for frictional grains (friction > 0, "
             "tangential_restitution > -1): "
             "the smooth-sphere theory would ignore the friction",
             "\"smooth\"");
  md::EffectiveRestitution e_eff;
  e_eff.e_eff = e_grain;
  if (col_model == "effective_restitution")
    e_eff = md::effective_restitution({e_grain, mu_grain, beta0_grain});
  const double e = e_eff.e_eff;

  Section grav = cfg.section("gravity");
  double g_ms2 = grav.get_double("g", 9.8, "m/s^2", 0.0);
  const std::string g_from = grav.get_string("from_summary", "");
  // which number of the MD summary: the true g the MD ran with (default), or its measured
  // free-stream acceleration, which already holds the kinetic pressure gradient that the
  // continuum adds itself (taking it counts that gradient twice)
  const std::string g_take = grav.get_choice("take", "g", {"g", "free_stream_acceleration"});
  nlohmann::ordered_json gravity_source = {{"value_ms2", g_ms2}, {"source", "gravity.g"}};
  if (!g_from.empty()) {
    nlohmann::json s;
    try {
      s = nlohmann::json::parse(read_text(g_from));
    } catch (const nlohmann::json::parse_error& err) {
      throw IoError(
          fmt::format("gravity.from_summary: '{}' is not a JSON summary ({})", g_from, err.what()));
    }
    const char* key = g_take == "g" ? "gravity_ms2" : "free_stream_acceleration_ms2";
    if (!s.contains(key) || !s[key].is_number())
      throw IoError(
          fmt::format("gravity.from_summary: '{}' has no number '{}' (gravity.take = \"{}\")",
                      g_from, key, g_take));
    g_ms2 = s[key];
    gravity_source = {
        {"value_ms2", g_ms2},
        {"source", fmt::format("{} of {}", key, g_from)},
        {"why",
         g_take == "g"
             ? "the true g of the MD run: the continuum's own pressure gradient supplies the rest "
               "of the free-stream acceleration"
             : "gravity.take = \"free_stream_acceleration\": the MD's measured acceleration "
               "(includes its kinetic pressure gradient, which the continuum adds again)"}};
  }

  Section in = cfg.section("inflow");
  double nu_in = in.get_double("volume_fraction", 0.018, "-", 0.0, 0.6);
  double U_ms = in.get_double("speed", 0.63, "m/s", 0.0);
  double T_m2s2 = in.get_double("temperature", 0.0042, "m^2/s^2", 0.0);
  const double mach_in = in.get_double("mach", 0.0, "-", 0.0);
  const std::string from_fields = in.get_string("from_fields", "");
  // the MD state at the continuum's inlet plane itself: the `sample_rows` bin rows just below the
  // plane, fitted by a line in y and evaluated at the plane (fields::values_at_plane)
  const int sample_rows = static_cast<int>(in.get_int("sample_rows", 4, 1, 1000));
  // profile: per column (volume fraction, u_x, u_y, T) instead of one uniform state
  const bool profile = in.get_bool("profile", false);
  struct PlaneColumn {
    double x = 0, nu = 0, ux = 0, uy = 0, T = 0, count = 0;
  };
  std::vector<PlaneColumn> md_plane;  // the MD's columns at the plane (from_fields only)
  double md_dx = 0;
  nlohmann::ordered_json inflow_source;
  if (!from_fields.empty()) {
    const auto fs = fields::read_fields(from_fields);
    const fields::Field *fn = fs.find("volume_fraction"), *fu = fs.find("ux"), *fv = fs.find("uy"),
                        *fT = fs.find("T");
    if (!fn || !fu || !fv || !fT)
      throw IoError(
          fmt::format("inflow.from_fields: '{}' lacks volume_fraction, ux, uy or T", from_fields));
    fields::PlaneValues pn, pu, pv, pT;
    try {
      pn = fields::values_at_plane(fs, *fn, inlet, sample_rows);
      pu = fields::values_at_plane(fs, *fu, inlet, sample_rows);
      pv = fields::values_at_plane(fs, *fv, inlet, sample_rows);
      pT = fields::values_at_plane(fs, *fT, inlet, sample_rows);
    } catch (const IoError& err) {
      throw IoError(fmt::format(
          "inflow.from_fields: '{}': {} (the inlet plane is cell.inlet_height = {} sigma)",
          from_fields, err.what(), inlet));
    }
    md_dx = fs.grid.dx;
    // the uniform state: the mean over the middle 70 % of the width (clear of the side
    // boundaries), volume fraction by area, velocities and T by mass (the particle samples of a
    // column); standard errors as of independent columns
    double sm = 0, sn = 0, su = 0, sT = 0, en = 0, eu = 0, eT = 0, cols = 0;
    for (int i = 0; i < fs.grid.nx; ++i) {
      const double x = fs.grid.xc(i);
      const bool good = std::isfinite(pn.value[i]) && std::isfinite(pu.value[i]) &&
                        std::isfinite(pv.value[i]) && std::isfinite(pT.value[i]) && pn.value[i] > 0;
      if (good)
        md_plane.push_back({x, pn.value[i], pu.value[i], pv.value[i], pT.value[i], pn.count[i]});
      if (!good || std::abs(x) > 0.35 * width) continue;
      const double m = pn.count[i];
      sm += m;
      sn += pn.value[i];
      su += m * pv.value[i];
      sT += m * pT.value[i];
      en += pn.stderr_[i] * pn.stderr_[i];
      eu += m * m * pv.stderr_[i] * pv.stderr_[i];
      eT += m * m * pT.stderr_[i] * pT.stderr_[i];
      ++cols;
    }
    if (!(sm > 0))
      throw IoError(
          fmt::format("inflow.from_fields: '{}' has no samples in the {} rows below the inlet "
                      "plane y = {} sigma",
                      from_fields, sample_rows, inlet));
    nu_in = sn / cols;
    U_ms = -su / sm;
    T_m2s2 = sT / sm;
    inflow_source = {
        {"from_fields", from_fields},
        {"plane_sigma", inlet},
        {"sample_rows", sample_rows},
        {"rows_sigma", {inlet - sample_rows * fs.grid.dy, inlet}},
        {"method", sample_rows > 1 ? "least-squares line through the rows, evaluated at the plane"
                                   : "the bin row just below the plane"},
        {"columns", cols},
        {"volume_fraction_stderr", std::sqrt(en) / cols},
        {"speed_ms_stderr", std::sqrt(eu) / sm},
        {"temperature_m2s2_stderr", std::sqrt(eT) / sm},
        {"profile", profile}};
  } else if (profile) {
    in.fail("profile", "inflow.from_fields (a profile is read from an MD fields file)",
            "true without from_fields");
  }
  if (!(nu_in > 0))
    in.fail("volume_fraction", "a positive volume fraction", fmt::format("{}", nu_in));
  if (!(T_m2s2 > 0))
    in.fail("temperature", "a positive temperature [m^2/s^2]", fmt::format("{}", T_m2s2));
  if (nu_in >= 0.64)
    in.fail("volume_fraction", "below random close packing (0.64)", fmt::format("{}", nu_in));

  // a starting state other than the uniform inflow: a continuum fields.h5 (of any grid: a
  // coarser solution as the first guess of a finer one, "grid sequencing")
  Section init = cfg.section("initial");
  const std::string init_from = init.get_string("from_fields", "");

  Section run = cfg.section("run");
  const double max_time_s = run.get_double("max_time", 5.0, "s", 0.0);
  const double tol = run.get_double("steady_tolerance", 1e-4, "-", 0.0);
  const double check_s = run.get_double("check_interval", 0.02, "s", 1e-6);
  const bool progress_on = run.get_bool("progress", true);
  // implicit: checkpoint.h5 every this many pseudo steps (0: none); `--resume DIR` continues it
  const int checkpoint_every = static_cast<int>(run.get_int("checkpoint_every", 20, 0, 1000000));
  cfg.check_unknown();
  const int ranks = continuum::implicit_ranks(distributed);
  if (ranks > 1 && !implicit)
    cont.fail("solver", "solver = \"implicit\" under mpirun (the explicit schemes run on one rank)",
              "\"explicit\"");
  // several ranks (a distributed solve or a sweep): one OpenMP thread each unless told otherwise
  const int threads = ranks > 1 || (parallel::active() && parallel::size() > 1)
                          ? cs::one_thread_per_rank_unless_set()
                          : 0;
  // under MPI every rank solves its slab; rank 0 alone writes
  const bool writer = continuum::implicit_rank(distributed) == 0;
  const std::string effective = cfg.effective_toml();
  // a resume continues the checkpoint of exactly this config; anything else would change the run
  struct Checkpoint {
    double cell = 0;
    std::vector<double> state, damp, recent;
    cs::ImplicitStatus status;
    std::string residuals, levels;
  } ck;
  const std::filesystem::path ck_path = out / "checkpoint.h5";
  if (resume) {
    if (!implicit)
      throw ConfigError(
          "continuum --resume: only the implicit solver checkpoints (continuum.solver = "
          "\"explicit\" found)");
    if (!std::filesystem::exists(ck_path))
      throw IoError(
          fmt::format("continuum --resume: '{}' does not exist (no checkpoint was written yet)",
                      ck_path.string()));
    h5::File f(ck_path.string(), h5::File::Mode::read);
    // the same keys and values (comment lines, such as the source path, may differ)
    auto keys_only = [](const std::string& text) {
      std::string o, line;
      std::istringstream lines(text);
      while (std::getline(lines, line))
        if (!line.empty() && line[0] != '#') o += line + "\n";
      return o;
    };
    if (keys_only(f.read_attr_string("/", "config")) != keys_only(effective))
      throw ConfigError(fmt::format(
          "continuum --resume: the config differs from the one in '{}'; a resume that would "
          "change the physics is refused",
          ck_path.string()));
    ck.cell = f.read_attr_double("/", "cell");
    const auto ck_nx = static_cast<std::size_t>(f.read_attr_int64("/", "nx"));
    ck.state = f.read_double("state", ck_nx * cs::kVars);
    ck.damp = f.read_double("damp", ck_nx);
    ck.recent = f.read_double("recent", 1);
    ck.status.iteration = static_cast<int>(f.read_attr_int64("/", "iteration"));
    ck.status.cfl = f.read_attr_double("/", "cfl");
    ck.status.residual0 = f.read_attr_double("/", "residual0");
    ck.status.residual = f.read_attr_double("/", "residual");
    ck.status.limited_cells = static_cast<std::uint64_t>(f.read_attr_int64("/", "limited_cells"));
    ck.status.linear_iterations_total = f.read_attr_int64("/", "linear_iterations_total");
    ck.status.residual_evaluations =
        static_cast<std::uint64_t>(f.read_attr_int64("/", "residual_evaluations"));
    ck.residuals = f.read_attr_string("/", "residuals");
    ck.levels = f.read_attr_string("/", "levels");
  }
  if (writer) {
    std::filesystem::create_directories(out);
    write_text_atomic(out / "config.effective.toml", effective);
  }

  // reduced units: sigma = m = 1, tau = sqrt(sigma/g_units); T per unit mass in (sigma/tau)^2
  const double n_in = 6.0 * nu_in / std::numbers::pi;
  const double T_in = T_m2s2 / (vu * vu);
  cs::SolverSpec sp;
  sp.restitution = e;
  sp.transport_b = transport == "B";
  sp.g0 = g0s == "bougie"       ? cs::RadialDistribution::bougie
          : g0s == "lun_savage" ? cs::RadialDistribution::lun_savage
                                : cs::RadialDistribution::carnahan_starling;
  sp.viscous = viscous;
  sp.scheme =
      scheme == "paper" ? cs::SolverSpec::Scheme::paper : cs::SolverSpec::Scheme::muscl_hlle;
  sp.riemann = riemann == "hllc" ? cs::SolverSpec::Riemann::hllc : cs::SolverSpec::Riemann::hlle;
  sp.cooling = e < 1.0;
  sp.cfl = cfl;
  sp.gy = -g_ms2 / g_units;
  sp.dx = sp.dy = h;
  sp.x0 = -0.5 * width;
  sp.y0 = -(H + outlet);
  // the grid must fit the cell exactly: an inlet moved to the nearest cell face would change the
  // flow the continuum is compared with
  auto fits = [&](double hh) {
    const double cx = width / hh, cy = (inlet - sp.y0) / hh;
    return std::abs(cx - std::round(cx)) < 1e-9 * cx && std::abs(cy - std::round(cy)) < 1e-9 * cy;
  };
  if (!fits(h))
    cont.fail(
        "cell",
        fmt::format("a cell size that divides cell.width = {} and inlet_height + wedge.height + "
                    "outlet_depth = {} sigma exactly",
                    width, inlet - sp.y0),
        fmt::format("{}", h));
  sp.nx = static_cast<int>(std::round(width / h));
  sp.ny = static_cast<int>(std::round((inlet - sp.y0) / h));
  double U = U_ms / vu;
  if (mach_in > 0) {  // the speed from the Mach number, with the inlet's dense sound speed
    cs::SolverSpec one = sp;
    one.nx = one.ny = 1;
    U = mach_in * cs::Solver(one).sound_speed(n_in, T_in);
  }
  const cs::Boundary side_bc = sides == "periodic" ? cs::Boundary::periodic
                               : sides == "walls"  ? cs::Boundary::wall
                                                   : cs::Boundary::outflow;
  sp.bc = {side_bc, side_bc, cs::Boundary::outflow, cs::Boundary::inflow};
  // with the plates, T_zz of every imposed state from the inlet ratio alpha = T_zz / T_inplane
  auto with_tz = [&](cs::Primitive q) {
    q.Tz = plate_spec.on ? cs::closure_Tz(plate_spec.alpha, q.T) : 0.0;
    return q;
  };
  sp.inflow[3] = with_tz({n_in, 0.0, -U, T_in});
  // the profile inflow on a grid of cells hh: each column the mean of the MD columns whose
  // centres fall in it (volume fraction by area, velocities and T by mass)
  auto inflow_profile = [&](double hh) {
    std::vector<cs::Primitive> prof;
    if (!profile) return prof;
    const int nxh = static_cast<int>(std::round(width / hh));
    for (int i = 0; i < nxh; ++i) {
      const double xl = sp.x0 + i * hh, xr = xl + hh;
      double wc = 0, m = 0, nu = 0, u = 0, v = 0, T = 0;
      for (const auto& c : md_plane)
        if (c.x >= xl && c.x < xr) {
          wc += 1;
          m += c.count;  // particle samples: the mass in the column
          nu += c.nu;
          u += c.count * c.ux;
          v += c.count * c.uy;
          T += c.count * c.T;
        }
      if (!(wc > 0) || !(m > 0))
        throw IoError(fmt::format(
            "inflow.profile: '{}' has no MD column with samples at the inlet plane in x = [{}, {}] "
            "sigma (MD bins of {} sigma, continuum cells of {})",
            from_fields, xl, xr, md_dx, hh));
      prof.push_back(
          with_tz({6.0 * (nu / wc) / std::numbers::pi, u / m / vu, v / m / vu, T / m / (vu * vu)}));
    }
    return prof;
  };
  sp.inflow_profile[3] = inflow_profile(h);
  if (profile &&
      continuum::implicit_rank(distributed) == 0) {  // what was imposed, column by column
    std::string csv = fmt::format(
        "# inflow profile at the inlet plane y = {} sigma, from {} ({} MD rows below it)\n"
        "x_sigma,volume_fraction,ux_ms,uy_ms,T_m2s2\n",
        inlet, from_fields, sample_rows);
    for (int i = 0; i < sp.nx; ++i) {
      const auto& q = sp.inflow_profile[3][static_cast<std::size_t>(i)];
      csv += fmt::format("{:.6g},{:.10g},{:.10g},{:.10g},{:.10g}\n", sp.x0 + (i + 0.5) * h,
                         q.n * std::numbers::pi / 6.0, q.u * vu, q.v * vu, q.T * vu * vu);
    }
    std::filesystem::create_directories(out);
    write_text_atomic(out / "inflow_profile.csv", csv);
  }
  const md::Prism2D wedge = md::make_wedge({apex_x, 0.0}, H, angle * std::numbers::pi / 180.0, {});
  sp.solid_distance = [wedge](double x, double y) { return wedge.signed_distance(x, y); };
  sp.solid_normal = [wedge](double x, double y) {
    const Vec3 n = wedge.contact_normal({x, y, 0.0});
    return std::pair{n.x, n.y};
  };
  sp.wall_heat_coefficient = C_w;
  sp.slip = slip == "A"         ? cs::SolverSpec::Slip::A
            : slip == "B"       ? cs::SolverSpec::Slip::B
            : slip == "C"       ? cs::SolverSpec::Slip::C
            : slip == "kinetic" ? cs::SolverSpec::Slip::kinetic
                                : cs::SolverSpec::Slip::free;
  sp.wall = wall_law;
  sp.plates = plate_spec;
  sp.slip_ratio = slip_ratio;
  sp.slip_length = slip_length;
  sp.vacuum_density = vacuum * n_in;
  // the energy the flow can have (docs/theory.md 5.5): walls at rest, cooling and the plates only
  // remove energy, so in a steady state no cell can hold more energy per mass than the inflow's
  // total enthalpy plus gravity's work across the grid (conduction moves some about: the final
  // audit flags 1.5 x, the run stops at 1000 x as run away: the implicit solver's transients reach
  // 100 x in the wake's thinner cells on the way to a steady state)
  double supply = 0;
  {
    const cs::Eos eos{sp.mass, sp.diameter, sp.restitution, sp.g0};
    auto enthalpy = [&](const cs::Primitive& q) {
      return 0.5 * (q.u * q.u + q.v * q.v) + (1.5 * q.T + eos.pressure(q.n, q.T) / q.n) / sp.mass;
    };
    supply = enthalpy(sp.inflow[3]);
    for (const auto& q : sp.inflow_profile[3]) supply = std::max(supply, enthalpy(q));
    supply += std::abs(sp.gy) * (inlet - sp.y0) + std::abs(sp.gx) * width;
  }
  sp.energy_limit = 1000.0 * supply;
  // where there is mass: the near-vacuum wake (below the transport limiter's density) is left out
  const double energy_density = std::max(sp.vacuum_density, 1e-3 * n_in);
  sp.energy_check_density = energy_density;
  cs::Solver s(sp);
  for (int j = 0; j < sp.ny; ++j)
    for (int i = 0; i < sp.nx; ++i) s.set(i, j, with_tz({n_in, 0.0, -U, T_in}));
  // grid sequencing (implicit path): the steady state on cells of 2h, 4h, ... (at most
  // coarse_cell sigma, grids that fit the cell and resolve the wedge) is solved first, coarsest
  // first from the uniform inflow, and each starts the next finer solve
  std::vector<double> levels;
  if (implicit && sequence && init_from.empty())
    for (double hh = 2 * h; hh <= coarse_cell * (1 + 1e-12) && half_base >= 2 * hh; hh *= 2)
      if (fits(hh)) levels.insert(levels.begin(), hh);
  int initial_from_fields = 0;
  if (!init_from.empty()) {
    const auto fs = fields::read_fields(init_from);
    const fields::Field *fn = fs.find("volume_fraction"), *fu = fs.find("ux"), *fv = fs.find("uy"),
                        *fT = fs.find("T");
    if (!fn || !fu || !fv || !fT)
      throw IoError(
          fmt::format("initial.from_fields: '{}' lacks volume_fraction, ux, uy or T", init_from));
    for (int j = 0; j < sp.ny; ++j)
      for (int i = 0; i < sp.nx; ++i) {
        if (s.solid(i, j)) continue;
        const double x = s.xc(i), y = s.yc(j);
        const double nu = fields::sample(fs, *fn, x, y), u = fields::sample(fs, *fu, x, y),
                     v = fields::sample(fs, *fv, x, y), T = fields::sample(fs, *fT, x, y);
        if (!(nu > 0) || !std::isfinite(u) || !std::isfinite(v) || !(T > 0))
          continue;  // outside, solid or empty
        s.set(i, j, with_tz({6.0 * nu / std::numbers::pi, u / vu, v / vu, T / (vu * vu)}));
        ++initial_from_fields;
      }
  }

  // ---- fields in the MD schema (also for the last good state of a diverging run)
  auto write_fields_of = [&](const cs::Solver& st, const std::filesystem::path& path,
                             const std::string& state) {
    if (!writer) return;
    fields::FieldSet fs;
    fs.grid = {sp.x0, sp.y0, sp.dx, sp.dy, sp.nx, sp.ny};
    const std::size_t nb = fs.grid.size();
    fs.count.assign(nb, 0.0);
    // the schema's accumulated fields in its order (the MD's), then the solid mask
    const double nan = std::nan(""), p_unit = mass_kg / (sigma_m * tau * tau);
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
        const double nu = p.n * std::numbers::pi / 6.0;
        const double c = st.sound_speed(p.n, p.T), Z = st.pressure(p.n, p.T) / (p.n * p.T);
        const double speed = std::hypot(p.u, p.v);
        // with the plates' closure T_zz = alpha T_inplane (plates.hpp); isotropic without plates
        const double Tz = sp.plates.on ? p.Tz : p.T;
        const double Tp = sp.plates.on ? 0.5 * (3.0 * p.T - Tz) : p.T;
        const double v[16] = {nu,
                              nu * 1.5 * gap,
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
                              c * vu,
                              std::sqrt(5.0 / 3.0 * p.T) * vu,
                              speed / c,
                              speed / std::sqrt(5.0 / 3.0 * p.T)};
        for (int f = 0; f < 16; ++f) fs.fields[f].value[k] = v[f];
      }
    fields::add_knudsen_fields(fs, {sigma_m, e});
    fields::WriteExtras extras;
    extras.attrs.push_back({"state", state});
    extras.numbers = {{"sigma_m", sigma_m},
                      {"wedge_height_sigma", H},
                      {"wedge_half_angle_deg", angle},
                      {"wedge_apex_x_sigma", apex_x}};
    fields::write_fields(path.string(), fs, effective,
                         fmt::format("granshock {} ({}) continuum, transport set {}", kVersion,
                                     kGitDescribe, transport),
                         0.0, 1.0, extras);
  };
  nlohmann::ordered_json j;
  j["granshock_version"] = kVersion;
  j["git"] = kGitDescribe;
  j["command"] = "continuum";
  j["description"] = description;
  j["solver"] = solver_kind;
  j["ranks"] = ranks;
  if (threads > 0) j["openmp_threads"] = threads;
  auto write_summary = [&] {
    if (writer) write_text_atomic(out / "summary.json", j.dump(2) + "\n");
  };
  // where the explicit scheme's positivity fallbacks happened: the tip (10 sigma), the wedge
  // surface (3 sigma), the wake under the base, everywhere else
  auto positivity_by_region = [&](const cs::Solver& st) {
    std::uint64_t tip = 0, surface = 0, wake = 0, other = 0;
    for (int jj = 0; jj < sp.ny; ++jj)
      for (int ii = 0; ii < sp.nx; ++ii) {
        const std::uint64_t n = st.positivity_fixes_at(ii, jj);
        if (n == 0) continue;
        const double x = st.xc(ii), y = st.yc(jj);
        if (std::hypot(x - apex_x, y) < 10)
          tip += n;
        else if (wedge.signed_distance(x, y) < 3)
          surface += n;
        else if (y < -H && std::abs(x - apex_x) < half_base)
          wake += n;
        else
          other += n;
      }
    return nlohmann::ordered_json{
        {"tip", tip}, {"wedge_surface", surface}, {"wake", wake}, {"elsewhere", other}};
  };
  // a diverged run: the last finite state marked as such, the summary saying so, and the error
  auto diverged = [&](const cs::Solver& last, const std::string& what,
                      const std::string& residual_text) {
    write_fields_of(last, out / "fields.h5", "diverged");
    if (writer) write_text_atomic(out / "residuals.csv", residual_text);
    j["state"] = "diverged";
    j["error"] = what;
    j["time_final_s"] = last.time() * tau;
    j["positivity_fallbacks"] = last.positivity_fixes();
    j["positivity_fallbacks_by_region"] = positivity_by_region(last);
    j["outputs"] = {"summary.json", "fields.h5", "fields.xdmf", "residuals.csv",
                    "config.effective.toml"};
    write_summary();
    throw SimulationError(
        fmt::format("{}; the last finite state is in {} (attribute state = \"diverged\")", what,
                    (out / "fields.h5").string()));
  };

  // ---- to steady state
  Progress progress(!quiet && progress_on && writer);
  std::string residuals;
  bool steady = false;
  double residual = INFINITY;
  std::uint64_t steps = 0, evaluations = 0;
  const auto solve_start = std::chrono::steady_clock::now();
  if (implicit) {
    // pseudo-transient Newton-Krylov; its stopping rule is the paper's mass-flux criterion (the
    // change dU/dt would make in check_interval) and the residual drop residual_tolerance
    residuals =
        "# iteration, relative scaled 2-norm of dU/dt, the paper's mass-flux criterion, "
        "pseudo-time CFL, "
        "GMRES iterations, cells whose update was limited, wall seconds\n"
        "iteration,residual,mass_flux_change,cfl,linear_iterations,limited_cells,wall_s\n";
    iopt.mass_flux_tol = tol;
    iopt.check_time = check_s / tau;
    iopt.distributed = distributed;
    const double rho = n_in, mom = n_in * std::max(U, 1e-12),
                 E = 0.5 * n_in * U * U + 1.5 * n_in * T_in;
    iopt.scale = {rho, mom, mom, E,
                  0.5 * n_in * T_in};              // the last: E_z = n T_zz / 2, with the plates
    std::vector<std::pair<double, double>> trend;  // (wall s, log10 residual), for the ETA
    std::string level_label;                       // which grid of the sequence is being solved
    iopt.on_iteration = [&](const cs::ImplicitStatus& st) {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_start).count();
      residuals +=
          fmt::format("{},{:.6e},{:.6e},{:.4g},{},{},{:.3f}\n", st.iteration, st.residual,
                      st.mass_flux_change, st.cfl, st.linear_iterations, st.limited_last, wall);
      const double lr = std::log10(std::max(st.residual, 1e-300));
      trend.push_back({wall, lr});
      // the slope of log10 residual over the last ~20 steps gives the ETA to the tolerance
      const std::size_t k0 = trend.size() > 20 ? trend.size() - 20 : 0;
      const double dt_w = trend.back().first - trend[k0].first,
                   dl = trend.back().second - trend[k0].second;
      const double slope = dt_w > 0 ? dl / dt_w : 0;  // decades per second (negative when falling)
      const double need = lr - std::log10(iopt.rtol);
      const double eta = slope < 0 && need > 0 ? need / -slope : -1;
      progress.update_eta(
          fmt::format("{}step {}, residual {:.2e} ({:+.2f} decades/s), mass-flux criterion {:.1e}, "
                      "cfl {:.3g}",
                      level_label, st.iteration, st.residual, slope, st.mass_flux_change, st.cfl),
          eta);
      return true;
    };
    cs::ImplicitStatus st;
    nlohmann::json level_log = nlohmann::json::array();
    if (resume) {
      residuals = ck.residuals;
      level_log = nlohmann::json::parse(ck.levels);
    }
    double level_cell = 0;  // the grid being solved, for the checkpoint
    iopt.checkpoint_every = checkpoint_every;
    iopt.on_checkpoint = [&](const cs::Solver& full, const cs::ImplicitStatus& cst) {
      const auto& fsp = full.spec();
      std::vector<double> state;
      state.reserve(static_cast<std::size_t>(fsp.nx) * fsp.ny * cs::kVars);
      for (int jj = 0; jj < fsp.ny; ++jj)
        for (int ii = 0; ii < fsp.nx; ++ii)
          for (double v : full.cons(ii, jj)) state.push_back(v);
      AtomicPath ap(ck_path);
      {
        h5::File f(ap.str(), h5::File::Mode::truncate_digest);
        f.write("state", state, static_cast<std::size_t>(fsp.nx) * cs::kVars,
                "conservative rho, rho u, rho v, E, E_z (reduced)");
        f.write("damp", cst.damp, static_cast<std::size_t>(fsp.nx));
        f.write("recent", cst.recent.empty() ? std::vector<double>{} : cst.recent);
        f.attr("/", "format", "granshock-continuum-checkpoint-1");
        f.attr("/", "config", effective);
        f.attr("/", "cell", level_cell);
        f.attr("/", "nx", static_cast<std::int64_t>(fsp.nx));
        f.attr("/", "iteration", static_cast<std::int64_t>(cst.iteration));
        f.attr("/", "cfl", cst.cfl);
        f.attr("/", "residual0", cst.residual0);
        f.attr("/", "residual", cst.residual);
        f.attr("/", "limited_cells", static_cast<std::int64_t>(cst.limited_cells));
        f.attr("/", "linear_iterations_total",
               static_cast<std::int64_t>(cst.linear_iterations_total));
        f.attr("/", "residual_evaluations", static_cast<std::int64_t>(cst.residual_evaluations));
        f.attr("/", "residuals", residuals);
        f.attr("/", "levels", level_log.dump());
        f.close();  // checked: a failed final write is an error, not a rename
      }
      ap.commit();
    };
    // a level's state from the checkpoint (the level it was written on)
    auto from_checkpoint = [&](cs::Solver& target) {
      const auto& tsp = target.spec();
      if (ck.state.size() != static_cast<std::size_t>(tsp.nx) * tsp.ny * cs::kVars)
        throw IoError(
            fmt::format("continuum --resume: '{}' holds {} values, the {} sigma grid needs {}",
                        ck_path.string(), ck.state.size(), ck.cell,
                        static_cast<std::size_t>(tsp.nx) * tsp.ny * cs::kVars));
      std::size_t k = 0;
      for (int jj = 0; jj < tsp.ny; ++jj)
        for (int ii = 0; ii < tsp.nx; ++ii, k += cs::kVars)
          target.set_cons(
              ii, jj,
              {ck.state[k], ck.state[k + 1], ck.state[k + 2], ck.state[k + 3], ck.state[k + 4]});
      ck.status.damp = ck.damp;
      ck.status.recent = ck.recent;
      iopt.resume = ck.status;
    };
    try {
      std::unique_ptr<cs::Solver> prev;
      for (const double hh : levels) {
        if (resume && hh < ck.cell * (1 - 1e-12))
          continue;  // finer than the checkpoint: not yet reached
        if (resume && hh > ck.cell * (1 + 1e-12)) continue;  // finished before the checkpoint
        cs::SolverSpec lsp = sp;
        lsp.dx = lsp.dy = hh;
        lsp.nx = static_cast<int>(std::round(width / hh));
        lsp.ny = static_cast<int>(std::round((inlet - sp.y0) / hh));
        lsp.inflow_profile[3] = inflow_profile(hh);
        auto lev = std::make_unique<cs::Solver>(lsp);
        for (int jj = 0; jj < lsp.ny; ++jj)
          for (int ii = 0; ii < lsp.nx; ++ii) lev->set(ii, jj, with_tz({n_in, 0.0, -U, T_in}));
        iopt.reference_residual = cs::residual_norm(*lev, iopt.scale);  // of the uniform start
        if (prev) cs::interpolate_state(*prev, *lev);
        const auto t0 = std::chrono::steady_clock::now();
        level_label = fmt::format("[{} sigma first] ", hh);
        level_cell = hh;
        if (resume) {
          from_checkpoint(*lev);
          resume = false;
        } else {
          residuals += fmt::format("# grid sequencing: cells of {} sigma\n", hh);
        }
        const cs::ImplicitStatus ls = cs::solve_steady(*lev, iopt);
        iopt.resume = {};
        level_log.push_back(
            {{"cell_sigma", hh},
             {"iterations", ls.iteration},
             {"stop_reason", ls.stop_reason},
             {"wall_seconds",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}});
        trend.clear();
        prev = std::move(lev);
      }
      iopt.reference_residual = init_from.empty() ? cs::residual_norm(s, iopt.scale) : 0.0;
      if (prev) cs::interpolate_state(*prev, s);
      level_label = fmt::format("[{} sigma] ", h);
      level_cell = h;
      if (resume) {
        if (std::abs(ck.cell - h) > 1e-12 * h)
          throw IoError(fmt::format(
              "continuum --resume: '{}' was written on {} sigma cells, not a grid of this run",
              ck_path.string(), ck.cell));
        from_checkpoint(s);
      } else {
        residuals += fmt::format("# cells of {} sigma (the run's grid)\n", h);
      }
      st = cs::solve_steady(s, iopt);
    } catch (const SimulationError& err) {
      diverged(s, err.what(), residuals);
    }
    steady = st.converged;
    residual = st.mass_flux_change;
    steps = static_cast<std::uint64_t>(st.iteration);
    evaluations = st.residual_evaluations;
    j["implicit"] = {{"iterations", st.iteration},
                     {"stop_reason", st.stop_reason},
                     {"residual_relative", st.residual},
                     {"residual_tolerance", iopt.rtol},
                     {"jacobians", st.jacobians},
                     {"jacobian", jac},
                     {"jacobian_lag", iopt.jacobian_lag},
                     {"linear_iterations", st.linear_iterations_total},
                     {"residual_evaluations", st.residual_evaluations},
                     {"limited_cell_updates", st.limited_cells},
                     {"final_cfl", st.cfl},
                     {"failed_linear_solves", st.failed_solves},
                     {"nonfinite_probes", st.nonfinite_probes},
                     {"grid_sequence", level_log}};
  } else {
    residuals =
        "# time [s], residual = max over rows |F(t) - F(t - dt_check)| / mean "
        "|F|\ntime_s,residual,steps\n";
    std::vector<double> last = s.row_mass_flux();
    double t_check = check_s / tau;
    const double t_max = max_time_s / tau;
    cs::Solver last_good = s;  // the state at the last residual check, kept for a diverging run
    while (s.time() < t_max) {
      try {
        s.step(t_check - s.time());
      } catch (const SimulationError& err) {
        diverged(last_good, err.what(), residuals);
      }
      ++steps;
      if (s.time() >= t_check * (1 - 1e-12)) {
        const auto now = s.row_mass_flux();
        double mean = 0, dmax = 0;
        for (std::size_t r = 0; r < now.size(); ++r) mean += std::abs(now[r]) / now.size();
        for (std::size_t r = 0; r < now.size(); ++r)
          dmax = std::max(dmax, std::abs(now[r] - last[r]));
        residual = mean > 0 ? dmax / mean : INFINITY;
        residuals += fmt::format("{:.6g},{:.6e},{}\n", s.time() * tau, residual, steps);
        last = now;
        if (const std::string bad = s.find_runaway();
            !bad.empty())  // the run-away guard (time-accurate: at once)
          diverged(last_good,
                   fmt::format("continuum diverged at t = {:.6g} s: {}", s.time() * tau, bad),
                   residuals);
        last_good = s;
        t_check += check_s / tau;
        progress.update(s.time() / t_max,
                        fmt::format("t = {:.3f} s, residual {:.2e}", s.time() * tau, residual));
        if (residual < tol && s.time() > 2.0 * (inlet + H + outlet) / std::max(U, 1e-9)) {
          steady = true;
          break;
        }
      }
    }
    evaluations = 2 * steps;
  }
  progress.finish();
  if (writer) write_text_atomic(out / "residuals.csv", residuals);

  write_fields_of(s, out / "fields.h5", steady ? "steady" : "not_steady");
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  j["state"] = steady ? "steady" : "not_steady";
  j["steady"] = steady;
  j["steps"] = steps;
  j["time_final_s"] = s.time() * tau;
  j["final_residual"] = residual;
  j["steady_tolerance"] = tol;
  j["cells"] = {sp.nx, sp.ny};
  j["wall_seconds"] = wall_s;
  // one cell-update = one evaluation of the discretisation in one cell
  j["cell_updates_per_second"] =
      static_cast<double>(evaluations) * sp.nx * sp.ny / std::max(wall_s, 1e-12);
  j["positivity_fallbacks"] = s.positivity_fixes();
  j["positivity_fallbacks_by_region"] = positivity_by_region(s);
  {  // the energy audit: the largest specific energy against what the inflow and gravity supply
    double worst = 0, wx = NAN, wy = NAN;
    for (int jj = 0; jj < sp.ny; ++jj)
      for (int i = 0; i < sp.nx; ++i) {
        if (s.solid(i, jj)) continue;
        const cs::Cons c = s.cons(i, jj);
        if (c[0] / sp.mass < energy_density) continue;  // near vacuum: no mass to hold the energy
        if (c[3] > worst * c[0]) {
          worst = c[3] / c[0];
          wx = s.xc(i);
          wy = s.yc(jj);
        }
      }
    const double ratio = worst / supply;
    j["energy_audit"] = {
        {"supply_m2s2", supply * vu * vu},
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
  j["inflow"] = {
      {"volume_fraction", nu_in}, {"speed_ms", U * vu}, {"temperature_m2s2", T_in * vu * vu}};
  for (const auto& [k, v] : inflow_source.items()) j["inflow"][k] = v;
  j["gravity"] = gravity_source;
  j["collision"] = {{"model", col_model},
                    {"restitution", e_grain},
                    {"friction", mu_grain},
                    {"tangential_restitution", beta0_grain},
                    {"restitution_used", e}};
  if (col_model == "effective_restitution")
    j["collision"]["effective"] = {
        {"e_eff", e_eff.e_eff},
        {"stderr", e_eff.stderr_},
        {"rotational_ratio", e_eff.rotational_ratio},
        {"samples", e_eff.samples},
        {"definition",
         "Jenkins & Zhang (2002): smooth spheres with e_eff lose translational "
         "energy per collision as fast as the rough grains do with their rotation "
         "in balance; evaluated by Monte Carlo on Walton's operator"}};
  j["gravity_ms2"] = g_ms2;
  {  // the free stream's acceleration, fitted as the MD's (wedge/analysis.hpp)
    fields::FieldSet fa;
    fa.grid = {sp.x0, sp.y0, sp.dx, sp.dy, sp.nx, sp.ny};
    fa.count.assign(fa.grid.size(), 0.0);
    fa.fields.push_back({"uy", "m/s", std::vector<double>(fa.grid.size(), std::nan("")), {}});
    for (int jj = 0; jj < sp.ny; ++jj)
      for (int i = 0; i < sp.nx; ++i) {
        if (s.solid(i, jj)) continue;
        const std::size_t k = static_cast<std::size_t>(jj) * sp.nx + i;
        fa.count[k] = 1.0;
        fa.fields[0].value[k] = s.get(i, jj).v * vu;
      }
    j["free_stream_acceleration_ms2"] = free_stream_acceleration(fa, apex_x, width, inlet, sigma_m);
  }
  if (sp.plates.on) {
    const cs::PlateRates pt = s.plate_totals();
    const double watt = gap * mass_kg * sigma_m * sigma_m /
                        (tau * tau * tau);  // reduced rate per depth -> W over the gap
    j["plates"] = {{"enabled", true},
                   {"gap_sigma", sp.plates.gap},
                   {"restitution", sp.plates.law.e},
                   {"friction", sp.plates.law.mu},
                   {"tangential_restitution", sp.plates.law.beta0},
                   {"alpha", sp.plates.alpha},
                   {"T_zz",
                    "carried (E_z = n T_zz / 2): plate loss, relaxation at p / eta; alpha sets the "
                    "inlet (docs/theory.md 3.5)"},
                   {"energy_rate_W", pt.energy * watt},
                   {"drag_work_W", pt.drag_work * watt}};
  } else {
    j["plates"] = {{"enabled", false}};
  }
  if (!init_from.empty())
    j["initial"] = {{"from_fields", init_from}, {"cells_taken", initial_from_fields}};
  j["outputs"] = {"summary.json", "fields.h5", "fields.xdmf", "residuals.csv",
                  "config.effective.toml"};
  if (!std::isfinite(residual)) j["final_residual"] = nullptr;
  write_summary();
  return nlohmann::json::parse(j.dump());
}

}  // namespace granshock::wedge
