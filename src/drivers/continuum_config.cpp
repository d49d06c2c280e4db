// SPDX-License-Identifier: MIT
#include "drivers/continuum_config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "core/io.hpp"
#include "fields/analysis.hpp"
#include "setups/wedge/experiment.hpp"

namespace granshock::wedge {

namespace cs = continuum;

double ContinuumConfig::half_base() const {
  return height * std::tan(half_angle_deg * std::numbers::pi / 180.0);
}

// the grid must fit the cell exactly: an inlet moved to the nearest cell face would change the
// flow the continuum is compared with
bool ContinuumConfig::fits(double h) const {
  const double cx = width / h, cy = (inlet - y0()) / h;
  return std::abs(cx - std::round(cx)) < 1e-9 * cx && std::abs(cy - std::round(cy)) < 1e-9 * cy;
}

namespace {

// [continuum]: the discretisation and the solver
void parse_numerics(Section cont, ContinuumConfig& c) {
  c.model =
      cont.get_choice("model", "navier_stokes", {"navier_stokes", "ten_moment"}) == "ten_moment"
          ? ContinuumConfig::Model::ten_moment
          : ContinuumConfig::Model::navier_stokes;
  c.ten_moment_heat_flux = cont.get_bool("heat_flux", false);
  if (c.ten_moment_heat_flux && c.model != ContinuumConfig::Model::ten_moment)
    cont.fail("heat_flux",
              "heat_flux only with model = \"ten_moment\" (Navier-Stokes has Fourier's)", "true");
  c.cell = cont.get_double("cell", 1.0, "sigma", 0.05);
  c.transport = cont.get_choice("transport", "A", {"A", "B"});
  const std::string g0 =
      cont.get_choice("g0", "carnahan_starling", {"carnahan_starling", "bougie", "lun_savage"});
  c.g0 = g0 == "bougie"       ? grains::RadialDistribution::bougie
         : g0 == "lun_savage" ? grains::RadialDistribution::lun_savage
                              : grains::RadialDistribution::carnahan_starling;
  c.viscous = cont.get_bool("viscous", true);
  const std::string scheme = cont.get_choice("scheme", "muscl_hlle", {"muscl_hlle", "paper"});
  c.scheme = scheme == "paper" ? cs::SolverSpec::Scheme::paper : cs::SolverSpec::Scheme::muscl_hlle;
  // the Riemann flux of muscl_hlle: hlle (two waves) or hllc (the contact and shear wave kept)
  c.riemann = cont.get_choice("riemann", "hlle", {"hlle", "hllc"}) == "hllc"
                  ? cs::SolverSpec::Riemann::hllc
                  : cs::SolverSpec::Riemann::hlle;
  c.cfl = cont.get_double("cfl", 0.4, "-", 0.01, 1.0);
  c.vacuum_fraction = cont.get_double("vacuum_fraction", 0.2, "-", 0.0, 1.0);
  // the steady-state path (src/continuum/implicit.hpp): pseudo-transient Newton-Krylov on PETSc
  c.solver_name = cont.get_choice("solver", "implicit", {"implicit", "explicit"});
  c.implicit = c.solver_name == "implicit";
  cs::ImplicitOptions& io = c.implicit_options;
  io.cfl_start = cont.get_double("cfl_start", io.cfl_start, "-", 1e-3, 1e6);
  io.cfl_max = cont.get_double("cfl_max", io.cfl_max, "-", 1e-3, 1e12);
  io.max_iterations =
      static_cast<int>(cont.get_int("max_iterations", io.max_iterations, 1, 10000000));
  io.rtol = cont.get_double("residual_tolerance", io.rtol, "-", 1e-16, 1.0);
  // matrix_free: Jacobian-free Newton-Krylov preconditioned by the first-order coloured Jacobian;
  // first_order / full: the coloured Jacobian of that residual is the operator
  c.jacobian = cont.get_choice("jacobian", "matrix_free", {"matrix_free", "first_order", "full"});
  io.full_jacobian = c.jacobian == "full";
  io.matrix_free = c.jacobian == "matrix_free";
  io.jacobian_lag = static_cast<int>(cont.get_int("jacobian_lag", io.matrix_free ? 5 : 1, 1, 1000));
  io.linear_rtol = cont.get_double("linear_tolerance", io.linear_rtol, "-", 1e-12, 0.9);
  c.grid_sequence = cont.get_bool("grid_sequence", true);
  c.coarse_cell = cont.get_double("coarse_cell", 4.0, "sigma", 0.05);
  if (c.implicit && scheme == "paper")
    cont.fail("scheme",
              "scheme = \"muscl_hlle\" with solver = \"implicit\" (the paper's scheme is explicit "
              "forward Euler)",
              "\"paper\"");
}

// [cell], [wedge] and [plates]: the thin cell, the wedge and its wall law, the glass plates
void parse_geometry(Config& cfg, ContinuumConfig& c) {
  // [cell] and the wedge's shape: setups/wedge/experiment.hpp, shared with the MD and the DSMC
  const CellGeometry geo = parse_cell_geometry(cfg);
  c.width = geo.width;
  c.gap = geo.gap;
  c.inlet = geo.inlet_height;
  c.outlet = geo.outlet_depth;
  c.sides = geo.sides == CellGeometry::Sides::periodic ? cs::Boundary::periodic
            : geo.sides == CellGeometry::Sides::walls  ? cs::Boundary::wall
                                                       : cs::Boundary::outflow;
  c.height = geo.wedge_height;
  c.half_angle_deg = geo.half_angle_deg;
  c.apex_x = geo.apex_x;
  Section w = cfg.section("wedge");
  // negative: the wall heats the gas (friction work beyond its dissipation, as the MD measures on
  // a frictional wedge: docs/theory.md 5.3)
  c.heat_flux_coefficient = w.get_double("heat_flux_coefficient", 0.2, "-", -10.0, 10.0);
  // docs/theory.md 5.2: the paper's "ratio of tangential to normal strain rate = 1" (reading A) by
  // default; B (Coulomb stress ratio) and C (Navier slip) as checks; free = free slip
  const std::string slip = w.get_choice("slip", "A", {"free", "A", "B", "C", "kinetic"});
  c.slip = slip == "A"         ? cs::SolverSpec::Slip::A
           : slip == "B"       ? cs::SolverSpec::Slip::B
           : slip == "C"       ? cs::SolverSpec::Slip::C
           : slip == "kinetic" ? cs::SolverSpec::Slip::kinetic
                               : cs::SolverSpec::Slip::free;
  c.slip_ratio = w.get_double("slip_ratio", 1.0, "-", 0.0);
  c.slip_length = w.get_double("slip_length", 0.0, "sigma", 0.0);
  // the wedge's Walton coefficients, for slip = "kinetic" (docs/theory.md 5.4); default smooth
  // and elastic (the kinetic wall is then specular)
  c.wall.e = w.get_double("restitution", 1.0, "-", 0.0, 1.0);
  c.wall.mu = w.get_double("friction", 0.0, "-", 0.0, 10.0);
  c.wall.beta0 = w.get_double("tangential_restitution", -1.0, "-", -1.0, 1.0);
  // the thin cell's glass plates (docs/theory.md 3.5): off by default, the paper's 2-D model
  Section plates = cfg.section("plates");
  c.plates.on = plates.get_bool("enabled", false);
  c.plates.gap = plates.get_double("gap", c.gap, "sigma", 1.0 + 1e-6);
  c.plates.law.e = plates.get_double("restitution", 0.97, "-", 0.0, 1.0);
  c.plates.law.mu = plates.get_double("friction", 0.15, "-", 0.0, 10.0);
  c.plates.law.beta0 = plates.get_double("tangential_restitution", 0.35, "-", -1.0, 1.0);
  if (plates.has("alpha"))
    plates.fail("alpha", "inflow.alpha (T_zz / T_inplane of the stream, one key for every method)",
                "plates.alpha");
  // the pair collisions of grains between the plates (docs/theory.md 3.6), or the 3-D ones
  c.plates.slab_collisions = plates.get_bool("slab_collisions", true);
  const double half_base = c.half_base();
  Section cont = cfg.section("continuum");
  // at least one grid cell of gas between the wedge's base corner and the side boundary
  if (std::abs(c.apex_x) + half_base + c.cell > 0.5 * c.width)
    cont.fail(
        "cell",
        fmt::format("a cell size below the gap between the wedge's base corner and the side "
                    "boundary (cell.width/2 - base half-width {:.2f} - |apex_x| = {:.2f} sigma)",
                    half_base, 0.5 * c.width - half_base - std::abs(c.apex_x)),
        fmt::format("{}", c.cell));
  if (half_base < 2 * c.cell)
    cont.fail(
        "cell",
        fmt::format("cells small enough to resolve the wedge (base half-width {:.2f} sigma needs "
                    "cells below {:.2f})",
                    half_base, 0.5 * half_base),
        fmt::format("{}", c.cell));
}

// [collision]: smooth spheres with e, or rough frictional grains through Jenkins & Zhang's e_eff
// evaluated on the MD's collision operator (src/grains/effective_restitution.hpp)
void parse_collision(Section col, ContinuumConfig& c) {
  c.e_grain = col.get_double("restitution", 0.97, "-", 0.0, 1.0);
  c.collision_model =
      col.get_choice("model", "smooth", {"smooth", "effective_restitution"}) == "smooth"
          ? ContinuumConfig::CollisionModel::smooth
          : ContinuumConfig::CollisionModel::effective_restitution;
  c.mu_grain = col.get_double("friction", 0.0, "-", 0.0);
  c.beta0_grain = col.get_double("tangential_restitution", -1.0, "-", -1.0, 1.0);
  const bool smooth = c.collision_model == ContinuumConfig::CollisionModel::smooth;
  if (smooth && (c.mu_grain > 0 && c.beta0_grain > -1.0))
    col.fail("model",
             "model = \"effective_restitution\" for frictional grains (friction > 0, "
             "tangential_restitution > -1): "
             "the smooth-sphere theory would ignore the friction",
             "\"smooth\"");
  c.e_eff = grains::EffectiveRestitution{};
  c.e_eff.e_eff = c.e_grain;
  if (!smooth) c.e_eff = grains::effective_restitution({c.e_grain, c.mu_grain, c.beta0_grain});
}

// [gravity]: g, or a number of an MD run's summary: the true g the MD ran with (default), or its
// measured free-stream acceleration, which already holds the kinetic pressure gradient that the
// continuum adds itself (taking it counts that gradient twice)
void parse_gravity(Section grav, ContinuumConfig& c) {
  c.g_ms2 = md::parse_gravity_g(grav, c.units);
  const std::string from = grav.get_string("from_summary", "");
  const std::string take = grav.get_choice("take", "g", {"g", "free_stream_acceleration"});
  c.gravity_source = {{"value_ms2", c.g_ms2}, {"source", "gravity.g"}};
  if (from.empty()) return;
  nlohmann::json s;
  try {
    s = nlohmann::json::parse(read_text(from));
  } catch (const nlohmann::json::parse_error& err) {
    throw IoError(
        fmt::format("gravity.from_summary: '{}' is not a JSON summary ({})", from, err.what()));
  }
  const char* key = take == "g" ? "gravity_ms2" : "free_stream_acceleration_ms2";
  if (!s.contains(key) || !s[key].is_number())
    throw IoError(fmt::format(
        "gravity.from_summary: '{}' has no number '{}' (gravity.take = \"{}\")", from, key, take));
  c.g_ms2 = s[key];
  if (!std::isfinite(c.g_ms2) || c.g_ms2 < 0)
    throw IoError(
        fmt::format("gravity.from_summary: '{}': '{}' = {:g}, expected a finite number "
                    ">= 0 [m/s^2]",
                    from, key, c.g_ms2));
  c.gravity_source = {
      {"value_ms2", c.g_ms2},
      {"source", fmt::format("{} of {}", key, from)},
      {"why",
       take == "g"
           ? "the true g of the MD run: the continuum's own pressure gradient supplies the rest "
             "of the free-stream acceleration"
           : "gravity.take = \"free_stream_acceleration\": the MD's measured acceleration "
             "(includes its kinetic pressure gradient, which the continuum adds again)"}};
}

// The MD state at the continuum's inlet plane itself: the `sample_rows` bin rows just below the
// plane, fitted by a line in y and evaluated at the plane (fields::values_at_plane); the uniform
// state is the mean over the middle 70 % of the width (clear of the side boundaries), volume
// fraction by area, velocities and T by mass (the particle samples of a column), standard errors
// as of independent columns
void read_inflow_plane(ContinuumConfig& c) {
  const auto fs = fields::read_fields(c.from_fields);
  const fields::Field *fn = fs.find("volume_fraction"), *fu = fs.find("ux"), *fv = fs.find("uy"),
                      *fT = fs.find("T");
  if (!fn || !fu || !fv || !fT)
    throw IoError(
        fmt::format("inflow.from_fields: '{}' lacks volume_fraction, ux, uy or T", c.from_fields));
  fields::PlaneValues pn, pu, pv, pT;
  try {
    pn = fields::values_at_plane(fs, *fn, c.inlet, c.sample_rows);
    pu = fields::values_at_plane(fs, *fu, c.inlet, c.sample_rows);
    pv = fields::values_at_plane(fs, *fv, c.inlet, c.sample_rows);
    pT = fields::values_at_plane(fs, *fT, c.inlet, c.sample_rows);
  } catch (const IoError& err) {
    throw IoError(fmt::format(
        "inflow.from_fields: '{}': {} (the inlet plane is cell.inlet_height = {} sigma)",
        c.from_fields, err.what(), c.inlet));
  }
  c.md_dx = fs.grid.dx;
  double sm = 0, sn = 0, su = 0, sT = 0, en = 0, eu = 0, eT = 0, cols = 0;
  for (int i = 0; i < fs.grid.nx; ++i) {
    const double x = fs.grid.xc(i);
    const bool good = std::isfinite(pn.value[i]) && std::isfinite(pu.value[i]) &&
                      std::isfinite(pv.value[i]) && std::isfinite(pT.value[i]) && pn.value[i] > 0;
    if (good)
      c.md_plane.push_back({x, pn.value[i], pu.value[i], pv.value[i], pT.value[i], pn.count[i]});
    if (!good || std::abs(x) > 0.35 * c.width) continue;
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
                    c.from_fields, c.sample_rows, c.inlet));
  c.nu_in = sn / cols;
  c.U_ms = -su / sm;
  c.T_m2s2 = sT / sm;
  // the tensor's diagonal at the plane, mass-weighted over the same columns (where written)
  auto tensor_mean = [&](const char* name) {
    const fields::Field* f = fs.find(name);
    if (!f) return std::nan("");
    const fields::PlaneValues pv_t = fields::values_at_plane(fs, *f, c.inlet, c.sample_rows);
    double s_t = 0, m_t = 0;
    for (int i = 0; i < fs.grid.nx; ++i) {
      if (std::abs(fs.grid.xc(i)) > 0.35 * c.width || !std::isfinite(pv_t.value[i]) ||
          !std::isfinite(pn.value[i]) || !(pn.value[i] > 0))
        continue;
      s_t += pn.count[i] * pv_t.value[i], m_t += pn.count[i];
    }
    return m_t > 0 ? s_t / m_t : std::nan("");
  };
  c.T_xx_m2s2 = tensor_mean("T_xx");
  c.T_yy_m2s2 = tensor_mean("T_yy");
  c.T_zz_m2s2 = tensor_mean("T_zz");
  c.inflow_source = {
      {"from_fields", c.from_fields},
      {"plane_sigma", c.inlet},
      {"sample_rows", c.sample_rows},
      {"rows_sigma", {c.inlet - c.sample_rows * fs.grid.dy, c.inlet}},
      {"method", c.sample_rows > 1 ? "least-squares line through the rows, evaluated at the plane"
                                   : "the bin row just below the plane"},
      {"columns", cols},
      {"volume_fraction_stderr", std::sqrt(en) / cols},
      {"speed_ms_stderr", std::sqrt(eu) / sm},
      {"temperature_m2s2_stderr", std::sqrt(eT) / sm},
      {"temperature_tensor_m2s2", {c.T_xx_m2s2, c.T_yy_m2s2, c.T_zz_m2s2}},
      {"profile", c.profile}};
}

// [inflow]: a uniform state, or the MD's at the inlet plane (uniform or per column: profile)
void parse_inflow(Section in, ContinuumConfig& c) {
  // the stream's state: setups/wedge/experiment.hpp, shared with the MD and the DSMC
  const InflowState st = parse_inflow_state(in, c.e_grain);
  c.nu_in = st.volume_fraction;
  c.U_ms = st.speed_ms;
  c.T_m2s2 = st.temperature_3d_m2s2;
  c.plates.alpha = st.alpha;
  c.from_fields = in.get_string("from_fields", "");
  c.sample_rows = static_cast<int>(in.get_int("sample_rows", 4, 1, 1000));
  c.profile = in.get_bool("profile", false);
  if (!c.from_fields.empty())
    read_inflow_plane(c);
  else if (c.profile)
    in.fail("profile", "inflow.from_fields (a profile is read from an MD fields file)",
            "true without from_fields");
}

// [run]: the explicit path's time limit, the steady-state criterion, progress, checkpoints
void parse_run(Section run, ContinuumConfig& c) {
  c.max_time_s = run.get_double("max_time", 5.0, "s", 0.0);
  c.steady_tolerance = run.get_double("steady_tolerance", 1e-4, "-", 0.0);
  c.check_s = run.get_double("check_interval", 0.02, "s", 1e-6);
  c.progress = run.get_bool("progress", true);
  // implicit: checkpoint.h5 every this many pseudo steps (0: none); `--resume DIR` continues it
  c.checkpoint_every = static_cast<int>(run.get_int("checkpoint_every", 20, 0, 1000000));
}

}  // namespace

ContinuumConfig parse_continuum_config(Config& cfg) {
  ContinuumConfig c;
  c.description = md::parse_meta(cfg);
  c.units = md::parse_units(cfg, false);
  parse_numerics(cfg.section("continuum"), c);
  parse_geometry(cfg, c);
  parse_collision(cfg.section("collision"), c);
  parse_gravity(cfg.section("gravity"), c);
  parse_inflow(cfg.section("inflow"), c);
  // a starting state other than the uniform inflow: a continuum fields.h5 (of any grid: a
  // coarser solution as the first guess of a finer one, "grid sequencing")
  c.init_from = cfg.section("initial").get_string("from_fields", "");
  parse_run(cfg.section("run"), c);
  cfg.check_unknown();
  if (!c.fits(c.cell))
    cfg.section("continuum")
        .fail("cell",
              fmt::format("a cell size that divides cell.width = {} and inlet_height + "
                          "wedge.height + outlet_depth = {} sigma exactly",
                          c.width, c.inlet - c.y0()),
              fmt::format("{}", c.cell));
  c.effective_toml = cfg.effective_toml();
  return c;
}

}  // namespace granshock::wedge
