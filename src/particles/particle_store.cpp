#include "particles/particle_store.h"

#include <algorithm>
#include <numbers>

namespace talus {

std::size_t ParticleStore::add(Id new_id, int new_type, double diameter, double new_density,
                               const Vec3& position) {
  id.push_back(new_id);
  type.push_back(new_type);
  mask.push_back(1u);
  radius.push_back(0.5 * diameter);
  density.push_back(new_density);
  mass.push_back(0.0);
  inv_mass.push_back(0.0);
  inv_inertia.push_back(0.0);
  x.push_back(position);
  v.emplace_back();
  omega.emplace_back();
  f.emplace_back();
  torque.emplace_back();
  frozen.push_back(0);
  update_mass(size() - 1);
  index_valid_ = false;
  return size() - 1;
}

void ParticleStore::update_mass(std::size_t i) {
  const double r = radius[i];
  mass[i] = density[i] * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  inv_mass[i] = 1.0 / mass[i];
  inv_inertia[i] = 1.0 / (0.4 * mass[i] * r * r);
}

void ParticleStore::remove_if(const std::vector<bool>& doomed) {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < size(); ++i) {
    if (doomed[i]) continue;
    if (kept != i) {
      id[kept] = id[i];
      type[kept] = type[i];
      mask[kept] = mask[i];
      radius[kept] = radius[i];
      density[kept] = density[i];
      mass[kept] = mass[i];
      inv_mass[kept] = inv_mass[i];
      inv_inertia[kept] = inv_inertia[i];
      x[kept] = x[i];
      v[kept] = v[i];
      omega[kept] = omega[i];
      f[kept] = f[i];
      torque[kept] = torque[i];
      frozen[kept] = frozen[i];
    }
    ++kept;
  }
  id.resize(kept);
  type.resize(kept);
  mask.resize(kept);
  radius.resize(kept);
  density.resize(kept);
  mass.resize(kept);
  inv_mass.resize(kept);
  inv_inertia.resize(kept);
  x.resize(kept);
  v.resize(kept);
  omega.resize(kept);
  f.resize(kept);
  torque.resize(kept);
  frozen.resize(kept);
  index_valid_ = false;
}

namespace {
template <class T>
void apply_order(std::vector<T>& values, const std::vector<std::uint32_t>& order, std::vector<T>& scratch) {
  scratch.resize(values.size());
  for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = values[order[k]];
  values.swap(scratch);
}
}  // namespace

void ParticleStore::permute(const std::vector<std::uint32_t>& order) {
  std::vector<Vec3> vectors;
  std::vector<double> scalars;
  apply_order(x, order, vectors);
  apply_order(v, order, vectors);
  apply_order(omega, order, vectors);
  apply_order(f, order, vectors);
  apply_order(torque, order, vectors);
  apply_order(radius, order, scalars);
  apply_order(density, order, scalars);
  apply_order(mass, order, scalars);
  apply_order(inv_mass, order, scalars);
  apply_order(inv_inertia, order, scalars);
  std::vector<Id> ids;
  apply_order(id, order, ids);
  std::vector<int> ints;
  apply_order(type, order, ints);
  std::vector<unsigned> masks;
  apply_order(mask, order, masks);
  std::vector<std::uint8_t> bytes;
  apply_order(frozen, order, bytes);
  index_valid_ = false;
}

ParticleStore::Id ParticleStore::max_id() const {
  return id.empty() ? 0 : *std::max_element(id.begin(), id.end());
}

long long ParticleStore::local_index(Id global_id) const {
  if (!index_valid_) {
    index_of_.clear();
    for (std::size_t i = 0; i < size(); ++i) index_of_[id[i]] = i;
    index_valid_ = true;
  }
  const auto it = index_of_.find(global_id);
  return it == index_of_.end() ? -1 : static_cast<long long>(it->second);
}

}  // namespace talus
