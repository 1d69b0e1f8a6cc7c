#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/simulation.h"
#include "particles/create_particles.h"
#include "particles/random.h"
#include "support/script_runner.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
using testing::ScriptRunner;

double solid_volume(const Simulation& sim) {
  double v = 0.0;
  for (double r : sim.particles.radius) v += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  return v;
}

bool any_overlap(const Simulation& sim) {
  const ParticleStore& p = sim.particles;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double reach = p.radius[i] + p.radius[j];
      if (norm2(sim.domain.minimum_image(p.x[i] - p.x[j])) < reach * reach * (1.0 - 1e-12)) return true;
    }
  return false;
}

TEST(CreateParticles, PackReachesTheVolumeFractionWithoutOverlap) {
  ScriptRunner runner;
  runner.run(
      "boundary f f p\nregion box block 0 0.02 0 0.04 0 0.01\ncreate_box 1 box\n"
      "region column block 0 0.02 0 0.02 0 0.01\n"
      "create_particles 1 pack column volume_fraction 0.3 7 diameter gaussian 0.001 0.0001 density 2650\n");
  const Simulation& sim = runner.interpreter().simulation();
  const double fraction = solid_volume(sim) / (0.02 * 0.02 * 0.01);
  // Overshoot is at most one particle: 1.2 mm^3 max / 4000 mm^3 column.
  EXPECT_NEAR(fraction, 0.3, 0.003);
  EXPECT_FALSE(any_overlap(sim));
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    EXPECT_GE(sim.particles.x[i].x - sim.particles.radius[i], 0.0);
    EXPECT_LE(sim.particles.x[i].y + sim.particles.radius[i], 0.02);
  }
}

TEST(CreateParticles, PackTooDenseIsAClearError) {
  ScriptRunner runner;
  runner.run("region box block 0 0.01 0 0.01 0 0.01\ncreate_box 1 box\n");
  EXPECT_THAT(runner.error_of(
                  "create_particles 1 pack box volume_fraction 0.6 1 diameter constant 0.001 attempts 200\n"),
              HasSubstr("volume fraction 0.6 cannot be reached in region 'box'"));
}

TEST(CreateParticles, GaussianSizesHaveThePaperMeanAndSpread) {
  // 5000 draws of N(1 mm, 0.1 mm) truncated at 3 sigma: the standard deviation of a normal
  // truncated at +-3 sigma is 0.98658 sigma.
  DiameterDistribution dist{DiameterDistribution::Kind::Gaussian, 1e-3, 1e-4};
  RandomStream random(12345);
  const int n = 20000;
  double sum = 0.0, sum2 = 0.0, lo = 1.0, hi = 0.0;
  for (int k = 0; k < n; ++k) {
    const double d = dist.sample(random);
    sum += d;
    sum2 += d * d;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 1e-3, 4.0 * 1e-4 / std::sqrt(n));  // 4 standard errors
  EXPECT_NEAR(sd, 0.98658e-4, 0.03 * 1e-4);
  EXPECT_GE(lo, 0.7e-3);
  EXPECT_LE(hi, 1.3e-3);
}

TEST(CreateParticles, RandomCountAndReproducibleWithSeed) {
  auto positions = [](int seed) {
    ScriptRunner runner;
    runner.run("region box block 0 0.01 0 0.01 0 0.01\ncreate_box 1 box\ncreate_particles 1 random 50 " +
               std::to_string(seed) + " box diameter uniform 0.0008 0.0012 density 2500\n");
    return runner.interpreter().simulation().particles.x;
  };
  const auto a = positions(3), b = positions(3), c = positions(4);
  ASSERT_EQ(a.size(), 50u);
  EXPECT_EQ(a[17].x, b[17].x);
  EXPECT_NE(a[17].x, c[17].x);
}

TEST(CreateParticles, LatticeIsAClosePackedLayer) {
  ScriptRunner runner;
  runner.run(
      "boundary f f p\nregion box block 0 0.02 0 0.01 0 0.01\ncreate_box 1 box\n"
      "region base block 0 0.02 0 0.001 0 0.01\ncreate_particles 1 lattice base diameter constant 0.001\n");
  const Simulation& sim = runner.interpreter().simulation();
  // One hexagonal layer in the x-z plane: rows 1 mm apart along x, sqrt(3)/2 mm apart in z.
  // 20 per row; rows fit within 10 mm periodic length: z = 0.5 + k 0.866 <= 9.5 gives 11 rows,
  // and odd rows hold 19 (shifted by half a diameter); the periodic image rejects none here.
  EXPECT_FALSE(any_overlap(sim));
  EXPECT_EQ(sim.particles.size(), 6u * 20u + 5u * 19u);
  for (const auto& x : sim.particles.x) EXPECT_DOUBLE_EQ(x.y, 0.0005);
}

TEST(CreateParticles, Errors) {
  ScriptRunner runner;
  EXPECT_THAT(runner.error_of("create_particles 1 random 1 1 box\n"), HasSubstr("needs the box"));
  runner.run("region box block 0 0.01 0 0.01 0 0.01\ncreate_box 1 box\n");
  EXPECT_THAT(runner.error_of("create_particles 2 random 1 1 box\n"),
              HasSubstr("type 2 is out of range 1..1"));
  EXPECT_THAT(runner.error_of("create_particles 1 random 1 1 nowhere\n"),
              HasSubstr("region 'nowhere' does not exist"));
  EXPECT_THAT(runner.error_of("create_particles 1 random 1 1 box diameter gaussian 0.001 0.0005\n"),
              HasSubstr("mean - 3 sigma must be > 0"));
  EXPECT_THAT(runner.error_of("create_particles 1 random 10000 1 box attempts 10\n"),
              HasSubstr("placed only"));
  EXPECT_THAT(runner.error_of("create_particles 1 scatter box\n"),
              HasSubstr("create_particles mode must be one of"));
}

}  // namespace
}  // namespace talus
