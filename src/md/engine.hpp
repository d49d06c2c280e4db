// SPDX-License-Identifier: MIT
/// @file The event-driven MD engine: exact parabolic flights under uniform gravity, Walton
/// collisions, plane walls (optionally moving), periodic boundaries, cell lists with
/// cell-crossing events, one event per particle in a calendar queue, lazy per-particle clocks,
/// stale-event detection by per-particle collision counters, particle insertion and removal, and
/// system events (sampling, checkpoints, audits) in the same queue.
///
/// The loop is `Engine::run_until`; docs/architecture.md#md-loop describes it step by step.
///
/// REFERENCES
/// - D. C. Rapaport, The Art of Molecular Dynamics Simulation (2004), ch. 14: cell lists and
///   cell-crossing events in EDMD.
/// - M. N. Bannerman et al., J. Comput. Chem. 32, 3329 (2011) (DynamO): delayed states, the
///   event-loop order and its defences against non-finite times.
/// - F. Smallenburg, arXiv:2201.01161 (2022): one event per particle, collision counters.
/// - S. Luding & S. McNamara, Granular Matter 1, 113 (1998): the TC model.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "grains/contact_law.hpp"
#include "md/event_queue.hpp"
#include "md/geometry.hpp"

namespace granshock::md {

/// What the engine simulates: geometry, particle species, laws. Immutable during a run.
struct SystemSpec {
  Vec3 box_lo{0, 0, 0}, box_hi{10, 10, 10};  ///< domain [sigma]
  std::array<bool, 3> periodic{true, true, true};
  double diameter = 1.0;        ///< [sigma]
  double mass = 1.0;            ///< [m]
  double inertia_factor = 0.4;  ///< I = q m R^2; 2/5 for solid spheres
  Vec3 gravity{};               ///< [sigma/tau^2]
  grains::ContactLaw pair_law;  ///< particle-particle coefficients
  double tc_time = 0.0;  ///< TC model: e = 1 when a partner collided less than this ago [tau]
  std::vector<Obstacle> obstacles;
  /// Cells per dimension; 0 = as many as fit (cell edge >= diameter). 1 everywhere gives the
  /// all-pairs search over the 27 periodic images, used as a reference.
  std::array<int, 3> cells{0, 0, 0};
  /// Non-periodic dimensions only: a particle crossing the domain boundary is removed (an open
  /// outlet) instead of being reported as an error.
  std::array<bool, 3> remove_on_exit{false, false, false};
  /// Every this many pair collisions the particles are renumbered in cell order (a spatial sort,
  /// for memory locality) and all events re-predicted; 0 = never. Slots change meaning then.
  std::uint64_t sort_interval = 0;
};

/// A particle's full state at a given time.
struct ParticleState {
  Vec3 r, v, w;
  std::uint64_t id = 0;
};

enum class EventKind : std::uint8_t { none, pair, wall, cell };

/// Passed to collision observers: everything a collisional stress or flux estimator needs.
struct CollisionRecord {
  EventKind kind;
  std::int32_t i, j;  ///< j = obstacle index for walls
  double time;
  Vec3 r_ij;           ///< r_i - r_j (minimum image) at contact; for walls r_i - contact point
  Vec3 impulse;        ///< impulse on i
  double energy_loss;  ///< mechanical energy dissipated [m sigma^2/tau^2], >= 0 for e <= 1
};

/// A face of the domain box, numbered 2*dim + (upper ? 1 : 0) (removal counts, cell crossings).
enum class Face : std::uint8_t { x_lower = 0, x_upper, y_lower, y_upper, z_lower, z_upper };

/// Running totals the engine keeps; all restored exactly from a checkpoint.
struct EngineStats {
  std::uint64_t events = 0, pair_collisions = 0, wall_collisions = 0, cell_crossings = 0,
                stale_events = 0, system_events = 0, grazing = 0, inserted = 0, removed = 0;
  double dissipated = 0.0;       ///< energy lost in collisions
  double wall_work = 0.0;        ///< work done on particles by moving walls
  double wrap_correction = 0.0;  ///< potential energy bookkeeping across periodic wraps
  double inserted_energy = 0.0, removed_energy = 0.0;
  std::uint64_t removed_face[6] = {0, 0, 0, 0, 0, 0};  ///< removals at open faces, indexed by Face
  std::uint64_t removed_through(Face f) const { return removed_face[static_cast<int>(f)]; }
  // Virial accumulators (collisional part of p V), sampled only while `virial_on`.
  bool virial_on = false;
  std::uint64_t virial_after = 0;  ///< the virial switches on after this many pair collisions
  double virial_sum = 0.0, virial_start_time = 0.0;
  std::uint64_t virial_collisions = 0;
  /// The largest overlap [sigma] seen since `Engine::take_overlap_seen()` last reset it: at each
  /// contact (a pair's sigma - |r_ij|, a wall's penetration) and in each `audit_overlaps()`.
  double overlap_seen = 0.0;
};

class Engine {
 public:
  using Callback = std::function<void(Engine&)>;
  using CollisionObserver = std::function<void(const Engine&, const CollisionRecord&)>;

  Engine(SystemSpec spec, const std::vector<ParticleState>& particles, double time = 0.0);

  /// Run events in time order until simulated time `t_end`, or until `stop()` is called from a
  /// callback. Afterwards every particle is brought up to the final time.
  void run_until(double t_end);
  /// Ask the loop to stop after the current event.
  void stop() { stop_requested_ = true; }
  /// Stop as soon as the pair-collision count reaches this value.
  void set_collision_limit(std::uint64_t n) { collision_limit_ = n; }
  /// Called every 2^16 particle events from the loop, whatever simulated time does: progress on
  /// a wall-clock basis (inelastic collapse or a dense system may advance simulated time slowly).
  void set_heartbeat(Callback cb) { heartbeat_ = std::move(cb); }
  /// The stall watchdog: this many consecutive particle events each advancing simulated time by
  /// at most 1e-12 max(|t|, 1) tau stop the
  /// run with a SimulationError naming the last particles and the time (inelastic collapse, a
  /// resting contact). Default max(10^6, 10 N) at construction.
  void set_stall_limit(std::uint64_t n) { stall_limit_ = n; }

  /// A periodic system event (sampling, checkpoint, audit): first at `first`, then every
  /// `period` (period <= 0: once). Callbacks with equal times run in the order added.
  void add_periodic(double first, double period, Callback cb, std::uint64_t fired = 0);
  /// A system event at `first`; the callback returns the absolute time of its next firing
  /// (+inf: never again). For irregular schedules such as Poisson inflow.
  void add_event(double first, std::function<double(Engine&)> cb);
  /// True if a particle centred at r would overlap no particle and no obstacle.
  bool can_insert(const Vec3& r) const;
  void add_collision_observer(CollisionObserver obs) { observers_.push_back(std::move(obs)); }

  /// Insert a particle at the current time (scheduled actions call this). Returns its slot.
  std::int32_t insert(const ParticleState& p);
  /// Remove the particle in `slot` at the current time.
  void erase(std::int32_t slot);

  /// Bring every particle to the current time, rebuild the cell lists from positions and
  /// predict every event afresh. The state afterwards depends only on the particle states, so
  /// a run restarted from a checkpoint taken right after `resync()` continues identically.
  void resync();
  /// Renumber particles in cell order, then `resync()`.
  void sort_and_resync() { renumber_and_resync(true); }
  /// Renumber active particles 0..n-1 in slot order (the layout a restart from a checkpoint
  /// has), then `resync()`: checkpoints call this so that a resumed run is bitwise identical.
  void compact_and_resync() { renumber_and_resync(false); }
  /// Continue a checkpointed run: the engine was built from the checkpoint's particles (slots
  /// 0..n-1 in its order); their collision counters and last collision times, and the running
  /// totals, are set as they were, then `resync()`. The only way to set them from outside.
  /// `images` (the checkpoint's, in slot order; null or empty: all zero) restores the periodic
  /// image counts too.
  void restore(const std::vector<std::uint64_t>& counters,
               const std::vector<double>& last_collision, const EngineStats& stats,
               const std::vector<std::array<std::int32_t, 3>>* images = nullptr);
  /// Accumulate the collisional virial from the pair collision after `pair_collisions` on
  /// (0: from now on). For equilibration before measuring the pressure.
  void start_virial_after(std::uint64_t pair_collisions);
  /// Bytes held by the engine's arrays (capacity-based; deterministic).
  std::size_t memory_bytes() const;

  // ---- const views
  double time() const { return time_; }
  const SystemSpec& spec() const { return spec_; }
  const EngineStats& stats() const { return stats_; }
  std::size_t capacity() const { return body_.size(); }
  std::size_t count() const { return active_count_; }
  bool active(std::int32_t s) const { return active_[s] != 0; }
  /// State of particle `s` at the current time (without updating it).
  ParticleState state(std::int32_t s) const;
  Vec3 position_at(std::int32_t s, double t) const;
  Vec3 velocity_at(std::int32_t s, double t) const;
  std::uint32_t counter(std::int32_t s) const { return body_[s].counter; }
  double last_collision_time(std::int32_t s) const { return last_coll_[s]; }
  /// How many times the particle in slot s has crossed each periodic boundary, up (+1) or down
  /// (-1), since it entered: its unwrapped position is r + image x L (H5MD's `image`).
  const std::array<std::int32_t, 3>& image(std::int32_t s) const { return image_[s]; }
  std::array<int, 3> cell_counts() const { return ncell_; }
  double volume() const;
  /// Mechanical energy: kinetic + rotational + potential (-m g.r) + wrap correction.
  double mechanical_energy() const;
  /// Largest overlap between any two particles or a particle and a wall [sigma]; O(N).
  double max_overlap() const;
  /// The all-pairs audit (max_overlap()), its result also kept in the stats' overlap_seen.
  double audit_overlaps();
  /// The largest overlap [sigma] at a contact or in an audit since the previous call, then 0:
  /// the thermo rows' incremental audit (every colliding pair checked where it touches).
  double take_overlap_seen();
  /// The same audit, with where the worst overlap is: "particles 12 and 40 at (x, y, z)" or
  /// "particle 12 and 'wedge' at (x, y, z)", and the time; empty where there is none.
  std::string describe_max_overlap() const;
  double inertia() const { return inertia_; }
  double radius() const { return radius_; }

 private:
  /// The hot per-particle data, one cache line: everything a neighbour scan reads.
  struct alignas(64) Body {
    Vec3 r, v;
    double t = 0;
    std::int32_t next = -1;     // next particle in the same cell
    std::uint32_t counter = 0;  // collisions so far: invalidates predictions naming it
  };
  /// A particle's one scheduled event (Smallenburg's scheme): its time, and for a pair the
  /// partner and the partner's collision counter at prediction (stale once it moves).
  struct Event {
    double t = kNever;
    std::int32_t partner = -1;
    std::uint32_t partner_count = 0;
    EventKind kind = EventKind::none;
    std::uint8_t aux = 0;  ///< wall: index into spec.obstacles; cell: the Face crossed
  };
  /// A predicted pair contact: the time, the partner and the partner's collision counter then.
  struct PairCache {
    double t = kNever;
    std::int32_t j = -1;  // -1: no contact; kUnknown: not known (the second after a promotion)
    std::uint32_t count = 0;
  };
  static constexpr std::int32_t kUnknown = -2;
  /// The two earliest pair contacts of s's last neighbourhood scan (and the crossings' scans
  /// since). The first is s's pair event; when its partner changes course the second, if still
  /// current, takes its place without a rescan: every other contact in the scanned cells is
  /// later, and a neighbour that changed course predicted its own contact with s.
  struct Candidates {
    PairCache first, second;
  };
  /// A system event (sampling, checkpoint, audit, inflow): a periodic schedule (`cb` at first +
  /// k * period) or an irregular one (`next_cb` returns its next time). Queue slot = its index.
  struct System {
    double first, period;
    std::uint64_t k;  // next firing is first + k * period
    Callback cb;
    std::function<double(Engine&)> next_cb;  // irregular schedule, if set
    double next_time = kNever;
    double next() const {
      if (next_cb) return next_time;
      return period > 0 ? first + static_cast<double>(k) * period : (k ? kNever : first);
    }
  };
  static constexpr std::int32_t kSys = 16;  // queue slots [0, kSys) are system events

  /// Move the active particles to slots 0..n-1 (in cell order if by_cell), then resync().
  void renumber_and_resync(bool by_cell);
  /// Bring particle i to the current time and wrap it into the periodic box (energy booked).
  void sync_and_wrap(std::int32_t i);
  /// Calls f(j) for every particle in the 27 cells around cell index ci (each cell once per
  /// image offset; no minimum-image shift applied).
  template <class F>
  void for_each_near(const std::array<int, 3>& ci, F&& f) const;
  /// Move particle s along its flight to time t (the lazy clock catches up).
  void advance(std::int32_t s, double t);
  /// Predict and schedule s's next event from scratch: all neighbour cells, walls, cell faces.
  void predict_full(std::int32_t s);
  /// A cell away from every domain face (or in the one layer of a bounded thin dimension).
  bool interior(const std::array<int, 3>& c) const;
  /// After s crossed into a new cell: the cached pair plus only the newly adjacent slab.
  void predict_after_crossing(std::int32_t s, int dim, int dir);
  /// The earliest contact of s with the particles of one cell list (from `first`), into best.
  template <bool kGravity, bool kShift>
  void scan_cell(std::int32_t s, std::int32_t first, const Vec3& shift, const Body& bi,
                 Candidates& best) const;
  /// scan_cell over n lists (shift: per list, or nullptr for none).
  template <bool kGravity>
  void scan_lists(std::int32_t s, const std::int32_t* first, const Vec3* shift, int n,
                  Candidates& best) const;
  /// scan_cell over s's 27 neighbour cells (only_dim >= 0: the 9 at offset only_dir along it).
  void scan_neighbourhood(std::int32_t s, Candidates& best, int only_dim, int only_dir);
  /// The partner of a cached contact has not collided or left since the prediction.
  bool current(const PairCache& p) const { return active_[p.j] && body_[p.j].counter == p.count; }
  /// s's first candidate is void (its partner changed course): the second takes its place if it
  /// is known and current (or there was none); false when only a rescan can tell.
  bool promote_candidate(std::int32_t s);
  /// Combine the pair result with wall and cell-face times, and schedule the earliest.
  void finish_prediction(std::int32_t s, const PairCache& best);
  /// Store s's event and give its queue slot the event time (after check_event_time).
  void schedule(std::int32_t s, const Event& ev);
  /// Resolve the pair collision of i and j now (Walton's operator), notify, re-predict both.
  void do_pair(std::int32_t i, std::int32_t j);
  /// Resolve i's collision with obstacle w now, notify, re-predict.
  void do_wall(std::int32_t i, int w);
  /// Move i across cell face `face` (wrap, remove at an open face, or error), re-predict.
  void do_cell(std::int32_t i, int face);
  /// Link s into / out of a cell's doubly linked list.
  void cell_insert(std::int32_t s, std::int32_t c);
  void cell_remove(std::int32_t s);
  /// The cell (and its per-dimension index) holding position r, clamped into the grid.
  std::int32_t cell_of_position(const Vec3& r, std::array<int, 3>& idx) const;
  /// The minimum periodic image of a separation.
  Vec3 min_image(Vec3 d) const;
  /// Throws SimulationError naming the particle for a NaN or past event time.
  void check_event_time(std::int32_t s, const Event& ev) const;
  /// Enlarge every per-slot array to `cap` slots (new slots free).
  void grow(std::size_t cap);
  /// Kinetic + rotational + potential energy of one particle.
  double particle_energy(const Vec3& r, const Vec3& v, const Vec3& w) const;

  SystemSpec spec_;
  double time_ = 0.0, radius_, inertia_, sigma2_;
  bool gravity_ = false;  // g != 0: flights are parabolas (scan_cell's drift terms)
  Vec3 L_;
  std::array<int, 3> ncell_{};
  Vec3 cell_size_;
  bool stop_requested_ = false;
  std::uint64_t collision_limit_ = UINT64_MAX;
  std::uint64_t stall_limit_ = 1000000, stalled_events_ = 0, heartbeat_count_ = 0;
  Callback heartbeat_;
  /// per slot: consecutive wall collisions with impact and sliding speeds below slow_impact_ (a
  /// particle resting on a wall under gravity; impacts below slow_impact_ are elastic, do_wall)
  std::vector<std::uint32_t> slow_walls_;
  double slow_impact_ = 0.0;
  /// The stall watchdog's error: simulated time stopped advancing (collapse, resting contact).
  [[noreturn]] void report_stall(std::int32_t i, const Event& ev) const;
  /// The overlap audit: the worst overlap and its particles (wj) or obstacle (wo).
  void scan_overlaps(double& worst, std::int32_t& wi, std::int32_t& wj, std::int32_t& wo) const;

  // per particle (slot)
  std::vector<Body> body_;
  std::vector<Vec3> w_;
  std::vector<std::uint64_t> id_;
  std::vector<std::array<std::int32_t, 3>> image_;  // periodic image counts per slot
  std::vector<double> last_coll_;
  std::vector<Event> event_;
  std::vector<Candidates> cache_;
  std::vector<std::array<std::int32_t, 3>> cidx_;  // cell index per dimension
  std::vector<std::int32_t> cell_, prev_;
  std::vector<std::uint8_t> active_;
  std::vector<std::int32_t> free_;
  std::size_t active_count_ = 0;
  std::vector<std::int32_t> head_;         // per cell
  std::array<bool, 3> flat_{};             // a bounded dimension one cell thick (a thin cell's gap)
  std::vector<std::int32_t> offsets_all_;  // the 27 neighbours of an interior cell
  std::array<std::vector<std::int32_t>, 6> offsets_face_;  // the 9 beyond each face (2*dim + up)
  std::vector<std::uint8_t> near_;  // per cell: bit k set if local obstacle k is within reach
  std::vector<int> local_index_;    // per obstacle: its bit in near_, or -1 for global ones

  std::vector<System> systems_;
  std::vector<CollisionObserver> observers_;
  CalendarQueue queue_;  // slots [0, kSys) system events, then one per particle
  std::size_t nsys_slots_ = 0;
  EngineStats stats_;
};

}  // namespace granshock::md
