// The SIMD Hertz pair loop gives the bits of the scalar reference loop: forces, torques and
// the updated tangential histories of a collapsing pile (sliding and sticking contacts, frozen
// partners, contacts that open), on one and on two threads, with one material for all type
// pairs (constants loaded once) and with constants per type pair, adding to zeroed forces
// (compute) and setting them (compute_from_zero, the run loop's form); and the loop's fused
// gravity gives the bits of fix gravity run after it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <string>

#include "contact/pair_granular.h"
#include "fix/fix.h"
#include "support/dem_fixture.h"
#include "support/thread_count.h"

namespace talus {
namespace {

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

/// A pile of 2,400 grains (enough for the threaded path) collapsing on a frozen base for 1500
/// steps, with the given material and contact commands.
std::string collapse_script(const std::string& materials) {
  return "units si\natom_style sphere\nboundary f f p\nregion box block 0 0.06 0 0.03 0 0.006\ncreate_box 2 "
         "box\n" +
         materials +
         "pair_style hertz/history\nneighbor 0.0002 bin\ntimestep 1e-6\nthermo 0\n"
         "region base block 0 0.06 0 0.001 0 0.006\ncreate_particles 2 lattice base diameter constant 0.001 "
         "density 2650\n"
         "region column block 0 0.02 0.001 0.02 0 0.006\n"
         "create_particles 1 lattice column diameter constant 0.001 density 2650\n"
         "group base type 2\nfix glue base freeze\nfix g all gravity 9.81 vector 0 -1 0\n"
         "fix back all wall/gran xplane 0 type 1\nfix move all nve/sphere\nrun 1500\n";
}

/// The benchmark's glass beads for every type pair (the loop then loads its constants once).
constexpr const char* kOneMaterial =
    "material * youngs 5e9 poisson 0.24\ncontact * * restitution 0.5 friction 0.5\n";

/// Compares the SIMD pair loop (1 and 2 threads) with the scalar reference loop on the pile's
/// last state, and on that state with every seventh grain moved up by a tenth of its
/// diameter, so that some contacts open (their history and results are cleared) and others
/// press harder. Returns the number of contacts that opened.
std::size_t compare_with_reference(const std::string& materials, bool uniform) {
  testing::ScriptRunner runner;
  runner.run(collapse_script(materials));
  Simulation& sim = runner.interpreter().simulation();
  EXPECT_EQ(sim.pair->uniform_hertz_coefficients(), uniform);
  EXPECT_GT(sim.particles.size(), 2048u);
  EXPECT_GT(sim.neighbors.touching_count(), 3000u);
  const std::vector<Vec3> settled = sim.particles.x;  // copies: the loop below sets x from them
  std::vector<Vec3> moved = settled;
  for (std::size_t i = 0; i < moved.size(); ++i)
    if (sim.particles.id[i] % 7 == 0) moved[i].y += 0.2 * sim.particles.radius[i];
  const std::size_t touching_before = sim.neighbors.touching_count();
  std::size_t opened = 0;
  for (const std::vector<Vec3>* positions : {&settled, static_cast<const std::vector<Vec3>*>(&moved)}) {
    sim.particles.x = *positions;
    // The list's pairs only (the mirror pairs are made again from them).
    sim.neighbors.drop_mirrors();
    const std::vector<Vec3> shear = sim.neighbors.shear;
    const std::vector<std::uint8_t> touching = sim.neighbors.touching;
    // lanes: 0 the scalar reference, 1 compute() (adds to zeroed arrays), 2 compute_from_zero()
    // (sets them: they hold garbage before).
    auto evaluate = [&](int lanes, int threads) {
      sim.neighbors.drop_mirrors();
      sim.neighbors.shear = shear;
      sim.neighbors.touching = touching;
      const Vec3 start = lanes == 2 ? Vec3{1e9, -3.0, 0.5} : Vec3{};
      std::fill(sim.particles.f.begin(), sim.particles.f.end(), start);
      std::fill(sim.particles.torque.begin(), sim.particles.torque.end(), start);
      {
        const testing::ThreadCount thread_count(threads);
        if (lanes == 2)
          sim.pair->compute_from_zero(sim);
        else if (lanes == 1)
          sim.pair->compute(sim);
        else
          sim.pair->compute_reference(sim);
      }
      // The list's pairs; on two threads each mirror pair (the copy of a pair across the
      // threads' border, evaluated by its second particle's thread) ends with its original's bits.
      const NeighborList& list = sim.neighbors;
      std::size_t mirrors = 0;
      for (std::size_t m = list.pair_count(); m < list.first.size(); ++m, ++mirrors) {
        const std::uint32_t i = list.first[m], j = list.second[m];
        std::uint32_t p = list.row_offset[i];
        while (p < list.row_offset[i + 1] && list.second[p] != j) ++p;
        EXPECT_LT(p, list.row_offset[i + 1]) << "a mirror pair without its original";
        if (p < list.row_offset[i + 1]) {
          EXPECT_EQ(std::memcmp(&list.shear[m], &list.shear[p], sizeof(Vec3)), 0) << "mirror history differs";
          EXPECT_EQ(list.touching[m], list.touching[p]);
        }
      }
      if (lanes > 0 && threads == 2) {
        EXPECT_GT(mirrors, 20u);
      }
      const auto pairs = static_cast<std::ptrdiff_t>(list.pair_count());
      return std::vector<std::vector<Vec3>>{
          sim.particles.f, sim.particles.torque,
          std::vector<Vec3>(list.shear.begin(), list.shear.begin() + pairs)};
    };
    const auto reference = evaluate(0, 1);
    for (int lanes : {1, 2})
      for (int threads : {1, 2}) {
        const auto result = evaluate(lanes, threads);
        const std::string how = (lanes == 2 ? "from zero, " : "") + std::to_string(threads) + " thread(s)";
        EXPECT_TRUE(same_bits(result[0], reference[0])) << "forces differ, " << how;
        EXPECT_TRUE(same_bits(result[1], reference[1])) << "torques differ, " << how;
        EXPECT_TRUE(same_bits(result[2], reference[2])) << "shear histories differ, " << how;
      }
    if (positions == &moved) {
      for (std::size_t p = 0; p < touching.size(); ++p)
        if (touching[p] && !sim.neighbors.touching[p]) ++opened;
      sim.particles.x = settled;
      sim.neighbors.shear = shear;
      sim.neighbors.touching = touching;
    }
  }
  EXPECT_EQ(sim.neighbors.touching_count(), touching_before);
  return opened;
}

TEST(HertzLanes, PairLoopMatchesTheScalarLawBitForBitWithPerTypeMaterials) {
  // Base grains stiffer and rougher than the column's: every type pair has other constants.
  const std::size_t opened = compare_with_reference(
      "material 1 youngs 5e9 poisson 0.24\nmaterial 2 youngs 2e10 poisson 0.3\n"
      "contact 1 1 restitution 0.5 friction 0.5\ncontact 1 2 restitution 0.6 friction 0.7\n"
      "contact 2 2 restitution 0.7 friction 0.9\n",
      false);
  EXPECT_GT(opened, 100u);
}

TEST(HertzLanes, PairLoopMatchesTheScalarLawBitForBit) {
  EXPECT_GT(compare_with_reference(kOneMaterial, true), 100u);
  // The sliding check below runs on a fresh pile of the same materials.
  testing::ScriptRunner runner;
  runner.run(collapse_script(kOneMaterial));
  Simulation& sim = runner.interpreter().simulation();
  // Some contacts slide (Coulomb limit) and some stick, so both branches were compared.
  std::size_t sliding = 0;
  for (std::size_t p = 0; p < sim.neighbors.pair_count(); ++p) {
    if (!sim.neighbors.touching[p]) continue;
    const std::uint32_t i = sim.neighbors.first[p], j = sim.neighbors.second[p];
    const Vec3 del = sim.domain.minimum_image(sim.particles.x[i] - sim.particles.x[j]);
    const double r = norm(del), delta = sim.particles.radius[i] + sim.particles.radius[j] - r;
    const double r_eff = sim.particles.radius[i] * sim.particles.radius[j] /
                         (sim.particles.radius[i] + sim.particles.radius[j]);
    const PairCoefficients& c = sim.pair->coefficients(sim.particles.type[i], sim.particles.type[j]);
    const double kt = 8.0 * c.g_star * std::sqrt(r_eff * delta);
    const double fn_elastic = 4.0 / 3.0 * c.y_star * std::sqrt(r_eff * delta) * delta;
    if (kt * norm(sim.neighbors.shear[p]) > 0.99 * c.friction * fn_elastic) ++sliding;
  }
  EXPECT_GT(sliding, 10u);
  EXPECT_LT(sliding, sim.neighbors.touching_count());
}

// The Hertz loop keeps its results by contact, found through each pair's slot, which it sets to
// 0 when the contact opens. Contacts that open in the general loop (Hooke's, or the rolling
// models') clear only the touching flags: the next Hertz evaluation in the same build must not
// read their old slots. Sequence: a Hertz evaluation of the settled pile, one of the general
// loop after every seventh grain was lifted by a tenth of its diameter (many contacts open),
// then the Hertz loop again there, against the scalar reference loop from the same state.
TEST(HertzLanes, ContactsOpenedInTheGeneralLoopLeaveNoResultInTheHertzLoop) {
  testing::ScriptRunner runner;
  runner.run(collapse_script(kOneMaterial));
  Simulation& sim = runner.interpreter().simulation();
  NeighborList& list = sim.neighbors;
  const long long build = list.builds();
  sim.pair->compute_from_zero(sim);
  const std::vector<std::uint8_t> touching_settled = list.touching;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    if (sim.particles.id[i] % 7 == 0) sim.particles.x[i].y += 0.2 * sim.particles.radius[i];
  sim.pair->compute_reference(sim);
  const std::size_t touching_lifted = list.touching_count();
  std::size_t opened = 0;
  for (std::size_t p = 0; p < list.pair_count(); ++p) opened += touching_settled[p] && !list.touching[p];
  EXPECT_GT(opened, 100u);
  const std::vector<Vec3> shear = list.shear;
  const std::vector<std::uint8_t> touching = list.touching;
  std::fill(sim.particles.f.begin(), sim.particles.f.end(), Vec3{});
  std::fill(sim.particles.torque.begin(), sim.particles.torque.end(), Vec3{});
  sim.pair->compute_reference(sim);
  const std::vector<Vec3> reference_force = sim.particles.f, reference_torque = sim.particles.torque;
  for (const int threads : {1, 2}) {
    list.shear = shear;
    list.touching = touching;
    const testing::ThreadCount thread_count(threads);
    sim.pair->compute_from_zero(sim);
    EXPECT_EQ(list.builds(), build);
    EXPECT_EQ(list.touching_count(), touching_lifted);
    EXPECT_TRUE(same_bits(sim.particles.f, reference_force)) << threads << " thread(s)";
    EXPECT_TRUE(same_bits(sim.particles.torque, reference_torque)) << threads << " thread(s)";
  }
}

// The threads' rows: contiguous, covering every particle, with even work (pairs, 3 x contacts,
// particles) to a few percent while the threads are equally fast, and three times the work
// for a thread three times as fast; the integrator's share follows them only when they are
// for its particle and thread counts. The pair loop measures the threads' speeds.
TEST(HertzLanes, RowsSplitEvenlyByWorkAndTheIntegratorFollowsThem) {
  testing::ScriptRunner runner;
  runner.run(collapse_script(kOneMaterial));
  Simulation& sim = runner.interpreter().simulation();
  NeighborList& list = sim.neighbors;
  std::optional<testing::ThreadCount> two_threads(std::in_place, 2);
  // The split is worked out again every kSplitInterval evaluations: enough of them that the
  // last used these speeds (the speeds learnt in between are set back each time).
  auto evaluate_at_speeds = [&](const std::vector<double>& speeds) {
    for (std::size_t k = 0; k <= NeighborList::kSplitInterval + 1; ++k) {
      list.thread_speed = speeds;
      sim.pair->compute_from_zero(sim);
    }
  };
  evaluate_at_speeds({1.0, 3.0});
  // Measured: both threads had work and time, and the speeds moved from the values set.
  ASSERT_EQ(list.thread_busy.size(), 2u);
  EXPECT_GT(list.thread_busy[0], 0.0);
  EXPECT_GT(list.thread_busy[1], 0.0);
  EXPECT_NE(list.thread_speed, (std::vector<double>{1.0, 3.0}));
  const std::size_t fast_second = list.row_split[1];
  evaluate_at_speeds({1.0, 1.0});
  two_threads.reset();
  const auto n = static_cast<std::ptrdiff_t>(sim.particles.size());
  ASSERT_EQ(list.row_split.size(), 3u);
  EXPECT_EQ(list.row_split[0], 0u);
  EXPECT_EQ(list.row_split[2], static_cast<std::size_t>(n));
  const std::size_t middle = list.row_split[1];
  auto work = [&](std::size_t from, std::size_t to) {
    double pairs = 0.0, contacts = 0.0;
    for (std::uint32_t p = list.row_offset[from]; p < list.row_offset[to]; ++p) {
      pairs += 1.0;
      contacts += list.touching[p];
    }
    return pairs + 3.0 * contacts + static_cast<double>(to - from);
  };
  const double first = work(0, middle), second = work(middle, static_cast<std::size_t>(n));
  EXPECT_NEAR(first / second, 1.0, 0.05) << "rows 0.." << middle << " of " << n;
  EXPECT_NEAR(work(0, fast_second) / work(fast_second, static_cast<std::size_t>(n)), 1.0 / 3.0, 0.05 / 3.0)
      << "rows 0.." << fast_second << " of " << n << " at speeds 1 and 3";
  // Not the equal slabs (the pile's rows hold more contacts than the base's).
  EXPECT_GT(std::abs(static_cast<double>(middle) - 0.5 * static_cast<double>(n)), 20.0);
  EXPECT_EQ(list.particle_share(0, 2, n), (std::pair<std::ptrdiff_t, std::ptrdiff_t>{0, middle}));
  EXPECT_EQ(list.particle_share(1, 2, n), (std::pair<std::ptrdiff_t, std::ptrdiff_t>{middle, n}));
  EXPECT_EQ(list.particle_share(1, 3, n), (std::pair<std::ptrdiff_t, std::ptrdiff_t>{n / 3, 2 * n / 3}));
  EXPECT_EQ(list.particle_share(1, 2, n + 1),
            (std::pair<std::ptrdiff_t, std::ptrdiff_t>{(n + 1) / 2, n + 1}));
}

TEST(HertzLanes, FusedGravityGivesTheBitsOfTheGravityFixAfterThePairLoop) {
  testing::ScriptRunner runner;
  runner.run(collapse_script(kOneMaterial) +
             "region left block 0 0.01 INF INF INF INF\ngroup left region left\n"
             "fix lifted left gravity 3.5 vector 1 2 -0.5\n");
  Simulation& sim = runner.interpreter().simulation();
  const std::vector<std::uint8_t> touching = sim.neighbors.touching;
  const std::vector<Vec3> shear = sim.neighbors.shear;
  // The gravity of a subgroup (some of it frozen base), along a slanted direction.
  Fix* lifted = nullptr;
  for (auto& fix : sim.fixes)
    if (fix->id() == "lifted") lifted = fix.get();
  ASSERT_NE(lifted, nullptr);
  const BodyAcceleration body{*lifted->gravity(), lifted->group_bit()};
  auto evaluate = [&](bool fused, int threads) {
    sim.neighbors.touching = touching;
    sim.neighbors.shear = shear;
    std::fill(sim.particles.f.begin(), sim.particles.f.end(), Vec3{7.0, 7.0, 7.0});
    {
      const testing::ThreadCount thread_count(threads);
      if (fused) {
        EXPECT_TRUE(sim.pair->compute_from_zero(sim, &body));
      } else {
        EXPECT_FALSE(sim.pair->compute_from_zero(sim));
        lifted->post_force(sim);
      }
    }
    return sim.particles.f;
  };
  const std::vector<Vec3> pair_only = [&] {
    sim.neighbors.touching = touching;
    sim.neighbors.shear = shear;
    sim.pair->compute_from_zero(sim);
    return sim.particles.f;
  }();
  const std::vector<Vec3> reference = evaluate(false, 1);
  std::size_t pulled = 0, frozen_in_group = 0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const bool in_group = (sim.particles.mask[i] & body.group_bit) != 0;
    if (in_group && !sim.particles.frozen[i]) {
      ++pulled;
      // m a added to the contact force (to rounding: the sum is the fix's).
      for (int d = 0; d < 3; ++d)
        EXPECT_NEAR(reference[i][d], pair_only[i][d] + sim.particles.mass[i] * body.acceleration[d],
                    1e-12 * (std::fabs(pair_only[i][d]) + 1e-9));
    } else {
      frozen_in_group += in_group ? 1 : 0;
      EXPECT_EQ(std::memcmp(&reference[i], &pair_only[i], sizeof(Vec3)), 0) << "particle " << i;
    }
  }
  EXPECT_GT(pulled, 100u);
  EXPECT_GT(frozen_in_group, 10u);  // the base under the group: skipped
  EXPECT_LT(pulled, reference.size() / 2);
  for (int threads : {1, 2})
    EXPECT_TRUE(same_bits(evaluate(true, threads), reference)) << threads << " thread(s)";
}

}  // namespace
}  // namespace talus
