/// \brief Lane4: four doubles side by side (GCC's vector extension: one AVX register, or two
/// SSE ones), for loops whose lanes must keep a fixed order of operations: lane l of a sum
/// takes items l, l + 4, l + 8, ... exactly as four scalar partial sums would, so a loop written
/// with Lane4 gives the scalar loop's bits in every instruction-set clone (the library is built
/// without fused multiply-adds). Its helpers are inline and never called across an ABI boundary
/// (GCC's -Wpsabi note about AVX vector returns is turned off in src/CMakeLists.txt).
#pragma once

namespace talus {

using Lane4 = double __attribute__((vector_size(32)));

/// Four doubles from p (any alignment).
inline Lane4 load4(const double* p) {
  Lane4 v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}

/// Four doubles to p (any alignment).
inline void store4(double* p, Lane4 v) {
  __builtin_memcpy(p, &v, sizeof v);
}

/// (v0 + v1) + (v2 + v3): the pairwise total of four partial sums.
inline double pairwise_total(Lane4 v) {
  return (v[0] + v[1]) + (v[2] + v[3]);
}

}  // namespace talus
