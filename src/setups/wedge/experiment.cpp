// SPDX-License-Identifier: MIT
#include "setups/wedge/experiment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "grains/kinetic_theory.hpp"

namespace granshock::wedge {

double CellGeometry::half_base() const {
  return wedge_height * std::tan(half_angle_deg * std::numbers::pi / 180.0);
}

CellGeometry parse_cell_geometry(Config& cfg) {
  CellGeometry g;
  Section cell = cfg.section("cell");
  g.width = cell.get_double("width", g.width, "sigma", 2.0);
  g.gap = cell.get_double("gap", g.gap, "sigma", 0.0);
  g.inlet_height = cell.get_double("inlet_height", g.inlet_height, "sigma", 0.0);
  g.outlet_depth = cell.get_double("outlet_depth", g.outlet_depth, "sigma", 0.0);
  const std::string sides = cell.get_choice("sides", "periodic", {"periodic", "walls", "outflow"});
  g.sides = sides == "periodic" ? CellGeometry::Sides::periodic
            : sides == "walls"  ? CellGeometry::Sides::walls
                                : CellGeometry::Sides::outflow;
  if (g.gap < 1.0 + 1e-9)
    cell.fail("gap",
              "a gap of more than one diameter (1 sigma) so that spheres fit between the plates",
              fmt::format("{}", g.gap));
  if (g.inlet_height < 2.0)
    cell.fail("inlet_height",
              "an inlet at least 2 sigma above the wedge tip (the wedge must not cut the inlet)",
              fmt::format("{}", g.inlet_height));
  Section w = cfg.section("wedge");
  g.wedge_height = w.get_double("height", g.wedge_height, "sigma", 1.0);
  g.half_angle_deg = w.get_double("half_angle_deg", g.half_angle_deg, "deg", 0.5, 80.0);
  g.apex_x = w.get_double("apex_x", g.apex_x, "sigma");
  if (std::abs(g.apex_x) + g.half_base() + 1.0 > 0.5 * g.width)
    w.fail("half_angle_deg",
           fmt::format(
               "a wedge inside the cell: wedge.apex_x ({}) +/- base half-width {:.2f} (from "
               "wedge.height and wedge.half_angle_deg) must stay 1 sigma inside cell.width/2 = {}",
               g.apex_x, g.half_base(), 0.5 * g.width),
           "a wedge wider than the cell");
  return g;
}

InflowState parse_inflow_state(Section in, double pair_restitution) {
  InflowState s;
  if (in.has("temperature"))
    in.fail("temperature",
            "inflow.temperature_inplane (T_xx = T_yy, what the MD injects) or "
            "inflow.temperature_3d ((2 + alpha)/3 of it, what the continuum carries): the MD read "
            "inflow.temperature as the one and the continuum as the other",
            "inflow.temperature");
  s.volume_fraction = in.get_double("volume_fraction", s.volume_fraction, "-", 0.0, 0.6);
  if (!(s.volume_fraction > 0))
    in.fail("volume_fraction", "a positive volume fraction", fmt::format("{}", s.volume_fraction));
  s.speed_ms = in.get_double("speed", s.speed_ms, "m/s", 0.0);
  s.alpha = in.get_double("alpha", s.alpha, "-", 0.0, 10.0);
  const double f3 = (2.0 + s.alpha) / 3.0;  // T = f3 T_inplane
  if (in.has("temperature_inplane") && in.has("temperature_3d"))
    in.fail("temperature_3d",
            "one of inflow.temperature_inplane and inflow.temperature_3d (T = (2 + alpha)/3 "
            "T_inplane: the one sets the other)",
            "both");
  if (in.has("temperature_3d")) {
    s.temperature_3d_m2s2 = in.get_double("temperature_3d", 0.0042, "m^2/s^2", 0.0);
    s.temperature_inplane_m2s2 = 3.0 * s.temperature_3d_m2s2 / (2.0 + s.alpha);
  } else {
    s.temperature_inplane_m2s2 =
        in.get_double("temperature_inplane", s.temperature_inplane_m2s2, "m^2/s^2", 0.0);
    s.temperature_3d_m2s2 = f3 * s.temperature_inplane_m2s2;
  }
  // mach > 0 replaces the temperature given: the one that gives this Mach number at the stream's
  // speed with the dense sound speed of the 3-D temperature (a sweep over inflow.mach keeps the
  // config's speed)
  const double mach = in.get_double("mach", 0.0, "-", 0.0);
  if (mach > 0) {
    const double f = grains::sound_speed_factor(std::min(s.volume_fraction, 0.6), pair_restitution);
    s.temperature_3d_m2s2 = std::pow(s.speed_ms / (mach * f), 2);
    s.temperature_inplane_m2s2 = 3.0 * s.temperature_3d_m2s2 / (2.0 + s.alpha);
  }
  if (!(s.temperature_inplane_m2s2 > 0))
    in.fail(in.has("temperature_3d") ? "temperature_3d" : "temperature_inplane",
            "a positive temperature [m^2/s^2]", fmt::format("{}", s.temperature_inplane_m2s2));
  return s;
}

}  // namespace granshock::wedge
