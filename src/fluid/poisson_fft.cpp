/// \brief PoissonFft: eigenvalues per direction and the r2r transform pair (see the header).
#include "fluid/poisson_fft.h"

#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>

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
  {
    const std::lock_guard lock(planner_mutex());
    // Row-major order: z is the slowest index, x the fastest.
    forward_.reset(fftw_plan_r2r_3d(cells[2], cells[1], cells[0], buffer_.get(), buffer_.get(),
                                    axes[2].forward, axes[1].forward, axes[0].forward, FFTW_ESTIMATE));
    backward_.reset(fftw_plan_r2r_3d(cells[2], cells[1], cells[0], buffer_.get(), buffer_.get(),
                                     axes[2].backward, axes[1].backward, axes[0].backward, FFTW_ESTIMATE));
  }
  if (!forward_ || !backward_) throw std::runtime_error("FFTW could not plan the pressure transforms");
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
}

void PoissonFft::solve(std::vector<double>& values) {
  if (values.size() != size_) throw std::logic_error("PoissonFft: wrong size");
  double* data = buffer_.get();
  for (std::size_t i = 0; i < size_; ++i) data[i] = values[i];
  fftw_execute(forward_.get());
  for (std::size_t i = 0; i < size_; ++i) data[i] *= inverse_eigenvalue_[i];
  fftw_execute(backward_.get());
  for (std::size_t i = 0; i < size_; ++i) values[i] = data[i];
}

}  // namespace talus
