// SPDX-License-Identifier: MIT
/// @file Direct simulation Monte Carlo of the inelastic Enskog-Boltzmann equation for rough
/// spheres (docs/theory.md 11).
///
/// Simulated particles carry 3-D position, velocity and spin; each stands for `weight` grains.
/// A time step is (1) free flight under gravity, with every wall, plate and wedge contact inside
/// the step resolved exactly by the MD's obstacles and Walton's wall operator (md/geometry.hpp,
/// grains/contact_law.hpp), open faces removing what crosses them; (2) the particles binned into
/// collision cells; (3) in each cell, Bird's no-time-counter selection: M = N(N-1)/2 w chi pi
/// sigma^2 g_max dt / V candidate pairs, each accepted with probability |g| / g_max (g = v_i -
/// v_j), an accepted pair given a contact direction k with density |g.k| / pi on the hemisphere g.k
/// < 0 (together the hard-sphere kernel Theta(-g.k)(-g.k) sigma^2), and then collided by the MD's
/// own pair operator (`grains::collide_pair`: the same e, mu, beta0 and e(v) laws). chi = g0(nu) of
/// the cell's volume fraction (Carnahan-Starling) is Enskog's collision factor: with it the
/// collision rate, the cooling rate and the collisional virial are Enskog's; without (`enskog =
/// false`) the equation is Boltzmann's. Between plates (z not periodic, walls at the z faces, as in
/// the thin cell) the centres live in a slab of depth gap - sigma: the partner density is N w / (A
/// (gap - sigma)) and a contact direction k is possible only if the partner's centre r_i - sigma k
/// lies in the slab (candidates with k outside are rejected). This restriction of the collision
/// geometry, not an empirical factor, is what lowers the thin cell's collision rate below the 3-D
/// Enskog rate of its density (the MD measures 0.81; docs/theory.md 11). Repeated collisions are
/// prohibited: two particles whose last collision was with each other do not collide again until
/// one of them has met another (hard spheres separate after colliding; in cells holding a few
/// particles a fast pair would otherwise collide several times in one step, and the rate grew with
/// the cell count). The collisional transfer of momentum and energy across the contact distance
/// (the part of the dense gas's pressure and transport that point particles lack) is off in this
/// class's default spec (the wedge driver's `dsmc.position_shift` defaults to on): without it the
/// equation of state and the collision rate are Enskog's, the transfer is not.
/// `position_shift` adds it in the manner of Alexander, Garcia & Alder's consistent Boltzmann
/// algorithm: after a collision with contact direction k (from j to i) and impulse J on i, i
/// moves by +a k and j by -a k. Carrying their momenta p_i', p_j' that far adds a k (p_i' - p_j')
/// to the first moment sum p r, whose trace is a m e |g.k| for relative normal speed |g.k|; the
/// Enskog collision transfers sigma k . J = sigma (m/2)(1 + e)|g.k|: equal for
/// a = sigma (1 + e) / (2 e) (sigma for elastic spheres, CBA's value). The traceless remainder
/// vanishes for an isotropic distribution of relative velocities (docs/theory.md 11). In a slab
/// the z component is reflected into the slab of centres; a displacement that would cross a
/// closed face or enter an obstacle is skipped for both particles (counted).
///
/// REFERENCES
/// - G. A. Bird, Molecular Gas Dynamics and the Direct Simulation of Gas Flows (Oxford, 1994):
///   the no-time-counter scheme.
/// - F. J. Alexander, A. L. Garcia & B. J. Alder, Phys. Rev. Lett. 74, 5212 (1995): the
///   consistent Boltzmann algorithm (the displacement after a collision).
/// - J. M. Montanero & A. Santos, Phys. Rev. E 54, 438 (1996): Monte Carlo of the Enskog
///   equation for inelastic hard spheres (chi in the selection).
/// - J. J. Brey, M. J. Ruiz-Montero & D. Cubero, Phys. Rev. E 54, 3664 (1996): DSMC of the
///   homogeneous cooling state (the test of tests/dsmc_test.cpp).
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "core/vec3.hpp"
#include "md/engine.hpp"
#include "md/prism.hpp"

namespace granshock::dsmc {

struct DsmcSpec {
  md::SystemSpec system;  ///< box, periodicity, open faces, gravity, pair law, obstacles (the MD's)
  double weight = 1.0;    ///< grains per simulated particle (F_N)
  std::array<int, 3> cells{1, 1, 1};  ///< collision cells per dimension
  double dt = 0.01;                   ///< time step [tau]
  bool enskog = true;  ///< the Enskog factor chi = g0(nu); false: the Boltzmann equation
  /// OpenMP threads of a step, chosen by the driver (0: OpenMP's default); the DSMC never
  /// changes the process's thread count, and the result does not depend on it.
  int threads = 0;
  /// The collisional transfer (dsmc.hpp's file comment): after each pair collision the two
  /// particles are displaced by +-a k, a = sigma (1 + e) / (2 e), so that the momentum they carry
  /// over that distance is on average the Enskog collisional virial sigma k . J. Needs e >= 0.5.
  bool position_shift = false;
  std::uint64_t seed = 1;
};

struct DsmcStats {
  std::uint64_t steps = 0, candidates = 0, pair_collisions = 0, wall_collisions = 0, removed = 0,
                inserted = 0;
  double dissipated = 0;  ///< energy lost in collisions, per grain units (weight included)
  double virial = 0;  ///< sum of sigma k . J over collisions (weight included) [m sigma^2 / tau]
  double virial_time = 0;  ///< time over which the virial was summed [tau]
  double removed_energy = 0,
         inserted_energy = 0;  ///< mechanical energy carried out / in (weight included;
                               ///< the initial particles count as inserted)
  double mean_per_cell = 0;    ///< simulated particles per occupied collision cell, last step
};

/// Everything a step depends on, for checkpoints: restoring it continues the run bit for bit.
struct DsmcState {
  double time = 0;
  std::vector<md::ParticleState> particles;
  std::vector<std::uint64_t> last;       ///< each particle's last collision partner's id
  std::vector<double> g_max, remainder;  ///< per cell
  DsmcStats stats;
  // the diagnostics, so that a resumed run reports the whole run's
  double wall_impulse = 0;
  std::uint64_t shifts_skipped = 0, steps_on_threads = 0;
};

class Dsmc {
 public:
  Dsmc(DsmcSpec spec, const std::vector<md::ParticleState>& particles, double time = 0.0);
  /// One time step of spec.dt: free flight with walls, then collisions.
  void step();
  /// Add a particle at time() (its state as given); returns false, adding nothing, if it is
  /// outside the box or inside an obstacle.
  bool insert(const md::ParticleState& p);
  /// Insert a particle that crossed the inlet a time `flight` ago (within the last step): insert
  /// it at the inlet and fly it for `flight` at once (walls included), so that it is where it
  /// would be now. Returns false if it could not be inserted.
  bool inject(const md::ParticleState& p, double flight);
  /// Called for every pair collision with both positions and the virial sigma k . J (weight
  /// included).
  using PairObserver = std::function<void(const Vec3& ri, const Vec3& rj, double virial)>;
  void set_pair_observer(PairObserver f) { observer_ = std::move(f); }
  double time() const { return time_; }
  std::size_t count() const { return r_.size(); }
  const std::vector<Vec3>& positions() const { return r_; }
  const std::vector<Vec3>& velocities() const { return v_; }
  const std::vector<Vec3>& spins() const { return w_; }
  const std::vector<std::uint64_t>& ids() const { return id_; }
  const DsmcSpec& spec() const { return spec_; }
  DsmcState state() const;
  /// Replace the particles, time, cell memories and counters by a checkpoint's (IoError if its
  /// cell count is not this spec's).
  void restore(const DsmcState& s);
  const DsmcStats& stats() const { return stats_; }
  /// Translational plus rotational plus potential energy of the grains (weight included).
  double mechanical_energy() const;
  /// The fraction of each collision cell outside the obstacles (1 without obstacles).
  const std::vector<double>& fluid_fraction() const { return fluid_; }
  /// Pair collision rates need at least two particles per cell: the mean over occupied cells.
  double mean_per_cell() const { return stats_.mean_per_cell; }
  /// Diagnostics of this process's steps (not checkpointed): the sum of the normal impulse the
  /// walls gave (weight included; the pressure on the walls is its rate per area), and the pair
  /// collisions whose position shift was skipped (a displaced particle would have left the box
  /// through a closed face or entered an obstacle).
  double wall_normal_impulse() const { return wall_impulse_; }
  /// The OpenMP threads a step would use (1 when built without OpenMP). The result does not
  /// depend on it.
  int threads() const;
  /// Steps of this process whose flight ran on more than one thread (a diagnostic).
  std::uint64_t steps_on_threads() const { return steps_on_threads_; }
  std::uint64_t shifts_skipped() const { return shifts_skipped_; }

 private:
  /// What one flight or one cell's collisions add to the counters: kept per chunk of particles
  /// or cells and summed in chunk order, so that the sums do not depend on the thread count.
  struct Tally {
    double dissipated = 0, impulse = 0, virial = 0;
    std::uint64_t walls = 0, candidates = 0, pairs = 0, shifts_skipped = 0;
    void add_to(DsmcStats& st, double& impulse_sum, std::uint64_t& skipped_sum) const;
  };
  /// A pair collision for the observer, replayed after the parallel loop in cell order.
  struct PairSeen {
    Vec3 ri, rj;
    double virial;
  };
  struct Chunk {  // one chunk's tally, observer records and first error (kept between steps)
    Tally tally;
    std::vector<PairSeen> seen;
    std::string error;
  };
  /// Move particle i through dt with its wall contacts (or mark it for removal), counting them
  /// into `tally`.
  void fly(std::size_t i, double dt, Tally& tally);
  /// 1. every particle's flight, over threads in fixed chunks of particles.
  void fly_all();
  /// The counting sort by cell; returns the mean particles per occupied cell.
  double sort_by_cell();
  /// 2-3. the pair collisions of each cell, over threads in fixed chunks of cells, each chunk
  /// with its own random stream (the same draws on any number of threads).
  void collide_cells();
  void collide_cell(std::size_t c, Rng& rng, Tally& t, std::vector<PairSeen>& seen);
  /// Sum the chunks' tallies in order, replay their pair records to the observer, rethrow the
  /// first error.
  void merge_chunks(std::size_t used);
  /// r + d where a particle may be: periodic sides wrapped, z reflected into the slab of centres;
  /// false if it would cross a closed face or lie inside an obstacle.
  bool shifted(const Vec3& r, const Vec3& d, Vec3& out) const;
  /// True if a sphere centred at r overlaps no obstacle (a prism's full height, a wall).
  bool clear_of_obstacles(const Vec3& r) const;
  std::size_t cell_of(const Vec3& r) const;

  DsmcSpec spec_;
  double time_ = 0, radius_ = 0.5, inertia_ = 0.1, cell_volume_ = 1;
  std::array<double, 3> cell_scale_{1, 1, 1};  ///< collision cells per unit length
  bool slab_ = false;           ///< z bounded by plates: the restricted collision geometry
  double z_lo_ = 0, z_hi_ = 0;  ///< where centres can be, between the plates
  std::vector<Vec3> r_, v_, w_;
  std::vector<std::uint64_t> id_, last_;  ///< ids, and each particle's last collision partner's id
  std::vector<char> gone_;
  std::vector<double> fluid_, g_max_, remainder_;
  std::vector<std::pair<md::Vec2, md::Vec2>> bounds_;  ///< in-plane bounding boxes of the prisms
  std::vector<std::uint32_t> start_, order_, cell_, fill_;  ///< the per-step counting sort by cell
  std::vector<Chunk> chunks_;
  double wall_impulse_ = 0;
  std::uint64_t shifts_skipped_ = 0, steps_on_threads_ = 0;
  DsmcStats stats_;
  PairObserver observer_;
};

}  // namespace granshock::dsmc
