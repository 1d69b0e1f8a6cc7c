#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "core/elementary.h"

namespace talus {
namespace {

// Distance in units of the last place between a double and a long double reference.
double ulps(double value, long double exact) {
  const long double spacing = std::ldexp(1.0L, std::ilogb(static_cast<double>(exact)) - 52);
  return static_cast<double>(std::fabs(static_cast<long double>(value) - exact) / spacing);
}

// exp_arithmetic is within 2 units of the last place of e^x (long double reference) over its
// whole range and near zero, and exact where e^x is: e^0 = 1.
TEST(Elementary, ExpWithinTwoUlpsOverItsRange) {
  std::mt19937_64 random(12345);
  std::uniform_real_distribution<double> wide(-708.0, 709.0), narrow(-3.0, 3.0);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x = i % 2 ? wide(random) : narrow(random);
    worst = std::max(worst, ulps(exp_arithmetic(x), std::exp(static_cast<long double>(x))));
  }
  EXPECT_LT(worst, 2.0);
  EXPECT_EQ(exp_arithmetic(0.0), 1.0);
  // Clamped beyond the range: finite and positive, never infinity or 0.
  EXPECT_GT(exp_arithmetic(-1e6), 0.0);
  EXPECT_TRUE(std::isfinite(exp_arithmetic(1e6)));
}

// log_arithmetic is within 2 units of the last place of ln x over the normal doubles, and
// ln 1 = 0 exactly.
TEST(Elementary, LogWithinTwoUlpsOverTheNormalDoubles) {
  std::mt19937_64 random(54321);
  std::uniform_real_distribution<double> decade(-307.0, 308.0), near_one(0.5, 2.0);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x = i % 2 ? std::pow(10.0, decade(random)) : near_one(random);
    if (x == 1.0) continue;
    worst = std::max(worst, ulps(log_arithmetic(x), std::log(static_cast<long double>(x))));
  }
  EXPECT_LT(worst, 2.0);
  EXPECT_EQ(log_arithmetic(1.0), 0.0);
  EXPECT_NEAR(log_arithmetic(2.0), std::numbers::ln2, 1e-16);
  // No number for what has no logarithm.
  for (const double bad :
       {0.0, -1.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()})
    EXPECT_TRUE(std::isnan(log_arithmetic(bad))) << bad;
  // NaN passes through exp.
  EXPECT_TRUE(std::isnan(exp_arithmetic(std::numeric_limits<double>::quiet_NaN())));
}

}  // namespace
}  // namespace talus
