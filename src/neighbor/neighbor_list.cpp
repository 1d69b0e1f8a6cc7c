#include "neighbor/neighbor_list.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <type_traits>

#include "core/error.h"
#include "core/parallel.h"
#include "core/strings.h"

namespace talus {
namespace {

/// v with n elements, whose values are to be overwritten. When v must grow, its old storage is
/// freed before the new one is taken (a plain resize takes the new first, which made the peak
/// memory of a rebuild the old and the new arrays together), with an eighth to spare for the next
/// builds.
template <class T>
void regrow(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n + n / 8);
  }
  v.resize(n);
}

/// One thread's part of a build: the pairs of its slab (the first thread's go straight to the
/// list), the incidence counts and then fill positions of its particles, its idle ranges. A
/// cache line of its own.
struct alignas(64) BuildScratch {
  std::vector<std::uint32_t> first, second, fill;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> idle;
  std::size_t incidence = 0;
};

/// The history of a touching pair kept across a rebuild: the row of its first particle (the
/// smaller id) in the current memory order, the partner's global id, and the springs seen from
/// the first.
struct SavedPair {
  std::uint32_t row;
  ParticleStore::Id partner;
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

std::vector<std::size_t> NeighborList::balanced_slabs(std::size_t n, std::size_t threads,
                                                      const std::vector<std::size_t>& last_slab,
                                                      const std::vector<double>& last_seconds) {
  std::vector<std::size_t> slab(threads + 1);
  for (std::size_t t = 0; t <= threads; ++t) slab[t] = n * t / threads;
  if (threads < 2 || last_slab.size() != threads + 1 || last_slab.front() != 0 || last_slab.back() != n ||
      last_seconds.size() != threads)
    return slab;
  double total = 0.0;
  for (const double seconds : last_seconds) {
    if (!(seconds >= 0.0)) return slab;
    total += seconds;
  }
  if (!(total > 0.0)) return slab;
  // The time spent before each position, linear within each of the last slabs; the new border t
  // where it reaches t / threads of the total.
  double before = 0.0;
  std::size_t last = 0;
  for (std::size_t t = 1; t < threads; ++t) {
    const double target = total * static_cast<double>(t) / static_cast<double>(threads);
    while (last + 1 < threads && before + last_seconds[last] < target) before += last_seconds[last++];
    const double width = static_cast<double>(last_slab[last + 1] - last_slab[last]);
    const double into = last_seconds[last] > 0.0 ? (target - before) / last_seconds[last] : 0.0;
    const auto position = static_cast<std::size_t>(
        std::llround(static_cast<double>(last_slab[last]) + std::clamp(into, 0.0, 1.0) * width));
    slab[t] = std::clamp(position, slab[t - 1], n);
  }
  return slab;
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

PairResult NeighborList::result_of(std::size_t p) const {
  if (!pair_result.empty()) return pair_result.at(p);
  const std::uint32_t slot = contact_slot.at(p);
  if (slot == 0) return {};
  const std::size_t thread = row_split.size() > 2 ? row_owner(first.at(p)) : 0;
  return contact_scratch.at(thread).result.at(slot);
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
  contact_slot.resize(own_pairs_);
}

void NeighborList::make_mirrors() {
  drop_mirrors();
  if (!roll.empty() || row_split.size() < 2)
    throw ScriptError(
        "internal: mirror pairs need the Hertz loop without rolling resistance and a row split");
  const std::size_t threads = row_split.size() - 1;
  // The pairs across, counted and then placed by the thread of their second particle.
  constexpr std::uint32_t kNone = 0xffffffffu;
  std::vector<std::uint32_t> mirror_of(own_pairs_, kNone), second_owner(own_pairs_, kNone);
  mirror_offset.assign(threads + 1, 0);
  for (std::size_t p = 0; p < own_pairs_; ++p) {
    const std::size_t t = row_owner(second[p]);
    if (row_owner(first[p]) == t) continue;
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
  contact_slot.resize(total);
  std::vector<std::uint32_t> fill(mirror_offset.begin(), mirror_offset.end() - 1);
  for (std::size_t p = 0; p < own_pairs_; ++p) {
    if (second_owner[p] == kNone) continue;
    const std::uint32_t m = fill[second_owner[p]]++;
    first[m] = first[p];
    second[m] = second[p];
    touching[m] = touching[p];
    shear[m] = shear[p];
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

void NeighborList::plan_border_traffic(const std::vector<std::uint8_t>& frozen) {
  if (!mirrors_current() || frozen.size() + 1 != row_offset.size())
    throw ScriptError("internal: the border plan needs current mirror pairs and a flag for every particle");
  const std::size_t threads = row_split.size() - 1;
  if (contact_scratch.size() < threads) contact_scratch.resize(threads);
  for (std::size_t t = 0; t < threads; ++t) {
    contact_scratch[t].border.clear();
    contact_scratch[t].border_readers = 0;
  }
  // Thread t reads the second particles of its rows' pairs and the first of its mirrors.
  for (std::size_t t = 0; t < threads; ++t) {
    const std::size_t begin = row_split[t], end = row_split[t + 1];
    auto read_by_t = [&](std::uint32_t k) {
      if ((k >= begin && k < end) || frozen[k]) return;
      ContactScratch& owner = contact_scratch[row_owner(k)];
      owner.border.push_back(k);
      if (t < kBorderPlanThreads) owner.border_readers |= std::uint64_t{1} << t;
    };
    for (std::uint32_t p = row_offset[begin]; p < row_offset[end]; ++p) read_by_t(second[p]);
    for (std::uint32_t p = mirror_offset[t]; p < mirror_offset[t + 1]; ++p) read_by_t(first[p]);
  }
  constexpr std::size_t align = NeighborList::kRowAlignment;
  for (std::size_t t = 0; t < threads; ++t) {
    ContactScratch& scratch = contact_scratch[t];
    std::vector<std::uint32_t>& border = scratch.border;
    std::sort(border.begin(), border.end());
    border.erase(std::unique(border.begin(), border.end()), border.end());
    const std::size_t begin = row_split[t], end = row_split[t + 1], middle = begin + (end - begin) / 2;
    // The border's rows at either end of the range, to whole blocks.
    std::size_t low = begin, high = end;
    for (const std::uint32_t k : border)
      if (k < middle)
        low = k + 1;
      else
        high = std::min<std::size_t>(high, k);
    scratch.interior_begin = std::min(end, (low + align - 1) / align * align);
    scratch.interior_end = std::max(scratch.interior_begin, high / align * align);
    // A particle in the middle read by others (a periodic wrap), or readers beyond the mask:
    // no interior.
    const bool middle_read = std::any_of(border.begin(), border.end(), [&](std::uint32_t k) {
      return k >= scratch.interior_begin && k < scratch.interior_end;
    });
    if (middle_read || threads > kBorderPlanThreads) scratch.interior_begin = scratch.interior_end = begin;
  }
  plan_build_ = builds_;
  plan_split_ = row_split;
}

void NeighborList::build(const ParticleStore& particles, const Domain& domain, double skin, bool rolling) {
  const std::size_t n = particles.size();
  if (n > 0xffffffffu / 2) throw ScriptError("too many particles for the neighbour list");

  drop_mirrors();
  // 1. The history of the touching pairs, each by the row of its first particle (the one with
  // the smaller id) in the current memory order and its partner's global id: the new list's
  // order, in which step 4 finds it again by one merge. The ids are those at the previous build:
  // particles may have been moved in memory (sort_particles) or deleted since.
  std::vector<SavedPair> saved;
  {
    const bool same_order = ids_at_build_.size() == n &&
                            std::equal(ids_at_build_.begin(), ids_at_build_.end(), particles.id.begin());
    // After a reordering, the current row of each id: from an array when the ids are dense (as
    // create_particles and read_data make them), else by the store's lookup.
    constexpr std::uint32_t kGone = 0xffffffffu;
    std::vector<std::uint32_t> row_of_id;
    if (!same_order && n > 0) {
      const auto [lowest, highest] = std::minmax_element(particles.id.begin(), particles.id.end());
      if (*lowest >= 0 && *highest <= static_cast<ParticleStore::Id>(4 * n + 1024)) {
        row_of_id.assign(static_cast<std::size_t>(*highest) + 1, kGone);
        for (std::size_t i = 0; i < n; ++i)
          row_of_id[static_cast<std::size_t>(particles.id[i])] = static_cast<std::uint32_t>(i);
      }
    }
    auto current_row = [&](ParticleStore::Id id_now, long long row_at_build) -> long long {
      if (same_order && row_at_build >= 0) return row_at_build;
      if (!row_of_id.empty()) {
        if (id_now < 0 || id_now >= static_cast<ParticleStore::Id>(row_of_id.size())) return -1;
        const std::uint32_t row = row_of_id[static_cast<std::size_t>(id_now)];
        return row == kGone ? -1 : row;
      }
      return particles.local_index(id_now);
    };
    saved.reserve(touching_count() + restored_.size());
    // The pair (id_i, id_j) seen from the particle with the smaller id, at its current row; a pair
    // whose first particle is gone is dropped (one whose partner is gone matches no new pair).
    auto keep = [&](ParticleStore::Id id_i, ParticleStore::Id id_j, long long row_i, long long row_j,
                    const Vec3& shear_from_i, const Vec3& roll_from_i) {
      const bool flip = id_i > id_j;
      const long long row = flip ? current_row(id_j, row_j) : current_row(id_i, row_i);
      if (row < 0) return;
      const double sign = flip ? -1.0 : 1.0;
      saved.push_back(
          {static_cast<std::uint32_t>(row), flip ? id_i : id_j, sign * shear_from_i, sign * roll_from_i});
    };
    for (std::size_t p = 0; p < first.size(); ++p)
      if (touching[p])
        keep(ids_at_build_[first[p]], ids_at_build_[second[p]], first[p], second[p], shear[p],
             roll.empty() ? Vec3{} : roll[p]);
    // History restored from a restart file (by ids only): after the list's, so that it wins.
    for (const SavedContact& contact : restored_)
      keep(contact.first, contact.second, -1, -1, contact.shear, contact.roll);
    restored_.clear();
    // A restored contact stays after one of the list's with the same ids (stable).
    auto before = [](const SavedPair& a, const SavedPair& b) {
      return a.row != b.row ? a.row < b.row : a.partner < b.partner;
    };
    if (!std::is_sorted(saved.begin(), saved.end(), before))
      std::stable_sort(saved.begin(), saved.end(), before);
  }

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

  // 3. Pairs (id_i < id_j) closer than r_i + r_j + skin. Frozen-frozen pairs never interact.
  // The cells a cell reaches along each axis (itself and its neighbours, wrapped across a
  // periodic direction, each once when that direction has fewer than 3 cells). Along x, whose
  // cells are consecutive in the bin order, they are one or two runs of consecutive cells, whose
  // particles are then one run of bin_particles each.
  struct AxisReach {
    std::array<int, 3> cell{};
    int count = 0;
  };
  std::array<std::vector<AxisReach>, 3> reach;
  for (int d = 0; d < 3; ++d) {
    reach[d].resize(static_cast<std::size_t>(bins[d]));
    for (int c = 0; c < bins[d]; ++c) {
      std::array<int, 3> cells{};
      int count = 0;
      for (int offset = -1; offset <= 1; ++offset) {
        int b = c + offset;
        if (domain.periodic[d])
          b = (b + bins[d]) % bins[d];
        else if (b < 0 || b >= bins[d])
          continue;
        if (std::find(cells.begin(), cells.begin() + count, b) == cells.begin() + count) cells[count++] = b;
      }
      for (int k = 1; k < count; ++k)  // at most three: insertion
        for (int m = k; m > 0 && cells[m - 1] > cells[m]; --m) std::swap(cells[m - 1], cells[m]);
      reach[d][static_cast<std::size_t>(c)] = {cells, count};
    }
  }
  // Along x, runs [first, last] of consecutive cells.
  struct CellRuns {
    std::array<std::pair<int, int>, 3> run{};
    int count = 0;
  };
  std::vector<CellRuns> x_runs(static_cast<std::size_t>(bins[0]));
  for (std::size_t c = 0; c < x_runs.size(); ++c) {
    const AxisReach& r = reach[0][c];
    CellRuns& runs = x_runs[c];
    for (int k = 0; k < r.count; ++k) {
      if (runs.count > 0 && runs.run[static_cast<std::size_t>(runs.count - 1)].second + 1 == r.cell[k])
        runs.run[static_cast<std::size_t>(runs.count - 1)].second = r.cell[k];
      else
        runs.run[static_cast<std::size_t>(runs.count++)] = {r.cell[k], r.cell[k]};
    }
  }
  // The pairs of particles [begin, end) in row order (by first particle, each row by the partner's
  // global id), appended to `pair_first` and `pair_second`.
  const MinimumImage image = domain.image();
  const Vec3* const x = particles.x.data();
  const double* const radius = particles.radius.data();
  const ParticleStore::Id* const id = particles.id.data();
  const std::uint8_t* const frozen = particles.frozen.data();
  auto find_pairs = [&](std::size_t begin, std::size_t end, std::vector<std::uint32_t>& pair_first,
                        std::vector<std::uint32_t>& pair_second) {
    std::vector<std::uint32_t> row;  // the partners of one particle, found without a branch
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 xi = x[i];
      const ParticleStore::Id id_i = id[i];
      const std::uint8_t frozen_i = frozen[i];
      const double radius_i = radius[i];
      const std::size_t cell = particle_bin[i];
      const std::size_t cx = cell % static_cast<std::size_t>(bins[0]);
      const std::size_t cy = cell / static_cast<std::size_t>(bins[0]) % static_cast<std::size_t>(bins[1]);
      const std::size_t cz = cell / (static_cast<std::size_t>(bins[0]) * static_cast<std::size_t>(bins[1]));
      const AxisReach& along_z = reach[2][cz];
      const AxisReach& along_y = reach[1][cy];
      const CellRuns& along_x = x_runs[cx];
      // The runs of bin_particles in reach, and their length (a bound on the partners).
      std::array<std::pair<std::uint32_t, std::uint32_t>, 27> runs;
      std::size_t run_count = 0, candidates = 0;
      for (int a = 0; a < along_z.count; ++a)
        for (int b = 0; b < along_y.count; ++b) {
          const std::size_t cells_row =
              (static_cast<std::size_t>(along_z.cell[a]) * bins[1] + along_y.cell[b]) * bins[0];
          for (int r = 0; r < along_x.count; ++r) {
            const auto [lo, hi] = along_x.run[static_cast<std::size_t>(r)];
            const std::uint32_t from = bin_start[cells_row + lo], to = bin_start[cells_row + hi + 1];
            runs[run_count++] = {from, to};
            candidates += to - from;
          }
        }
      if (row.size() < candidates) row.resize(candidates);
      // Each candidate is written and kept when it pairs (a coin toss a branch would lose):
      // each pair once, first = the smaller id; frozen-frozen pairs never interact.
      std::size_t found = 0;
      for (std::size_t r = 0; r < run_count; ++r)
        for (std::uint32_t k = runs[r].first; k < runs[r].second; ++k) {
          const std::uint32_t j = bin_particles[k];
          const double contact = radius_i + radius[j] + skin;
          const bool pairs =
              (id[j] > id_i) & ((frozen_i & frozen[j]) == 0) & (norm2(image(xi - x[j])) < contact * contact);
          row[found] = j;
          found += pairs ? 1 : 0;
        }
      // Within one row, pairs by the partner's global id.
      std::sort(row.begin(), row.begin() + static_cast<std::ptrdiff_t>(found),
                [&](std::uint32_t a, std::uint32_t b) { return id[a] < id[b]; });
      pair_second.insert(pair_second.end(), row.begin(), row.begin() + static_cast<std::ptrdiff_t>(found));
      pair_first.resize(pair_second.size(), static_cast<std::uint32_t>(i));
    }
  };
  // On several threads, each finds the pairs of a slab of particles, and the slabs' pairs, in
  // slab order, are the list one thread finds: the same for any number of threads and any slabs.
  // The slabs share the last build's time evenly (balanced_slabs); chunks handed out in turn would
  // cost more in cache lines passed between the cores than they gain.
  const int team = team_threads(static_cast<std::ptrdiff_t>(n), kParallelMinimum);
  const auto threads = static_cast<std::size_t>(team);
  const std::vector<std::size_t> slab = balanced_slabs(n, threads, build_slab_, build_seconds_);
  std::vector<BuildScratch> build_scratch(threads);
  first.clear();
  second.clear();
  using Clock = std::chrono::steady_clock;
  std::vector<double> slab_seconds(threads, 0.0);
  ThreadTeam::instance().run(team, [&](const TeamMember& member) {
    const Clock::time_point start = Clock::now();
    const auto t = static_cast<std::size_t>(member.thread());
    BuildScratch& scratch = build_scratch[t];
    scratch.first.clear();
    scratch.second.clear();
    find_pairs(slab[t], slab[t + 1], t == 0 ? first : scratch.first, t == 0 ? second : scratch.second);
    slab_seconds[t] = std::chrono::duration<double>(Clock::now() - start).count();
  });
  std::vector<std::size_t> pair_begin(threads + 1, 0);
  pair_begin[1] = first.size();
  for (std::size_t t = 1; t < threads; ++t) pair_begin[t + 1] = pair_begin[t] + build_scratch[t].first.size();
  const std::size_t pairs = pair_begin[threads];
  first.resize(pairs);  // the first slab's pairs are already there
  second.resize(pairs);
  regrow(touching, pairs);
  regrow(shear, pairs);
  regrow(roll, rolling ? pairs : 0);
  regrow(contact_slot, pairs);
  regrow(pair_rolling, rolling ? pairs : 0);
  regrow(incidence, pairs);
  row_offset.resize(n + 1);
  incidence_offset.resize(n + 1);
  x_at_build_.resize(n);
  ids_at_build_.resize(n);

  // 4. Each slab's pairs in place, with the saved history back on those that kept touching (by
  // row and partner id), and the slab's rows (the pairs of each first particle, ordered by the
  // partner's global id). Which particle of a pair is first depends only on the ids, so the
  // order of every force sum does not depend on where the particles sit in memory, on when the
  // list was built, or on the number of threads. Then each slab counts the pairs whose second
  // particle is its own.
  ThreadTeam::instance().run(team, [&](const TeamMember& member) {
    const auto t = static_cast<std::size_t>(member.thread());
    BuildScratch& scratch = build_scratch[t];
    const std::size_t begin = slab[t], end = slab[t + 1], p_begin = pair_begin[t], p_end = pair_begin[t + 1];
    if (t > 0) {
      std::copy(scratch.first.begin(), scratch.first.end(),
                first.begin() + static_cast<std::ptrdiff_t>(p_begin));
      std::copy(scratch.second.begin(), scratch.second.end(),
                second.begin() + static_cast<std::ptrdiff_t>(p_begin));
    }
    // The slab's pairs start with no history.
    auto clear = [&](auto& v) {
      using T = typename std::decay_t<decltype(v)>::value_type;
      std::fill(v.begin() + static_cast<std::ptrdiff_t>(p_begin),
                v.begin() + static_cast<std::ptrdiff_t>(p_end), T{});
    };
    clear(touching);
    clear(shear);
    clear(contact_slot);
    if (rolling) {
      clear(roll);
      clear(pair_rolling);
    }
    // Pairs and saved history both run by row, then partner id: one merge. Of several entries
    // for one pair, the last (a restored contact) counts.
    std::size_t next = static_cast<std::size_t>(
        std::lower_bound(saved.begin(), saved.end(), begin,
                         [](const SavedPair& s, std::size_t row) { return s.row < row; }) -
        saved.begin());
    for (std::size_t p = p_begin; p < p_end && next < saved.size(); ++p) {
      const std::uint32_t row = first[p];
      const ParticleStore::Id partner = particles.id[second[p]];
      while (next < saved.size() &&
             (saved[next].row < row || (saved[next].row == row && saved[next].partner < partner)))
        ++next;
      std::size_t match = next;
      while (match < saved.size() && saved[match].row == row && saved[match].partner == partner) ++match;
      if (match == next) continue;
      const SavedPair& history = saved[match - 1];
      shear[p] = history.shear;
      if (rolling) roll[p] = history.roll;
      touching[p] = 1;
      next = match;
    }
    // Rows: the slab's pairs run by first particle.
    for (std::size_t k = begin, p = p_begin; k < end; ++k) {
      row_offset[k] = static_cast<std::uint32_t>(p);
      while (p < p_end && first[p] == k) ++p;
    }
    if (t + 1 == threads) row_offset[n] = static_cast<std::uint32_t>(pairs);
    std::copy(particles.x.begin() + static_cast<std::ptrdiff_t>(begin),
              particles.x.begin() + static_cast<std::ptrdiff_t>(end),
              x_at_build_.begin() + static_cast<std::ptrdiff_t>(begin));
    std::copy(particles.id.begin() + static_cast<std::ptrdiff_t>(begin),
              particles.id.begin() + static_cast<std::ptrdiff_t>(end),
              ids_at_build_.begin() + static_cast<std::ptrdiff_t>(begin));
    // The slab's incidence counts, by particle, from where each slab found its pairs (the list's
    // own arrays are being filled by the other threads).
    std::vector<std::uint32_t>& count = scratch.fill;
    count.assign(end - begin, 0u);
    for (std::size_t u = 0; u < threads; ++u) {
      const std::uint32_t* found = u == 0 ? second.data() : build_scratch[u].second.data();
      const std::size_t found_count = pair_begin[u + 1] - pair_begin[u];
      for (std::size_t q = 0; q < found_count; ++q)
        if (const std::uint32_t j = found[q]; j >= begin && j < end) ++count[j - begin];
    }
    scratch.incidence = 0;
    for (const std::uint32_t c : count) scratch.incidence += c;
  });

  // 5. Incidence lists (the pairs where a particle is second), ordered by the partner's global
  // id, slab by slab; and the frozen particles in no pair.
  std::vector<std::size_t> incidence_begin(threads + 1, 0);
  for (std::size_t t = 0; t < threads; ++t)
    incidence_begin[t + 1] = incidence_begin[t] + build_scratch[t].incidence;
  incidence_offset[0] = 0;
  ThreadTeam::instance().run(team, [&](const TeamMember& member) {
    const auto t = static_cast<std::size_t>(member.thread());
    BuildScratch& scratch = build_scratch[t];
    const std::size_t begin = slab[t], end = slab[t + 1];
    // The counts become offsets, and fill positions.
    auto offset = static_cast<std::uint32_t>(incidence_begin[t]);
    std::vector<std::uint32_t>& fill = scratch.fill;
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t count = fill[k - begin];
      fill[k - begin] = offset;
      incidence_offset[k] = offset;
      offset += count;
    }
    if (t + 1 == threads) incidence_offset[n] = offset;
    for (std::size_t p = 0; p < pairs; ++p)
      if (const std::uint32_t j = second[p]; j >= begin && j < end)
        incidence[fill[j - begin]++] = static_cast<std::uint32_t>(p);
    for (std::size_t k = begin; k < end; ++k)
      std::sort(
          incidence.begin() + static_cast<std::ptrdiff_t>(incidence_offset[k]),
          incidence.begin() + static_cast<std::ptrdiff_t>(fill[k - begin]),
          [&](std::uint32_t a, std::uint32_t b) { return particles.id[first[a]] < particles.id[first[b]]; });
    // The frozen particles in no pair, as ranges.
    auto idle = [&](std::size_t i) {
      return particles.frozen[i] && row_offset[i] == row_offset[i + 1] &&
             incidence_offset[i] == fill[i - begin];
    };
    scratch.idle.clear();
    for (std::size_t k = begin; k < end;) {
      if (!idle(k)) {
        ++k;
        continue;
      }
      const std::size_t from = k;
      while (k < end && idle(k)) ++k;
      scratch.idle.emplace_back(static_cast<std::uint32_t>(from), static_cast<std::uint32_t>(k));
    }
  });
  // The slabs' idle ranges, joined where one ends at the next one's start.
  idle_ranges.clear();
  for (std::size_t t = 0; t < threads; ++t)
    for (const auto& range : build_scratch[t].idle) {
      if (!idle_ranges.empty() && idle_ranges.back().second == range.first)
        idle_ranges.back().second = range.second;
      else
        idle_ranges.push_back(range);
    }
  build_slab_ = slab;
  build_seconds_ = slab_seconds;
  own_pairs_ = pairs;
  skin_ = skin;
  ++builds_;
}

}  // namespace talus
