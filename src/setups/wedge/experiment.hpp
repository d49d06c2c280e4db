// SPDX-License-Identifier: MIT
/// @file The paper's experiment as every method sees it: the thin cell and the wedge in it
/// ([cell] and [wedge]'s geometry) and the state of the stream that enters at the top ([inflow]).
/// Parsed here once for the MD, the DSMC and the continuum, with one default and one meaning per
/// key (docs/config.md "The experiment"); each method then adds the keys only it has (the MD's
/// `cell.grid_cell`, the continuum's `inflow.from_fields`, ...).
///
/// Temperatures: the stream's in-plane temperature T_inplane = T_xx = T_yy and its out-of-plane
/// ratio alpha = T_zz / T_inplane give the 3-D temperature T = (2 + alpha)/3 T_inplane. The MD
/// injects T_inplane; the continuum carries T. Either may be given
/// (`inflow.temperature_inplane` or `inflow.temperature_3d`), the other is derived; the old
/// `inflow.temperature`, which the MD read as the one and the continuum as the other, is refused
/// naming both.
#pragma once
#include "core/config.hpp"

namespace granshock::wedge {

/// [cell] and the wedge's shape in [wedge] [sigma, deg].
struct CellGeometry {
  enum class Sides { periodic, walls, outflow };
  double width = 160.0;        ///< cell.width: across the stream
  double gap = 1.6;            ///< cell.gap: between the glass plates
  double inlet_height = 42.0;  ///< cell.inlet_height: the inlet plane above the wedge's tip
  double outlet_depth = 30.0;  ///< cell.outlet_depth: the outlet below the wedge's base
  Sides sides = Sides::periodic;
  double wedge_height = 100.0;   ///< wedge.height: tip to base
  double half_angle_deg = 15.0;  ///< wedge.half_angle_deg
  double apex_x = 0.0;           ///< wedge.apex_x: the tip's offset from the cell's centre line
  double half_base() const;      ///< the wedge's base half-width
  double y_bottom() const { return -(wedge_height + outlet_depth); }  ///< the outlet plane
};

/// The stream at the inlet plane, in SI.
struct InflowState {
  double volume_fraction = 0.018;            ///< inflow.volume_fraction [-]
  double speed_ms = 0.63;                    ///< inflow.speed: mean downward speed [m/s]
  double alpha = 0.8;                        ///< inflow.alpha = T_zz / T_inplane [-]
  double temperature_inplane_m2s2 = 0.0045;  ///< T_xx = T_yy [m^2/s^2]
  double temperature_3d_m2s2 = 0.0042;       ///< (2 + alpha)/3 T_inplane [m^2/s^2]
};

/// [cell] and [wedge]'s height, half_angle_deg and apex_x, checked against each other (the wedge
/// 1 sigma inside the cell, the inlet 2 sigma above the tip, a gap of more than one diameter).
CellGeometry parse_cell_geometry(Config& cfg);
/// [inflow]'s volume_fraction, speed, alpha and one of temperature_inplane / temperature_3d;
/// mach > 0 replaces that temperature by the one of this Mach number at the speed.
/// `pair_restitution` is the grains' e, for the dense sound speed that `mach` uses: c = sqrt(T)
/// f(nu, e) of the Jenkins-Richman equation of state (grains::sound_speed_factor).
InflowState parse_inflow_state(Section in, double pair_restitution);

}  // namespace granshock::wedge
