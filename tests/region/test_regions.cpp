#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/simulation.h"
#include "support/script_runner.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
using testing::ScriptRunner;

class RegionTest : public ::testing::Test {
 protected:
  void SetUp() override { runner.run("region box block 0 10 0 10 0 10\ncreate_box 1 box\n"); }
  const Region& region(const std::string& id) { return *runner.interpreter().simulation().regions.at(id); }
  ScriptRunner runner;
};

TEST_F(RegionTest, BlockWithInfAndEdge) {
  runner.run("region b block 2 4 INF EDGE 1 3\n");
  EXPECT_TRUE(region("b").contains({3, -100, 2}));
  EXPECT_TRUE(region("b").contains({3, 9.9, 2}));
  EXPECT_FALSE(region("b").contains({3, 10.1, 2}));
  EXPECT_FALSE(region("b").contains({5, 5, 2}));
  EXPECT_DOUBLE_EQ(region("b").distance({3, 5, 2}), -1.0);  // 1 from the x and z faces
  EXPECT_DOUBLE_EQ(region("b").distance({7, 5, 2}), 3.0);   // 3 beyond x = 4
}

TEST_F(RegionTest, SphereAndCylinderDistances) {
  runner.run("region s sphere 5 5 5 2\nregion c cylinder y 5 5 1 0 4\n");
  EXPECT_DOUBLE_EQ(region("s").distance({5, 5, 8}), 1.0);
  EXPECT_TRUE(region("s").contains_sphere({5, 5, 6}, 0.9));
  EXPECT_FALSE(region("s").contains_sphere({5, 5, 6}, 1.1));
  // y axis: (c1, c2) are (x, z)
  EXPECT_TRUE(region("c").contains({5.5, 2, 5.5}));
  EXPECT_FALSE(region("c").contains({5.5, 5, 5.5}));
  EXPECT_DOUBLE_EQ(region("c").distance({8, 2, 5}), 2.0);
}

TEST_F(RegionTest, SideOutUnionIntersect) {
  runner.run(
      "region a block 0 4 0 4 0 4\nregion b block 2 6 0 4 0 4\n"
      "region u union 2 a b\nregion i intersect 2 a b\nregion o block 0 4 0 4 0 4 side out\n");
  EXPECT_TRUE(region("u").contains({5, 1, 1}));
  EXPECT_TRUE(region("u").contains({1, 1, 1}));
  EXPECT_FALSE(region("i").contains({1, 1, 1}));
  EXPECT_TRUE(region("i").contains({3, 1, 1}));
  EXPECT_FALSE(region("o").contains({1, 1, 1}));
  EXPECT_TRUE(region("o").contains({5, 1, 1}));
}

TEST_F(RegionTest, Errors) {
  EXPECT_THAT(runner.error_of("region x blok 0 1 0 1 0 1\n"),
              HasSubstr("unknown region style 'blok'; did you mean 'block'?"));
  EXPECT_THAT(runner.error_of("region x block 1 0 0 1 0 1\n"), HasSubstr("xhi must be greater than xlo"));
  EXPECT_THAT(runner.error_of("region x sphere 0 0 0 -1\n"), HasSubstr("sphere radius must be > 0"));
  EXPECT_THAT(runner.error_of("region x union 2 a nothere\n"), HasSubstr("region 'a', which does not exist"));
  EXPECT_THAT(runner.error_of("region x block 0 1 0 1 0 1 side up\n"),
              HasSubstr("side must be one of in, out"));
  EXPECT_THAT(runner.error_of("region box block 0 1 0 1 0 1\n"), HasSubstr("region 'box' already exists"));
  EXPECT_THAT(runner.error_of("region x block 0 1 0 1 0\n"), HasSubstr("missing argument: block zhi"));
}

}  // namespace
}  // namespace talus
