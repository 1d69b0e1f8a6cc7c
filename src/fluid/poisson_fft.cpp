/// \brief PoissonFft: eigenvalues per direction and the r2r transform pair (see the header).
#include "fluid/poisson_fft.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <type_traits>

#include "core/lane4.h"

namespace talus {
namespace {

/// FFTW's planner is not thread-safe: plans are made one at a time.
std::mutex& planner_mutex() {
  static std::mutex mutex;
  return mutex;
}

struct Axis {
  fftw_r2r_kind forward, backward;
  double normalisation;        ///< forward then backward multiplies by this
  std::vector<double> lambda;  ///< (4/h^2) sin^2(...) for each wave index
};

Axis make_axis(int n, double h, PressureEnd lo, PressureEnd hi) {
  Axis axis{};
  axis.lambda.resize(static_cast<std::size_t>(n));
  const double pi = std::numbers::pi, scale = 4.0 / (h * h);
  for (int k = 0; k < n; ++k) {
    double angle = 0.0;
    if (lo == PressureEnd::Periodic) {
      angle = pi * std::min(k, n - k) / n;
    } else if (lo == PressureEnd::ZeroGradient && hi == PressureEnd::ZeroGradient) {
      angle = pi * k / (2.0 * n);
    } else if (lo == PressureEnd::FixedValue && hi == PressureEnd::FixedValue) {
      angle = pi * (k + 1) / (2.0 * n);
    } else {
      angle = pi * (2 * k + 1) / (4.0 * n);
    }
    const double s = std::sin(angle);
    axis.lambda[static_cast<std::size_t>(k)] = scale * s * s;
  }
  if (lo == PressureEnd::Periodic) {
    axis.forward = FFTW_R2HC;
    axis.backward = FFTW_HC2R;
    axis.normalisation = n;
  } else if (lo == PressureEnd::ZeroGradient && hi == PressureEnd::ZeroGradient) {
    axis.forward = FFTW_REDFT10;
    axis.backward = FFTW_REDFT01;
    axis.normalisation = 2.0 * n;
  } else if (lo == PressureEnd::FixedValue && hi == PressureEnd::FixedValue) {
    axis.forward = FFTW_RODFT10;
    axis.backward = FFTW_RODFT01;
    axis.normalisation = 2.0 * n;
  } else if (lo == PressureEnd::ZeroGradient) {
    axis.forward = axis.backward = FFTW_REDFT11;
    axis.normalisation = 2.0 * n;
  } else {
    axis.forward = axis.backward = FFTW_RODFT11;
    axis.normalisation = 2.0 * n;
  }
  return axis;
}

/// The matrix [out][in] of FFTW's 1D transform `kind` of n values: column j is the transform
/// of the unit vector e_j.
std::vector<double> transform_matrix(int n, fftw_r2r_kind kind) {
  const auto size = static_cast<std::size_t>(n);
  std::vector<double> matrix(size * size);
  std::unique_ptr<double, void (*)(void*)> line(fftw_alloc_real(size), fftw_free);
  if (!line) throw std::bad_alloc();
  // The plan is made and destroyed under the planner's lock (FFTW's planner is not thread-safe).
  const auto destroy = [](fftw_plan_s* plan) {
    const std::lock_guard lock(planner_mutex());
    fftw_destroy_plan(plan);
  };
  std::unique_ptr<fftw_plan_s, decltype(destroy)> plan(nullptr, destroy);
  {
    const std::lock_guard lock(planner_mutex());
    plan.reset(fftw_plan_r2r_1d(n, line.get(), line.get(), kind, FFTW_ESTIMATE));
  }
  if (!plan) throw std::runtime_error("FFTW could not plan a 1D pressure transform");
  for (std::size_t j = 0; j < size; ++j) {
    std::fill_n(line.get(), size, 0.0);
    line.get()[j] = 1.0;
    fftw_execute(plan.get());
    for (std::size_t k = 0; k < size; ++k) matrix[k * size + j] = line.get()[k];
  }
  return matrix;
}

/// Eight floats side by side (one AVX register): the single-precision preconditioner's lanes.
using Lane8f = float __attribute__((vector_size(32)));

/// 32 bytes of T side by side (Lane4 or Lane8f), loaded and stored at any alignment.
template <class T>
struct Wide;
template <>
struct Wide<double> {
  using Vector = Lane4;
};
template <>
struct Wide<float> {
  using Vector = Lane8f;
};
template <class T>
inline typename Wide<T>::Vector load_wide(const T* p) {
  typename Wide<T>::Vector v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
template <class T>
inline void store_wide(T* p, typename Wide<T>::Vector v) {
  __builtin_memcpy(p, &v, sizeof v);
}

/// combine_rows with the number of terms known at compile time (Terms > 0: the loop over them
/// unrolls, with no exit to mispredict at every row piece; the preconditioner's transforms make
/// about two thousand such calls per fluid step) or not (Terms = 0: `terms`).
template <class T, std::size_t Terms>
[[gnu::always_inline]] inline void combine_rows_kernel(const T* __restrict coefficient, std::size_t terms,
                                                       const T* __restrict in, std::size_t step,
                                                       T* __restrict out, std::size_t length) {
  using Vector = typename Wide<T>::Vector;
  constexpr std::size_t lanes = sizeof(Vector) / sizeof(T);
  const std::size_t count = Terms > 0 ? Terms : terms;
  std::size_t i = 0;
  for (; i + 4 * lanes <= length; i += 4 * lanes) {
    Vector s0{}, s1{}, s2{}, s3{};
    for (std::size_t q = 0; q < count; ++q) {
      const T c = coefficient[q];
      const T* source = in + q * step + i;
      s0 += c * load_wide(source);
      s1 += c * load_wide(source + lanes);
      s2 += c * load_wide(source + 2 * lanes);
      s3 += c * load_wide(source + 3 * lanes);
    }
    store_wide(out + i, s0);
    store_wide(out + i + lanes, s1);
    store_wide(out + i + 2 * lanes, s2);
    store_wide(out + i + 3 * lanes, s3);
  }
  for (; i + lanes <= length; i += lanes) {
    Vector s0{};
    for (std::size_t q = 0; q < count; ++q) s0 += coefficient[q] * load_wide(in + q * step + i);
    store_wide(out + i, s0);
  }
  if constexpr (std::is_same_v<T, float>) {
    // Four floats at a time (an SSE register) before the last few.
    using Quarter = float __attribute__((vector_size(16)));
    for (; i + 4 <= length; i += 4) {
      Quarter s0{};
      for (std::size_t q = 0; q < count; ++q) {
        Quarter v;
        __builtin_memcpy(&v, in + q * step + i, sizeof v);
        s0 += coefficient[q] * v;
      }
      __builtin_memcpy(out + i, &s0, sizeof s0);
    }
  }
  for (; i < length; ++i) {
    T sum = 0;
    for (std::size_t q = 0; q < count; ++q) sum += coefficient[q] * in[q * step + i];
    out[i] = sum;
  }
}

/// out[i] = sum_q coefficient[q] in[q step + i] for i < length: `terms` rows of `in`, `step`
/// apart, combined into one. Each output is summed over q in order from +0, so every
/// instruction-set clone (and every count of terms) gives the same bits; 16 doubles or 32
/// floats (then 4 or 8) are kept in registers while q runs.
template <class T>
__attribute__((target_clones("avx512f", "avx2", "default"))) void combine_rows(
    const T* __restrict coefficient, std::size_t terms, const T* __restrict in, std::size_t step,
    T* __restrict out, std::size_t length) {
  switch (terms) {
#define TALUS_COMBINE_ROWS_CASE(N) \
  case N: return combine_rows_kernel<T, N>(coefficient, terms, in, step, out, length);
    TALUS_COMBINE_ROWS_CASE(1)
    TALUS_COMBINE_ROWS_CASE(2)
    TALUS_COMBINE_ROWS_CASE(3)
    TALUS_COMBINE_ROWS_CASE(4)
    TALUS_COMBINE_ROWS_CASE(5)
    TALUS_COMBINE_ROWS_CASE(6)
    TALUS_COMBINE_ROWS_CASE(7)
    TALUS_COMBINE_ROWS_CASE(8)
    TALUS_COMBINE_ROWS_CASE(9)
    TALUS_COMBINE_ROWS_CASE(10)
    TALUS_COMBINE_ROWS_CASE(11)
    TALUS_COMBINE_ROWS_CASE(12)
    TALUS_COMBINE_ROWS_CASE(13)
    TALUS_COMBINE_ROWS_CASE(14)
    TALUS_COMBINE_ROWS_CASE(15)
    TALUS_COMBINE_ROWS_CASE(16)
#undef TALUS_COMBINE_ROWS_CASE
    default: return combine_rows_kernel<T, 0>(coefficient, terms, in, step, out, length);
  }
}

/// out = in transposed: in has `rows` rows of `columns` values, out `columns` rows of `rows`;
/// by tiles of 4 x 4 (both sides touch four lines at a time).
template <class T>
void transpose(const T* __restrict in, std::size_t columns, std::size_t rows, T* __restrict out) {
  std::size_t r = 0;
  for (; r + 4 <= rows; r += 4) {
    const T* __restrict source = in + r * columns;
    std::size_t c = 0;
    for (; c + 4 <= columns; c += 4)
      for (std::size_t a = 0; a < 4; ++a)
        for (std::size_t b = 0; b < 4; ++b) out[(c + a) * rows + r + b] = source[b * columns + c + a];
    for (; c < columns; ++c)
      for (std::size_t b = 0; b < 4; ++b) out[c * rows + r + b] = source[b * columns + c];
  }
  for (; r < rows; ++r)
    for (std::size_t c = 0; c < columns; ++c) out[c * rows + r] = in[r * columns + c];
}

/// (a, b) = (a + b, a - b), n values in place.
template <class T>
__attribute__((target_clones("avx2", "default"))) void fold_rows(T* __restrict a, T* __restrict b,
                                                                 std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const T sum = a[i] + b[i], difference = a[i] - b[i];
    a[i] = sum;
    b[i] = difference;
  }
}

/// out[(o m + p) S + i] = sum_q matrix[p][q] in[(o m + q) S + i] for o < outer, p < m, i < S:
/// the m x m matrix applied along a direction of stride S, `outer` blocks of m S values.
template <class T>
void apply_along(const T* matrix, std::size_t m, std::size_t stride, std::size_t outer, const T* in, T* out) {
  for (std::size_t o = 0; o < outer; ++o)
    for (std::size_t p = 0; p < m; ++p)
      combine_rows(matrix + p * m, m, in + o * m * stride, stride, out + (o * m + p) * stride, stride);
}

/// The coefficients of a transform in the precision of the values they combine.
template <class T>
const std::vector<T>& in_precision(const std::vector<double>& coefficients,
                                   const std::vector<float>& single) {
  if constexpr (std::is_same_v<T, double>)
    return coefficients;
  else
    return single;
}

/// A copy rounded to float.
std::vector<float> rounded_to_single(const std::vector<double>& values) {
  return std::vector<float>(values.begin(), values.end());
}

}  // namespace

PoissonFft::PoissonFft(std::array<int, 3> cells, double h, std::array<std::array<PressureEnd, 2>, 3> ends) {
  std::array<Axis, 3> axes;
  for (int d = 0; d < 3; ++d) {
    if ((ends[d][0] == PressureEnd::Periodic) != (ends[d][1] == PressureEnd::Periodic))
      throw std::logic_error("PoissonFft: a periodic direction must be periodic at both ends");
    axes[d] = make_axis(cells[d], h, ends[d][0], ends[d][1]);
  }
  size_ = static_cast<std::size_t>(cells[0]) * cells[1] * cells[2];
  buffer_.reset(fftw_alloc_real(size_));
  if (!buffer_) throw std::bad_alloc();
  // The line direction: the non-periodic direction with the most cells (none: all periodic).
  // (Another choice can be cheaper: on 60 x 25 x 4 cells with walls in x and y, lines along y
  // transform faster, but with an outflow end in x the mixed-end transform along x costs more.)
  for (int d = 0; d < 3; ++d)
    if (ends[d][0] != PressureEnd::Periodic && cells[d] >= 2 &&
        (line_axis_ < 0 || cells[d] > cells[static_cast<std::size_t>(line_axis_)]))
      line_axis_ = d;
  const std::array<int, 3> stride{1, cells[0], cells[0] * cells[1]};
  cells_ = cells;
  dense_ = line_axis_ == 0 && cells[1] <= kDenseLimit && cells[2] <= kDenseLimit;
  if (dense_) {
    dense_work_.assign(size_, 0.0);
    single_.assign(size_, 0.0f);
    single_work_.assign(size_, 0.0f);
    // Folded by the rows' mirror symmetry: the cosines between two zero-gradient ends, and the
    // periodic transforms; the other end pairs take FFTW's transforms as matrices.
    for (int t = 0; t < 2; ++t) {
      const auto& end = ends[static_cast<std::size_t>(t + 1)];
      const bool cosine = end[0] == PressureEnd::ZeroGradient && end[1] == PressureEnd::ZeroGradient;
      const auto at = static_cast<std::size_t>(t);
      if (cosine || end[0] == PressureEnd::Periodic) {
        folded_[at] = folded_transform(cells[t + 1], !cosine);
        for (auto& output : folded_[at].outputs)
          output.coefficients_single = rounded_to_single(output.coefficients);
        for (auto& slot : folded_[at].slots) {
          slot.even_single = rounded_to_single(slot.even);
          slot.odd_single = rounded_to_single(slot.odd);
        }
      } else {
        dense_forward_[at] = transform_matrix(cells[t + 1], axes[at + 1].forward);
        dense_backward_[at] = transform_matrix(cells[t + 1], axes[at + 1].backward);
        dense_forward_single_[at] = rounded_to_single(dense_forward_[at]);
        dense_backward_single_[at] = rounded_to_single(dense_backward_[at]);
      }
    }
  }
  if (!dense_transforms()) {
    const std::lock_guard lock(planner_mutex());
    if (line_axis_ < 0) {
      // Row-major order: z is the slowest index, x the fastest.
      forward_.reset(fftw_plan_r2r_3d(cells[2], cells[1], cells[0], buffer_.get(), buffer_.get(),
                                      axes[2].forward, axes[1].forward, axes[0].forward, FFTW_ESTIMATE));
      backward_.reset(fftw_plan_r2r_3d(cells[2], cells[1], cells[0], buffer_.get(), buffer_.get(),
                                       axes[2].backward, axes[1].backward, axes[0].backward, FFTW_ESTIMATE));
    } else {
      // The two other directions transformed for every position along the line.
      std::array<fftw_iodim, 2> dims{};
      std::array<fftw_r2r_kind, 2> forward{}, backward{};
      int m = 0;
      for (int d = 2; d >= 0; --d) {
        if (d == line_axis_) continue;
        dims[static_cast<std::size_t>(m)] = fftw_iodim{cells[d], stride[d], stride[d]};
        forward[static_cast<std::size_t>(m)] = axes[d].forward;
        backward[static_cast<std::size_t>(m)] = axes[d].backward;
        ++m;
      }
      fftw_iodim line{cells[line_axis_], stride[line_axis_], stride[line_axis_]};
      forward_.reset(fftw_plan_guru_r2r(2, dims.data(), 1, &line, buffer_.get(), buffer_.get(),
                                        forward.data(), FFTW_ESTIMATE));
      backward_.reset(fftw_plan_guru_r2r(2, dims.data(), 1, &line, buffer_.get(), buffer_.get(),
                                         backward.data(), FFTW_ESTIMATE));
    }
  }
  if (!dense_transforms() && (!forward_ || !backward_))
    throw std::runtime_error("FFTW could not plan the pressure transforms");
  if (line_axis_ < 0) {
    const double normalisation = axes[0].normalisation * axes[1].normalisation * axes[2].normalisation;
    inverse_eigenvalue_.resize(size_);
    std::size_t at = 0;
    for (int k = 0; k < cells[2]; ++k)
      for (int j = 0; j < cells[1]; ++j)
        for (int i = 0; i < cells[0]; ++i, ++at) {
          const double lambda = axes[0].lambda[static_cast<std::size_t>(i)] +
                                axes[1].lambda[static_cast<std::size_t>(j)] +
                                axes[2].lambda[static_cast<std::size_t>(k)];
          if (lambda <= 0.0) {
            singular_ = true;
            inverse_eigenvalue_[at] = 0.0;  // the mean: fixed by the zero-mean choice
          } else {
            inverse_eigenvalue_[at] = 1.0 / (lambda * normalisation);
          }
        }
    return;
  }
  // The line systems, one per transverse mode m: (T + lambda_m) x = b / N with T the 1D
  // operator -d2/dx2 along the line (diagonal 2/h^2, 1/h^2 at a zero-gradient end, 3/h^2 at a
  // fixed-value end, off-diagonals -1/h^2) and N the transforms' normalisation. Thomas
  // algorithm with the elimination factors kept per mode.
  const int a = line_axis_ == 0 ? 1 : 0, b = line_axis_ == 2 ? 1 : 2;  // the transverse directions
  line_length_ = cells[line_axis_];
  line_stride_ = static_cast<std::size_t>(stride[line_axis_]);
  modes_ = static_cast<std::size_t>(cells[a]) * cells[b];
  row_modes_ = static_cast<std::size_t>(cells[a]);  // a is x unless the lines run along x
  if (dense_transforms()) {                         // transposed: value i of mode m at i * modes + m
    line_stride_ = modes_;
    row_modes_ = modes_;
  }
  line_start_.resize(modes_);
  const double inv_h2 = 1.0 / (h * h);
  const double normalisation = axes[a].normalisation * axes[b].normalisation;
  const auto length = static_cast<std::size_t>(line_length_);
  elimination_.assign(length * modes_, 0.0);
  pivot_inverse_.assign(length * modes_, 0.0);
  line_scale_ = 1.0 / normalisation;
  line_coupling_ = inv_h2;
  std::size_t mode = 0;
  for (int mb = 0; mb < cells[b]; ++mb)
    for (int ma = 0; ma < cells[a]; ++ma, ++mode) {
      // Dense transforms: the lines are solved transposed, the modes side by side.
      line_start_[mode] = dense_transforms() ? mode
                                             : static_cast<std::size_t>(ma) * stride[a] +
                                                   static_cast<std::size_t>(mb) * stride[b];
      const double lambda =
          axes[a].lambda[static_cast<std::size_t>(ma)] + axes[b].lambda[static_cast<std::size_t>(mb)];
      const bool fixed_lo = ends[line_axis_][0] == PressureEnd::FixedValue,
                 fixed_hi = ends[line_axis_][1] == PressureEnd::FixedValue;
      if (lambda <= 0.0 && !fixed_lo && !fixed_hi) {
        singular_ = true;
        singular_mode_ = mode;  // solved by partial sums (see solve_lines)
        continue;
      }
      double previous = 0.0;  // elimination factor of the row before
      for (std::size_t i = 0; i < length; ++i) {
        double diagonal = 2.0 * inv_h2 + lambda;
        if (i == 0) diagonal += (fixed_lo ? 1.0 : -1.0) * inv_h2;
        if (i + 1 == length) diagonal += (fixed_hi ? 1.0 : -1.0) * inv_h2;
        const double pivot = diagonal + inv_h2 * previous;  // b_i - a_i c'_{i-1}, a = c = -1/h^2
        const double inverse = 1.0 / pivot;
        pivot_inverse_[i * modes_ + mode] = inverse;
        previous = -inv_h2 * inverse;  // c'_i = c_i / pivot
        elimination_[i * modes_ + mode] = previous;
      }
    }
  if (dense_transforms()) {
    elimination_single_ = rounded_to_single(elimination_);
    pivot_inverse_single_ = rounded_to_single(pivot_inverse_);
  }
}

void PoissonFft::solve(std::vector<double>& values) {
  solve(values, values, 1.0);
}

void PoissonFft::solve(const std::vector<double>& in, std::vector<double>& out, double divisor) {
  if (in.size() != size_) throw std::logic_error("PoissonFft: wrong size");
  double* data = buffer_.get();
  std::copy(in.begin(), in.end(), data);
  solve_buffer(divisor);
  out.assign(data, data + size_);
}

PoissonFft::FoldedTransform PoissonFft::folded_transform(int cells, bool periodic) {
  FoldedTransform t;
  const auto n = static_cast<std::size_t>(cells);
  const double pi = std::numbers::pi, count = static_cast<double>(cells);
  t.n = n;
  if (!periodic) {
    // Cosines (REDFT10 forward, REDFT01 backward): row j mirrors onto n - 1 - j, and
    // cos(pi k (n - 1 - j + 1/2) / n) = (-1)^k cos(pi k (j + 1/2) / n).
    auto cosine = [&](std::size_t k, std::size_t j) {
      return std::cos(pi * static_cast<double>(k) * (static_cast<double>(j) + 0.5) / count);
    };
    const std::size_t upper = (n + 1) / 2;
    for (std::size_t j = 0; j < n / 2; ++j) t.pairs.push_back({j, n - 1 - j});
    // Forward: Y_k = 2 sum_j X_j cos(...). Folded in place, rows j < upper hold the sums (and
    // the middle row), row r >= upper the difference of the pair j = n - 1 - r: even k from
    // the first, odd k from the second (the middle row's cosine is zero).
    for (std::size_t k = 0; k < n; ++k) {
      FoldedTransform::Output out{k, k % 2 == 0 ? 0 : upper, {}, {}};
      if (k % 2 == 0)
        for (std::size_t j = 0; j < upper; ++j) out.coefficients.push_back(2.0 * cosine(k, j));
      else
        for (std::size_t r = upper; r < n; ++r) out.coefficients.push_back(2.0 * cosine(k, n - 1 - r));
      t.outputs.push_back(std::move(out));
    }
    // Backward: Y_j = X_0 + 2 sum_{k >= 1} X_k cos(...) = E_j + O_j over the even and the odd k,
    // and Y_{n-1-j} = E_j - O_j.
    t.even = {0, 2};
    t.odd = {1, 2};
    for (std::size_t j = 0; j < (n + 1) / 2; ++j) {
      FoldedTransform::Slot slot{j, j < n / 2 ? n - 1 - j : j, {}, {}, {}, {}};
      for (std::size_t k = 0; k < n; k += 2) slot.even.push_back(k == 0 ? 1.0 : 2.0 * cosine(k, j));
      if (j < n / 2)
        for (std::size_t k = 1; k < n; k += 2) slot.odd.push_back(2.0 * cosine(k, j));
      t.slots.push_back(std::move(slot));
    }
    return t;
  }
  // Periodic (R2HC forward, HC2R backward; FFTW's half-complex order: r_0 ... r_{n/2}, then
  // i_k at n - k): row j mirrors onto n - j, with cos(2 pi j k / n) even and sin odd in j.
  const std::size_t m = (n - 1) / 2;  // mirrored pairs j = 1 .. m
  const bool even_count = n % 2 == 0;
  auto angle = [&](std::size_t j, std::size_t k) {
    return 2.0 * pi * static_cast<double>(j) * static_cast<double>(k) / count;
  };
  for (std::size_t j = 1; j <= m; ++j) t.pairs.push_back({j, n - j});
  // Forward: folded in place, rows 0 .. n/2 hold X_0, the sums and X_{n/2}, row r > n/2 the
  // difference of the pair j = n - r. r_k = sum_j X_j cos(2 pi j k / n) (k <= n/2) from the
  // first; i_k = -sum_j X_j sin(2 pi j k / n) (written at n - k) from the second.
  const std::size_t sums = n / 2 + 1;
  for (std::size_t k = 0; k <= n / 2; ++k) {
    FoldedTransform::Output out{k, 0, {1.0}, {}};
    for (std::size_t j = 1; j <= m; ++j) out.coefficients.push_back(std::cos(angle(j, k)));
    if (even_count) out.coefficients.push_back(k % 2 == 0 ? 1.0 : -1.0);
    t.outputs.push_back(std::move(out));
  }
  for (std::size_t k = 1; k <= m; ++k) {
    FoldedTransform::Output out{n - k, sums, {}, {}};
    for (std::size_t r = sums; r < n; ++r) out.coefficients.push_back(-std::sin(angle(n - r, k)));
    t.outputs.push_back(std::move(out));
  }
  // Backward: X_j = r_0 + 2 sum_{k=1}^{m} (r_k cos - i_k sin) + [n even] (-1)^j r_{n/2}
  // = E_j + O_j, X_{n-j} = E_j - O_j; E over rows 0 .. n/2, O over rows n - m .. n - 1
  // (row n - m + q holds i_{m-q}).
  t.even = {0, 1};
  t.odd = {n - m, 1};
  for (std::size_t j = 0; j <= n / 2; ++j) {
    const bool pair = j >= 1 && j <= m;
    FoldedTransform::Slot slot{j, pair ? n - j : j, {}, {}, {}, {}};
    slot.even.push_back(1.0);
    for (std::size_t k = 1; k <= n / 2; ++k)
      slot.even.push_back(even_count && k == n / 2 ? (j % 2 == 0 ? 1.0 : -1.0) : 2.0 * std::cos(angle(j, k)));
    if (pair)
      for (std::size_t q = 0; q < m; ++q) slot.odd.push_back(-2.0 * std::sin(angle(j, m - q)));
    t.slots.push_back(std::move(slot));
  }
  return t;
}

template <class T>
void PoissonFft::fold_forward(const FoldedTransform& t, T* in, T* out, std::size_t stride,
                              std::size_t outer) {
  const std::size_t n = t.n;
  for (std::size_t o = 0; o < outer; ++o) {
    T* block = in + o * n * stride;
    // In place: the low row of each pair becomes the sum, the high row the difference.
    for (const auto& pair : t.pairs) fold_rows(block + pair[0] * stride, block + pair[1] * stride, stride);
    for (const auto& output : t.outputs) {
      const std::vector<T>& coefficients = in_precision<T>(output.coefficients, output.coefficients_single);
      combine_rows(coefficients.data(), coefficients.size(), block + output.first * stride, stride,
                   out + (o * n + output.row) * stride, stride);
    }
  }
}

template <class T>
void PoissonFft::fold_backward(const FoldedTransform& t, const T* in, T* out, std::size_t stride,
                               std::size_t outer) {
  const std::size_t n = t.n;
  for (std::size_t o = 0; o < outer; ++o) {
    const T* block = in + o * n * stride;
    T* target = out + o * n * stride;
    for (const auto& slot : t.slots) {
      const std::vector<T>& even = in_precision<T>(slot.even, slot.even_single);
      const std::vector<T>& odd = in_precision<T>(slot.odd, slot.odd_single);
      // E into the low row, O into the high one, then (E + O, E - O) in place.
      T* low = target + slot.low * stride;
      combine_rows(even.data(), even.size(), block + t.even.first * stride, t.even.step * stride, low,
                   stride);
      if (odd.empty()) continue;  // a row that mirrors onto itself
      T* high = target + slot.high * stride;
      combine_rows(odd.data(), odd.size(), block + t.odd.first * stride, t.odd.step * stride, high, stride);
      fold_rows(low, high, stride);
    }
  }
}

template <class T>
void PoissonFft::dense_transform(bool forward, T* data, T* work) {
  const auto nx = static_cast<std::size_t>(cells_[0]), ny = static_cast<std::size_t>(cells_[1]),
             nz = static_cast<std::size_t>(cells_[2]);
  const std::array<std::size_t, 2> stride{nx, nx * ny}, outer{nz, 1}, size{ny, nz};
  // y from data into the work buffer, z back (a forward fold uses up its input).
  for (std::size_t t = 0; t < 2; ++t) {
    T* in = t == 0 ? data : work;
    T* out = t == 0 ? work : data;
    if (folded_[t].n == 0)
      apply_along(forward ? in_precision<T>(dense_forward_[t], dense_forward_single_[t]).data()
                          : in_precision<T>(dense_backward_[t], dense_backward_single_[t]).data(),
                  size[t], stride[t], outer[t], in, out);
    else if (forward)
      fold_forward(folded_[t], in, out, stride[t], outer[t]);
    else
      fold_backward(folded_[t], in, out, stride[t], outer[t]);
  }
}

void PoissonFft::solve_buffer(double divisor) {
  double* data = buffer_.get();
  if (dense_transforms()) {
    dense_solve(data, dense_work_.data(), line_scale_ / divisor);
    return;
  }
  fftw_execute(forward_.get());
  if (line_axis_ < 0) {
    for (std::size_t i = 0; i < size_; ++i) data[i] *= inverse_eigenvalue_[i];
    fftw_execute(backward_.get());
    for (std::size_t i = 0; i < size_; ++i) data[i] /= divisor;
    return;
  }
  solve_lines(data, line_scale_ / divisor);
  fftw_execute(backward_.get());
}

namespace {

/// out[i] = float(in[i] * factor) (to_single) and out[i] = double(in[i]) * factor (from_single),
/// each with an AVX2 clone.
__attribute__((target_clones("avx2", "default"))) void to_single(const double* __restrict in, double factor,
                                                                 float* __restrict out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(in[i] * factor);
}
__attribute__((target_clones("avx2", "default"))) void from_single(const float* __restrict in, double factor,
                                                                   double* __restrict out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<double>(in[i]) * factor;
}

}  // namespace

void PoissonFft::precondition_buffer(double divisor, double magnitude) {
  if (!dense_transforms() || !(magnitude > 0.0) || !std::isfinite(magnitude)) {
    solve_buffer(divisor);
    return;
  }
  double* data = buffer_.get();
  float* __restrict single = single_.data();
  float* __restrict work = single_work_.data();
  to_single(data, 1.0 / magnitude, single, size_);
  dense_solve(single, work, line_scale_);
  from_single(single, magnitude / divisor, data, size_);
}

template <class T>
void PoissonFft::dense_solve(T* data, T* work, double scale) {
  // The transformed lines transposed (modes side by side: the solves run across them), solved,
  // and back.
  dense_transform(true, data, work);
  const std::size_t length = static_cast<std::size_t>(line_length_), modes = modes_;
  transpose(data, length, modes, work);
  solve_lines(work, scale);
  transpose(work, modes, length, data);
  dense_transform(false, data, work);
}

template <class T>
void PoissonFft::solve_lines(T* data, double scale) {
  const auto length = static_cast<std::size_t>(line_length_);
  const double coupling = line_coupling_;  // 1/h^2
  if (singular_) {
    // The mode with a zero eigenvalue along a zero-gradient line: T x = b has a solution only
    // for b of zero mean, and x is fixed up to a constant, here its zero mean. With S_i the
    // partial sums of b - mean(b): x_{i+1} = x_i - h^2 S_i. (Set aside while the elimination
    // below, which gives this line nonsense, runs over all lines.)
    const T* line = data + line_start_[singular_mode_];
    singular_line_.resize(length);
    double mean = 0.0;
    for (std::size_t i = 0; i < length; ++i) mean += line[i * line_stride_] * scale;
    mean /= static_cast<double>(length);
    double sum = 0.0, x = 0.0, x_mean = 0.0;
    for (std::size_t i = 0; i < length; ++i) {
      sum += line[i * line_stride_] * scale - mean;
      singular_line_[i] = x;
      x_mean += x;
      x -= sum / coupling;
    }
    x_mean /= static_cast<double>(length);
    for (auto& value : singular_line_) value -= x_mean;
  }
  // Forward elimination, then back substitution:
  //   y_i = (r_i + y_{i-1} / h^2) / pivot_i,  x_i = y_i - c'_i x_{i+1}.
  if (line_axis_ != 0 || dense_transforms()) {
    // Lines across x (or transposed): the lines of one row of modes lie side by side, a row of
    // them at a time.
    for (std::size_t first = 0; first < modes_; first += row_modes_)
      solve_line_row(data + line_start_[first], first, scale);
  } else if constexpr (std::is_same_v<T, double>) {
    solve_lines_along_x(data, scale);
  }
  if (singular_) {
    T* line = data + line_start_[singular_mode_];
    for (std::size_t i = 0; i < length; ++i) line[i * line_stride_] = static_cast<T>(singular_line_[i]);
  }
}

namespace {

/// The Thomas solves of `count` lines side by side (PoissonFft::solve_line_row): values `stride`
/// apart along the lines, factors `modes` apart.
template <class T>
__attribute__((target_clones("avx2", "default"))) void thomas_row(
    T* __restrict row, const T* __restrict inverse, const T* __restrict factor, std::size_t count,
    std::size_t length, std::size_t stride, std::size_t modes, T scale, T coupling) {
  for (std::size_t q = 0; q < count; ++q) row[q] = row[q] * scale * inverse[q];
  for (std::size_t i = 1; i < length; ++i) {
    T* __restrict here = row + i * stride;
    const T* __restrict before = here - stride;
    const T* __restrict inverse_i = inverse + i * modes;
    for (std::size_t q = 0; q < count; ++q) here[q] = (here[q] * scale + coupling * before[q]) * inverse_i[q];
  }
  for (std::size_t i = length - 1; i-- > 0;) {
    T* __restrict here = row + i * stride;
    const T* __restrict after = here + stride;
    const T* __restrict factor_i = factor + i * modes;
    for (std::size_t q = 0; q < count; ++q) here[q] -= factor_i[q] * after[q];
  }
}

}  // namespace

template <class T>
void PoissonFft::solve_line_row(T* row, std::size_t first_mode, double scale) const {
  const std::vector<T>& inverse = in_precision<T>(pivot_inverse_, pivot_inverse_single_);
  const std::vector<T>& factor = in_precision<T>(elimination_, elimination_single_);
  thomas_row(row, inverse.data() + first_mode, factor.data() + first_mode, row_modes_,
             static_cast<std::size_t>(line_length_), line_stride_, modes_, static_cast<T>(scale),
             static_cast<T>(line_coupling_));
}

void PoissonFft::solve_lines_along_x(double* data, double scale) const {
  const auto length = static_cast<std::size_t>(line_length_);
  const double coupling = line_coupling_;
  // 16 lines at a time (independent chains).
  constexpr std::size_t kLanes = 16;
  for (std::size_t first = 0; first < modes_; first += kLanes) {
    const std::size_t lanes = std::min(kLanes, modes_ - first);
    std::array<double*, kLanes> line{};
    for (std::size_t q = 0; q < lanes; ++q) line[q] = data + line_start_[first + q];
    for (std::size_t q = 0; q < lanes; ++q) line[q][0] = line[q][0] * scale * pivot_inverse_[first + q];
    for (std::size_t i = 1; i < length; ++i) {
      const double* inverse = &pivot_inverse_[i * modes_ + first];
      const std::size_t here = i * line_stride_;
      for (std::size_t q = 0; q < lanes; ++q)
        line[q][here] = (line[q][here] * scale + coupling * line[q][here - line_stride_]) * inverse[q];
    }
    for (std::size_t i = length - 1; i-- > 0;) {
      const double* factor = &elimination_[i * modes_ + first];
      const std::size_t here = i * line_stride_;
      for (std::size_t q = 0; q < lanes; ++q) line[q][here] -= factor[q] * line[q][here + line_stride_];
    }
  }
}

}  // namespace talus
