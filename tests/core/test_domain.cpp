// The minimum image of the box: each periodic component folded into [-l/2, l/2] by one box
// length, the others untouched; the loop form (MinimumImage, branch-free) gives the bits of
// Domain::minimum_image, and both give the nearest image where one fold is enough.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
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

}  // namespace
}  // namespace talus
