// The minimum image of the box: each periodic component folded into [-l/2, l/2] by one box
// length, the others untouched; the loop form (MinimumImage, branch-free) gives the bits of
// Domain::minimum_image, and both give the nearest image where one fold is enough.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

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

TEST(Domain, FoldedMagnitudeHasTheBitsOfTheFoldsMagnitude) {
  std::mt19937_64 random(5);
  for (const double l : {2.0, 0.3, 0.01}) {
    std::uniform_real_distribution<double> within(-3.0 * l, 3.0 * l);
    for (int k = 0; k < 20000; ++k) {
      // Random displacements, and the edges: +-l/2 exactly, just beyond, +-l, zeros.
      const double edges[] = {
          0.5 * l, -0.5 * l, std::nextafter(0.5 * l, l), -std::nextafter(0.5 * l, l), l, -l, 0.0, -0.0};
      const double delta = k < 8 ? edges[k] : within(random);
      const double folded = std::fabs(MinimumImage::fold(delta, l));
      const double magnitude = MinimumImage::folded_magnitude(delta, l);
      ASSERT_EQ(std::memcmp(&folded, &magnitude, sizeof(double)), 0) << delta << " in " << l;
    }
  }
  EXPECT_TRUE(std::isnan(MinimumImage::folded_magnitude(std::numeric_limits<double>::quiet_NaN(), 1.0)));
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

// The drift's follow-up: every periodic pattern wraps each position to the bits of
// Domain::wrap (far-out ones included), and reports a move beyond the limit measured by the
// minimum image (a particle that crossed a periodic face has not moved far), and a NaN.
TEST(Domain, DriftFollowUpWrapsLikeTheDomainAndFindsLongMovesByTheMinimumImage) {
  std::mt19937_64 random(11);
  for (int pattern = 0; pattern < 8; ++pattern) {
    const Domain d = box({(pattern & 1) != 0, (pattern & 2) != 0, (pattern & 4) != 0});
    const double limit = 0.002;  // well below every box length
    std::vector<Vec3> built(400), x(400);
    for (std::size_t i = 0; i < built.size(); ++i) {
      for (int a = 0; a < 3; ++a) {
        std::uniform_real_distribution<double> inside(d.lo[a], d.hi[a]);
        built[i][a] = inside(random);
      }
      // Small moves, some of them across a face.
      std::uniform_real_distribution<double> step(-0.3 * limit, 0.3 * limit);
      for (int a = 0; a < 3; ++a) x[i][a] = built[i][a] + step(random);
    }
    // Far out in every direction (several box lengths), which the periodic directions fold.
    x[17] = {d.hi.x + 5.5 * d.length(0), d.lo.y - 2.25 * d.length(1), d.hi.z + 3.1 * d.length(2)};
    auto follow = [&](std::vector<Vec3> positions, bool check, std::ptrdiff_t split) {
      DriftFollowUp follow_up;
      follow_up.lo = d.lo;
      follow_up.hi = d.hi;
      follow_up.image = d.image();
      follow_up.built = built.data();
      follow_up.limit2 = limit * limit;
      follow_up.check = check;
      const auto n = static_cast<std::ptrdiff_t>(positions.size());
      follow_up.apply(positions.data(), 0, split);
      follow_up.apply(positions.data(), split, n);
      return std::pair{positions, follow_up.moved.load()};
    };
    std::vector<Vec3> expected = x;
    for (Vec3& p : expected) d.wrap(p);
    const auto [wrapped, moved] = follow(x, true, 150);
    ASSERT_EQ(std::memcmp(wrapped.data(), expected.data(), expected.size() * sizeof(Vec3)), 0) << pattern;
    EXPECT_TRUE(moved) << pattern;  // particle 17
    // Without it, nothing moved far (across a periodic face by the minimum image).
    x[17] = built[17];
    EXPECT_FALSE(follow(x, true, 399).second) << pattern;
    // One particle just past the limit along y, one NaN; and no check asked.
    std::vector<Vec3> past = x;
    past[250].y = built[250].y + 1.001 * limit;
    EXPECT_TRUE(follow(past, true, 0).second) << pattern;
    past[250] = built[250];
    past[3].x = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(follow(past, true, 200).second) << pattern;
    EXPECT_FALSE(follow(past, false, 200).second) << pattern;
  }
}

}  // namespace
}  // namespace talus
