# Grain-level physics shared by every method: the contact law, the effective restitution of rough
# spheres, and kinetic theory (one g0, equations of state, Enskog rates, transport coefficients).
add_library(granshock_grains kinetic_theory.cpp contact_law.cpp effective_restitution.cpp)
target_link_libraries(granshock_grains PUBLIC granshock_core)
