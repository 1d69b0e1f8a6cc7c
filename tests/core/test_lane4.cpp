// Lane4 loops keep the scalar loop's order of operations: a sum over Lane4 lanes is, to the bit,
// the sum of four scalar partial sums of every fourth item added pairwise, for any length.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/lane4.h"

namespace talus {
namespace {

TEST(Lane4, SumOfLanesIsTheFourPartialSumsBitForBit) {
  std::vector<double> a(103), b(103);
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = std::sin(0.7 * static_cast<double>(i)) * std::pow(10.0, static_cast<double>(i % 7) - 3.0);
    b[i] = std::cos(1.3 * static_cast<double>(i));
  }
  for (std::size_t n = 0; n <= a.size(); ++n) {
    // The scalar reference: partial sums of items i, i + 4, ...; the tail into the first.
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
      s0 += a[i] * b[i];
      s1 += a[i + 1] * b[i + 1];
      s2 += a[i + 2] * b[i + 2];
      s3 += a[i + 3] * b[i + 3];
    }
    for (; i < n; ++i) s0 += a[i] * b[i];
    const double scalar = (s0 + s1) + (s2 + s3);
    Lane4 sum{};
    std::size_t k = 0;
    for (; k + 4 <= n; k += 4) sum += load4(a.data() + k) * load4(b.data() + k);
    for (; k < n; ++k) sum[0] += a[k] * b[k];
    EXPECT_EQ(std::bit_cast<std::uint64_t>(pairwise_total(sum)), std::bit_cast<std::uint64_t>(scalar)) << n;
  }
}

TEST(Lane4, LoadAndStoreAtAnyAlignment) {
  std::vector<double> values{1.0, -2.0, 3.5, 0.25, -0.0, 7.0};
  std::vector<double> out(6, 9.0);
  store4(out.data() + 1, load4(values.data() + 1) * 2.0);
  EXPECT_EQ(out, (std::vector<double>{9.0, -4.0, 7.0, 0.5, -0.0, 9.0}));
  EXPECT_TRUE(std::signbit(out[4]));
}

}  // namespace
}  // namespace talus
