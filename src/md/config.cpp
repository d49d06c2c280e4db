// SPDX-License-Identifier: MIT
#include "md/config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "core/resources.hpp"

namespace granshock::md {

double UnitsParams::time_unit() const { return time_s > 0 ? time_s : std::sqrt(sigma_m / g_m_s2); }

std::string parse_meta(Config& cfg) {
  Section meta = cfg.section("meta");
  meta.get_string("reference", "");
  return meta.get_string("description", "");
}

UnitsParams parse_units(Config& cfg, bool with_time) {
  UnitsParams u;
  u.given = cfg.has_table("units");
  Section s = cfg.section("units");
  u.sigma_m = s.get_double("sigma", u.sigma_m, "m", 1e-12);
  u.g_m_s2 = s.get_double("g", u.g_m_s2, "m/s^2", 1e-12);
  if (with_time) u.time_s = s.get_double("time", 0.0, "s", 0.0);
  u.mass_kg = s.get_double("mass", u.mass_kg, "kg", 1e-30);
  return u;
}

double parse_gravity_g(Section& grav, const UnitsParams& u) {
  const double g = grav.get_double("g", 9.8, "m/s^2", 0.0);
  constexpr double kMaxRatio = 1e6;
  if (g > kMaxRatio * u.g_m_s2)
    grav.fail("g",
              fmt::format("at most {:g} times units.g = {:g} m/s^2 (the time unit's g; set units.g "
                          "near gravity.g)",
                          kMaxRatio, u.g_m_s2),
              fmt::format("{:g} m/s^2", g));
  return g;
}

grains::ContactLaw parse_contact_law(Section& s, const grains::ContactLaw& def) {
  grains::ContactLaw law;
  law.e = s.get_double("restitution", def.e, "-", 0.0, 1.0);
  law.mu = s.get_double("friction", def.mu, "-", 0.0);
  law.beta0 = s.get_double("tangential_restitution", def.beta0, "-", -1.0, 1.0);
  const std::string def_law = def.law == grains::RestitutionLaw::bizon ? "bizon" : "constant";
  law.law = s.get_choice("restitution_law", def_law, {"constant", "bizon"}) == "bizon"
                ? grains::RestitutionLaw::bizon
                : grains::RestitutionLaw::constant;
  law.v0 = s.get_double("bizon_v0", def.v0, "sigma/tau", 0.0);
  if (law.law == grains::RestitutionLaw::bizon && !(law.v0 > 0))
    s.fail("bizon_v0", "a positive speed [sigma/tau] for restitution_law = \"bizon\"", "0");
  return law;
}

namespace {

// [initial]: the lattice (fcc, random, explicit positions, a snapshot) and its temperatures
void parse_initial(Section init, MdConfig& c) {
  {
    using L = InitialParams::Lattice;
    const std::string lattice =
        init.get_choice("lattice", "fcc", {"fcc", "random", "explicit", "snapshot"});
    c.initial.lattice = lattice == "fcc"        ? L::fcc
                        : lattice == "random"   ? L::random
                        : lattice == "explicit" ? L::listed
                                                : L::snapshot;
  }
  c.initial.temperature = init.get_double("temperature", 1.0, "m sigma^2/tau^2", 0.0);
  c.initial.rotational_temperature =
      init.get_double("rotational_temperature", 0.0, "m sigma^2/tau^2", 0.0);
  c.initial.positions = init.get_vec3_list("positions", "sigma");
  c.initial.velocities = init.get_vec3_list("velocities", "sigma/tau");
  c.initial.angular_velocities = init.get_vec3_list("angular_velocities", "1/tau");
  c.initial.snapshot = init.get_string("snapshot", "");
  c.initial.allow_modified = init.get_bool("allow_modified", false);

  if (c.initial.lattice == InitialParams::Lattice::listed) {
    if (c.initial.positions.empty())
      init.fail("positions", "a non-empty list of [x, y, z] for lattice = \"explicit\"", "nothing");
    if (c.initial.velocities.size() != c.initial.positions.size())
      init.fail("velocities",
                fmt::format("{} entries (one per position)", c.initial.positions.size()),
                fmt::format("{}", c.initial.velocities.size()));
    if (!c.initial.angular_velocities.empty() &&
        c.initial.angular_velocities.size() != c.initial.positions.size())
      init.fail("angular_velocities", fmt::format("{} entries", c.initial.positions.size()),
                fmt::format("{}", c.initial.angular_velocities.size()));
  }
  if (c.initial.lattice == InitialParams::Lattice::snapshot && c.initial.snapshot.empty())
    init.fail("snapshot", "an HDF5 snapshot path for lattice = \"snapshot\"", "nothing");
}

// [particles] count: the explicit list's length, else required; bounded by the memory it needs
void parse_count(Section p, MdConfig& c) {
  const std::int64_t default_count = c.initial.lattice == InitialParams::Lattice::listed
                                         ? static_cast<std::int64_t>(c.initial.positions.size())
                                         : 0;
  c.count = p.get_int("count", default_count, 0, 100000000);
  // about 640 B of engine state per particle (bench/RESULTS.md), plus the outputs
  require_memory(1000.0 * static_cast<double>(c.count),
                 fmt::format("particles.count = {}", c.count));
  if (c.initial.lattice == InitialParams::Lattice::listed && c.count != default_count)
    p.fail("count", fmt::format("{} (the number of initial.positions)", default_count),
           std::to_string(c.count));
  if ((c.initial.lattice == InitialParams::Lattice::fcc ||
       c.initial.lattice == InitialParams::Lattice::random) &&
      c.count < 1)
    p.fail("count", "an integer >= 1", std::to_string(c.count));
}

// [box]: origin, size or the packing fraction, periodic and open faces
void parse_box(Section box, Section p, MdConfig& c) {
  SystemSpec& sp = c.spec;
  const bool has_size = box.has("size");
  const bool has_phi = p.has("packing_fraction");
  if (has_size && has_phi)
    p.fail("packing_fraction", "either particles.packing_fraction or box.size, not both", "both");
  sp.box_lo = box.get_vec3("origin", {0, 0, 0}, "sigma");
  Vec3 size;
  if (has_size) {
    size = box.get_vec3("size", {}, "sigma");
    for (int k = 0; k < 3; ++k)
      if (!(size[k] > 0))
        box.fail("size", "three positive lengths [sigma]", fmt::format("{}", size[k]));
    c.packing_fraction =
        c.count * std::numbers::pi * std::pow(sp.diameter, 3) / 6.0 / (size.x * size.y * size.z);
  } else {
    c.packing_fraction = p.get_double("packing_fraction", 0.1, "-", 1e-9, 0.7);
    const double l = std::cbrt(c.count * std::numbers::pi * std::pow(sp.diameter, 3) /
                               (6.0 * c.packing_fraction));
    size = {l, l, l};
  }
  sp.box_hi = sp.box_lo + size;
  const auto per = box.get_bool3("periodic", {true, true, true});
  const auto rem = box.get_bool3("remove_on_exit", {false, false, false});
  for (int k = 0; k < 3; ++k) {
    sp.periodic[k] = per[k];
    sp.remove_on_exit[k] = rem[k];
  }
}

// [[walls]]: plane walls with their own contact laws (the pair law by default)
void parse_walls(Config& cfg, SystemSpec& sp) {
  for (Section& w : cfg.table_array("walls")) {
    PlaneWall pw;
    pw.name = w.get_string("name", "wall");
    Vec3 n = w.get_vec3("normal", {0, 0, 1}, "-");
    if (!(norm(n) > 0)) w.fail("normal", "a non-zero vector", "zero");
    pw.normal = n / norm(n);
    pw.offset = w.get_double("offset", 0.0, "sigma");
    pw.velocity = w.get_vec3("velocity", {0, 0, 0}, "sigma/tau");
    pw.law = parse_contact_law(w, sp.pair_law);
    sp.obstacles.emplace_back(pw);
  }
}

// [run] and [output]: the end, the intervals, the seed, the neighbour search
void parse_run(Section run, Config& cfg, MdConfig& c) {
  SystemSpec& sp = c.spec;
  c.run.seed = static_cast<std::uint64_t>(run.get_int("seed", 1, 0));
  c.run.end_time = run.get_limit("end_time", kNever, "tau", 0.0);
  c.run.collisions_per_particle = run.get_limit("collisions_per_particle", kNever, "-", 0.0);
  if (std::isinf(c.run.end_time) && std::isinf(c.run.collisions_per_particle))
    run.fail("end_time", "a finite run.end_time or run.collisions_per_particle", "neither");
  c.run.equilibration = run.get_double("equilibration_collisions_per_particle", 0.0, "-", 0.0);
  c.run.thermo_interval = run.get_double("thermo_interval", 0.0, "tau", 0.0);
  c.run.checkpoint_interval = run.get_double("checkpoint_interval", 0.0, "tau", 0.0);
  // a collision-limited run needs collisions: at T = 0 without gravity none ever happens, and the
  // thermo rows would pile up forever
  if (std::isinf(c.run.end_time) && !(c.initial.temperature > 0) && norm(sp.gravity) == 0.0 &&
      c.initial.lattice != InitialParams::Lattice::snapshot &&
      c.initial.lattice != InitialParams::Lattice::listed)
    cfg.section("initial").fail(
        "temperature",
        "> 0 for a run that ends after run.collisions_per_particle (at T = 0 without gravity "
        "no collision ever happens)",
        "0");
  if (std::isfinite(c.run.end_time)) {
    if (c.run.thermo_interval > 0 && c.run.end_time / c.run.thermo_interval > 1e6)
      run.fail("thermo_interval",
               fmt::format("at most 1e6 thermo rows over end_time = {} tau (an interval of at "
                           "least {} tau, or 0 for end_time / 200)",
                           c.run.end_time, c.run.end_time / 1e6),
               fmt::format("{} tau: {:.3g} rows", c.run.thermo_interval,
                           c.run.end_time / c.run.thermo_interval));
    if (c.run.checkpoint_interval > 0 && c.run.end_time / c.run.checkpoint_interval > 1e5)
      run.fail("checkpoint_interval",
               fmt::format("at most 1e5 checkpoints over end_time = {} tau (0 for none)",
                           c.run.end_time),
               fmt::format("{} tau: {:.3g} checkpoints", c.run.checkpoint_interval,
                           c.run.end_time / c.run.checkpoint_interval));
  }
  c.run.progress = run.get_bool("progress", true);
  c.output.trajectory_interval =
      cfg.section("output").get_double("trajectory_interval", 0.0, "tau", 0.0);
  c.run.neighbor_search =
      run.get_choice("neighbor_search", "cells", {"cells", "all_pairs"}) == "all_pairs"
          ? RunParams::NeighborSearch::all_pairs
          : RunParams::NeighborSearch::cells;
  if (c.run.neighbor_search == RunParams::NeighborSearch::all_pairs) sp.cells = {1, 1, 1};
}

}  // namespace

MdConfig parse_md_config(Config& cfg) {
  MdConfig c;
  c.description = parse_meta(cfg);
  c.units = parse_units(cfg, true);
  SystemSpec& sp = c.spec;
  Section p = cfg.section("particles");
  sp.diameter = p.get_double("diameter", 1.0, "sigma", 1e-9);
  sp.mass = p.get_double("mass", 1.0, "m", 1e-300);
  sp.inertia_factor = p.get_double("inertia_factor", 0.4, "-", 1e-9, 2.0 / 3.0);
  parse_initial(cfg.section("initial"), c);
  parse_count(p, c);
  parse_box(cfg.section("box"), p, c);
  Section col = cfg.section("collision");
  sp.pair_law = parse_contact_law(col, grains::ContactLaw{});
  sp.tc_time = col.get_double("tc_time", 0.0, "tau", 0.0);
  sp.gravity = cfg.section("gravity").get_vec3("g", {0, 0, 0}, "sigma/tau^2");
  parse_walls(cfg, sp);
  parse_run(cfg.section("run"), cfg, c);
  cfg.check_unknown();
  c.effective_toml = cfg.effective_toml();
  return c;
}

}  // namespace granshock::md
