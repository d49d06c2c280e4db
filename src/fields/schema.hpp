// SPDX-License-Identifier: MIT
/// @file The fields schema shared by the MD, the continuum and tracking (docs/formats.md): every
/// field a fields.h5 may hold, with its unit, label and definition, in one table. Writers take
/// names and units from here, readers the list of names, and write_fields the `long_name` and
/// `description` attributes.
#pragma once
#include <array>
#include <string_view>

namespace granshock::fields {

/// name, units (UDUNITS-readable, except granshock's length unit "sigma"), long_name (a short
/// label, as xarray and ParaView print it on an axis) and description (the definition).
struct FieldInfo {
  std::string_view name, units, long_name, description;
};

/// The first kAccumulated entries are, in order, what Accumulator::finalize computes.
inline constexpr std::array<FieldInfo, 23> kSchema{{
    {"volume_fraction", "1", "volume fraction",
     "solid volume fraction n pi sigma^3 / 6 (three-dimensional, over the gap)"},
    {"area_fraction", "1", "area fraction",
     "area fraction of the grains' discs in the plane of the cell"},
    {"ux", "m/s", "u_x", "mean velocity across the cell (x)"},
    {"uy", "m/s", "u_y", "mean velocity along the cell, up (y)"},
    {"uz", "m/s", "u_z", "mean velocity across the gap (z)"},
    {"T_xx", "m^2/s^2", "T_xx", "kinetic temperature per unit mass, xx component"},
    {"T_yy", "m^2/s^2", "T_yy", "kinetic temperature per unit mass, yy component"},
    {"T_zz", "m^2/s^2", "T_zz", "kinetic temperature per unit mass, zz component (across the gap)"},
    {"T_inplane", "m^2/s^2", "in-plane T", "in-plane temperature (T_xx + T_yy) / 2"},
    {"T", "m^2/s^2", "granular temperature", "granular temperature (T_xx + T_yy + T_zz) / 3"},
    {"pressure_kinetic", "Pa", "kinetic pressure", "kinetic pressure n m T"},
    {"pressure_collisional", "Pa", "collisional pressure",
     "collisional pressure (the collisions' virial per volume and time)"},
    {"sound_speed", "m/s", "sound speed",
     "sound speed of the dense (Jenkins-Richman) equation of state"},
    {"sound_speed_ideal", "m/s", "ideal-gas sound speed", "ideal-gas sound speed (5 T / 3)^(1/2)"},
    {"mach", "1", "Mach number", "Mach number |u| / sound_speed"},
    {"mach_ideal", "1", "ideal-gas Mach number", "Mach number |u| / sound_speed_ideal"},
    {"mean_free_path", "sigma", "mean free path",
     "Enskog mean free path 1 / (2^(1/2) pi n sigma^2 g0)"},
    {"collision_time", "s", "collision time", "Enskog mean time between collisions of a grain"},
    {"kn_gradient", "1", "gradient Knudsen number",
     "gradient Knudsen number: mean free path x |grad nu| / nu"},
    {"kn_strain", "1", "strain Knudsen number", "strain Knudsen number: collision time x |grad u|"},
    {"ns_stress_ratio", "1", "NS stress / pressure",
     "Navier-Stokes deviatoric stress over pressure (transport set A)"},
    {"solid", "1", "solid", "1 inside the wedge (solid), 0 in the gas"},
    {"T_xy", "m^2/s^2", "T_xy",
     "kinetic temperature per unit mass, xy component (ten-moment continuum)"},
}};
inline constexpr int kAccumulated = 16;

/// The schema's entry for `name` (a `<field>_stderr` name gives its field's), or nullptr.
constexpr const FieldInfo* field_info(std::string_view name) {
  if (name.size() > 7 && name.substr(name.size() - 7) == "_stderr")
    name = name.substr(0, name.size() - 7);
  for (const auto& f : kSchema)
    if (f.name == name) return &f;
  return nullptr;
}

}  // namespace granshock::fields
