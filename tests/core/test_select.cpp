#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/select.h"

namespace talus {
namespace {

// The selection returns the chosen operand to the bit: signed zeros, infinities and NaN
// payloads pass unchanged, and the other operand leaves no trace.
TEST(Select, ReturnsTheChosenOperandBitForBit) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const double values[] = {0.0, -0.0, 1.5, -2.25e-300, inf, -inf, nan, 4.9e-324};
  for (const double a : values)
    for (const double b : values) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(select(true, a, b)), std::bit_cast<std::uint64_t>(a))
          << a << " " << b;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(select(false, a, b)), std::bit_cast<std::uint64_t>(b))
          << a << " " << b;
    }
}

}  // namespace
}  // namespace talus
