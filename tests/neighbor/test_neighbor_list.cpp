#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <set>
#include <tuple>
#include <vector>

#include "neighbor/neighbor_list.h"
#include "support/thread_count.h"

namespace talus {
namespace {

/// Three spheres of radius 0.5 on the x axis at 0, 1.05 and 2.2, plus one far away.
ParticleStore line_of_spheres() {
  ParticleStore p;
  p.add(7, 1, 1.0, 1000.0, {0.0, 5.0, 5.0});
  p.add(3, 1, 1.0, 1000.0, {1.05, 5.0, 5.0});
  p.add(9, 1, 1.0, 1000.0, {2.2, 5.0, 5.0});
  p.add(4, 1, 1.0, 1000.0, {8.0, 5.0, 5.0});
  return p;
}

Domain box(bool periodic_x) {
  Domain d;
  d.created = true;
  d.ntypes = 1;
  d.lo = {0, 0, 0};
  d.hi = {10, 10, 10};
  d.periodic = {periodic_x, false, false};
  return d;
}

TEST(NeighborList, PairsWithinSkinWithTheSmallerIdFirst) {
  const ParticleStore p = line_of_spheres();
  NeighborList list;
  list.build(p, box(false), 0.1);
  // Gaps: 0-1: 0.05 (in the skin), 1-2: 0.15 (outside), 0-3 and others far.
  ASSERT_EQ(list.pair_count(), 1u);
  EXPECT_EQ(p.id[list.first[0]], 3);  // ids 7 and 3: 3 is first
  EXPECT_EQ(p.id[list.second[0]], 7);
  EXPECT_EQ(list.row_offset[1] - list.row_offset[0], 0u);
  EXPECT_EQ(list.incidence_offset[1] - list.incidence_offset[0], 1u);  // id 7 is second
}

TEST(NeighborList, PeriodicImagesAreNeighbours) {
  ParticleStore p;
  p.add(1, 1, 1.0, 1000.0, {0.4, 5.0, 5.0});
  p.add(2, 1, 1.0, 1000.0, {9.65, 5.0, 5.0});  // 0.75 apart across x = 0: overlapping by 0.25
  NeighborList list;
  list.build(p, box(true), 0.1);
  EXPECT_EQ(list.pair_count(), 1u);
  NeighborList closed;
  closed.build(p, box(false), 0.1);
  EXPECT_EQ(closed.pair_count(), 0u);
}

TEST(NeighborList, HistoryFollowsIdsThroughReorderingAndDeletion) {
  ParticleStore p = line_of_spheres();
  NeighborList list;
  list.build(p, box(false), 0.1);
  list.touching[0] = 1;
  list.shear[0] = Vec3{1e-6, 2e-6, 0};  // seen from id 3 (first)
  // Reverse the memory order and delete id 9: the pair (3, 7) keeps its history.
  p.permute({3, 2, 1, 0});
  std::vector<bool> doomed(p.size(), false);
  doomed[static_cast<std::size_t>(p.local_index(9))] = true;
  p.remove_if(doomed);
  list.build(p, box(false), 0.1);
  ASSERT_EQ(list.pair_count(), 1u);
  EXPECT_EQ(p.id[list.first[0]], 3);
  EXPECT_EQ(list.touching[0], 1);
  EXPECT_EQ(list.shear[0].x, 1e-6);
  EXPECT_EQ(list.shear[0].y, 2e-6);
}

/// A random polydisperse cloud of `count` spheres (radius 0.3 to 0.5) in `domain`, ids in random
/// order from `first_id`, one in five frozen, put in spatial order as a run would.
ParticleStore random_cloud(const Domain& domain, int count, ParticleStore::Id first_id, std::uint64_t seed) {
  std::uint64_t state = seed;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  std::vector<ParticleStore::Id> ids(static_cast<std::size_t>(count));
  // Three apart: from 1 they are dense (below 4 n: NeighborList::build finds rows by an array).
  for (int k = 0; k < count; ++k) ids[static_cast<std::size_t>(k)] = first_id + 3 * k;
  for (int k = count - 1; k > 0; --k)
    std::swap(ids[static_cast<std::size_t>(k)], ids[static_cast<std::size_t>(uniform() * (k + 1))]);
  ParticleStore p;
  for (int k = 0; k < count; ++k) {
    Vec3 x;
    for (int d = 0; d < 3; ++d) x[d] = domain.lo[d] + domain.length(d) * uniform();
    p.add(ids[static_cast<std::size_t>(k)], 1, 2.0 * (0.3 + 0.2 * uniform()), 1000.0, x);
  }
  for (std::size_t k = 0; k < p.size(); k += 5) p.frozen[k] = 1;
  p.permute(spatial_order(p, domain, 1.2));
  return p;
}

/// Every pair by brute force, in the list's order: by first particle (the smaller id) in
/// memory order, then by the partner's id; frozen pairs left out.
std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const ParticleStore& p,
                                                                       const Domain& domain, double skin) {
  std::vector<std::tuple<std::uint32_t, ParticleStore::Id, std::uint32_t>> found;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = 0; j < p.size(); ++j) {
      if (p.id[j] <= p.id[i] || (p.frozen[i] && p.frozen[j])) continue;
      const double reach = p.radius[i] + p.radius[j] + skin;
      if (norm2(domain.minimum_image(p.x[i] - p.x[j])) < reach * reach) found.emplace_back(i, p.id[j], j);
    }
  std::sort(found.begin(), found.end());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (const auto& [i, id_j, j] : found) pairs.emplace_back(i, j);
  return pairs;
}

// The binned search finds the pairs brute force finds, in the same order, on one and two
// threads (above kParallelMinimum particles), in boxes periodic along none, one or all axes,
// with periodic axes of two cells and a fixed axis of one.
TEST(NeighborList, BinnedSearchFindsTheBruteForcePairsOnAnyThreadCount) {
  struct Case {
    Vec3 hi;
    std::array<bool, 3> periodic;
  };
  const double skin = 0.1;  // cutoff 1.1: a periodic length of 2.5 is two cells, 0.9 one
  const std::vector<Case> cases = {{{16.0, 12.0, 8.0}, {false, false, false}},
                                   {{16.0, 12.0, 2.5}, {false, false, true}},
                                   {{2.5, 30.0, 0.9}, {true, false, false}},
                                   {{12.0, 9.0, 9.0}, {true, true, true}}};
  for (const Case& c : cases) {
    Domain domain = box(false);
    domain.hi = c.hi;
    domain.periodic = c.periodic;
    const ParticleStore p = random_cloud(domain, 2600, 1, 99);
    const auto expected = brute_force_pairs(p, domain, skin);
    ASSERT_GT(expected.size(), 1000u);
    for (int threads : {1, 2}) {
      const testing::ThreadCount thread_count(threads);
      NeighborList list;
      list.build(p, domain, skin);
      ASSERT_EQ(list.pair_count(), expected.size()) << "threads " << threads << ", box " << c.hi.x;
      for (std::size_t q = 0; q < expected.size(); ++q) {
        ASSERT_EQ(list.first[q], expected[q].first) << "pair " << q << ", threads " << threads;
        ASSERT_EQ(list.second[q], expected[q].second) << "pair " << q << ", threads " << threads;
      }
    }
  }
}

// The parallel build gives the whole list one thread gives, to the bit: pairs, history carried
// from the last build (through a reordering), rows, incidence lists, idle ranges and the
// positions at the build, on two, three and four threads, with slabs balanced on any times.
TEST(NeighborList, BuildGivesTheSameListOnAnyThreadCountAndSlabs) {
  Domain domain = box(false);
  domain.hi = {16.0, 12.0, 2.5};
  domain.periodic = {false, false, true};
  ParticleStore start = random_cloud(domain, 2600, 1, 17);
  // A frozen base, whose lower particles touch no moving one (idle ranges).
  for (std::size_t k = 0; k < start.size(); ++k)
    if (start.x[k].y < 4.0) start.frozen[k] = 1;
  // A second state: every particle nudged, the memory order reversed.
  ParticleStore moved = start;
  for (std::size_t k = 0; k < moved.size(); ++k) moved.x[k].x += 0.01 * static_cast<double>(k % 7) - 0.03;
  std::vector<std::uint32_t> reverse(moved.size());
  for (std::size_t k = 0; k < moved.size(); ++k)
    reverse[k] = static_cast<std::uint32_t>(moved.size() - 1 - k);
  moved.permute(reverse);
  auto build_twice = [&](int threads) {
    const testing::ThreadCount thread_count(threads);
    NeighborList list;
    list.build(start, domain, 0.1);
    for (std::size_t q = 0; q < list.pair_count(); q += 3) {
      list.touching[q] = 1;
      list.shear[q] = Vec3{1e-7 * static_cast<double>(q), -2e-7, 3e-7 * static_cast<double>(list.first[q])};
    }
    // Several builds of the same state, so that the slabs follow the measured times.
    for (int build = 0; build < 3; ++build) list.build(moved, domain, 0.1);
    return list;
  };
  const NeighborList one = build_twice(1);
  ASSERT_GT(one.pair_count(), 1000u);
  ASSERT_GT(one.touching_count(), 100u);
  ASSERT_FALSE(one.idle_ranges.empty());
  for (int threads : {2, 3, 4}) {
    const NeighborList many = build_twice(threads);
    EXPECT_EQ(many.first, one.first) << threads << " threads";
    EXPECT_EQ(many.second, one.second) << threads << " threads";
    EXPECT_EQ(many.touching, one.touching) << threads << " threads";
    ASSERT_EQ(many.shear.size(), one.shear.size());
    for (std::size_t q = 0; q < one.shear.size(); ++q)
      ASSERT_TRUE(many.shear[q].x == one.shear[q].x && many.shear[q].y == one.shear[q].y &&
                  many.shear[q].z == one.shear[q].z)
          << "pair " << q << ", " << threads << " threads";
    EXPECT_EQ(many.row_offset, one.row_offset) << threads << " threads";
    EXPECT_EQ(many.incidence_offset, one.incidence_offset) << threads << " threads";
    EXPECT_EQ(many.incidence, one.incidence) << threads << " threads";
    EXPECT_EQ(many.idle_ranges, one.idle_ranges) << threads << " threads";
    EXPECT_EQ(many.moving_ranges, one.moving_ranges) << threads << " threads";
    EXPECT_EQ(many.contact_slot, one.contact_slot) << threads << " threads";
    EXPECT_TRUE(many.built_for(moved.size()));
    const DriftFollowUp follow_up = many.drift_follow_up(domain, true);
    for (std::size_t k = 0; k < moved.size(); ++k)
      ASSERT_TRUE(follow_up.built[k].x == moved.x[k].x && follow_up.built[k].y == moved.x[k].y &&
                  follow_up.built[k].z == moved.x[k].z)
          << "particle " << k << ", " << threads << " threads";
  }
}

// The build's slabs share the last build's time evenly, the cost per particle taken as even
// within each of its slabs: 3 s for particles [0, 50) and 1 s for [50, 100) put the half-way
// point at 2 s, two thirds into the first slab (particle 33); three slabs of 1, 1 and 4 s over
// 30, 30 and 40 particles put the thirds of 6 s at 2 s (end of the second slab, 60) and 4 s
// (half of the third, 80). Other counts, or no time, give equal slabs.
TEST(NeighborList, BuildSlabsShareTheLastBuildsTimeEvenly) {
  EXPECT_EQ(NeighborList::balanced_slabs(100, 2, {0, 50, 100}, {3.0, 1.0}),
            (std::vector<std::size_t>{0, 33, 100}));
  EXPECT_EQ(NeighborList::balanced_slabs(100, 3, {0, 30, 60, 100}, {1.0, 1.0, 4.0}),
            (std::vector<std::size_t>{0, 60, 80, 100}));
  EXPECT_EQ(NeighborList::balanced_slabs(100, 2, {0, 50, 100}, {1.0, 1.0}),
            (std::vector<std::size_t>{0, 50, 100}));
  EXPECT_EQ(NeighborList::balanced_slabs(101, 2, {0, 50, 100}, {3.0, 1.0}),
            (std::vector<std::size_t>{0, 50, 101}));
  EXPECT_EQ(NeighborList::balanced_slabs(100, 3, {0, 50, 100}, {3.0, 1.0}),
            (std::vector<std::size_t>{0, 33, 66, 100}));
  EXPECT_EQ(NeighborList::balanced_slabs(100, 2, {0, 50, 100}, {0.0, 0.0}),
            (std::vector<std::size_t>{0, 50, 100}));
  EXPECT_EQ(NeighborList::balanced_slabs(100, 1, {}, {}), (std::vector<std::size_t>{0, 100}));
}

// The history of touching pairs follows their ids through a reordering in memory and a deletion,
// with dense ids (found by an array) and with sparse ones (by the store's lookup); a restored
// contact replaces the list's history of the same pair.
TEST(NeighborList, HistoryFollowsTheIdsThroughASortDenseOrSparse) {
  Domain domain = box(false);
  domain.hi = {12.0, 9.0, 9.0};
  domain.periodic = {true, false, true};
  for (const ParticleStore::Id first_id : {ParticleStore::Id{1}, ParticleStore::Id{1'000'000'007}}) {
    ParticleStore p = random_cloud(domain, 600, first_id, 5);
    NeighborList list;
    list.build(p, domain, 0.1);
    ASSERT_GT(list.pair_count(), 100u);
    // Every third pair touches, with a history that names it.
    auto history = [](ParticleStore::Id a, ParticleStore::Id b) {
      return Vec3{1e-9 * static_cast<double>(a % 1000), 1e-9 * static_cast<double>(b % 1000), -1e-6};
    };
    std::set<std::pair<ParticleStore::Id, ParticleStore::Id>> touched;
    for (std::size_t q = 0; q < list.pair_count(); q += 3) {
      list.touching[q] = 1;
      list.shear[q] = history(p.id[list.first[q]], p.id[list.second[q]]);
      touched.emplace(p.id[list.first[q]], p.id[list.second[q]]);
    }
    // A restored contact for the first touching pair, with another history.
    const ParticleStore::Id restored_first = p.id[list.first[0]], restored_second = p.id[list.second[0]];
    list.restore_contacts({{restored_first, restored_second, Vec3{7.0, 8.0, 9.0}, Vec3{}}});
    // Reverse the memory order and delete one particle of a touching pair.
    std::vector<std::uint32_t> reverse(p.size());
    for (std::size_t k = 0; k < p.size(); ++k) reverse[k] = static_cast<std::uint32_t>(p.size() - 1 - k);
    const ParticleStore::Id doomed_id = p.id[list.second[3]];
    p.permute(reverse);
    std::vector<bool> doomed(p.size(), false);
    doomed[static_cast<std::size_t>(p.local_index(doomed_id))] = true;
    p.remove_if(doomed);
    std::size_t expected_kept = 0;
    for (const auto& [a, b] : touched) expected_kept += a != doomed_id && b != doomed_id ? 1 : 0;
    ASSERT_LT(expected_kept, touched.size());
    list.build(p, domain, 0.1);
    std::size_t kept = 0;
    for (std::size_t q = 0; q < list.pair_count(); ++q) {
      const ParticleStore::Id a = p.id[list.first[q]], b = p.id[list.second[q]];
      if (!list.touching[q]) {
        EXPECT_EQ(list.shear[q].z, 0.0);
        continue;
      }
      ++kept;
      EXPECT_EQ(touched.count({a, b}), 1u) << "ids " << a << ", " << b;
      const Vec3 expected = a == restored_first && b == restored_second ? Vec3{7.0, 8.0, 9.0} : history(a, b);
      EXPECT_EQ(list.shear[q].x, expected.x) << "ids " << a << ", " << b;
      EXPECT_EQ(list.shear[q].y, expected.y) << "ids " << a << ", " << b;
      EXPECT_EQ(list.shear[q].z, expected.z) << "ids " << a << ", " << b;
    }
    EXPECT_EQ(kept, expected_kept) << "first id " << first_id;
  }
}

// Mirror pairs: a pair whose particles are in two threads' rows is copied once, for its second
// particle's thread, with its history; that thread's incidence list reads the copy; a build or
// drop_mirrors leaves only the list's pairs.
TEST(NeighborList, MirrorPairsCopyThePairsAcrossTheThreadsBorders) {
  // A chain of touching spheres along x, ids in reverse memory order (so that pairs' first
  // particles are the later ones in memory), split into three threads' rows.
  ParticleStore p;
  const int count = 12;
  for (int k = 0; k < count; ++k) p.add(100 - k, 1, 1.0, 1000.0, {0.5 + 0.95 * k, 5.0, 5.0});
  NeighborList list;
  list.build(p, box(false), 0.1);
  ASSERT_EQ(list.pair_count(), static_cast<std::size_t>(count - 1));
  for (std::size_t q = 0; q < list.pair_count(); ++q) {
    list.touching[q] = 1;
    list.shear[q] = Vec3{1e-6 * static_cast<double>(q), 0.0, -2e-6};
  }
  list.row_split = {0, 4, 8, static_cast<std::size_t>(count)};
  list.make_mirrors();
  EXPECT_TRUE(list.mirrors_current());
  // Pairs (3,4) and (7,8) cross: the first particle (smaller id) is the later one in memory,
  // so each is mirrored for the thread of the earlier one.
  ASSERT_EQ(list.mirror_offset.size(), 4u);
  EXPECT_EQ(list.first.size(), list.pair_count() + 2);
  EXPECT_EQ(list.mirror_offset[0], list.pair_count());
  EXPECT_EQ(list.mirror_offset[1] - list.mirror_offset[0], 1u);  // thread 0: pair (4, 3)
  EXPECT_EQ(list.mirror_offset[2] - list.mirror_offset[1], 1u);  // thread 1: pair (8, 7)
  EXPECT_EQ(list.mirror_offset[3] - list.mirror_offset[2], 0u);
  for (std::uint32_t m = list.mirror_offset[0]; m < list.mirror_offset[3]; ++m) {
    const std::uint32_t i = list.first[m], j = list.second[m];
    const std::uint32_t original = list.row_offset[i];
    ASSERT_EQ(list.row_offset[i + 1] - original, 1u);
    EXPECT_EQ(list.second[original], j);
    EXPECT_EQ(list.shear[m].x, list.shear[original].x);
    EXPECT_EQ(list.shear[m].z, -2e-6);
    EXPECT_EQ(list.touching[m], 1);
    // The second particle's incidence entry is the mirror; the original is still in `incidence`.
    ASSERT_EQ(list.incidence_offset[j + 1] - list.incidence_offset[j], 1u);
    EXPECT_EQ(list.mirror_incidence[list.incidence_offset[j]], m);
    EXPECT_EQ(list.incidence[list.incidence_offset[j]], original);
  }
  // Pairs within one thread's rows keep their own entry.
  const std::uint32_t inside = list.incidence_offset[1];
  EXPECT_EQ(list.mirror_incidence[inside], list.incidence[inside]);
  // Another split makes the mirrors stale; dropping them leaves the list as it was built.
  list.row_split = {0, 6, static_cast<std::size_t>(count)};
  EXPECT_FALSE(list.mirrors_current());
  list.drop_mirrors();
  EXPECT_EQ(list.first.size(), list.pair_count());
  EXPECT_EQ(list.shear.size(), list.pair_count());
  EXPECT_EQ(list.touching_count(), list.pair_count());
  list.make_mirrors();
  EXPECT_EQ(list.first.size(), list.pair_count() + 1);
  EXPECT_EQ(list.saved_contacts().size(), list.pair_count());  // mirrors are not saved
  list.build(p, box(false), 0.1);
  EXPECT_FALSE(list.mirrors_current());
  EXPECT_EQ(list.first.size(), list.pair_count());
  EXPECT_EQ(list.touching_count(), list.pair_count());  // history kept, once per pair
}

// The border plan (what the threads wait for instead of a barrier before integrating): every
// moving particle that another thread's rows or mirrors read is in its owner's border, with the
// reader's bit, and outside the owner's interior; nothing else is; frozen particles never are.
// A lattice of 40 x 6 x 6 touching spheres, x slowest in memory, ids scattered, every other row
// of the bottom layer frozen, on three threads' rows (the borders cut through layers of x), in a
// closed box and periodic along x.
TEST(NeighborList, BorderPlanHoldsEveryMovingParticleAnotherThreadReads) {
  constexpr int nx = 40, ny = 6, nz = 6, count = nx * ny * nz;
  constexpr double spacing = 0.98;
  for (const bool periodic_x : {false, true}) {
    ParticleStore p;
    for (int k = 0; k < count; ++k) {
      const int i = k / (ny * nz), j = k / nz % ny, l = k % nz;
      p.add(static_cast<ParticleStore::Id>(k * 7919 % count + 1), 1, 1.0, 1000.0,
            {spacing * (i + 0.5), spacing * (j + 0.5), spacing * (l + 0.5)});
      p.frozen[static_cast<std::size_t>(k)] = l == 0 && j % 2 == 0 ? 1 : 0;
    }
    Domain d = box(periodic_x);
    d.hi = {spacing * nx, spacing * ny, spacing * nz};
    NeighborList list;
    list.build(p, d, 0.1);
    list.row_split = {0, 480, 1056, static_cast<std::size_t>(count)};
    list.make_mirrors();
    EXPECT_FALSE(list.border_plan_current());
    list.plan_border_traffic(p.frozen);
    ASSERT_TRUE(list.border_plan_current());
    const std::string how = periodic_x ? "periodic in x" : "closed";

    // Brute force: per owner, the particles other threads read, and who reads them.
    std::vector<std::set<std::uint32_t>> read(3);
    std::vector<std::uint64_t> readers(3, 0);
    std::size_t frozen_read = 0;
    for (std::size_t t = 0; t < 3; ++t) {
      auto note = [&](std::uint32_t k) {
        const std::size_t owner = k < 480 ? 0 : k < 1056 ? 1 : 2;
        if (owner == t) return;
        if (p.frozen[k]) {
          ++frozen_read;
          return;
        }
        read[owner].insert(k);
        readers[owner] |= std::uint64_t{1} << t;
      };
      for (std::uint32_t q = list.row_offset[list.row_split[t]]; q < list.row_offset[list.row_split[t + 1]];
           ++q)
        note(list.second[q]);
      for (std::uint32_t q = list.mirror_offset[t]; q < list.mirror_offset[t + 1]; ++q) note(list.first[q]);
    }
    EXPECT_GT(frozen_read, 0u) << how;
    for (std::size_t t = 0; t < 3; ++t) {
      const ContactScratch& plan = list.contact_scratch[t];
      const std::string which = how + ", thread " + std::to_string(t);
      EXPECT_EQ(plan.border, std::vector<std::uint32_t>(read[t].begin(), read[t].end())) << which;
      EXPECT_EQ(plan.border_readers, readers[t]) << which;
      // Three layers of 36 particles at most on either side are within reach of a neighbour.
      EXPECT_GT(plan.border.size(), 0u) << which;
      EXPECT_LE(plan.border.size(), 2u * 3u * 30u) << which;
      const std::size_t begin = list.row_split[t], end = list.row_split[t + 1];
      EXPECT_GE(plan.interior_begin, begin) << which;
      EXPECT_LE(plan.interior_end, end) << which;
      EXPECT_EQ(plan.interior_begin % NeighborList::kRowAlignment, 0u) << which;
      EXPECT_EQ(plan.interior_end % NeighborList::kRowAlignment, 0u) << which;
      // The interior is most of the range: 13 to 16 layers a thread, a few of them border.
      EXPECT_GT(plan.interior_end - plan.interior_begin, (end - begin) / 2) << which;
      for (const std::uint32_t k : plan.border)
        EXPECT_TRUE(k < plan.interior_begin || k >= plan.interior_end) << which << ", particle " << k;
    }
    // The first thread's first particles are read across x = 0 only when x is periodic.
    EXPECT_EQ(read[0].count(1) == 1, periodic_x) << how;
    // Another split, or a build, makes the plan stale.
    list.row_split = {0, 512, static_cast<std::size_t>(count)};
    EXPECT_FALSE(list.border_plan_current());
  }
}

// The frozen particles in no pair, whose contact sums the Hertz loop skips: not a frozen one
// with a partner, not a moving one without.
TEST(NeighborList, IdleRangesAreTheFrozenParticlesInNoPair) {
  ParticleStore p = line_of_spheres();  // pair (0, 1); 2 and 3 have none
  p.frozen[0] = 1;
  p.frozen[3] = 1;
  NeighborList list;
  list.build(p, box(false), 0.1);
  ASSERT_EQ(list.pair_count(), 1u);
  ASSERT_EQ(list.idle_ranges.size(), 1u);
  EXPECT_EQ(list.idle_ranges[0], (std::pair<std::uint32_t, std::uint32_t>{3, 4}));
  // All frozen: pairs of two frozen particles are never listed, so every particle is idle.
  std::fill(p.frozen.begin(), p.frozen.end(), std::uint8_t{1});
  list.build(p, box(false), 0.1);
  EXPECT_EQ(list.pair_count(), 0u);
  ASSERT_EQ(list.idle_ranges.size(), 1u);
  EXPECT_EQ(list.idle_ranges[0], (std::pair<std::uint32_t, std::uint32_t>{0, 4}));
}

TEST(NeighborList, RebuildNeededAfterHalfTheSkin) {
  ParticleStore p = line_of_spheres();
  const Domain d = box(false);
  NeighborList list;
  list.build(p, d, 0.1);
  ASSERT_TRUE(list.built_for(p.size()));
  // The run's test (the drift's follow-up) against the list's positions and limit.
  auto moved_too_far = [&] {
    DriftFollowUp follow_up = list.drift_follow_up(d, true);
    follow_up.apply(p.x.data(), 0, static_cast<std::ptrdiff_t>(p.size()));
    return follow_up.moved.load();
  };
  p.x[3].x += 0.049;
  EXPECT_FALSE(moved_too_far());
  p.x[3].x += 0.002;
  EXPECT_TRUE(moved_too_far());
  p.x[3].x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(moved_too_far());  // a NaN always forces the check
}

TEST(NeighborList, SpatialOrderGroupsNearbyParticles) {
  const ParticleStore p = line_of_spheres();
  const auto order = spatial_order(p, box(false), 2.0);
  ASSERT_EQ(order.size(), 4u);
  // All four share y and z; along x the bins are 0, 0, 1, 4 (width 2): memory order by x.
  EXPECT_EQ(order, (std::vector<std::uint32_t>{0, 1, 2, 3}));
}

// Frozen base grains come first within each slab of the slowest direction (x here, bins of
// width 2): the moving grains of a slab are then one range of memory. y and z order the
// rest within a slab.
TEST(NeighborList, SpatialOrderPutsEachSlabsFrozenParticlesFirst) {
  ParticleStore p;
  p.add(1, 1, 1.0, 1000.0, {0.5, 2.5, 5.0});  // slab 0, moving, y bin 1
  p.add(2, 1, 1.0, 1000.0, {0.7, 0.5, 5.0});  // slab 0, frozen, y bin 0
  p.add(3, 1, 1.0, 1000.0, {2.5, 0.5, 5.0});  // slab 1, moving, y bin 0
  p.add(4, 1, 1.0, 1000.0, {1.5, 4.5, 5.0});  // slab 0, frozen, y bin 2
  p.add(5, 1, 1.0, 1000.0, {3.5, 6.5, 5.0});  // slab 1, frozen, y bin 3
  p.frozen = {0, 1, 0, 1, 1};
  const auto order = spatial_order(p, box(false), 2.0);
  // Slab 0: frozen 2 (y bin 0), frozen 4 (y bin 2), moving 1; slab 1: frozen 5, moving 3.
  EXPECT_EQ(order, (std::vector<std::uint32_t>{1, 3, 0, 4, 2}));
}

// The integrator's pieces: the runs of particles that are not frozen, found at the build,
// clipped to the range asked for; the whole range while the list is not built for n.
TEST(NeighborList, MovingRangesSkipTheFrozenParticles) {
  ParticleStore p = line_of_spheres();
  p.add(11, 1, 1.0, 1000.0, {9.0, 5.0, 5.0});
  p.add(12, 1, 1.0, 1000.0, {9.0, 8.0, 5.0});
  p.frozen = {1, 0, 0, 1, 0, 1};
  NeighborList list;
  list.build(p, box(false), 0.1);
  using Ranges = std::vector<std::pair<std::uint32_t, std::uint32_t>>;
  EXPECT_EQ(list.moving_ranges, (Ranges{{1, 3}, {4, 5}}));
  // 1/m as contacts see it: 0 for the frozen, set by the build.
  ASSERT_EQ(list.contact_inverse_mass.size(), 6u);
  EXPECT_EQ(list.contact_inverse_mass[0], 0.0);
  EXPECT_EQ(list.contact_inverse_mass[1], p.inv_mass[1]);
  auto pieces = [&](std::ptrdiff_t begin, std::ptrdiff_t end, std::ptrdiff_t n) {
    std::vector<std::pair<std::ptrdiff_t, std::ptrdiff_t>> out;
    list.for_moving(begin, end, n, [&](std::ptrdiff_t lo, std::ptrdiff_t hi) { out.emplace_back(lo, hi); });
    return out;
  };
  using Pieces = std::vector<std::pair<std::ptrdiff_t, std::ptrdiff_t>>;
  EXPECT_EQ(pieces(0, 6, 6), (Pieces{{1, 3}, {4, 5}}));
  EXPECT_EQ(pieces(2, 5, 6), (Pieces{{2, 3}, {4, 5}}));
  EXPECT_EQ(pieces(3, 4, 6), Pieces{});  // only a frozen particle
  EXPECT_EQ(pieces(5, 6, 6), Pieces{});
  EXPECT_EQ(pieces(0, 7, 7), (Pieces{{0, 7}}));  // built for 6: everything
  EXPECT_EQ(pieces(2, 2, 7), Pieces{});
  // And the frozen pieces between them (fix freeze).
  auto frozen = [&](std::ptrdiff_t begin, std::ptrdiff_t end, std::ptrdiff_t n) {
    Pieces out;
    list.for_frozen(begin, end, n, [&](std::ptrdiff_t lo, std::ptrdiff_t hi) { out.emplace_back(lo, hi); });
    return out;
  };
  EXPECT_EQ(frozen(0, 6, 6), (Pieces{{0, 1}, {3, 4}, {5, 6}}));
  EXPECT_EQ(frozen(1, 3, 6), Pieces{});
  EXPECT_EQ(frozen(2, 6, 6), (Pieces{{3, 4}, {5, 6}}));
  EXPECT_EQ(frozen(0, 7, 7), (Pieces{{0, 7}}));
}

// The pair loop's thread speeds: each thread's work per busy second relative to the mean over
// the threads (here 10/1 and 10/2 against their mean 7.5: 4/3 and 2/3), folded in with weight
// kSpeedUpdate (0.1); a relative speed is kept within 1/4 and 4; a thread without work or
// time teaches nothing.
TEST(NeighborList, ThreadSpeedsFollowWorkPerBusySecond) {
  NeighborList list;
  list.thread_speed = {1.0, 1.0};
  list.thread_work = {10.0, 10.0};
  list.thread_busy = {1.0, 2.0};
  list.update_thread_speeds();
  EXPECT_NEAR(list.thread_speed[0], 0.9 + 0.1 * 4.0 / 3.0, 1e-15);
  EXPECT_NEAR(list.thread_speed[1], 0.9 + 0.1 * 2.0 / 3.0, 1e-15);
  list.thread_speed = {1.0, 1.0};
  list.thread_work = {1000.0, 1.0};
  list.thread_busy = {1.0, 1.0};
  list.update_thread_speeds();
  EXPECT_NEAR(list.thread_speed[0], 0.9 + 0.1 * 1000.0 / 500.5, 1e-15);
  EXPECT_NEAR(list.thread_speed[1], 0.9 + 0.1 * 0.25, 1e-15);
  list.thread_speed = {1.0, 1.0};
  list.thread_busy = {1.0, 0.0};
  list.update_thread_speeds();
  EXPECT_EQ(list.thread_speed, (std::vector<double>{1.0, 1.0}));
  // Many steps at the same speeds converge to them, relative to their mean (1.2 and 0.8).
  list.thread_work = {12.0, 8.0};
  list.thread_busy = {1.0, 1.0};
  for (int step = 0; step < 400; ++step) list.update_thread_speeds();
  EXPECT_NEAR(list.thread_speed[0], 1.2, 1e-12);
  EXPECT_NEAR(list.thread_speed[1], 0.8, 1e-12);
}

}  // namespace
}  // namespace talus
