// The geometry shared by the collapse computes: sphere-slab volumes, the stoppage test on a
// synthetic front history, and the main cluster.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "compute/collapse_frame.h"
#include "core/simulation.h"
#include "support/script_runner.h"
#include "support/thread_count.h"

namespace talus {
namespace {

// The slabs of a partition of the line add up to the sphere volume 4/3 pi r^3; one half is
// 2/3 pi r^3 and a cap of height h is pi h^2 (3r - h) / 3.
TEST(CollapseFrame, SphereSlabVolumesAreExact) {
  const double r = 0.7, c = 1.3, pi = std::numbers::pi;
  double total = 0.0;
  for (int k = -10; k < 10; ++k)
    total += sphere_slab_volume(c, r, 0.13 * k + c - 0.05, 0.13 * (k + 1) + c - 0.05);
  EXPECT_NEAR(total, 4.0 / 3.0 * pi * r * r * r, 1e-12);
  EXPECT_NEAR(sphere_slab_volume(c, r, c, 10.0), 2.0 / 3.0 * pi * r * r * r, 1e-12);
  const double h = 0.2;
  EXPECT_NEAR(sphere_slab_volume(c, r, c + r - h, c + r + 1.0), pi * h * h * (3.0 * r - h) / 3.0, 1e-12);
  EXPECT_EQ(sphere_slab_volume(c, r, c + r, c + 2.0 * r), 0.0);
}

// x_f(t) = 0.1 min(t, 1): the front stops at t = 1; the detector, sampled every 1 ms with a
// tolerance of 1e-5 and a window of 0.05, reports the first sample after the stop.
TEST(CollapseFrame, StoppageOfASyntheticFrontIsFound) {
  StoppageDetector detector(1e-5, 0.05);
  for (int k = 0; k <= 2000; ++k) {
    const double t = 1e-3 * k;
    detector.add(t, 0.1 * std::min(t, 1.0));
    if (t < 1.0 + 0.05 - 1e-9) {
      EXPECT_FALSE(detector.stopped()) << t;
    }
  }
  ASSERT_TRUE(detector.stopped());
  EXPECT_NEAR(detector.stop_time(), 1.0, 1e-3 + 1e-12);
}

// A front that creeps at 0.5 tolerance per window never counts as stopped; a front that jumps
// once after a long rest does not undo the first stop (the stop is the first such time).
TEST(CollapseFrame, CreepingFrontIsNotStoppedAndFirstStopIsKept) {
  StoppageDetector creeping(1e-3, 0.1);
  for (int k = 0; k <= 10000; ++k) creeping.add(1e-3 * k, 2e-2 * 1e-3 * k);  // 2e-3 per window
  EXPECT_FALSE(creeping.stopped());
  StoppageDetector resting(1e-3, 0.1);
  for (int k = 0; k <= 300; ++k) resting.add(1e-3 * k, k < 200 ? 0.0 : 1.0);
  ASSERT_TRUE(resting.stopped());
  EXPECT_DOUBLE_EQ(resting.stop_time(), 0.0);
}

// Three chains: the longest is the main cluster; links need a surface gap below `gap`.
TEST(CollapseFrame, MainClusterIsTheLargestConnectedGroup) {
  testing::ScriptRunner runner;
  std::string script =
      "units si\natom_style sphere\nboundary f f p\nregion box block 0 0.1 0 0.1 0 0.01\ncreate_box 1 box\n";
  // Chain A: 5 particles with 0.5 mm gaps (connected at gap 1 mm); chain B: 3 particles
  // touching; they are 5 mm apart. A lone particle at 0.09.
  for (int k = 0; k < 5; ++k)
    script += "create_particles 1 single " + std::to_string(0.005 + 0.0015 * k) +
              " 0.05 0.005 diameter constant 0.001 density 2650\n";
  for (int k = 0; k < 3; ++k)
    script += "create_particles 1 single " + std::to_string(0.02 + 0.0011 * k) +
              " 0.05 0.005 diameter constant 0.001 density 2650\n";
  script += "create_particles 1 single 0.09 0.05 0.005 diameter constant 0.001 density 2650\n";
  runner.run(script);
  const Simulation& sim = runner.interpreter().simulation();
  const std::vector<std::uint8_t> main = main_cluster(sim, 1u, 1e-3);
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    EXPECT_EQ(main[i], sim.particles.id[i] <= 5 ? 1 : 0) << "particle " << sim.particles.id[i];
  // With a gap of 0.2 mm chain A falls apart into single particles and chain B (3) wins.
  const std::vector<std::uint8_t> tight = main_cluster(sim, 1u, 2e-4);
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    const auto id = sim.particles.id[i];
    EXPECT_EQ(tight[i], (id >= 6 && id <= 8) ? 1 : 0) << "particle " << id;
  }
}

/// The main cluster by brute force: every pair of the group, linked when |x_i - x_j| (minimum
/// image) < r_i + r_j + gap; the largest set, ties to the one with the lowest id.
std::vector<std::uint8_t> brute_force_cluster(const Simulation& sim, double gap) {
  const ParticleStore& p = sim.particles;
  const std::size_t n = p.size();
  std::vector<std::size_t> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = i;
  auto find = [&](std::size_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double reach = p.radius[i] + p.radius[j] + gap;
      if (norm2(sim.domain.minimum_image(p.x[i] - p.x[j])) < reach * reach) parent[find(i)] = find(j);
    }
  std::vector<std::size_t> size(n, 0);
  std::vector<long long> lowest(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t root = find(i);
    ++size[root];
    if (lowest[root] < 0 || p.id[i] < lowest[root]) lowest[root] = p.id[i];
  }
  std::size_t best = 0;
  for (std::size_t l = 0; l < n; ++l)
    if (size[l] > size[best] || (size[l] == size[best] && size[l] > 0 && lowest[l] < lowest[best])) best = l;
  std::vector<std::uint8_t> members(n, 0);
  for (std::size_t i = 0; i < n; ++i) members[i] = find(i) == best ? 1 : 0;
  return members;
}

// Random clouds, sparse enough to fall into several clusters, in boxes periodic in z: one deep
// enough for a cell grid of several layers, one so thin that the grid has one layer (every
// neighbouring cell repeats). The main cluster is the brute-force one, across the periodic
// boundary too.
TEST(CollapseFrame, MainClusterMatchesBruteForceInPeriodicBoxes) {
  for (const double depth : {0.012, 0.0025}) {
    testing::ScriptRunner runner;
    const std::string z = std::to_string(depth);
    runner.run("units si\natom_style sphere\nboundary f f p\nregion box block 0 0.03 0 0.03 0 " + z +
               "\ncreate_box 1 box\ncreate_particles 1 random 300 7 box diameter uniform 0.0008 0.0012 "
               "density 2650\n");
    const Simulation& sim = runner.interpreter().simulation();
    for (const double gap : {2e-4, 6e-4}) {
      const std::vector<std::uint8_t> fast = main_cluster(sim, 1u, gap);
      const std::vector<std::uint8_t> slow = brute_force_cluster(sim, gap);
      const auto count = std::count(slow.begin(), slow.end(), std::uint8_t{1});
      EXPECT_GT(count, 1) << "depth " << depth << ", gap " << gap;
      EXPECT_LT(count, 300) << "depth " << depth << ", gap " << gap;
      EXPECT_EQ(fast, slow) << "depth " << depth << ", gap " << gap;
    }
  }
  // In boxes 2.5 mm deep (two cell layers: the neighbours repeat) and 12 mm deep (twelve): a
  // zigzag of six grains whose links all cross the periodic boundary in z (0.89 mm through it)
  // beats a straight chain of four.
  for (const double depth : {0.0025, 0.012}) {
    testing::ScriptRunner runner;
    std::string script = "units si\natom_style sphere\nboundary f f p\nregion box block 0 0.03 0 0.03 0 " +
                         std::to_string(depth) + "\ncreate_box 1 box\n";
    for (int k = 0; k < 6; ++k)
      script += "create_particles 1 single " + std::to_string(0.005 + 0.0008 * k) + " 0.01 " +
                std::to_string(k % 2 == 0 ? 0.0002 : depth - 0.0002) +
                " diameter constant 0.0006 density 2650\n";
    for (int k = 0; k < 4; ++k)
      script += "create_particles 1 single " + std::to_string(0.02 + 0.0009 * k) + " 0.01 " +
                std::to_string(0.5 * depth) + " diameter constant 0.0006 density 2650\n";
    runner.run(script);
    const Simulation& sim = runner.interpreter().simulation();
    const std::vector<std::uint8_t> zigzag = main_cluster(sim, 1u, 4e-4);
    EXPECT_EQ(zigzag, brute_force_cluster(sim, 4e-4)) << "depth " << depth;
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      EXPECT_EQ(zigzag[i], sim.particles.id[i] <= 6 ? 1 : 0)
          << "particle " << sim.particles.id[i] << ", depth " << depth;
  }
}

// A cloud large enough for the links to be found in slabs on two threads, periodic in x (so
// that the first and the last slab are neighbours) and z: the same cluster as brute force and
// as one thread.
TEST(CollapseFrame, MainClusterOnTwoThreadsMatchesBruteForce) {
  // A box 6 mm deep (three or four cell layers) and one 2.5 mm deep (one layer in z).
  for (const std::string box : {"0 0.05 0 0.04 0 0.006", "0 0.08 0 0.04 0 0.0025"}) {
    testing::ScriptRunner runner;
    runner.run("units si\natom_style sphere\nboundary p f p\nregion box block " + box +
               "\ncreate_box 1 box\ncreate_particles 1 random 2600 11 box diameter uniform 0.0008 0.0012 "
               "density 2650\n");
    const Simulation& sim = runner.interpreter().simulation();
    for (const double gap : {2e-4, 4e-4}) {
      const std::vector<std::uint8_t> slow = brute_force_cluster(sim, gap);
      const auto count = std::count(slow.begin(), slow.end(), std::uint8_t{1});
      EXPECT_GT(count, 1) << box << ", gap " << gap;
      EXPECT_LT(count, 2600) << box << ", gap " << gap;
      for (const int threads : {1, 2}) {
        const testing::ThreadCount thread_count(threads);
        EXPECT_EQ(main_cluster(sim, 1u, gap), slow)
            << box << ", gap " << gap << ", " << threads << " thread(s)";
      }
    }
  }
  // Two bands at the ends of the box, in the first and the last slab, joined only through the
  // periodic boundary in x: one cluster of nearly all the grains (more than one band holds).
  testing::ScriptRunner bands;
  bands.run(
      "units si\natom_style sphere\nboundary p f p\nregion box block 0 0.05 0 0.04 0 0.006\ncreate_box 1 "
      "box\nregion left block 0 0.012 INF INF INF INF\nregion right block 0.038 0.05 INF INF INF INF\n"
      "create_particles 1 random 1100 5 left diameter uniform 0.0008 0.0012 density 2650\n"
      "create_particles 1 random 1100 6 right diameter uniform 0.0008 0.0012 density 2650\n");
  const Simulation& banded = bands.interpreter().simulation();
  const std::vector<std::uint8_t> joined = brute_force_cluster(banded, 4e-4);
  EXPECT_GT(std::count(joined.begin(), joined.end(), std::uint8_t{1}), 2000);
  for (const int threads : {1, 2}) {
    const testing::ThreadCount thread_count(threads);
    EXPECT_EQ(main_cluster(banded, 1u, 4e-4), joined) << threads << " thread(s)";
  }
}

}  // namespace
}  // namespace talus
