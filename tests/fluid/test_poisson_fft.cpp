// The FFT Poisson solver inverts the 7-point Laplacian exactly for every combination of end
// conditions: a random field p, r = -lap(p) by the stencil with ghost cells, solve, compare.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

// The benchmark's grid: walls in x and y, periodic in z; the x lines are solved directly.
TEST(PoissonFft, BenchmarkGridWithLinesAlongX) {
  PoissonFft solver({60, 20, 5}, 0.002, Ends{{{N, N}, {N, N}, {P, P}}});
  EXPECT_TRUE(solver.singular());
  check_inverse(Ends{{{N, N}, {N, N}, {P, P}}}, {60, 20, 5});
  check_inverse(Ends{{{D, N}, {N, N}, {P, P}}}, {12, 5, 3});
  check_inverse(Ends{{{D, D}, {P, P}, {N, D}}}, {9, 4, 5});
}

// Lines along y or z lie side by side across x and are solved a row of them at a time.
TEST(PoissonFft, LinesAcrossXSolvedSideBySide) {
  PoissonFft solver({5, 16, 3}, 0.002, Ends{{{N, N}, {N, N}, {P, P}}});
  EXPECT_TRUE(solver.singular());
  check_inverse(Ends{{{N, N}, {N, N}, {P, P}}}, {5, 16, 3});  // along y
  check_inverse(Ends{{{P, P}, {N, D}, {N, N}}}, {7, 9, 4});   // along y, z transformed too
  check_inverse(Ends{{{N, N}, {P, P}, {D, N}}}, {3, 4, 11});  // along z
  check_inverse(Ends{{{N, D}, {P, P}, {P, P}}}, {9, 5, 7});   // along x: 35 lines, 16 at a time
}

// Lines along x with at most PoissonFft::kDenseLimit cells across y and z: the transverse
// transforms are matrix products (the cosine transform along a y with zero gradient at both
// ends and the periodic transforms folded by their mirror symmetry, for even and odd numbers of
// cells); wider cross
// sections keep FFTW's transforms. Both invert the Laplacian.
TEST(PoissonFft, DenseTransformsOnSmallCrossSectionsFftwOnWideOnes) {
  EXPECT_TRUE(PoissonFft({60, 20, 5}, 0.002, Ends{{{N, N}, {N, N}, {P, P}}}).dense_transforms());
  EXPECT_FALSE(PoissonFft({40, 36, 5}, 0.002, Ends{{{N, N}, {N, N}, {P, P}}}).dense_transforms());
  EXPECT_FALSE(
      PoissonFft({8, 20, 5}, 0.002, Ends{{{P, P}, {N, N}, {N, D}}}).dense_transforms());  // lines along y
  check_inverse(Ends{{{N, N}, {N, N}, {P, P}}}, {40, 36, 5});                             // FFTW
  check_inverse(Ends{{{N, N}, {N, N}, {P, P}}}, {33, 7, 4});  // folded cosines, odd
  check_inverse(Ends{{{N, D}, {N, N}, {N, N}}}, {17, 8, 6});  // folded cosines, even; cosines in z
  check_inverse(Ends{{{D, D}, {N, D}, {P, P}}}, {19, 9, 3});  // mixed ends across y: plain matrices
  check_inverse(Ends{{{N, N}, {D, D}, {N, D}}}, {21, 6, 5});
  check_inverse(Ends{{{N, N}, {P, P}, {P, P}}}, {22, 16, 1});  // one cell across z
  check_inverse(Ends{{{N, D}, {N, N}, {P, P}}}, {10, 3, 2});   // the smallest folds
  check_inverse(Ends{{{N, D}, {N, N}, {N, N}}}, {9, 2, 2});
  check_inverse(Ends{{{D, D}, {P, P}, {P, P}}}, {8, 3, 2});
  check_inverse(Ends{{{D, N}, {N, N}, {P, P}}}, {7, 1, 3});
}

// With every direction periodic there is no line to solve: the 3D transform does it all.
TEST(PoissonFft, PeriodicEverywhere) {
  PoissonFft solver({6, 4, 5}, 0.002, Ends{{{P, P}, {P, P}, {P, P}}});
  EXPECT_TRUE(solver.singular());
  check_inverse(Ends{{{P, P}, {P, P}, {P, P}}}, {6, 4, 5});
}

// The divisor form gives the solution divided by it, without touching the input.
TEST(PoissonFft, SolveIntoAnotherVectorWithADivisor) {
  const std::array<int, 3> n{7, 3, 4};
  const Ends ends{{{N, N}, {P, P}, {N, D}}};
  PoissonFft solver(n, 0.002, ends);
  std::vector<double> r(84);
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = std::sin(0.3 * static_cast<double>(i));
  std::vector<double> direct = r, divided;
  solver.solve(direct);
  const std::vector<double> kept = r;
  solver.solve(r, divided, 4.0);
  EXPECT_EQ(r, kept);
  for (std::size_t i = 0; i < r.size(); ++i)
    EXPECT_NEAR(divided[i], direct[i] / 4.0, 1e-12 * std::abs(direct[i]) + 1e-18);
}

// The preconditioner's single-precision solve on dense cross sections (folded cosines along y,
// folded periodic transforms along z, the unfolded matrices of other end pairs, even and odd
// counts, the singular mode): the inverse to float's accuracy, 2e-6 of the largest value,
// also for values far below float's range (they go in scaled by `magnitude`). On a wide cross
// section (FFTW's transforms) it is solve_buffer(), to the bit.
TEST(PoissonFft, SinglePrecisionPreconditionerInvertsTheLaplacianToFloatAccuracy) {
  const double h = 0.002;
  auto check = [&](std::array<int, 3> n, const Ends& ends, double size) {
    PoissonFft solver(n, h, ends);
    ASSERT_TRUE(solver.dense_transforms());
    std::mt19937 random(11);
    std::uniform_real_distribution<double> uniform(-size, size);
    std::vector<double> p(static_cast<std::size_t>(n[0]) * n[1] * n[2]);
    for (auto& value : p) value = uniform(random);
    if (solver.singular()) {
      double mean = 0.0;
      for (double value : p) mean += value / static_cast<double>(p.size());
      for (auto& value : p) value -= mean;
    }
    const std::vector<double> r = negative_laplacian(p, n, h, ends);
    double norm = 0.0, largest = 0.0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      norm += r[i] * r[i];
      largest = std::max(largest, std::abs(p[i]));
    }
    std::copy(r.begin(), r.end(), solver.buffer());
    solver.precondition_buffer(2.0, std::sqrt(norm));
    for (std::size_t i = 0; i < p.size(); ++i)
      ASSERT_NEAR(solver.buffer()[i], 0.5 * p[i], 2e-6 * largest)
          << "cell " << i << " of " << n[0] << " x " << n[1] << " x " << n[2];
  };
  check({60, 20, 5}, Ends{{{N, N}, {N, N}, {P, P}}}, 1.0);  // the benchmark's grid
  check({60, 20, 5}, Ends{{{N, N}, {N, N}, {P, P}}}, 1e-45);
  check({17, 7, 6}, Ends{{{D, N}, {N, N}, {P, P}}}, 3.0);
  check({23, 8, 3}, Ends{{{N, D}, {D, N}, {N, N}}}, 1.0);   // unfolded y and z
  check({40, 5, 4}, Ends{{{N, N}, {P, P}, {D, D}}}, 1e30);  // periodic y, odd count
  // FFTW's transforms: the double-precision solve.
  const std::array<int, 3> wide{40, 36, 5};
  PoissonFft solver(wide, h, Ends{{{N, N}, {N, N}, {P, P}}});
  ASSERT_FALSE(solver.dense_transforms());
  std::vector<double> r(40 * 36 * 5);
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = std::sin(0.37 * static_cast<double>(i));
  std::vector<double> expected;
  solver.solve(r, expected, 3.0);
  std::copy(r.begin(), r.end(), solver.buffer());
  solver.precondition_buffer(3.0, 1.0);
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), solver.buffer()));
}

TEST(PoissonFft, OneCellAcrossAPeriodicDirection) {
  check_inverse(Ends{{{P, P}, {P, P}, {N, N}}}, {1, 1, 8});
}

}  // namespace
}  // namespace talus
