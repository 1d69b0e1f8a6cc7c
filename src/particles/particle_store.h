/// \brief The particles: one contiguous array per quantity (structure of arrays), indexed by a
/// local index that may change when particles are deleted or reordered. Each particle carries a
/// global id that never changes; contact history and outputs key on it, so a later MPI domain
/// decomposition (owned + ghost particles) can reuse this store unchanged.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/vec3.h"

namespace talus {

/// Spheres with translational and rotational state. Mass and moment of inertia follow from the
/// diameter and density: m = rho pi d^3 / 6, I = m d^2 / 10 (solid sphere).
class ParticleStore {
 public:
  using Id = std::int64_t;

  [[nodiscard]] std::size_t size() const { return id.size(); }

  /// Appends a particle at rest; returns its local index. Ids must be unique (not checked here).
  std::size_t add(Id new_id, int new_type, double diameter, double new_density, const Vec3& position);
  /// Recomputes mass and inertia of particle i from its radius and density.
  void update_mass(std::size_t i);
  /// Removes the particles whose flag is true, keeping the others in order.
  void remove_if(const std::vector<bool>& doomed);
  /// Reorders the particles: the particle at new index k is the one at old index order[k].
  void permute(const std::vector<std::uint32_t>& order);
  /// The largest id in use (0 when empty); new particles get larger ids.
  [[nodiscard]] Id max_id() const;
  /// Local index of a global id, or -1. Rebuilt on demand after changes.
  [[nodiscard]] long long local_index(Id global_id) const;

  // Per-particle fields, all of length size().
  std::vector<Id> id;
  std::vector<int> type;             ///< 1-based material type
  std::vector<unsigned> mask;        ///< group membership bits (bit 0: group all)
  std::vector<double> radius;        ///< m
  std::vector<double> density;       ///< kg/m^3
  std::vector<double> mass;          ///< kg
  std::vector<double> inv_mass;      ///< 1/kg
  std::vector<double> inv_inertia;   ///< 1/(kg m^2), I = 2/5 m r^2
  std::vector<Vec3> x;               ///< position, m
  std::vector<Vec3> v;               ///< velocity, m/s
  std::vector<Vec3> omega;           ///< angular velocity, rad/s
  std::vector<Vec3> f;               ///< force, N
  std::vector<Vec3> torque;          ///< torque, N m
  std::vector<std::uint8_t> frozen;  ///< 1: never moves, infinite mass in contacts (fix freeze)

 private:
  mutable std::unordered_map<Id, std::size_t> index_of_;
  mutable bool index_valid_ = false;
};

}  // namespace talus
