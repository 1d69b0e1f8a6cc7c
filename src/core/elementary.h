/// \brief exp and ln in plain arithmetic, for loops the compiler vectorises (a call to the C
/// library's exp or log keeps a loop scalar). Both are within a few units of the last place of
/// the exact value over the ranges given, and give the same bits on every machine (no FMA, no
/// table, no library call).
#pragma once
#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>

namespace talus {

/// e^x for -708 <= x <= 709 (x is clamped to that range: 0 and infinity are not reached).
/// Cody & Waite (1980) reduction x = k ln 2 + r with |r| <= ln 2 / 2 (ln 2 in two parts, so
/// that k ln2_hi is exact), e^r by its Taylor series to r^13 (truncation below 1e-17), and
/// 2^k from the exponent bits.
inline double exp_arithmetic(double x) {
  constexpr double kLog2e = 1.4426950408889634074, kLn2Hi = 6.93147180369123816490e-01,
                   kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  x = std::min(std::max(x, -708.0), 709.0);
  const double shifted = x * kLog2e + kShift;  // its low mantissa bits hold k = round(x / ln 2)
  const double k = shifted - kShift;
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  double p = 1.0 / 6227020800.0;  // 1 / 13!
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  // 2^k: k + 1023 in the exponent field (the shifted value's bits are 0x4338... + k).
  const double scale = std::bit_cast<double>((std::bit_cast<std::uint64_t>(shifted) + 1023) << 52);
  return p * scale;
}

/// ln x for normal positive x (x below the smallest normal double is taken as it; NaN for x
/// <= 0, infinite or NaN, so that a bad input cannot pass as a number). With
/// x = 2^e m, m in [sqrt(1/2), sqrt(2)): ln x = e ln 2 + 2 atanh(s), s = (m - 1) / (m + 1),
/// |s| <= 0.1716, the series 2 (s + s^3/3 + ... + s^23/23) (truncation below 1e-18).
inline double log_arithmetic(double input) {
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kSqrt2 = 1.41421356237309504880, kTwo52 = 4503599627370496.0;
  const double x = std::max(input, std::numeric_limits<double>::min());
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  // The biased exponent as a double, exactly: its bits below 2^52's.
  const double biased = std::bit_cast<double>((bits >> 52) | 0x4330000000000000ULL) - kTwo52;
  double m = std::bit_cast<double>((bits & 0x000FFFFFFFFFFFFFULL) | 0x3FF0000000000000ULL);  // [1, 2)
  const bool high = m > kSqrt2;
  m = high ? 0.5 * m : m;
  const double e = biased - (high ? 1022.0 : 1023.0);
  const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
  double p = 1.0 / 23.0;
  p = p * s2 + 1.0 / 21.0;
  p = p * s2 + 1.0 / 19.0;
  p = p * s2 + 1.0 / 17.0;
  p = p * s2 + 1.0 / 15.0;
  p = p * s2 + 1.0 / 13.0;
  p = p * s2 + 1.0 / 11.0;
  p = p * s2 + 1.0 / 9.0;
  p = p * s2 + 1.0 / 7.0;
  p = p * s2 + 1.0 / 5.0;
  p = p * s2 + 1.0 / 3.0;
  const double atanh_2 = 2.0 * s + 2.0 * s * s2 * p;  // 2 atanh(s), its leading term apart
  const double value = e * kLn2Hi + (e * kLn2Lo + atanh_2);
  // Two plain selections (a combined condition keeps GCC from vectorising the callers' loops).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double positive = input > 0.0 ? value : nan;
  return input <= std::numeric_limits<double>::max() ? positive : nan;
}

}  // namespace talus
