/// \brief Neighbour search: particles binned on a grid of cells at least one contact distance
/// wide, a half Verlet list of pairs within r_i + r_j + skin, rebuilt when some particle has
/// moved more than half the skin. Contact history (tangential spring, rolling spring) lives
/// with the pairs and is carried across rebuilds by global particle ids, so it survives any
/// reordering of particles in memory. Pairs are stored in rows (sorted by their first
/// particle) and each particle has the list of pairs where it is second, so forces are summed
/// in a fixed order whatever the number of threads: results are identical for every count.
#pragma once

#include <cstdint>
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

/// The pair list with its contact history.
class NeighborList {
 public:
  /// Builds the list from scratch, keeping the history of pairs that were touching.
  void build(const ParticleStore& particles, const Domain& domain, double skin);
  /// True when some particle moved more than skin/2 since the last build (or the particle
  /// count changed). Global ids must stay below 2^63.
  [[nodiscard]] bool moved_too_far(const ParticleStore& particles, const Domain& domain) const;
  /// Forgets all pairs and history (after particles were added or removed between runs the
  /// next build still transfers history by id).
  [[nodiscard]] std::size_t pair_count() const { return first.size(); }
  [[nodiscard]] long long builds() const { return builds_; }
  [[nodiscard]] std::size_t touching_count() const;

  // One entry per pair (first < second in local index), structure of arrays.
  std::vector<std::uint32_t> first, second;
  std::vector<std::uint8_t> touching;
  std::vector<Vec3> shear;  ///< accumulated tangential displacement, seen from `first`
  std::vector<Vec3> roll;   ///< elastic rolling torque (epsd), seen from `first`
  // Per-pair results of the force pass, summed per particle in the accumulation pass.
  std::vector<Vec3> pair_force, pair_lever, pair_rolling;
  // Rows: the pairs whose `first` is particle k are [row_offset[k], row_offset[k+1]).
  std::vector<std::uint32_t> row_offset;
  // Incidence: the pairs whose `second` is particle k, in pair order, are
  // incidence[incidence_offset[k] .. incidence_offset[k+1]).
  std::vector<std::uint32_t> incidence_offset, incidence;

 private:
  std::vector<Vec3> x_at_build_;
  std::vector<ParticleStore::Id> ids_at_build_;
  double skin_ = 0.0;
  long long builds_ = 0;
};

}  // namespace talus
