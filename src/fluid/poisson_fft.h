/// \brief Direct solver for the constant-coefficient pressure Poisson equation on a uniform
/// cell-centred grid, -lap(p) = r with the 7-point Laplacian, by FFTW real-to-real transforms
/// chosen per direction from its end conditions (Schumann & Sweet 1988):
///   periodic                        R2HC / HC2R,       lambda_k = (4/h^2) sin^2(pi k' / n), k' = min(k, n-k)
///   zero gradient at both ends      REDFT10 / REDFT01, lambda_k = (4/h^2) sin^2(pi k / (2n))
///   fixed value at both ends        RODFT10 / RODFT01, lambda_k = (4/h^2) sin^2(pi (k+1) / (2n))
///   zero gradient / fixed value     REDFT11 (RODFT11 the other way round),
///                                                      lambda_k = (4/h^2) sin^2(pi (2k+1) / (4n))
/// (ends are cell faces: a fixed value is reached half a cell beyond the last centre). The
/// eigenvalues add over the directions. When a direction is not periodic, only the other two are
/// transformed: along the non-periodic direction with the most cells (the "line"), each
/// transverse mode m leaves the tridiagonal system (T + lambda_m) x = r with T the 1D operator
/// -d2/dx2 (diagonal 2/h^2, 1/h^2 at a zero-gradient end, 3/h^2 at a fixed-value end,
/// off-diagonals -1/h^2), solved exactly by the Thomas algorithm with its factors kept per mode;
/// the one singular mode (zero gradient at both ends of every direction) by partial sums. That
/// replaces the longest transform by O(n) work and gives the same answer. Used as the
/// preconditioner of the conjugate gradients for the variable-coefficient equation.
/// Plans use FFTW_ESTIMATE and one thread, so the result does not depend on timing or threads.
/// When the lines run along x and both transverse directions have at most kDenseLimit cells
/// (the paper's a = 1 grid: 60 x 20 x 5), the transverse transforms are instead products with
/// the transforms' matrices (built from FFTW's own 1D transforms of the unit vectors, so they
/// are the same transforms), applied along y and then z to whole x rows at a time: the loops
/// run along x and vectorise, where FFTW's short strided transforms cost about three times as
/// many instructions. The cosine and periodic transforms are folded by the mirror symmetry of
/// their rows (half the products), and the line solves run across the modes, transposed. The
/// same operations in the same order for any instruction set.
#pragma once

#include <fftw3.h>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace talus {

/// What one end of a direction imposes on the pressure.
enum class PressureEnd { ZeroGradient, FixedValue, Periodic };

/// -lap(p) = r on n[0] x n[1] x n[2] cells of edge h (x fastest in memory).
class PoissonFft {
 public:
  PoissonFft(std::array<int, 3> cells, double h, std::array<std::array<PressureEnd, 2>, 3> ends);
  /// Replaces `values` (the right-hand side) by the solution. When the operator is singular
  /// (no fixed value anywhere) the solution has zero mean and the mean of r is ignored.
  void solve(std::vector<double>& values);
  /// out = (the solution for the right-hand side `in`) / divisor, without a copy of `in`.
  void solve(const std::vector<double>& in, std::vector<double>& out, double divisor);
  /// The solver's buffer of one value per cell: solve_buffer() replaces the right-hand side
  /// written there by the solution divided by `divisor` (the in-place form of solve()).
  [[nodiscard]] double* buffer() { return buffer_.get(); }
  void solve_buffer(double divisor);
  /// solve_buffer() to single precision where the transverse transforms are dense: the
  /// transforms and line solves in float (eight lanes to an AVX register, half the memory), a
  /// relative error of about 1e-6, for the preconditioner of the conjugate gradients (which
  /// converge as fast with it: 9.09 against 9.08 iterations a step at tolerance 1e-6 on the
  /// underwater benchmark, 19 and 19 at 1e-12). `magnitude` bounds the values' size (their
  /// 2-norm, say): they go into float divided by it, so that float's range is never the limit.
  /// Elsewhere, or for a magnitude that is zero or not finite, the same as solve_buffer().
  void precondition_buffer(double divisor, double magnitude);
  [[nodiscard]] bool singular() const { return singular_; }
  /// Whether the transverse transforms are dense matrix products (see the header comment).
  [[nodiscard]] bool dense_transforms() const { return dense_; }
  /// The largest transverse size transformed by matrix products.
  static constexpr int kDenseLimit = 32;

 private:
  struct PlanDeleter {
    void operator()(fftw_plan_s* plan) const { fftw_destroy_plan(plan); }
  };
  struct BufferDeleter {
    void operator()(double* data) const { fftw_free(data); }
  };
  std::size_t size_ = 0;
  std::unique_ptr<double, BufferDeleter> buffer_;
  std::unique_ptr<fftw_plan_s, PlanDeleter> forward_, backward_;
  /// The line solves of the transformed field, its values first multiplied by `scale`.
  template <class T>
  void solve_lines(T* data, double scale);
  /// The Thomas solves of one row of row_modes_ lines that lie side by side (lines across x),
  /// from the row's first value and first mode.
  template <class T>
  void solve_line_row(T* row, std::size_t first_mode, double scale) const;
  /// The Thomas solves of all lines when they run along x.
  void solve_lines_along_x(double* data, double scale) const;

  std::vector<double> inverse_eigenvalue_;  ///< all periodic: 1 / (lambda * normalisation), 0 for lambda = 0
  bool singular_ = false;
  // Line solves (a direction that is not periodic): the transforms run across the other two.
  int line_axis_ = -1;                               ///< the line direction, -1 when all three are periodic
  int line_length_ = 0;                              ///< cells along it
  std::size_t line_stride_ = 0;                      ///< index step along it
  std::size_t modes_ = 0;                            ///< transverse modes (lines)
  std::size_t row_modes_ = 0;                        ///< modes along the first transverse direction
  std::size_t singular_mode_ = SIZE_MAX;             ///< the line whose system is singular, if any
  double line_scale_ = 1.0;                          ///< 1 / the transforms' normalisation
  double line_coupling_ = 0.0;                       ///< 1/h^2, the off-diagonal
  std::vector<std::size_t> line_start_;              ///< first index of each mode's line
  std::vector<double> elimination_, pivot_inverse_;  ///< Thomas factors c'_i and 1/pivot_i, [i * modes + m]
  std::vector<float> elimination_single_, pivot_inverse_single_;  ///< the same, rounded to float
  std::vector<double> singular_line_;                             ///< the singular line's solution, set aside
  // Dense transverse transforms (lines along x): per transverse direction (0: y, 1: z) that is
  // not folded (below) the forward and backward matrices (row-major, [out][in]); the sizes, and
  // a work buffer.
  bool dense_ = false;
  std::array<std::vector<double>, 2> dense_forward_, dense_backward_;
  std::array<std::vector<float>, 2> dense_forward_single_, dense_backward_single_;
  std::array<int, 3> cells_{};
  std::vector<double> dense_work_;
  std::vector<float> single_, single_work_;  ///< precondition_buffer's field and work buffer
  /// The forward or backward transforms along y then z of `data` (the result back in data),
  /// through `work`.
  template <class T>
  void dense_transform(bool forward, T* data, T* work);
  /// The dense path's solve of `data` in place (work: a buffer of as many values), the line
  /// solves' values first multiplied by `scale`.
  template <class T>
  void dense_solve(T* data, T* work, double scale);
  /// A transform along one direction by matrix products folded by the mirror symmetry of its
  /// rows: the cosine transforms between two zero-gradient ends (row j mirrors onto n - 1 - j)
  /// and the periodic ones (onto n - j). Forward, the sums and differences of mirrored rows go
  /// in (each output row takes one kind, half the products; the input is folded in place);
  /// backward, mirrored output rows come out as E + O and E - O of two half sums over the input
  /// rows.
  struct FoldedTransform {
    std::size_t n = 0;                              ///< rows along the direction; 0: not folded
    std::vector<std::array<std::size_t, 2>> pairs;  ///< mirrored input rows (forward)
    struct Output {  ///< a forward output row, from the folded rows first, first + 1, ...
      std::size_t row, first;
      std::vector<double> coefficients;
      std::vector<float> coefficients_single;  ///< the same, rounded to float
    };
    std::vector<Output> outputs;
    struct Rows {  ///< input rows first, first + step, ... (as many as the coefficients), backward
      std::size_t first = 0, step = 1;
    };
    Rows even, odd;  ///< the rows the two half sums run over
    struct Slot {    ///< backward: output rows low = E + O and high = E - O (one row: E)
      std::size_t low, high;
      std::vector<double> even, odd;               ///< coefficients over the `even` and `odd` rows
      std::vector<float> even_single, odd_single;  ///< the same, rounded to float
    };
    std::vector<Slot> slots;
  };
  static FoldedTransform folded_transform(int cells, bool periodic);
  std::array<FoldedTransform, 2> folded_;  ///< y and z
  /// Forward: `in` is folded in place (its rows are sums and differences afterwards).
  template <class T>
  void fold_forward(const FoldedTransform& t, T* in, T* out, std::size_t stride, std::size_t outer);
  template <class T>
  void fold_backward(const FoldedTransform& t, const T* in, T* out, std::size_t stride, std::size_t outer);
};

}  // namespace talus
