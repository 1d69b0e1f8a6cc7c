// The FFT Poisson solver inverts the 7-point Laplacian exactly for every combination of end
// conditions: a random field p, r = -lap(p) by the stencil with ghost cells, solve, compare.
#include <gtest/gtest.h>

#include <random>

#include "fluid/poisson_fft.h"

namespace talus {
namespace {

using Ends = std::array<std::array<PressureEnd, 2>, 3>;

/// -lap(p) with ghosts: zero gradient p_g = p_0, fixed (zero) value p_g = -p_0, periodic wrap.
std::vector<double> negative_laplacian(const std::vector<double>& p, std::array<int, 3> n, double h,
                                       const Ends& ends) {
  std::vector<double> r(p.size());
  auto at = [&](int i, int j, int k) { return static_cast<std::size_t>(i + n[0] * (j + n[1] * k)); };
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const std::array<int, 3> cell{i, j, k};
        double sum = 0.0;
        for (int d = 0; d < 3; ++d)
          for (int s = 0; s < 2; ++s) {
            std::array<int, 3> other = cell;
            other[d] += s == 0 ? -1 : 1;
            double neighbour = 0.0;
            if (other[d] < 0 || other[d] >= n[d]) {
              const PressureEnd end = ends[d][s];
              if (end == PressureEnd::Periodic) {
                other[d] = (other[d] + n[d]) % n[d];
                neighbour = p[at(other[0], other[1], other[2])];
              } else {
                neighbour = end == PressureEnd::ZeroGradient ? p[at(i, j, k)] : -p[at(i, j, k)];
              }
            } else {
              neighbour = p[at(other[0], other[1], other[2])];
            }
            sum += p[at(i, j, k)] - neighbour;
          }
        r[at(i, j, k)] = sum / (h * h);
      }
  return r;
}

void check_inverse(const Ends& ends, std::array<int, 3> n) {
  const double h = 0.002;
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<double> p(static_cast<std::size_t>(n[0]) * n[1] * n[2]);
  for (auto& value : p) value = uniform(random);
  PoissonFft solver(n, h, ends);
  if (solver.singular()) {
    double mean = 0.0;
    for (double value : p) mean += value;
    mean /= static_cast<double>(p.size());
    for (auto& value : p) value -= mean;
  }
  std::vector<double> solution = negative_laplacian(p, n, h, ends);
  solver.solve(solution);
  for (std::size_t i = 0; i < p.size(); ++i) ASSERT_NEAR(solution[i], p[i], 1e-10) << "cell " << i;
}

constexpr PressureEnd N = PressureEnd::ZeroGradient, D = PressureEnd::FixedValue, P = PressureEnd::Periodic;

TEST(PoissonFft, ZeroGradientEverywhereIsSingularAndSolvedUpToTheMean) {
  PoissonFft solver({4, 3, 5}, 0.002, Ends{{{N, N}, {N, N}, {N, N}}});
  EXPECT_TRUE(solver.singular());
  check_inverse(Ends{{{N, N}, {N, N}, {N, N}}}, {4, 3, 5});
}

TEST(PoissonFft, PeriodicAndWalls) {
  check_inverse(Ends{{{P, P}, {P, P}, {N, N}}}, {6, 5, 7});
}

TEST(PoissonFft, FixedValueAtBothEnds) {
  PoissonFft solver({4, 4, 6}, 0.002, Ends{{{P, P}, {N, N}, {D, D}}});
  EXPECT_FALSE(solver.singular());
  check_inverse(Ends{{{P, P}, {N, N}, {D, D}}}, {4, 4, 6});
}

TEST(PoissonFft, MixedEnds) {
  check_inverse(Ends{{{N, D}, {D, N}, {P, P}}}, {5, 6, 4});
  check_inverse(Ends{{{P, P}, {P, P}, {N, D}}}, {3, 2, 9});
}

TEST(PoissonFft, OneCellAcrossAPeriodicDirection) {
  check_inverse(Ends{{{P, P}, {P, P}, {N, N}}}, {1, 1, 8});
}

}  // namespace
}  // namespace talus
