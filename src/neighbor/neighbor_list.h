/// \brief Neighbour search: particles binned on a grid of cells at least one contact distance
/// wide, a half Verlet list of pairs within r_i + r_j + skin, rebuilt when some particle has
/// moved more than half the skin. Contact history (tangential spring, rolling spring) lives
/// with the pairs and is carried across rebuilds by global particle ids, so it survives any
/// reordering of particles in memory. A pair's first particle is the one with the smaller
/// global id; pairs are stored in rows by first particle, and every force sum runs in the
/// order of the partners' global ids, so results do not depend on the number of threads, on
/// when the list was rebuilt, or on where particles sit in memory.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/domain.h"
#include "core/vec3.h"
#include "particles/particle_store.h"

namespace talus {

/// `neighbor SKIN bin` and `neigh_modify every N delay D check yes|no`.
struct NeighborSettings {
  double skin = 0.001;  ///< m (LAMMPS default for SI units)
  int every = 1;
  int delay = 0;
  bool check = true;
};

/// The order that puts particles in the same spatial bin next to each other in memory (bins
/// of width `bin`, the longest box direction varying slowest), for cache-friendly pair loops
/// and evenly loaded thread slabs.
std::vector<std::uint32_t> spatial_order(const ParticleStore& particles, const Domain& domain, double bin);

/// The history of one touching pair, by global ids (restart files).
struct SavedContact {
  ParticleStore::Id first = 0, second = 0;  ///< first < second
  Vec3 shear;                               ///< seen from `first`
  Vec3 roll;                                ///< epsd rolling spring, seen from `first` (zero without)
};

/// What a pair in contact gives its first particle: the force and the lever of the tangential
/// force (the torque on a particle of radius r is r times it). Both zero out of contact. One
/// record, so that the sums over a particle's pairs read one place per pair.
struct PairResult {
  Vec3 force, lever;
};

/// The touching pairs found by one thread in one force evaluation, and what each gives its
/// particles. A cache line of its own: each thread writes its scratch every step.
struct alignas(64) ContactScratch {
  std::vector<std::uint32_t> pair;    ///< pair indices; the first `count` are in use
  std::vector<std::uint32_t> opened;  ///< pairs whose contact opened in this evaluation
  /// result[c + 1] for contact c (pair[c]); result[0] stays zero, the result of every pair not
  /// in contact (NeighborList::contact_slot).
  std::vector<PairResult> result;
  std::size_t count = 0;
  /// The thread's traffic across the border (NeighborList::plan_border_traffic): its moving
  /// particles that other threads' pairs and mirrors read, in memory order, and the threads
  /// that read them (bit t for thread t).
  std::vector<std::uint32_t> border;
  std::uint64_t border_readers = 0;
  /// The thread's rows without border particles, [interior_begin, interior_end) (both
  /// multiples of NeighborList::kRowAlignment, or the range's ends; both the range's begin when
  /// there is no interior).
  std::size_t interior_begin = 0, interior_end = 0;
  /// The number of the last evaluation (NeighborList::hertz_evaluations) in which this thread
  /// has read every other thread's particle it needs, on a cache line of its own.
  struct alignas(64) Signal {
    std::uint64_t value = 0;
  };
  Signal done_reading;
  void resize(std::size_t size) {
    pair.resize(size);
    opened.resize(size);
  }
};

/// The pair list with its contact history.
class NeighborList {
 public:
  /// Builds the list from scratch, keeping the history of pairs that were touching.
  /// `rolling` allocates the rolling history and torques (rolling resistance in use).
  void build(const ParticleStore& particles, const Domain& domain, double skin, bool rolling = false);
  /// The drift's follow-up for this box against this list: the wrap and, when `check`, the
  /// run's test whether a particle moved more than skin/2 since the last build (|minimum image
  /// of x - x at the build|^2 > (skin/2)^2, NaN included). With `check` the caller makes sure
  /// the particle count is that of the last build (built_for).
  [[nodiscard]] DriftFollowUp drift_follow_up(const Domain& domain, bool check) const {
    return DriftFollowUp{domain.lo, domain.hi, domain.image(), x_at_build_.data(), 0.25 * skin_ * skin_,
                         check};
  }
  [[nodiscard]] bool built_for(std::size_t count) const { return x_at_build_.size() == count; }
  /// The list's pairs (the mirror pairs after them not counted).
  [[nodiscard]] std::size_t pair_count() const { return own_pairs_; }
  [[nodiscard]] long long builds() const { return builds_; }
  [[nodiscard]] std::size_t touching_count() const;
  /// The history of every touching pair, in pair order.
  [[nodiscard]] std::vector<SavedContact> saved_contacts() const;
  /// History the next build gives to the pairs it finds with these ids (read_restart).
  void restore_contacts(std::vector<SavedContact> contacts) { restored_ = std::move(contacts); }

  // One entry per pair (id of first < id of second), structure of arrays: the list's pairs
  // [0, pair_count()), then the mirror pairs, if any (make_mirrors).
  std::vector<std::uint32_t> first, second;
  std::vector<std::uint8_t> touching;
  std::vector<Vec3> shear;  ///< accumulated tangential displacement, seen from `first`
  std::vector<Vec3> roll;   ///< elastic rolling torque (epsd), seen from `first`; empty without rolling
  // What each pair gives its particles in the general pair loop (compute_pairs, which sizes
  // it), written by the thread that evaluates the contact and read by the rows and through the
  // incidence lists (after a barrier). Zero while the pair is not in contact. Empty while the
  // Hertz loop runs, which keeps its results by contact (ContactScratch::result).
  // pair_rolling is empty without rolling resistance.
  std::vector<PairResult> pair_result;
  long long pair_result_build = -1;  ///< the build pair_result holds the pairs of
  std::vector<Vec3> pair_rolling;
  /// The Hertz loop's place of each pair's result in its thread's ContactScratch::result: c + 1
  /// for its contact c, written when the contact is evaluated, and 0 (a zero result) while the
  /// pair is not in contact, set when its contact opens (0 after a build, and for new mirrors).
  std::vector<std::uint32_t> contact_slot;
  /// What pair p (one of the list's, not a mirror) gave its particles in the last evaluation:
  /// the general loop's pair_result, or the Hertz loop's result of the thread whose rows hold
  /// its first particle (zero when the pair is not in contact).
  [[nodiscard]] PairResult result_of(std::size_t p) const;
  // Rows: the pairs whose `first` is particle k are [row_offset[k], row_offset[k+1]).
  std::vector<std::uint32_t> row_offset;
  // Incidence: the pairs where particle k is second, ordered by the partner's global id, are
  // incidence[incidence_offset[k] .. incidence_offset[k+1]).
  std::vector<std::uint32_t> incidence_offset, incidence;
  /// Mirror pairs, for the Hertz pair loop on several threads. A pair whose first particle is
  /// in another thread's rows (row_split) than its second gets a copy after the list's pairs,
  /// evaluated by the second's thread alongside its rows: both copies start from the same
  /// history and see the same positions, so they give the same bits. Each thread then finds
  /// every force on its particles among its own pairs, needs no barrier between the evaluation
  /// and the sums, and never reads the results or writes the history of another thread's
  /// pairs; only the positions, velocities and spins near the border are read across.
  /// Thread t's mirrors are pairs [mirror_offset[t], mirror_offset[t+1]); mirror_incidence is
  /// `incidence` with each pair from another thread's rows replaced by its mirror.
  /// The mirrors hold for the row split and the build they were made for (mirrors_current);
  /// make_mirrors replaces them, drop_mirrors removes them, and a build drops them.
  std::vector<std::uint32_t> mirror_offset, mirror_incidence;
  void make_mirrors();
  void drop_mirrors();
  [[nodiscard]] bool mirrors_current() const {
    return mirror_build_ == builds_ && mirror_split_ == row_split && !mirror_offset.empty();
  }
  /// The traffic across the threads' borders for the row split and the mirrors
  /// (ContactScratch::border, border_readers, interior_begin, interior_end), with the
  /// particles' frozen flags (a frozen particle's position, velocity and spin are never written,
  /// so no thread waits for its readers). Holds for the split and build it was made for.
  /// Up to kBorderPlanThreads threads (the readers are bits of a word); with more, the pair
  /// loop waits at a barrier instead.
  void plan_border_traffic(const std::vector<std::uint8_t>& frozen);
  static constexpr std::size_t kBorderPlanThreads = 64;
  [[nodiscard]] bool border_plan_current() const {
    return plan_build_ == builds_ && plan_split_ == row_split && mirrors_current();
  }
  /// Scratch of the Hertz pair loop, one per thread: the touching pairs of its rows.
  std::vector<ContactScratch> contact_scratch;
  /// How many of contact_scratch the last Hertz evaluation filled (one per thread).
  std::size_t contact_lists = 0;
  /// Hertz evaluations on several threads so far (ContactScratch::done_reading).
  std::uint64_t hertz_evaluations = 0;
  /// The Hertz pair loop's rows per thread: thread t has [row_split[t], row_split[t+1]).
  /// Every split point but the last (n) is a multiple of kRowAlignment, so that a per-particle
  /// loop may keep sums by blocks of that many rows and each block is one thread's (fix freeze).
  std::vector<std::size_t> row_split;
  static constexpr std::size_t kRowAlignment = 32;
  /// Evaluations since the Hertz pair loop last worked out a split; it does so after each
  /// build and every kSplitInterval evaluations (keeping the split unless it moves enough work
  /// to be worth new mirror pairs).
  std::size_t split_age = 0;
  static constexpr std::size_t kSplitInterval = 50;
  /// The pair loop's balance between threads whose cores run at different speeds (another
  /// process on one of them): per thread, the work of its rows in the last evaluation (in
  /// hertz_row_split's units), the seconds it was busy with them (not waiting for other threads),
  /// and its speed relative to the others, smoothed over the steps, which weights its share of
  /// the next split. Only how the work is shared depends on it, never a result.
  std::vector<double> thread_work, thread_busy, thread_speed;
  /// Folds each thread's speed in the last evaluation (thread_work / thread_busy, relative to
  /// the mean over the threads, within 1/4 and 4) into thread_speed with weight kSpeedUpdate.
  /// Nothing is learnt from an evaluation in which a thread had no work or no time.
  void update_thread_speeds();
  static constexpr double kSpeedUpdate = 0.1;
  /// Thread `thread` of `threads`' share of n particles for the per-particle loops next to the
  /// pair loop (the integrator's): its rows in the pair loop when that split is for n
  /// particles and this many threads, so that each thread integrates the particles whose forces
  /// it summed (no cache line changes cores between the loops); equal slabs otherwise. Any
  /// split gives the same results.
  [[nodiscard]] std::pair<std::ptrdiff_t, std::ptrdiff_t> particle_share(int thread, int threads,
                                                                         std::ptrdiff_t n) const {
    const auto t = static_cast<std::size_t>(thread);
    if (row_split.size() == static_cast<std::size_t>(threads) + 1 &&
        row_split.back() == static_cast<std::size_t>(n))
      return {static_cast<std::ptrdiff_t>(row_split[t]), static_cast<std::ptrdiff_t>(row_split[t + 1])};
    return {n * thread / threads, n * (thread + 1) / threads};
  }
  /// The particles that are not frozen at the last build, as ranges [begin, end) in memory
  /// order (the spatial sort makes it one range per slab). A frozen particle's x, v and omega
  /// never change, so the integrator walks only these (for_moving), and fix freeze only the
  /// rest (for_frozen).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> moving_ranges;
  using Ranges = std::vector<std::pair<std::uint32_t, std::uint32_t>>;
  /// The first of `ranges` (increasing, disjoint [begin, end) pairs) that ends after `at`.
  static Ranges::const_iterator first_range_ending_after(const Ranges& ranges, std::ptrdiff_t at) {
    return std::lower_bound(ranges.begin(), ranges.end(), at, [](const auto& r, std::ptrdiff_t position) {
      return static_cast<std::ptrdiff_t>(r.second) <= position;
    });
  }
  /// The frozen particles in no pair at the last build (their contact forces are zero until the
  /// next), as ranges [begin, end) in memory order: the base beyond the pile's reach, a quarter
  /// of the benchmark's particles, which the Hertz loop's sums then skip.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> idle_ranges;
  /// body(begin, end) for each piece of [begin, end) that holds particles not frozen, in
  /// increasing order: the moving ranges within it when the list was built for n particles,
  /// else the whole of it. (Between two builds no particle becomes frozen or stops being
  /// frozen: the flags are set when a run starts and after particles are lost, and a build
  /// follows both.)
  template <class Body>
  void for_moving(std::ptrdiff_t begin, std::ptrdiff_t end, std::ptrdiff_t n, Body&& body) const {
    if (!built_for(static_cast<std::size_t>(n))) {
      if (begin < end) body(begin, end);
      return;
    }
    auto range = first_range_ending_after(moving_ranges, begin);
    for (; range != moving_ranges.end() && static_cast<std::ptrdiff_t>(range->first) < end; ++range) {
      const std::ptrdiff_t lo = std::max(begin, static_cast<std::ptrdiff_t>(range->first)),
                           hi = std::min(end, static_cast<std::ptrdiff_t>(range->second));
      if (lo < hi) body(lo, hi);
    }
  }
  /// body(begin, end) for each piece of [begin, end) between the moving ranges (the frozen
  /// particles), in increasing order; the whole of it when the list was not built for n.
  template <class Body>
  void for_frozen(std::ptrdiff_t begin, std::ptrdiff_t end, std::ptrdiff_t n, Body&& body) const {
    if (!built_for(static_cast<std::size_t>(n))) {
      if (begin < end) body(begin, end);
      return;
    }
    std::ptrdiff_t at = begin;
    for_moving(begin, end, n, [&](std::ptrdiff_t lo, std::ptrdiff_t hi) {
      if (at < lo) body(at, lo);
      at = hi;
    });
    if (at < end) body(at, end);
  }
  /// Per particle, 1/m as the Hertz pair loop's contacts see it (0 when frozen), set at each
  /// build (masses and frozen flags change only between runs and when particles are lost, and
  /// a build follows both): rewritten every step, its cache lines at the threads' borders
  /// would pass between the cores each step.
  std::vector<double> contact_inverse_mass;
  void set_contact_inverse_mass(const ParticleStore& particles) {
    contact_inverse_mass.resize(particles.size());
    for (std::size_t k = 0; k < particles.size(); ++k)
      contact_inverse_mass[k] = particles.inv_mass[k] * static_cast<double>(1 - particles.frozen[k]);
  }

  /// Slabs [slab[t], slab[t + 1]) of n particles for the pair search on `threads` threads that
  /// share its time evenly, from the last build's slabs and the seconds each took (the cost per
  /// particle taken as even within each of those); equal slabs when the last build had other
  /// particle or thread counts, or no time was measured. Any slabs give the same list.
  static std::vector<std::size_t> balanced_slabs(std::size_t n, std::size_t threads,
                                                 const std::vector<std::size_t>& last_slab,
                                                 const std::vector<double>& last_seconds);

 private:
  std::vector<Vec3> x_at_build_;
  std::vector<ParticleStore::Id> ids_at_build_;
  std::vector<SavedContact> restored_;
  double skin_ = 0.0;
  long long builds_ = 0;
  std::size_t own_pairs_ = 0;
  long long mirror_build_ = -1;
  std::vector<std::size_t> mirror_split_;
  std::vector<std::size_t> build_slab_;  ///< the pair search's slabs at the last build
  std::vector<double> build_seconds_;    ///< and the seconds each took
  long long plan_build_ = -1;
  std::vector<std::size_t> plan_split_;
  /// The thread whose rows (row_split) hold particle k.
  [[nodiscard]] std::size_t row_owner(std::uint32_t k) const {
    return static_cast<std::size_t>(std::upper_bound(row_split.begin() + 1, row_split.end() - 1, k) -
                                    (row_split.begin() + 1));
  }
};

}  // namespace talus
