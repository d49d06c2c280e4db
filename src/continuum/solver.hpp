// SPDX-License-Identifier: MIT
/// @file The 2-D granular Navier-Stokes solver core: conservative variables (mass
/// density, momentum, total energy) of smooth inelastic spheres on a uniform Cartesian grid, two
/// ghost layers per side. The residual (`rhs`) composes one method per file: reconstruction.hpp
/// (MUSCL-minmod), riemann.hpp (HLLE, HLLC, central), viscous.hpp (stress and heat flux),
/// immersed_wall.hpp (the wedge: mirror faces, heat sink, slip readings), sources.hpp (gravity,
/// cooling), with eos.hpp's equation of state; each file states its method and references.
/// Time stepping here: SSP-RK2 (or the paper's forward Euler) with cooling integrated exactly per
/// cell; the implicit steady path is implicit.hpp. The `continuum` command is
/// src/drivers/continuum_run.
///
/// Boundaries per side: periodic, outflow (zero gradient), reflecting wall, thermal wall
/// (no-slip, isothermal), inflow (fixed state or profile) or exchange (MPI slabs); OpenMP over
/// rows.
///
/// REFERENCES
/// - E. F. Toro, Riemann Solvers and Numerical Methods for Fluid Dynamics (2009): MUSCL, SSP-RK2,
///   the exact Riemann solver of `exact_riemann` (ch. 4).
/// - S. Gottlieb, C.-W. Shu & E. Tadmor, SIAM Rev. 43, 89 (2001): SSP-RK2.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "grains/kinetic_theory.hpp"
#include "continuum/eos.hpp"
#include "continuum/immersed_wall.hpp"
#include "continuum/plates.hpp"
#include "continuum/state.hpp"

namespace granshock::continuum {

/// periodic; outflow (zero gradient); wall (reflecting, free slip, adiabatic); inflow (a fixed
/// state); thermal_wall (impermeable, no slip at the wall velocity and isothermal at the wall
/// temperature, both imposed at the face through the ghost cells: `wall_state[side]`, whose n is
/// unused); exchange: ghost rows that belong to a neighbouring subdomain (the implicit solver's
/// MPI slabs, y sides only): filled from outside with `set_cons`, never by the solver.
enum class Boundary { periodic, outflow, wall, inflow, thermal_wall, exchange };

struct SolverSpec {
  int nx = 100, ny = 1;
  double x0 = 0, y0 = 0, dx = 1, dy = 1;  ///< lower-left corner and cell size [sigma]
  double restitution = 1.0, mass = 1.0, diameter = 1.0;
  grains::RadialDistribution g0 = grains::RadialDistribution::carnahan_starling;
  bool transport_b = false;  ///< Garzo-Dufty (set B) instead of set A
  /// OpenMP threads of the row loops, chosen by the driver (0: OpenMP's default, i.e.
  /// OMP_NUM_THREADS or the cores). The solver never changes the process's thread count, and the
  /// result does not depend on it.
  int threads = 0;
  bool viscous = true;  ///< viscous and heat fluxes (false: granular Euler)
  bool cooling = true;
  double gx = 0, gy = 0;  ///< gravity [sigma/tau^2]
  double cfl = 0.4;
  /// muscl_hlle: MUSCL-minmod + HLLE + SSP-RK2 (the robust default). paper: the paper's method,
  /// second-order central differences of the fluxes (no limiter, no upwinding) and forward Euler;
  /// it has no numerical dissipation, so it is stable only where the physical viscosity damps the
  /// grid scale (cell Reynolds number of order 1); elsewhere it diverges and the run says where.
  enum class Scheme { muscl_hlle, paper };
  Scheme scheme = Scheme::muscl_hlle;
  /// The Riemann flux of muscl_hlle: HLLE (two waves, robust; it diffuses contact and shear waves:
  /// in the Couette test its physical shear stress is uniform only to 1.8e-5) or HLLC (three
  /// waves: the contact and shear wave kept; uniform to 2e-13).
  enum class Riemann { hlle, hllc };
  Riemann riemann = Riemann::hlle;
  std::array<Boundary, 4> bc{Boundary::periodic, Boundary::periodic, Boundary::periodic,
                             Boundary::periodic};  ///< -x, +x, -y, +y
  std::array<Primitive, 4> inflow{};               ///< state for inflow boundaries
  /// A profile inflow: per column (y sides, nx states) or per row (x sides, ny states); where a
  /// side's vector is non-empty it replaces the uniform `inflow` state (corner ghosts take the
  /// nearest entry).
  std::array<std::vector<Primitive>, 4> inflow_profile{};
  std::array<Primitive, 4> wall_state{};  ///< velocity and temperature of thermal walls
  /// Immersed solid (the wedge): signed distance to its surface (< 0 inside) and the outward unit
  /// normal at a point. Cells whose centre is inside are solid; faces between fluid and solid
  /// cells are impermeable, free-slip and adiabatic walls along the solid's true normal (the
  /// fluid state against its mirror image). Empty: no solid.
  std::function<double(double, double)> solid_distance;
  std::function<std::pair<double, double>(double, double)> solid_normal;
  /// Tangential condition on the immersed solid's surface (docs/theory.md 5.2; viscous runs only).
  /// t is the surface tangent pointing downstream (t_y < 0), n the normal into the fluid; the
  /// fluid receives the traction -tau_tn t per unit surface, on faces the flow runs along
  /// (|n_x| > 0.1; a horizontal face such as the base in the lee stays free-slip):
  /// free: tau_tn = 0 (free slip);
  /// A: "tangential to normal strain-rate ratio" d u_t/dn = slip_ratio * d u_n/dn, so
  ///    tau_tn = eta * slip_ratio * d u_n/dn, with d u_n/dn = u_n / d at the fluid cell (d its
  ///    distance from the surface, at least half a cell);
  /// B: Coulomb-like tau_tn = slip_ratio * p * sign(u_t) (smoothed below 1 % of sqrt(T/m));
  /// C: Navier slip u_t = l d u_t/dn, tau_tn = eta u_t / l, l = slip_length (0: the mean free
  ///    path 1 / (sqrt(2) pi n sigma^2 g0) of the fluid cell);
  /// kinetic: the stress and the heat flux of a flat wall with the coefficients `wall`
  ///    (immersed_wall.hpp kinetic_wall, docs/theory.md 5.4) on every face, the base included;
  ///    its heat flux replaces the C_w law.
  using Slip = WallSlip;
  Slip slip = Slip::free;
  double slip_ratio = 1.0, slip_length = 0.0;
  WallCoefficients wall;
  /// The thin cell's glass plates (plates.hpp, docs/theory.md 3.5): off by default (the paper's 2-D
  /// model).
  PlateSpec plates;
  /// Wall heat flux into the solid, C_w n T^{3/2} / sqrt(m) per unit surface (docs/theory.md 5.2);
  /// 0: adiabatic.
  double wall_heat_coefficient = 0.0;
  /// Below this number density the transport coefficients are scaled by (n / n_vacuum)^2: where
  /// the mean free path exceeds the grid the continuum fluxes are meaningless, and their explicit
  /// time-step limit (diffusivity ~ 1/n) would stall the run in the near-vacuum wake. 0: off.
  double vacuum_density = 0.0;
  /// A run-away guard: a fluid cell whose specific energy E / rho exceeds this is reported by
  /// `find_runaway` (a state the inflow and gravity cannot supply; the wedge run sets 1000 times
  /// their supply): the explicit path stops at once, the implicit one when it persists for
  /// `ImplicitOptions::runaway_steps` pseudo steps (its pseudo-time transients are not physical
  /// states). 0: no limit.
  double energy_limit = 0.0;
  /// ... checked only where the number density is at least this: a near-vacuum wake cell's energy
  /// per mass means nothing (its transient temperature can be huge while it holds no mass).
  double energy_check_density = 0.0;
};

class Solver {
 public:
  explicit Solver(SolverSpec spec);
  void set(int i, int j, const Primitive& p);
  Primitive get(int i, int j) const;
  bool solid(int i, int j) const { return solid_[idx(i, j)] != 0; }
  double xc(int i) const { return spec_.x0 + (i + 0.5) * spec_.dx; }
  double yc(int j) const { return spec_.y0 + (j + 0.5) * spec_.dy; }
  /// Advance by one time step (CFL and diffusion limited, at most `dt_max`); returns the step.
  double step(double dt_max);
  /// Advance to time t.
  void run_until(double t);
  double time() const { return time_; }
  /// Totals over the interior: mass, x and y momentum, total energy (per unit depth).
  std::array<double, 4> totals() const;
  /// The plates' sources summed over the fluid cells at the current state (per unit depth): the
  /// force, the rate of change of the energy, and the drag's work (zero when the plates are off).
  PlateRates plate_totals() const;
  std::uint64_t positivity_fixes() const { return fixes_; }
  /// Positivity fallbacks in one interior cell (summed over both RK stages and all steps).
  std::uint64_t positivity_fixes_at(int i, int j) const {
    return fix_cell_.empty() ? 0 : fix_cell_[idx(i, j)];
  }
  /// The equation of state p = n T [1 + 2(1+e) nu g0] and its adiabatic sound speed (docs/theory.md
  /// 4).
  double pressure(double n, double T) const;
  double sound_speed(double n, double T) const;
  /// The sound speed a state's waves travel at: the 3-D one above, or between the plates with
  /// the slab's collisions that of in-plane compressions (eos.hpp)
  double sound_speed(const Primitive& p) const;
  /// Mass flux through each interior row (sum of rho v dx over fluid cells), for steady state.
  std::vector<double> row_mass_flux() const;
  /// The OpenMP threads its loops use (spec().threads, or OpenMP's default for 0).
  int threads() const;
  const SolverSpec& spec() const { return spec_; }

  // ---- the steady-state interface (src/continuum/implicit.*): the same discretisation as a
  // residual of the conservative state, cell by cell; cells (i, j) with -2 <= i < nx + 2 and
  // -2 <= j < ny + 2 (ghosts included).
  using Cons = continuum::Cons;  ///< rho, rho u, rho v, E (per unit area, reduced units)
  Cons cons(int i, int j) const { return U_[idx(i, j)]; }
  void set_cons(int i, int j, const Cons& c) { U_[idx(i, j)] = c; }
  Cons to_cons(const Primitive& p) const;
  Primitive to_prim(const Cons& c) const;
  /// dU/dt of every interior cell of the current state (ghosts filled first, except exchange
  /// rows): the fluxes, gravity and, unlike `step`'s split exact integration, the collisional
  /// cooling as a source. `first_order`: piecewise-constant reconstruction (the implicit
  /// solver's Jacobian). Solid cells get 0. Read with `rate(i, j)`.
  void evaluate_rates(bool first_order);
  const Cons& rate(int i, int j) const { return R_[idx(i, j)]; }
  /// The explicit stability rate of one cell, 1 / (largest stable explicit time step there):
  /// (|u| + c) / dx + (|v| + c) / dy + 2 D (1/dx^2 + 1/dy^2), D the largest diffusivity.
  double stiffness(int i, int j) const;
  /// A one-line description of the first interior fluid cell whose state is not finite and
  /// positive, or whose rate is not finite (after `evaluate_rates`); empty if none.
  std::string find_nonfinite(bool check_rates, const std::vector<Cons>* stage = nullptr) const;
  /// The same for the first cell (of at least `energy_check_density`) whose specific energy exceeds
  /// `SolverSpec::energy_limit`; empty if none or no limit.
  std::string find_runaway() const;
  /// The transport coefficients at one state (set A or B of the spec).
  grains::Transport transport_at(const Primitive& p) const;
  /// The pair collisions' cooling power per volume: the closure's, times the slab's factor
  /// between the plates (thin_cell.hpp)
  /// (of cell k's state p: its plate cache entry is used when it holds that state)
  double pair_cooling(const Primitive& p, std::size_t k) const;
  /// With the plates on: the pair collisions' rate of change of E_z, and its relaxation rate
  std::pair<double, double> pair_z_rate(const Primitive& q) const;

 private:
  void fill_ghosts(std::vector<Cons>& U) const;
  void rhs(const std::vector<Cons>& U, std::vector<Cons>& R, double& max_speed, double& max_diff,
           bool first_order = false) const;
  /// The flux through the face between cells a (left/below) and b along dir (0: x, 1: y), from
  /// the primitive states P; aa and bb are the next cells outward (the limited slopes), a_lo ..
  /// b_hi the cells beside a and b across the face (tangential derivatives), h_t their spacing.
  /// Positive toward b. max_speed and max_diff take the face's wave speed and diffusivity.
  Cons face_flux(const std::vector<Primitive>& P, std::size_t aa, std::size_t a, std::size_t b,
                 std::size_t bb, int dir, std::size_t a_lo, std::size_t a_hi, std::size_t b_lo,
                 std::size_t b_hi, double h_t, bool first_order, double& max_speed,
                 double& max_diff) const;
  /// Centre of the cell at index k of the ghost layout.
  std::pair<double, double> centre_of(std::size_t k) const {
    return {xc(static_cast<int>(k % (spec_.nx + 4)) - 2),
            yc(static_cast<int>(k / (spec_.nx + 4)) - 2)};
  }
  void check_finite_rates(const std::vector<Cons>* stage = nullptr) const;
  std::size_t idx(int i, int j) const {
    return static_cast<std::size_t>(j + 2) * (spec_.nx + 4) + (i + 2);
  }

  SolverSpec spec_;
  Eos eos_;
  std::vector<Cons> U_, U1_, R_;
  mutable std::vector<Primitive> prim_;  // rhs workspace: primitive states
  mutable std::vector<Cons> yflux_;      // rhs workspace: fluxes through the y faces
  mutable std::vector<std::pair<double, double>> cell_eos_;  // rhs workspace: each cell's p and c
  mutable bool cell_eos_valid_ = false;  // cell_eos_ holds the current residual's cells
  /// The plate terms of each cell at the state they were last computed for (rhs reuses them
  /// while the state is bit for bit the same).
  struct PlateCache {
    Primitive key;
    bool valid = false;
    Cons rate{};
    double diffusivity = 0;
    double cooling_factor = 1;  ///< the slab's pair cooling factor (thin_cell.hpp) at `key`
  };
  mutable std::vector<PlateCache> plate_cache_;
  std::vector<std::uint8_t> solid_;
  std::vector<std::uint8_t> thermal_;  ///< side + 1 for ghost cells of thermal walls, else 0
  double time_ = 0;
  std::uint64_t fixes_ = 0;
  std::vector<std::uint64_t>
      fix_cell_;  ///< per cell (ghost layout), allocated at the first fallback
};

/// The state of `from` carried onto `to` (another grid of the same domain): bilinear in the
/// primitive variables between the fluid cells of `from` around each fluid cell of `to` (solid
/// neighbours left out and the weights renormalised; a cell with none keeps its state). The
/// first guess of grid sequencing: a coarse steady state starts the finer solve.
void interpolate_state(const Solver& from, Solver& to);

/// Exact solution of the 1-D Riemann problem for an ideal gas with ratio gamma (Toro ch. 4):
/// density, velocity and pressure at x/t = s for left state (rl, ul, pl) and right (rr, ur, pr).
std::array<double, 3> exact_riemann(double rl, double ul, double pl, double rr, double ur,
                                    double pr, double gamma, double s);

}  // namespace granshock::continuum
