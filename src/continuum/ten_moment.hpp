// SPDX-License-Identifier: MIT
/// @file The anisotropic-Gaussian (10-moment) granular continuum (docs/theory.md 12): density,
/// in-plane momentum and the pressure tensor P_xx, P_xy, P_yy plus the out-of-plane P_zz of a
/// thin cell (a 3-D velocity with zero mean across the gap), carried in 2-D. Where the Knudsen
/// number is near 1 (the paper's free stream) the temperature is a tensor that a one-temperature
/// Navier-Stokes model cannot carry: a collisionless drifting Gaussian falling under gravity keeps
/// T_yy u_y^2 constant, which this model holds exactly in the continuum limit.
///
/// Per cell, conservative: rho, rho u, rho v, E_xx = rho u^2 + P_xx, E_xy = rho u v + P_xy,
/// E_yy = rho v^2 + P_yy, E_zz = P_zz. The Gaussian closure has no heat flux; the fluxes are
///   F_k(rho) = rho u_k, F_k(rho u_i) = rho u_i u_k + P_ik + p_c delta_ik,
///   F_k(E_ij) = rho u_i u_j u_k + u_i P_jk + u_j P_ik + u_k P_ij + p_c (u_i delta_jk + u_j
///   delta_ik), F_k(E_zz) = u_k P_zz,
/// with the dense gas's collisional pressure p_c = 2 (1 + e) nu g0 n T (T = tr P / 3n), so that the
/// trace is the Navier-Stokes (Euler) energy equation. Collisions (a local source, integrated
/// exactly per cell in each step, after the fluxes):
/// - inelastic loss: every P_ij scaled alike, dP_ij/dt = -zeta P_ij with Haff's
///   zeta = (4/3) sqrt(pi) (1 - e^2) g0 n sigma^2 sqrt(T/m) (the drag term of the inelastic BGK
///   model; its trace is the closure's cooling);
/// - isotropisation: dP'_ij/dt = -r P'_ij of the deviator P' = P - p I (P_zz included), the
///   BGK rate r = p/eta = (4/5) omega of the Enskog collision frequency
///   omega = 4 sqrt(pi) n sigma^2 g0 sqrt(T/m), times `rate_factor` (the thin cell's h/(2 sigma));
/// - with plates: T_zz cooled by the plate collisions, dT_zz/dt = -(1 - e_p^2) 2 sqrt(2/pi)
///   T_zz^{3/2} / (sqrt(m) (gap - sigma)).
/// Optional regularised heat flux: F_k(E_ij) -= kappa_t d(P_ij / rho)/dx_k rho-weighted, with
/// kappa_t = (2/3) kappa = (5/2) eta / m (its trace is Fourier's law with the dilute conductivity).
///
/// Numerics: HLL with the Gaussian's wave speeds u_n +- sqrt(3 (P_nn + 2 p_c) / rho), MUSCL-minmod
/// in the primitive variables (first order where a reconstructed face state is not realizable),
/// SSP-RK2. Realizability (rho > 0, P_xx > 0, P_yy > 0, P_xx P_yy > P_xy^2, P_zz > 0) is checked
/// after every stage: a step that breaks it anywhere is cut, counted per cell, and repeated with
/// the faces around that cell first order (HLL's realizable scheme), then at half the time step;
/// after 12 cuts the run stops naming the cell. An immersed solid's faces take
/// the fluid state against its mirror image about the surface's normal (velocity and tensor
/// reflected: a specular wall), the normal components scaled by the wall's restitution e_w
/// (u_n -> -e_w u_n, P_nn -> e_w^2 P_nn: the reflected half of a wall of restitution e_w).
///
/// REFERENCES
/// - C. D. Levermore, J. Stat. Phys. 83, 1021 (1996): the Gaussian (10-moment) closure.
/// - J. J. Brey, J. W. Dufty & A. Santos, J. Stat. Phys. 97, 281 (1999): the inelastic BGK model
///   (the drag term of the cooling, the relaxation at the elastic gas's rate).
/// - C. Berthon, SIAM J. Numer. Anal. 44, 1599 (2006): realizability of HLL-type schemes for the
///   10-moment system.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace granshock::continuum::ten_moment {

/// The primitive state: mass density, velocity, the kinetic pressure tensor (reduced units).
struct Prim {
  double rho = 1, u = 0, v = 0, pxx = 1, pxy = 0, pyy = 1, pzz = 1;
  double tr() const { return pxx + pyy + pzz; }
};
constexpr int kVars = 7;
using Cons = std::array<double, kVars>;  ///< rho, rho u, rho v, E_xx, E_xy, E_yy, E_zz

Cons to_cons(const Prim& p);
Prim to_prim(const Cons& c);
/// rho > 0, the in-plane tensor positive definite and P_zz > 0, all finite.
bool realizable(const Prim& p);

enum class Bc { periodic, outflow, wall, inflow };

struct Spec {
  int nx = 100, ny = 1;
  double x0 = 0, y0 = 0, dx = 1, dy = 1;  ///< lower-left corner and cell size [sigma]
  double mass = 1.0, diameter = 1.0, restitution = 1.0;
  double gx = 0, gy = 0;  ///< gravity [sigma/tau^2]
  double cfl = 0.4;
  bool collisions = true;    ///< the isotropisation and the inelastic loss
  bool dense = true;         ///< the collisional pressure p_c and Carnahan-Starling's g0
  double rate_factor = 1.0;  ///< on the collision rate (the thin cell: h / (2 sigma))
  bool heat_flux = false;    ///< the regularised heat flux
  /// Below this mass density the heat flux's conductivity is scaled by (rho / it)^2: where the
  /// mean free path exceeds the grid a diffusive flux means nothing, and its explicit limit
  /// (diffusivity ~ 1 / rho) would stall the run in the near-vacuum wake (as the Navier-Stokes
  /// solver's vacuum_density). 0: off.
  double transport_vacuum_density = 0.0;
  bool second_order = true;  ///< MUSCL (else first order)
  double plate_gap = 0;      ///< > 0: plates this far apart [sigma] cool T_zz
  double plate_restitution = 1.0;
  double wall_restitution = 1.0;  ///< the immersed solid's normal restitution e_w
  /// The dual tensor's switch: in a cell that expands (div u >= 0) and whose thermal part is
  /// below this share of its energy (tr P / (rho |u|^2 + tr P)), P comes from the tensor's own
  /// (non-conservative) equation instead of E - rho u u, whose truncation error at Mach ~10 is
  /// that of rho u u, far larger than P (docs/theory.md 12). 0: always conservative.
  double dual_threshold = 0.05;
  /// Below this mass density a cell is vacuum (the wake behind the base): its tensor, stretched
  /// towards rank one by the collisionless expansion, is made isotropic (trace kept) after each
  /// stage, counted in `vacuum_isotropised`. 0: never.
  double vacuum_density = 0.0;
  std::array<Bc, 4> bc{Bc::periodic, Bc::periodic, Bc::periodic, Bc::periodic};  ///< -x +x -y +y
  std::array<Prim, 4> inflow{};
  /// Immersed solid: signed distance (< 0 inside) and outward unit normal; empty: none.
  std::function<double(double, double)> solid_distance;
  std::function<std::pair<double, double>(double, double)> solid_normal;
};

class Solver {
 public:
  /// The pressure tensor carried by its own equation: P_xx, P_xy, P_yy, P_zz.
  using Tensor = std::array<double, 4>;
  explicit Solver(Spec spec);
  void set(int i, int j, const Prim& p);
  Prim get(int i, int j) const;
  bool solid(int i, int j) const { return solid_[idx(i, j)] != 0; }
  double xc(int i) const { return spec_.x0 + (i + 0.5) * spec_.dx; }
  double yc(int j) const { return spec_.y0 + (j + 0.5) * spec_.dy; }
  /// One SSP-RK2 step of at most dt_max (CFL-limited), cut as often as realizability needs;
  /// returns the step taken. SimulationError naming the cell after 12 cuts of one step.
  double step(double dt_max);
  void run_until(double t);
  double time() const { return time_; }
  /// Totals over the fluid cells (per unit depth): mass, x and y momentum, trace energy
  /// (E_xx + E_yy + E_zz) / 2.
  std::array<double, 4> totals() const;
  std::uint64_t cuts() const { return cuts_; }
  /// Cell-stages in which a vacuum cell's tensor was made isotropic (Spec::vacuum_density).
  std::uint64_t vacuum_isotropised() const { return vacuum_fixes_; }
  /// The cuts a cell caused (the first non-realizable cell of each cut step).
  std::uint64_t cuts_at(int i, int j) const { return cut_cell_[idx(i, j)]; }
  /// The collision terms of one cell over dt, exactly (what `step` applies after the fluxes).
  Prim collide(const Prim& p, double dt) const;
  /// Enskog's collision frequency omega of a state, times rate_factor [1/tau].
  double collision_rate(const Prim& p) const;
  /// The dense gas's collisional pressure of a state.
  double collisional_pressure(const Prim& p) const;
  /// Mass flux through each interior row (sum of rho v dx over fluid cells).
  std::vector<double> row_mass_flux() const;
  const Spec& spec() const { return spec_; }

 private:
  std::size_t idx(int i, int j) const {
    return static_cast<std::size_t>(j + 2) * (spec_.nx + 4) + (i + 2);
  }
  /// The ghosts of a primitive state by the sides' conditions.
  void fill_ghosts(std::vector<Prim>& P) const;
  /// The primitive state of every cell: density and velocity from U, the tensor from A; ghosts
  /// filled, solid cells a placeholder.
  std::vector<Prim> prims(const std::vector<Cons>& U, const std::vector<Tensor>& A) const;
  void rhs(const std::vector<Cons>& U, const std::vector<Tensor>& A, std::vector<Cons>& R,
           std::vector<Tensor>& RA) const;
  /// Per cell: the conservative tensor where it is trusted (else the carried one, and E made
  /// consistent with it); the carried tensor set to the chosen one.
  void select_tensor(std::vector<Cons>& U, std::vector<Tensor>& A) const;
  /// div u of cell k (central differences of the cell velocities; solid neighbours: the cell's
  /// own).
  double divergence(const std::vector<Prim>& P, int i, int j) const;
  /// The HLL flux through the face between cells a and b (aa, bb the next ones outward) along
  /// dir (0: x, 1: y), positive toward b; the face states it used (reconstructed or mirrored)
  /// into face_l / face_r when given.
  Cons face_flux(const std::vector<Prim>& P, std::size_t aa, std::size_t a, std::size_t b,
                 std::size_t bb, int dir, Prim* face_l = nullptr, Prim* face_r = nullptr) const;
  double max_rate(const std::vector<Cons>& U, const std::vector<Tensor>& A) const;
  /// -1 if every fluid cell of U is realizable, else its index.
  long first_unrealizable(const std::vector<Cons>& U, const std::vector<Tensor>& A) const;

  Spec spec_;
  std::vector<Cons> U_, U1_, R_;
  std::vector<Tensor> A_, A1_, RA_;
  std::vector<std::uint8_t> solid_;
  std::vector<std::uint8_t> first_order_;  ///< cells whose faces are first order in this step
  std::vector<std::uint64_t> cut_cell_;
  double time_ = 0;
  std::uint64_t cuts_ = 0;
  std::uint64_t vacuum_fixes_ = 0;
  /// Vacuum cells of U/A made isotropic; returns how many.
  std::uint64_t isotropise_vacuum(std::vector<Cons>& U, std::vector<Tensor>& A) const;
};

}  // namespace granshock::continuum::ten_moment
