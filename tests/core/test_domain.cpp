// The minimum image of the box: each periodic component folded into [-l/2, l/2] by one box
// length, the others untouched; the loop form (MinimumImage, branch-free) gives the bits of
// Domain::minimum_image, and both give the nearest image where one fold is enough.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/domain.h"

namespace talus {
namespace {

Domain box(std::array<bool, 3> periodic) {
  Domain d;
  d.created = true;
  d.lo = {-0.5, 0.0, 1.0};
  d.hi = {1.5, 0.3, 1.01};  // lengths 2, 0.3 and 0.01 (0.01 is not a binary fraction)
  d.periodic = periodic;
  return d;
}

TEST(Domain, MinimumImageFoldsPeriodicComponentsToTheNearestImage) {
  const Domain d = box({true, false, true});
  const Vec3 folded = d.minimum_image({1.5, 0.29, -0.009});
  EXPECT_DOUBLE_EQ(folded.x, -0.5);     // 1.5 - 2
  EXPECT_DOUBLE_EQ(folded.y, 0.29);     // y is fixed: untouched
  EXPECT_NEAR(folded.z, 0.001, 1e-15);  // -0.009 + 0.01
  // Half a box length stays where it is (the fold starts beyond l/2).
  EXPECT_EQ(d.minimum_image({1.0, 0.0, 0.005}).x, 1.0);
  EXPECT_EQ(d.minimum_image({-1.0, 0.0, -0.005}).z, -0.005);
}

TEST(Domain, LoopFormGivesTheBitsOfTheDomainAndTheNearestImage) {
  std::mt19937_64 random(42);
  for (const std::array<bool, 3> periodic :
       {std::array<bool, 3>{false, false, false}, std::array<bool, 3>{true, false, false},
        std::array<bool, 3>{false, true, true}, std::array<bool, 3>{true, true, true}}) {
    const Domain d = box(periodic);
    const MinimumImage image = d.image();
    for (int k = 0; k < 10000; ++k) {
      Vec3 delta;
      for (int a = 0; a < 3; ++a) {
        // Displacements between two points of the box: within (-l, l).
        std::uniform_real_distribution<double> within(-d.length(a), d.length(a));
        delta[a] = within(random);
      }
      const Vec3 by_domain = d.minimum_image(delta), by_loop = image(delta);
      ASSERT_EQ(std::memcmp(&by_domain, &by_loop, sizeof(Vec3)), 0);
      for (int a = 0; a < 3; ++a) {
        if (!periodic[a]) {
          EXPECT_EQ(by_loop[a], delta[a]);
          continue;
        }
        const double l = d.length(a);
        EXPECT_LE(std::fabs(by_loop[a]), 0.5 * l * (1.0 + 1e-15));
        // The nearest of delta, delta - l and delta + l.
        const double nearest =
            std::min({std::fabs(delta[a]), std::fabs(delta[a] - l), std::fabs(delta[a] + l)});
        EXPECT_NEAR(std::fabs(by_loop[a]), nearest, 1e-15 * l);
      }
    }
  }
}

TEST(Domain, WrapBringsCoordinatesIntoTheBoxAndSurvivesBlownUpValues) {
  Domain d = box({true, true, true});
  Vec3 p{1.7, -0.1, 1.0 + 0.025};  // x above hi by 0.2, y below lo by 0.1, z 1.5 lengths above lo
  d.wrap(p);
  EXPECT_EQ(p.x, 1.7 - 2.0);
  EXPECT_EQ(p.y, -0.1 + 0.3);
  EXPECT_GE(p.z, 1.0);
  EXPECT_LT(p.z, 1.01);
  EXPECT_NEAR(p.z, 1.005, 1e-12);
  // A blown-up coordinate ends in the box (no endless loop); a non-finite one is left for the
  // particle check to report.
  Vec3 far{1e300, -1e20, std::numeric_limits<double>::quiet_NaN()};
  d.wrap(far);
  EXPECT_GE(far.x, -0.5);
  EXPECT_LT(far.x, 1.5);
  EXPECT_GE(far.y, 0.0);
  EXPECT_LT(far.y, 0.3);
  EXPECT_TRUE(std::isnan(far.z));
  Vec3 infinite{std::numeric_limits<double>::infinity(), 0.1, 1.005};
  d.wrap(infinite);
  EXPECT_TRUE(std::isinf(infinite.x));
}

TEST(Domain, OneWrapWithoutBranchesGivesTheBitsOfTheLoopOrSaysItCannot) {
  std::mt19937_64 random(7);
  const double lo = 1.0, hi = 1.01;  // a box length that is not a binary fraction
  std::uniform_real_distribution<double> around(lo - 3.0 * (hi - lo), hi + 3.0 * (hi - lo));
  int outside_count = 0;
  for (int k = 0; k < 100000; ++k) {
    const double c = k % 2 ? around(random) : (k % 4 ? hi : lo) + (k % 8 < 4 ? 1 : -1) * 1e-17 * k;
    bool outside = false;
    const double once = Domain::wrap_axis_once(c, lo, hi, outside);
    double looped = c;
    Domain::wrap_axis(looped, lo, hi);
    if (outside) {
      ++outside_count;
      EXPECT_EQ(once, c);
      EXPECT_TRUE(c >= hi + (hi - lo) * 0.999 || c < lo - (hi - lo) * 0.999) << c;
    } else {
      ASSERT_EQ(once, looped) << c;
    }
  }
  EXPECT_GT(outside_count, 10000);  // the samples more than a box length out
}

}  // namespace
}  // namespace talus
