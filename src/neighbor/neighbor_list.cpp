#include "neighbor/neighbor_list.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "core/error.h"
#include "core/parallel.h"
#include "core/strings.h"

namespace talus {
namespace {

/// v = n copies of value. When v must grow, its old storage is freed before the new one is
/// taken (vector::assign takes the new first, which made the peak memory of a rebuild the old
/// and the new arrays together), with an eighth to spare for the next builds.
template <class T>
void refill(std::vector<T>& v, std::size_t n, const T& value) {
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n + n / 8);
  }
  v.assign(n, value);
}

/// An unordered pair of global ids (smaller first) and its hash.
struct PairKey {
  ParticleStore::Id lo, hi;
  PairKey(ParticleStore::Id a, ParticleStore::Id b) : lo(std::min(a, b)), hi(std::max(a, b)) {}
  bool operator==(const PairKey& other) const { return lo == other.lo && hi == other.hi; }
};
struct PairKeyHash {
  std::size_t operator()(const PairKey& key) const {
    return std::hash<std::uint64_t>()(static_cast<std::uint64_t>(key.lo) * 0x9E3779B97F4A7C15ull ^
                                      static_cast<std::uint64_t>(key.hi));
  }
};

/// History saved across a rebuild, oriented from the particle with the smaller id.
struct SavedHistory {
  Vec3 shear, roll;
};

}  // namespace

std::vector<std::uint32_t> spatial_order(const ParticleStore& particles, const Domain& domain, double bin) {
  const std::size_t n = particles.size();
  std::array<long long, 3> bins{};
  for (int d = 0; d < 3; ++d)
    bins[d] = std::max(1LL, static_cast<long long>(std::min(1.0e5, std::floor(domain.length(d) / bin))));
  // The longest direction varies slowest: each thread's share of the particles (a contiguous
  // range, split by particle or pair counts, so evenly loaded whatever the order) is then a
  // slab across the longest direction, and the faces where two threads' particles meet are the
  // box's smallest cross-section. The shortest direction slowest cut the benchmark collapse
  // (0.12 x 0.04 x 0.01 m) along its largest plane: the pair loop on two threads then took 29 %
  // more CPU time in cache lines passed between the threads, for 2 % less time on one thread.
  std::array<int, 3> dims{0, 1, 2};
  std::stable_sort(dims.begin(), dims.end(),
                   [&](int a, int b) { return domain.length(a) > domain.length(b); });
  const int slow = dims[0], middle = dims[1], fast = dims[2];
  // Within a slab of the slowest direction the frozen particles come first: the moving ones
  // are then one range per slab, which the integrator walks while it skips the frozen
  // (NeighborList::moving_ranges), and a slab stays one piece of memory.
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::array<long long, 3> b{};
    for (int d = 0; d < 3; ++d)
      b[d] = std::clamp(
          static_cast<long long>(std::floor((particles.x[i][d] - domain.lo[d]) / domain.length(d) * bins[d])),
          0LL, bins[d] - 1);
    const long long moving = particles.frozen[i] ? 0 : 1;
    key[i] = static_cast<std::uint64_t>(((b[slow] * 2 + moving) * bins[middle] + b[middle]) * bins[fast] +
                                        b[fast]);
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  return order;
}

std::vector<SavedContact> NeighborList::saved_contacts() const {
  std::vector<SavedContact> contacts;
  for (std::size_t p = 0; p < own_pairs_; ++p) {
    if (!touching[p]) continue;
    contacts.push_back(
        {ids_at_build_[first[p]], ids_at_build_[second[p]], shear[p], roll.empty() ? Vec3{} : roll[p]});
  }
  // History restored but not yet given to a list (read_restart, then write_restart before a run).
  contacts.insert(contacts.end(), restored_.begin(), restored_.end());
  return contacts;
}

// A core that runs slower for a while (another process on it) so takes a smaller share of the
// rows; the shares move a little each step, not with every hiccup. Equal shares would leave the
// faster thread waiting at every barrier.
void NeighborList::update_thread_speeds() {
  const std::size_t threads = thread_speed.size();
  if (threads < 2 || thread_busy.size() != threads || thread_work.size() != threads) return;
  double mean = 0.0;
  for (std::size_t t = 0; t < threads; ++t) {
    if (!(thread_busy[t] > 0.0) || !(thread_work[t] > 0.0)) return;
    mean += thread_work[t] / thread_busy[t] / static_cast<double>(threads);
  }
  for (std::size_t t = 0; t < threads; ++t) {
    const double relative = std::clamp(thread_work[t] / thread_busy[t] / mean, 0.25, 4.0);
    thread_speed[t] = (1.0 - kSpeedUpdate) * thread_speed[t] + kSpeedUpdate * relative;
  }
}

std::size_t NeighborList::touching_count() const {
  const auto end = touching.begin() + static_cast<std::ptrdiff_t>(own_pairs_);
  return static_cast<std::size_t>(std::count(touching.begin(), end, std::uint8_t{1}));
}

void NeighborList::drop_mirrors() {
  mirror_offset.clear();
  mirror_incidence.clear();
  mirror_build_ = -1;
  mirror_split_.clear();
  // Every array, whoever resized it (no-ops when they hold the list's pairs only).
  first.resize(own_pairs_);
  second.resize(own_pairs_);
  touching.resize(own_pairs_);
  shear.resize(own_pairs_);
  pair_result.resize(own_pairs_);
}

void NeighborList::make_mirrors() {
  drop_mirrors();
  if (!roll.empty() || row_split.size() < 2)
    throw ScriptError(
        "internal: mirror pairs need the Hertz loop without rolling resistance and a row split");
  const std::size_t threads = row_split.size() - 1;
  auto owner = [&](std::uint32_t k) {
    return static_cast<std::size_t>(std::upper_bound(row_split.begin() + 1, row_split.end() - 1, k) -
                                    (row_split.begin() + 1));
  };
  // The pairs across, counted and then placed by the thread of their second particle.
  constexpr std::uint32_t kNone = 0xffffffffu;
  std::vector<std::uint32_t> mirror_of(own_pairs_, kNone), second_owner(own_pairs_, kNone);
  mirror_offset.assign(threads + 1, 0);
  for (std::size_t p = 0; p < own_pairs_; ++p) {
    const std::size_t t = owner(second[p]);
    if (owner(first[p]) == t) continue;
    second_owner[p] = static_cast<std::uint32_t>(t);
    ++mirror_offset[t + 1];
  }
  mirror_offset[0] = static_cast<std::uint32_t>(own_pairs_);
  for (std::size_t t = 0; t < threads; ++t) mirror_offset[t + 1] += mirror_offset[t];
  const std::size_t total = mirror_offset[threads];
  first.resize(total);
  second.resize(total);
  touching.resize(total);
  shear.resize(total);
  pair_result.resize(total);
  std::vector<std::uint32_t> fill(mirror_offset.begin(), mirror_offset.end() - 1);
  for (std::size_t p = 0; p < own_pairs_; ++p) {
    if (second_owner[p] == kNone) continue;
    const std::uint32_t m = fill[second_owner[p]]++;
    first[m] = first[p];
    second[m] = second[p];
    touching[m] = touching[p];
    shear[m] = shear[p];
    pair_result[m] = pair_result[p];
    mirror_of[p] = m;
  }
  mirror_incidence.resize(incidence.size());
  for (std::size_t e = 0; e < incidence.size(); ++e) {
    const std::uint32_t p = incidence[e];
    mirror_incidence[e] = mirror_of[p] == kNone ? p : mirror_of[p];
  }
  mirror_build_ = builds_;
  mirror_split_ = row_split;
}

void NeighborList::build(const ParticleStore& particles, const Domain& domain, double skin, bool rolling) {
  const std::size_t n = particles.size();
  if (n > 0xffffffffu / 2) throw ScriptError("too many particles for the neighbour list");

  drop_mirrors();
  // 1. Save the history of touching pairs by global ids.
  // The ids are those at the previous build: particles may have been deleted since.
  std::unordered_map<PairKey, SavedHistory, PairKeyHash> saved;
  saved.reserve(touching_count() * 2 + 1);
  for (std::size_t p = 0; p < first.size(); ++p) {
    if (!touching[p]) continue;
    const ParticleStore::Id id_i = ids_at_build_[first[p]], id_j = ids_at_build_[second[p]];
    const double sign = id_i > id_j ? -1.0 : 1.0;
    saved[PairKey(id_i, id_j)] = {sign * shear[p], roll.empty() ? Vec3{} : sign * roll[p]};
  }
  for (const SavedContact& contact : restored_)
    saved[PairKey(contact.first, contact.second)] = {contact.shear, contact.roll};
  restored_.clear();

  set_contact_inverse_mass(particles);
  // The runs of particles that are not frozen, for the integrator.
  moving_ranges.clear();
  for (std::size_t i = 0; i < n;) {
    if (particles.frozen[i]) {
      ++i;
      continue;
    }
    const std::size_t begin = i;
    while (i < n && !particles.frozen[i]) ++i;
    moving_ranges.emplace_back(static_cast<std::uint32_t>(begin), static_cast<std::uint32_t>(i));
  }

  // 2. Bin the particles on a grid of cells no narrower than the largest contact distance.
  double r_max = 0.0;
  for (double r : particles.radius) r_max = std::max(r_max, r);
  const double cutoff = 2.0 * r_max + skin;
  std::array<int, 3> bins{};
  std::array<double, 3> bin_size{};
  for (int d = 0; d < 3; ++d) {
    const double length = domain.length(d);
    if (domain.periodic[d] && n > 0 && length < 2.0 * cutoff)
      throw ScriptError("the periodic box length in " + std::string(1, char('x' + d)) + " (" +
                        format_default(length) +
                        " m) must be at least twice the largest contact distance "
                        "d_max + skin = " +
                        format_default(cutoff) + " m");
    bins[d] = std::max(1, static_cast<int>(std::min(1.0e6, std::floor(length / std::max(cutoff, 1e-300)))));
    bin_size[d] = length / bins[d];
  }
  // Guard the total bin count for very sparse systems.
  while (static_cast<double>(bins[0]) * bins[1] * bins[2] > 8.0 * static_cast<double>(n) + 1000.0) {
    const int widest = static_cast<int>(std::max_element(bins.begin(), bins.end()) - bins.begin());
    bins[widest] = std::max(1, bins[widest] / 2);
    bin_size[widest] = domain.length(widest) / bins[widest];
  }
  auto bin_coordinate = [&](const Vec3& x, int d) {
    const int b = static_cast<int>(std::floor((x[d] - domain.lo[d]) / bin_size[d]));
    return std::clamp(b, 0, bins[d] - 1);
  };
  const std::size_t bin_count = static_cast<std::size_t>(bins[0]) * bins[1] * bins[2];
  std::vector<std::uint32_t> bin_start(bin_count + 1, 0), bin_particles(n);
  std::vector<std::uint32_t> particle_bin(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = particles.x[i];
    const std::size_t b =
        (static_cast<std::size_t>(bin_coordinate(x, 2)) * bins[1] + bin_coordinate(x, 1)) * bins[0] +
        bin_coordinate(x, 0);
    particle_bin[i] = static_cast<std::uint32_t>(b);
    ++bin_start[b + 1];
  }
  for (std::size_t b = 0; b < bin_count; ++b) bin_start[b + 1] += bin_start[b];
  {
    std::vector<std::uint32_t> fill(bin_start.begin(), bin_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      bin_particles[fill[particle_bin[i]]++] = static_cast<std::uint32_t>(i);
  }

  // Stencil offsets per dimension, without repeats when a periodic direction has < 3 bins.
  std::array<std::vector<int>, 3> offsets;
  for (int d = 0; d < 3; ++d) {
    if (bins[d] == 1)
      offsets[d] = {0};
    else if (bins[d] == 2 && domain.periodic[d])
      offsets[d] = {0, 1};
    else
      offsets[d] = {-1, 0, 1};
  }

  // 3. Pairs (id_i < id_j) closer than r_i + r_j + skin. Frozen-frozen pairs never interact.
  first.clear();
  second.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& xi = particles.x[i];
    const int b0[3] = {bin_coordinate(xi, 0), bin_coordinate(xi, 1), bin_coordinate(xi, 2)};
    for (int oz : offsets[2]) {
      int bz = b0[2] + oz;
      if (domain.periodic[2])
        bz = (bz + bins[2]) % bins[2];
      else if (bz < 0 || bz >= bins[2])
        continue;
      for (int oy : offsets[1]) {
        int by = b0[1] + oy;
        if (domain.periodic[1])
          by = (by + bins[1]) % bins[1];
        else if (by < 0 || by >= bins[1])
          continue;
        for (int ox : offsets[0]) {
          int bx = b0[0] + ox;
          if (domain.periodic[0])
            bx = (bx + bins[0]) % bins[0];
          else if (bx < 0 || bx >= bins[0])
            continue;
          const std::size_t b = (static_cast<std::size_t>(bz) * bins[1] + by) * bins[0] + bx;
          for (std::uint32_t k = bin_start[b]; k < bin_start[b + 1]; ++k) {
            const std::uint32_t j = bin_particles[k];
            if (particles.id[j] <= particles.id[i]) continue;  // each pair once: first = smaller id
            if (particles.frozen[i] && particles.frozen[j]) continue;
            const double reach = particles.radius[i] + particles.radius[j] + skin;
            if (norm2(domain.minimum_image(xi - particles.x[j])) < reach * reach) {
              first.push_back(static_cast<std::uint32_t>(i));
              second.push_back(j);
            }
          }
        }
      }
    }
  }
  // Within one row, order pairs by the partner's global id.
  {
    std::size_t start = 0;
    while (start < first.size()) {
      std::size_t end = start;
      while (end < first.size() && first[end] == first[start]) ++end;
      std::sort(second.begin() + static_cast<std::ptrdiff_t>(start),
                second.begin() + static_cast<std::ptrdiff_t>(end),
                [&](std::uint32_t a, std::uint32_t b) { return particles.id[a] < particles.id[b]; });
      start = end;
    }
  }

  // 4. Restore history by global ids.
  const std::size_t pairs = first.size();
  refill(touching, pairs, std::uint8_t{0});
  refill(shear, pairs, Vec3{});
  refill(roll, rolling ? pairs : 0, Vec3{});
  refill(pair_result, pairs, PairResult{});
  refill(pair_rolling, rolling ? pairs : 0, Vec3{});
  if (!saved.empty()) {
    for (std::size_t p = 0; p < pairs; ++p) {
      const auto idi = particles.id[first[p]], idj = particles.id[second[p]];
      const auto it = saved.find(PairKey(idi, idj));
      if (it == saved.end()) continue;
      const double sign = idi > idj ? -1.0 : 1.0;
      shear[p] = sign * it->second.shear;
      if (rolling) roll[p] = sign * it->second.roll;
      touching[p] = 1;
    }
  }

  // 5. Rows (the pairs of each first particle) and incidence lists (the pairs where a particle
  // is second), both ordered by the partner's global id. Which particle of a pair is first
  // depends only on the ids, so the order of every force sum does not depend on where the
  // particles sit in memory, on when the list was built, or on the number of threads.
  row_offset.assign(n + 1, 0);
  incidence_offset.assign(n + 1, 0);
  for (std::size_t p = 0; p < pairs; ++p) {
    ++row_offset[first[p] + 1];
    ++incidence_offset[second[p] + 1];
  }
  for (std::size_t k = 0; k < n; ++k) {
    row_offset[k + 1] += row_offset[k];
    incidence_offset[k + 1] += incidence_offset[k];
  }
  incidence.resize(pairs);
  {
    std::vector<std::uint32_t> fill(incidence_offset.begin(), incidence_offset.end() - 1);
    for (std::size_t p = 0; p < pairs; ++p) incidence[fill[second[p]]++] = static_cast<std::uint32_t>(p);
  }
  for (std::size_t k = 0; k < n; ++k)
    std::sort(
        incidence.begin() + static_cast<std::ptrdiff_t>(incidence_offset[k]),
        incidence.begin() + static_cast<std::ptrdiff_t>(incidence_offset[k + 1]),
        [&](std::uint32_t a, std::uint32_t b) { return particles.id[first[a]] < particles.id[first[b]]; });

  // 6. The frozen particles in no pair.
  auto idle = [&](std::size_t i) {
    return particles.frozen[i] && row_offset[i] == row_offset[i + 1] &&
           incidence_offset[i] == incidence_offset[i + 1];
  };
  idle_ranges.clear();
  for (std::size_t k = 0; k < n;) {
    if (!idle(k)) {
      ++k;
      continue;
    }
    const std::size_t begin = k;
    while (k < n && idle(k)) ++k;
    idle_ranges.emplace_back(static_cast<std::uint32_t>(begin), static_cast<std::uint32_t>(k));
  }
  own_pairs_ = pairs;
  x_at_build_ = particles.x;
  ids_at_build_ = particles.id;
  skin_ = skin;
  ++builds_;
}

}  // namespace talus
