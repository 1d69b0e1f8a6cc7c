#include <gtest/gtest.h>

#include <numbers>

#include "particles/particle_store.h"

namespace talus {
namespace {

TEST(ParticleStore, MassAndInertiaOfASolidSphere) {
  ParticleStore p;
  p.add(1, 1, 0.002, 2650.0, {0, 0, 0});
  const double m = 2650.0 * std::numbers::pi / 6.0 * 8e-9;
  EXPECT_NEAR(p.mass[0], m, 1e-15 * m);
  EXPECT_NEAR(1.0 / p.inv_inertia[0], 0.4 * m * 1e-6, 1e-15 * m * 1e-6);  // I = 2/5 m r^2
}

TEST(ParticleStore, PermuteAndRemoveKeepEveryFieldTogether) {
  ParticleStore p;
  for (int k = 1; k <= 4; ++k) {
    p.add(10 * k, k, 0.001 * k, 1000.0 * k, {1.0 * k, 0, 0});
    p.v.back() = Vec3{0, 1.0 * k, 0};
  }
  p.permute({2, 0, 3, 1});
  EXPECT_EQ(p.id, (std::vector<ParticleStore::Id>{30, 10, 40, 20}));
  EXPECT_EQ(p.type[0], 3);
  EXPECT_EQ(p.x[0].x, 3.0);
  EXPECT_EQ(p.v[3].y, 2.0);
  EXPECT_EQ(p.local_index(40), 2);
  p.remove_if({false, true, false, false});
  EXPECT_EQ(p.size(), 3u);
  EXPECT_EQ(p.local_index(10), -1);
  EXPECT_EQ(p.local_index(20), 2);
  EXPECT_EQ(p.radius[2], 0.001);
  EXPECT_EQ(p.max_id(), 40);
}

}  // namespace
}  // namespace talus
