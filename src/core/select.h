/// \brief Branch-free selection: a or b by bit masks, for conditions that are a coin toss for
/// the branch predictor (a compiler turns a plain `?:` into a branch when it guesses it is
/// predictable). Both operands are evaluated; the result is exactly the one selected.
#pragma once
#include <bit>
#include <cstdint>

namespace talus {

/// a if take_a, else b.
inline double select(bool take_a, double a, double b) {
  const std::uint64_t mask = std::uint64_t{0} - static_cast<std::uint64_t>(take_a);
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & mask) |
                               (std::bit_cast<std::uint64_t>(b) & ~mask));
}

}  // namespace talus
