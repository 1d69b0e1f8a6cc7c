/// \brief `fluid_grid uniform`: a staggered (MAC) Cartesian grid of cubic cells over the box,
/// solving the locally averaged Navier-Stokes equations (Jing et al. 2018, Eq. A1) by a
/// projection method (Chorin 1968) with the drag exchange implicit in the velocity.
///
/// Unknowns: the interstitial velocity u on cell faces (component d on the faces normal to d),
/// the pressure p' = p - rho_f g_h . (x - x_top) at cell centres, where g_h is the part of
/// gravity along non-periodic directions (its hydrostatic pressure is exact and never solved
/// for; gravity along periodic directions drives the flow as a body force g_p). Dividing A1a by
/// alpha rho_f, with K the drag exchange per volume and U_p the drag-weighted particle velocity:
///   du/dt + (u . grad) u = -c_m grad p' / rho_f + nu lap u + g_p - K (u - U_p) / (alpha rho_f),
/// c_m = 1 (model A) or 1/alpha (model B). One step of dt (first order in time, second order
/// in space: linear-upwind convection, central diffusion):
///   D = 1 + dt K / (alpha rho_f),
///   u* = (u^n + dt (-(u.grad)u + nu lap u + g_p + K U_p / (alpha rho_f))) / D,
///   u^{n+1} = u* - c grad p',  c = dt c_m / (rho_f D),
/// with p' from the continuity equation A1b, d alpha/dt + div(alpha u) = 0:
///   div(alpha c grad p') = div(alpha u*) + (alpha^{n+1} - alpha^n) / dt,
/// solved by conjugate gradients preconditioned with the FFT solve of the constant-coefficient
/// equation. Every loop writes disjoint data and every sum is taken in a fixed order, so the
/// result does not depend on the number of threads.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <tuple>
#include <type_traits>

#include "core/domain.h"
#include "core/error.h"
#include "core/lane4.h"
#include "core/select.h"
#include "core/serialize.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "core/thread_team.h"
#include "fluid/fluid_grid.h"
#include "fluid/poisson_fft.h"

namespace talus {
namespace {

/// Ghost layers around every staggered array (linear upwind reaches two nodes back).
constexpr int kGhost = 2;
/// Doubles per cell in the interleaved centre fields the particles gather from: velocity,
/// alpha_f, stress (div T - grad p'), 0.
constexpr std::size_t kCentreWidth = 8;
/// Doubles per cell in the cell exchange sums: K, K U_p.
constexpr std::size_t kCellExchangeWidth = 4;
/// Sums of more items than this are split into blocks summed in a fixed order.
constexpr std::size_t kSumBlock = 4096;
/// Fewest blocks of kSumBlock cells for which a cell loop is split over the threads: below
/// four (the paper's a = 1 grid has two) the fork and join cost more than the second thread
/// saves (the a = 1 fluid benchmark ran at 0.82x on two threads with two blocks). The blocks,
/// and so the sums, are the same either way.
constexpr std::ptrdiff_t kParallelBlocks = 4;

/// Sum of f(i) for begin <= i < end, f called in order of i: four partial sums of every
/// fourth item (the adds of four chains overlap, and the loop can vectorise), added pairwise.
/// A fixed order, set by begin and end alone.
template <class F>
double sequential_sum(std::size_t begin, std::size_t end, F&& f) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  std::size_t i = begin;
  for (; i + 4 <= end; i += 4) {
    s0 += f(i);
    s1 += f(i + 1);
    s2 += f(i + 2);
    s3 += f(i + 3);
  }
  for (; i < end; ++i) s0 += f(i);
  return (s0 + s1) + (s2 + s3);
}

/// The largest |v_i| of n values (exact in any order: four running maxima).
__attribute__((target_clones("avx2", "default"))) double max_abs(const double* __restrict v, std::size_t n) {
  double m0 = 0.0, m1 = 0.0, m2 = 0.0, m3 = 0.0;
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    m0 = std::max(m0, std::abs(v[i]));
    m1 = std::max(m1, std::abs(v[i + 1]));
    m2 = std::max(m2, std::abs(v[i + 2]));
    m3 = std::max(m3, std::abs(v[i + 3]));
  }
  for (; i < n; ++i) m0 = std::max(m0, std::abs(v[i]));
  return std::max(std::max(m0, m1), std::max(m2, m3));
}

/// Sum over the blocks [begin, end) of kSumBlock items of n of block_sum(begin, end), the
/// blocks in parallel and their sums added in order: a fixed order whatever the thread count.
template <class F>
double ordered_block_sum(std::size_t n, F&& block_sum) {
  const std::size_t blocks = (n + kSumBlock - 1) / kSumBlock;
  // The block sums on the stack for the usual small grid (no allocation per sum).
  std::array<double, 64> small{};
  std::vector<double> large(blocks > small.size() ? blocks : 0);
  double* partial = blocks > small.size() ? large.data() : small.data();
  const auto count = static_cast<std::ptrdiff_t>(blocks);
  parallel_for(count, kParallelBlocks, [&](std::ptrdiff_t b) {
    const std::size_t begin = static_cast<std::size_t>(b) * kSumBlock, end = std::min(n, begin + kSumBlock);
    partial[b] = block_sum(begin, end);
  });
  double total = 0.0;
  for (std::size_t b = 0; b < blocks; ++b) total += partial[b];
  return total;
}

/// Sum of f(i) for i < n in a fixed order whatever the thread count (ordered_block_sum of
/// sequential sums; f is called for ascending i within a block).
template <class F>
double ordered_sum(std::size_t n, F f) {
  return ordered_block_sum(n,
                           [&](std::size_t begin, std::size_t end) { return sequential_sum(begin, end, f); });
}

/// i brought into [0, n) along a periodic direction (no division for the usual one-off case).
inline int wrap_index(int i, int n) {
  if (i >= 0 && i < n) return i;
  if (i < 0 && i >= -n) return i + n;
  if (i >= n && i < 2 * n) return i - n;
  return ((i % n) + n) % n;
}

/// A face's neighbours along one direction d, as pointers that move with it along a row: the
/// same component two and one nodes back and ahead, and the four d-faces around it.
struct Neighbours {
  const double *back2, *back1, *ahead1, *ahead2;
  const double *face0, *face1, *face2, *face3;
};
inline Neighbours neighbours(const double* u, std::size_t stride, const double* faces, std::size_t step_c,
                             std::size_t step_d) {
  return {u - 2 * stride, u - stride,     u + stride,     u + 2 * stride,
          faces,          faces + step_c, faces + step_d, faces + step_c + step_d};
}

/// Direction d's diffusion and convection terms at face i of a row (Normal: d is the
/// component's own direction, whose velocity is the face's own).
template <bool Normal>
inline void add_direction_terms(const Neighbours& n, const double* u, int i, double inv_2h, double& laplacian,
                                double& convection) {
  const double minus = n.back1[i], plus = n.ahead1[i];
  laplacian += plus - 2.0 * u[i] + minus;
  // The advecting d-velocity: the face's own, or the mean of the four nearest d-faces.
  double advecting = u[i];
  if constexpr (!Normal) advecting = 0.25 * (n.face0[i] + n.face1[i] + n.face2[i] + n.face3[i]);
  // Linear upwind: (3 u_0 - 4 u_-1 + u_-2) / (2h) from the side the flow comes from, as
  // max(a, 0) D_below + min(a, 0) D_above: one of the two products is a zero, which leaves the
  // other and the sum (started from +0) unchanged, and the loop has no branch and vectorises
  // (the sign of the flow is a coin toss).
  const double from_below = 3.0 * u[i] - 4.0 * minus + n.back2[i];
  const double from_above = -3.0 * u[i] + 4.0 * plus - n.ahead2[i];
  convection += (std::max(advecting, 0.0) * from_below + std::min(advecting, 0.0) * from_above) * inv_2h;
}

/// One row of faces of component C for the predictor (UniformGrid::advance): its arrays from
/// the row's first face, the neighbours along x, y and z, and the number of faces.
struct PredictorRow {
  const double *u, *alpha_face, *exchange, *exchange_velocity;
  double *viscous, *star, *coefficient, *correction;  ///< viscous: mu lap u, into the stress field
  Neighbours nx, ny, nz;
  int count;
};
/// The predictor's constants: 1/(2h), 1/h^2, rho_f, nu, mu, the periodic gravity along C, dt.
struct PredictorConstants {
  double inv_2h, inv_h2, rho, nu, viscosity, gravity, dt;
};

/// The predictor on a row (UniformGrid's header: u*, the corrector's c and the pressure
/// equation's coefficient alpha c), with the drag implicit. No face the row writes is read in
/// it. Built for AVX2 too (4 faces per instruction, the same operations: the same bits).
template <int C, bool ModelA>
__attribute__((target_clones("avx2", "default"))) void predict_row(const PredictorRow& row,
                                                                   const PredictorConstants& k) {
  const double* __restrict u = row.u;
  const double* __restrict alpha_face = row.alpha_face;
  const double* __restrict exchange = row.exchange;
  const double* __restrict exchange_velocity = row.exchange_velocity;
  double* __restrict viscous = row.viscous;
  double* __restrict star = row.star;
  double* __restrict coefficient = row.coefficient;
  double* __restrict correction = row.correction;
  // Copies the loop can keep in registers.
  const Neighbours nx = row.nx, ny = row.ny, nz = row.nz;
  const double inv_2h = k.inv_2h, inv_h2 = k.inv_h2, rho = k.rho, nu = k.nu, viscosity = k.viscosity,
               gravity = k.gravity, dt = k.dt;
  const int count = row.count;
#pragma GCC ivdep
  for (int i = 0; i < count; ++i) {
    double convection = 0.0, laplacian = 0.0;
    add_direction_terms<C == 0>(nx, u, i, inv_2h, laplacian, convection);
    add_direction_terms<C == 1>(ny, u, i, inv_2h, laplacian, convection);
    add_direction_terms<C == 2>(nz, u, i, inv_2h, laplacian, convection);
    laplacian *= inv_h2;
    // With the drag implicit, alpha rho (u* - u) / dt = alpha rho F + K_pf (U_p - u*):
    // u* = (alpha rho (u + dt F) + dt K_pf U_p) / (alpha rho + dt K_pf), one division.
    const double alpha = alpha_face[i];
    const double alpha_rho = alpha * rho;
    const double per_denominator = 1.0 / (alpha_rho + dt * exchange[i]);
    viscous[i] = viscosity * laplacian;
    star[i] =
        (alpha_rho * (u[i] + dt * (-convection + nu * laplacian + gravity)) + dt * exchange_velocity[i]) *
        per_denominator;
    // The corrector's u = u* - c grad p': c = dt alpha / (alpha rho + dt K) under model A
    // (the force -alpha grad p), dt / (...) under model B (-grad p); the pressure
    // equation's coefficient is alpha c.
    const double c_face = dt * per_denominator * (ModelA ? alpha : 1.0);
    correction[i] = c_face;
    coefficient[i] = alpha * c_face;
  }
}

/// Cells [begin, end) of a row of y = -div(beta grad x) away from the row's ends (see
/// UniformGrid::apply_operator_cells; restrict parameters, so that the loop vectorises).
__attribute__((target_clones("avx2", "default"))) void operator_row_inner(
    double* __restrict y, const double* __restrict diagonal, const double* __restrict x,
    const double* __restrict x_ylo, const double* __restrict x_yhi, const double* __restrict x_zlo,
    const double* __restrict x_zhi, const double* __restrict wx, const double* __restrict wy,
    const double* __restrict wy_hi, const double* __restrict wz, const double* __restrict wz_hi,
    std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i)
    y[i] = diagonal[i] * x[i] - (wx[i] * x[i - 1] + wx[i + 1] * x[i + 1] + wy[i] * x_ylo[i] +
                                 wy_hi[i] * x_yhi[i] + wz[i] * x_zlo[i] + wz_hi[i] * x_zhi[i]);
}

/// alpha_i = max(1 - solid_i / V_cell, alpha_min) for n cells; returns how many were raised to
/// alpha_min. Without a branch, so that it vectorises.
__attribute__((target_clones("avx2", "default"))) long long void_fractions(const double* __restrict solid,
                                                                           double cell_volume,
                                                                           double alpha_min,
                                                                           double* __restrict alpha,
                                                                           std::size_t n) {
  long long clamped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double value = 1.0 - solid[i] / cell_volume;
    const bool low = value < alpha_min;
    clamped += static_cast<long long>(low);
    alpha[i] = low ? alpha_min : value;
  }
  return clamped;
}

/// One row of cells of the pressure equation's right-hand side (UniformGrid::advance):
/// out_i = div(alpha u*)_i / h + (alpha_new_i - alpha_old_i) / dt, the divergence summed x, y, z,
/// from each direction's lo faces of the row (a: alpha_f, s: u*) and the step to the hi faces.
__attribute__((target_clones("avx2", "default"))) void divergence_row(
    double* __restrict out, const double* __restrict ax, const double* __restrict sx,
    const double* __restrict ay, const double* __restrict sy, std::size_t up_y, const double* __restrict az,
    const double* __restrict sz, std::size_t up_z, const double* __restrict alpha_new,
    const double* __restrict alpha_old, double inv_h, double inv_dt, int count) {
  for (int i = 0; i < count; ++i) {
    double divergence = 0.0;
    divergence += ax[i + 1] * sx[i + 1] - ax[i] * sx[i];
    divergence += ay[i + up_y] * sy[i + up_y] - ay[i] * sy[i];
    divergence += az[i + up_z] * sz[i + up_z] - az[i] * sz[i];
    out[i] = divergence * inv_h + (alpha_new[i] - alpha_old[i]) * inv_dt;
  }
}

/// The corrector on a run of interior faces (UniformGrid::advance): grad p' = (p_above -
/// p_below) / h, u = u* - c grad p' (c: the predictor's `correction`), and the stress force
/// density div T - grad p' for the particles (`stress` holds div T = mu lap u on entry).
__attribute__((target_clones("avx2", "default"))) void correct_faces(
    double* __restrict u, double* __restrict stress, const double* __restrict star,
    const double* __restrict correction, const double* __restrict above, const double* __restrict below,
    double inv_h, int count) {
  for (int m = 0; m < count; ++m) {
    const double g = (above[m] - below[m]) * inv_h;
    stress[m] -= g;  // the predictor left mu lap u there
    u[m] = star[m] - correction[m] * g;
  }
}

/// Conjugate-gradient steps on the items [begin, end) of a block (UniformGrid::solve_pressure),
/// four items at a time: the sums have sequential_sum's four partial sums (in Lane4's lanes),
/// and so its bits.
/// p += a d, r -= a q, z = r; returns the sum of r^2.
__attribute__((target_clones("avx2", "default"))) double cg_update(double* __restrict p, double* __restrict r,
                                                                   double* __restrict z,
                                                                   const double* __restrict d,
                                                                   const double* __restrict q, double a,
                                                                   std::size_t begin, std::size_t end) {
  Lane4 sum{};
  std::size_t i = begin;
  for (; i + 4 <= end; i += 4) {
    store4(p + i, load4(p + i) + a * load4(d + i));
    const Lane4 residual = load4(r + i) - a * load4(q + i);
    store4(r + i, residual);
    store4(z + i, residual);
    sum += residual * residual;
  }
  for (; i < end; ++i) {
    p[i] += a * d[i];
    const double residual = r[i] - a * q[i];
    r[i] = residual;
    z[i] = residual;
    sum[0] += residual * residual;
  }
  return pairwise_total(sum);
}
/// The sum of a_i b_i (sequential_sum's order, four items at a time).
__attribute__((target_clones("avx2", "default"))) double block_dot(const double* __restrict a,
                                                                   const double* __restrict b,
                                                                   std::size_t begin, std::size_t end) {
  Lane4 sum{};
  std::size_t i = begin;
  for (; i + 4 <= end; i += 4) sum += load4(a + i) * load4(b + i);
  for (; i < end; ++i) sum[0] += a[i] * b[i];
  return pairwise_total(sum);
}
/// d = z + ratio d.
__attribute__((target_clones("avx2", "default"))) void cg_direction(double* __restrict d,
                                                                    const double* __restrict z, double ratio,
                                                                    std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) d[i] = z[i] + ratio * d[i];
}

class UniformGrid final : public FluidGrid {
 public:
  explicit UniformGrid(FluidGridContext& c) {
    const Domain& domain = c.sim.domain;
    lo_ = domain.lo;
    hi_ = domain.hi;
    std::string region_id;
    while (!c.args.done()) {
      const std::string key = c.args.word("fluid_grid keyword");
      if (key == "cell") {
        settings_.cell = c.args.positive("cell size");
      } else if (key == "region") {
        region_id = c.args.word("region ID");
        const auto region = c.sim.regions.find(region_id);
        if (region == c.sim.regions.end())
          throw ScriptError("fluid_grid: no region with ID '" + region_id + "'");
        // The grid covers the region's bounding box, clipped to the box.
        const Bounds bounds = region->second->bounds();
        for (int d = 0; d < 3; ++d) {
          lo_[d] = std::max(bounds.lo[d], domain.lo[d]);
          hi_[d] = std::min(bounds.hi[d], domain.hi[d]);
          if (!(hi_[d] > lo_[d]))
            throw ScriptError("fluid_grid: region " + region_id + " does not overlap the box in " +
                              std::string(1, "xyz"[d]));
        }
      } else if (key == "density") {
        settings_.density = c.args.positive("fluid density");
      } else if (key == "viscosity") {
        settings_.viscosity = c.args.positive("fluid viscosity");
      } else if (key == "model") {
        settings_.model = c.args.keyword("fluid model", {"A", "B"}) == "A" ? FluidModel::A : FluidModel::B;
      } else if (key == "tolerance") {
        settings_.tolerance = c.args.number_in("pressure tolerance", 1e-15, 0.1);
      } else if (key == "max_iterations") {
        settings_.max_iterations = static_cast<int>(c.args.number_in("max_iterations", 1, 1e6));
      } else {
        throw ScriptError("unknown fluid_grid uniform keyword '" + key +
                          "' (known: cell, region, density, viscosity, model, tolerance, max_iterations)");
      }
    }
    if (settings_.cell <= 0.0) throw ScriptError("fluid_grid uniform needs 'cell SIZE' (the paper uses 2 d)");
    const std::string extent =
        region_id.empty() ? "the box" : "region " + region_id + " (clipped to the box)";
    for (int d = 0; d < 3; ++d) {
      const double length = hi_[d] - lo_[d];
      const double cells = length / settings_.cell;
      const double whole = std::round(cells);
      if (whole < 1.0 || std::abs(cells - whole) > 1e-6 * cells) {
        const double suggestion = length / std::max(1.0, whole);
        throw ScriptError("fluid_grid: the length of " + extent + " in " + std::string(1, "xyz"[d]) + " (" +
                          format_number("%g", length) + " m) is not a whole number of cells of " +
                          format_number("%g", settings_.cell) + " m (" + format_number("%.4g", cells) +
                          " cells); cell " + format_number("%.6g", suggestion) + " would fit");
      }
      if (whole > 4096.0)
        throw ScriptError("fluid_grid: more than 4096 cells across " + std::string(1, "xyz"[d]));
      n_[d] = static_cast<int>(whole);
    }
    if (static_cast<double>(n_[0]) * n_[1] * n_[2] > 5.0e7)
      throw ScriptError("fluid_grid: more than 5e7 cells");
    for (int d = 0; d < 3; ++d) {
      const FaceKind kind = domain.periodic[d] ? FaceKind::Periodic : FaceKind::Wall;
      faces_[2 * d].kind = faces_[2 * d + 1].kind = kind;
      if (domain.periodic[d] && (std::abs(lo_[d] - domain.lo[d]) > 1e-9 * domain.length(d) ||
                                 std::abs(hi_[d] - domain.hi[d]) > 1e-9 * domain.length(d)))
        throw ScriptError("fluid_grid: " + extent + " must span the box along the periodic direction " +
                          std::string(1, "xyz"[d]));
    }
    h_ = settings_.cell;
    inv_h_ = 1.0 / h_;
    for (int d = 0; d < 3; ++d) {
      inside_box_[static_cast<std::size_t>(2 * d)] = lo_[d] > domain.lo[d] + 1e-9 * domain.length(d);
      inside_box_[static_cast<std::size_t>(2 * d + 1)] = hi_[d] < domain.hi[d] - 1e-9 * domain.length(d);
    }
    for (int c = 0; c < 3; ++c) {
      for (int d = 0; d < 3; ++d) dims_[c][d] = n_[d] + (c == d ? 1 : 0) + 2 * kGhost;
      const std::size_t size = static_cast<std::size_t>(dims_[c][0]) * dims_[c][1] * dims_[c][2];
      for (auto* field : {&u_[c], &star_[c], &exchange_[c], &exchange_velocity_[c], &stress_[c],
                          &coefficient_[c], &correction_[c], &alpha_face_[c]})
        field->assign(size, 0.0);
    }
    alpha_.assign(cells(), 1.0);
    alpha_next_.assign(cells(), 1.0);
    p_.assign(cells(), 0.0);
  }

  const char* style() const override { return "uniform"; }
  double min_cell() const override { return h_; }
  std::size_t cell_count() const override { return cells(); }

  void setup(const Domain& domain, const Vec3& gravity) override {
    for (int d = 0; d < 3; ++d) {
      const double length = n_[d] * h_;
      if (lo_[d] < domain.lo[d] - 1e-9 * length || hi_[d] > domain.hi[d] + 1e-9 * length ||
          (domain.periodic[d] && std::abs(domain.length(d) - length) > 1e-6 * length))
        throw ScriptError("the fluid grid no longer fits the box in " + std::string(1, "xyz"[d]) +
                          " (define fluid_grid after the box is final)");
      const bool lo = faces_[2 * d].kind == FaceKind::Periodic,
                 hi = faces_[2 * d + 1].kind == FaceKind::Periodic;
      if (lo != hi)
        throw ScriptError(std::string("fluid_boundary: ") + face_name(2 * d) + " and " +
                          face_name(2 * d + 1) + " must both be periodic or neither");
      if (lo != domain.periodic[d])
        throw ScriptError(std::string("fluid_boundary: the fluid is ") + (lo ? "" : "not ") + "periodic in " +
                          "xyz"[d] + " but the particle boundary is " + (domain.periodic[d] ? "p" : "f") +
                          " (they must agree)");
      if (!lo && n_[d] < 2)
        throw ScriptError(
            std::string("fluid_grid needs at least 2 cells across the non-periodic direction ") + "xyz"[d]);
    }
    bool inflow = false, outflow = false;
    for (const auto& face : faces_) {
      inflow = inflow || face.kind == FaceKind::Inflow;
      outflow = outflow || face.kind == FaceKind::Outflow;
    }
    if (inflow && !outflow)
      throw ScriptError("fluid_boundary: an inflow needs an outflow face for the fluid to leave by");
    gravity_periodic_ = gravity_hydrostatic_ = Vec3{};
    for (int d = 0; d < 3; ++d) {
      if (domain.periodic[d])
        gravity_periodic_[d] = gravity[d];
      else
        gravity_hydrostatic_[d] = gravity[d];
      // The hydrostatic pressure counts from the highest side of the box against gravity.
      top_[d] = gravity[d] < 0.0 ? hi_[d] : lo_[d];
    }
    std::array<std::array<PressureEnd, 2>, 3> ends{};
    for (int d = 0; d < 3; ++d)
      for (int s = 0; s < 2; ++s) {
        const FaceKind kind = faces_[2 * d + s].kind;
        ends[d][s] = kind == FaceKind::Periodic  ? PressureEnd::Periodic
                     : kind == FaceKind::Outflow ? PressureEnd::FixedValue
                                                 : PressureEnd::ZeroGradient;
      }
    if (!fft_ || ends != ends_) {
      fft_ = std::make_unique<PoissonFft>(n_, h_, ends);
      ends_ = ends;
    }
    // The stencils follow the face conditions.
    stencil_cache_.clear();
    centre_fields_changed();
    set_boundary_faces(u_);
    fill_ghosts(u_);
  }

  long long set_void_fraction(const std::vector<CoupledParticle>& particles, VoidFractionMode mode,
                              double alpha_min) override {
    std::vector<double>& solid = scratch_[3];
    solid.assign(cells(), 0.0);
    if (mode == VoidFractionMode::Centre) {
      for (const auto& particle : particles)
        if (contains(particle.x)) solid[cell_of(particle.x)] += sphere_volume(particle.diameter);
    } else {
      // The volumes added in order, each moved particle's stencil made as it comes (one
      // thread: see interpolate()).
      fit_stencil_cache(particles.size());
      add_divided_volumes(particles, solid.data());
    }
    const long long clamped =
        void_fractions(solid.data(), h_ * h_ * h_, alpha_min, alpha_next_.data(), cells());
    if (!have_alpha_) accept_void_fraction();
    return clamped;
  }

  void accept_void_fraction() override {
    alpha_ = alpha_next_;
    have_alpha_ = true;
  }

  void interpolate(const std::vector<CoupledParticle>& particles, std::vector<AtParticle>& out,
                   Gather what) const override {
    out.resize(particles.size());
    fit_stencil_cache(particles.size());
    set_centre_fields(what);
    // On one thread, like the other passes over the grains: the stencils are made, and the
    // results read, on the calling thread (volumes, drag law, forces), and each cache line a
    // second thread would write there has to travel between the cores and back. That costs
    // about what the second thread saves: 4117 grains on two threads, the void fraction and the
    // two gathers 0.06 s per 2000 couplings faster split in blocks when the two cores are close,
    // 0.20 s slower when they are far apart (coupling timer; bench/README.md, session 14).
    gather_at_particles(particles, out, what, 0, particles.size());
  }

  /// interpolate() for particles [begin, end): trilinear in the cell centres of centre_ (an AVX2
  /// clone too: the same operations).
  __attribute__((target_clones("avx2", "default"))) void gather_at_particles(
      const std::vector<CoupledParticle>& particles, std::vector<AtParticle>& out, Gather what,
      std::size_t begin, std::size_t end) const {
    const double* field = centre_.data();
    for (std::size_t i = begin; i < end; ++i) {
      AtParticle& at = out[i];
      const ParticleStencil& stencil = cached_stencil(particles, i);
      if (what == Gather::Drag) {
        const Lane4 flow = gather4(field, stencil);  // velocity and alpha_f
        at.velocity = Vec3{flow[0], flow[1], flow[2]};
        at.void_fraction = flow[3];
        continue;
      }
      const auto [flow, stress] = gather8(field, stencil);
      at.velocity = Vec3{flow[0], flow[1], flow[2]};
      if (what == Gather::All) at.void_fraction = flow[3];
      at.stress = Vec3{stress[0], stress[1], stress[2]};
    }
  }

  void set_exchange(const std::vector<CoupledParticle>& particles, const std::vector<double>& beta) override {
    fit_stencil_cache(particles.size());
    cell_exchange_.assign(kCellExchangeWidth * cells(), 0.0);
    spread_exchange(particles, beta);
    faces_from_cells();
  }

  /// The exchange sums K and K U_p of the particles per cell, in the particles' order, spread
  /// with their interpolation weights (an AVX2 clone too: the same operations).
  __attribute__((target_clones("avx2", "default"))) void spread_exchange(
      const std::vector<CoupledParticle>& particles, const std::vector<double>& beta) {
    const double per_volume = 1.0 / (h_ * h_ * h_);
    double* exchange = cell_exchange_.data();
    for (std::size_t i = 0; i < particles.size(); ++i) {
      const double b = beta[i] * per_volume;
      const Vec3& v = particles[i].v;
      const Lane4 sums{b, b * v.x, b * v.y, b * v.z};
      const ParticleStencil& stencil = cached_stencil(particles, i);
      for (int m = 0; m < 8; ++m) {
        double* cell = exchange + kCellExchangeWidth * stencil.cell[m];
        store4(cell, load4(cell) + stencil.weight[m] * sums);
      }
    }
  }

  FluidStepReport advance(double dt, long long step) override {
    centre_fields_changed();
    FluidStepReport report;
    const double rho = settings_.density, nu = settings_.viscosity / rho;
    const bool model_a = settings_.model == FluidModel::A;
    // Predictor: convection, diffusion, body force and implicit drag, on every unknown face.
    double max_speed = 0.0;
    for (int c = 0; c < 3; ++c)
      for_unknown_rows(c, [&](int first, int last, int j, int k) {
        const double* u = u_[c].data() + index(c, first, j, k);
        max_speed = std::max(max_speed, max_abs(u, static_cast<std::size_t>(last - first + 1)));
      });
    report.cfl = max_speed * dt / h_;
    set_face_void_fractions();
    const double inv_2h = 1.0 / (2.0 * h_), inv_h2 = 1.0 / (h_ * h_);
    // Row by row, with the component a compile-time constant (the loops over d unroll).
    auto predict = [&]<int C, bool ModelA>(std::integral_constant<int, C>, std::bool_constant<ModelA>) {
      const std::array<std::size_t, 3> stride = strides(C);
      const PredictorConstants constants{inv_2h, inv_h2, rho, nu, settings_.viscosity, gravity_periodic_[C],
                                         dt};
      for_unknown_rows_parallel(C, [&](int first, int last, int j, int k) {
        const std::size_t row = index(C, first, j, k);
        const double* u = u_[C].data() + row;
        // Per direction d: u two and one nodes back and ahead, and for d != C the four d-faces
        // around the row's first face (the first, then along C, along d, and both); along the
        // row all of them move by one.
        std::array<Neighbours, 3> n{};
        for (int d = 0; d < 3; ++d) {
          const double* faces = nullptr;
          std::array<std::size_t, 3> sd{};
          if (d != C) {
            std::array<int, 3> node{first, j, k};
            node[C] -= 1;
            sd = strides(d);
            faces = u_[d].data() + index(d, node[0], node[1], node[2]);
          }
          n[d] = neighbours(u, stride[d], faces, sd[C], sd[d]);
        }
        // The row's arrays from its first face.
        predict_row<C, ModelA>(
            {u, alpha_face_[C].data() + row, exchange_[C].data() + row, exchange_velocity_[C].data() + row,
             stress_[C].data() + row, star_[C].data() + row, coefficient_[C].data() + row,
             correction_[C].data() + row, n[0], n[1], n[2], last - first + 1},
            constants);
      });
    };
    auto predict_all = [&](auto model) {
      predict(std::integral_constant<int, 0>{}, model);
      predict(std::integral_constant<int, 1>{}, model);
      predict(std::integral_constant<int, 2>{}, model);
    };
    if (model_a)
      predict_all(std::true_type{});
    else
      predict_all(std::false_type{});
    set_boundary_faces(star_);
    // A periodic direction's hi face is its lo face.
    for (int d = 0; d < 3; ++d)
      if (faces_[2 * d].kind == FaceKind::Periodic)
        for_boundary_face(d, 1, [&](int i, int j, int k) {
          std::array<int, 3> wrapped{i, j, k};
          wrapped[d] = kGhost;
          coefficient_[d][index(d, i, j, k)] = coefficient_[d][index(d, wrapped[0], wrapped[1], wrapped[2])];
        });
    // Outflow faces carry the neighbouring face's predicted velocity (zero gradient).
    for (int d = 0; d < 3; ++d)
      for (int s = 0; s < 2; ++s) {
        if (faces_[2 * d + s].kind != FaceKind::Outflow) continue;
        for_boundary_face(d, s, [&](int i, int j, int k) {
          std::array<int, 3> inner{i, j, k};
          inner[d] += s == 0 ? 1 : -1;
          star_[d][index(d, i, j, k)] = star_[d][index(d, inner[0], inner[1], inner[2])];
          const double alpha = alpha_face_[d][index(d, i, j, k)];
          const double c_face = model_a ? dt / rho : dt / (alpha * rho);
          correction_[d][index(d, i, j, k)] = c_face;
          coefficient_[d][index(d, i, j, k)] = alpha * c_face;
        });
      }
    // Right-hand side: div(alpha u*) + d alpha/dt, less the outflow pressures (moved across),
    // by rows of cells along x (the faces of every component then step by one along the row).
    std::vector<double>& rhs = scratch_[4];
    rhs.resize(cells());  // every cell written below
    const double inv_dt = 1.0 / dt;
    const std::size_t rows = static_cast<std::size_t>(n_[1]) * static_cast<std::size_t>(n_[2]);
    const auto row_minimum = static_cast<std::ptrdiff_t>((kParallelBlocks * kSumBlock + n_[0] - 1) / n_[0]);
    parallel_for(static_cast<std::ptrdiff_t>(rows), row_minimum, [&](std::ptrdiff_t row_index) {
      const int j = static_cast<int>(static_cast<std::size_t>(row_index) % static_cast<std::size_t>(n_[1]));
      const int k = static_cast<int>(static_cast<std::size_t>(row_index) / static_cast<std::size_t>(n_[1]));
      const std::size_t row = cell_index({0, j, k});
      std::array<const double*, 3> alpha_lo{}, star_lo{};
      std::array<std::size_t, 3> up{};  // from a cell's lo face to its hi face
      for (int d = 0; d < 3; ++d) {
        const std::size_t first = index(d, kGhost, j + kGhost, k + kGhost);
        alpha_lo[d] = alpha_face_[d].data() + first;
        star_lo[d] = star_[d].data() + first;
        up[d] = strides(d)[d];
      }
      divergence_row(rhs.data() + row, alpha_lo[0], star_lo[0], alpha_lo[1], star_lo[1], up[1], alpha_lo[2],
                     star_lo[2], up[2], alpha_next_.data() + row, alpha_.data() + row, inv_h_, inv_dt, n_[0]);
    });
    for (int d = 0; d < 3; ++d)
      for (int s = 0; s < 2; ++s) {
        if (faces_[2 * d + s].kind != FaceKind::Outflow) continue;
        const double pressure = outflow_pressure(2 * d + s);
        for_boundary_face(d, s, [&](int i, int j, int k) {
          std::array<int, 3> cell{i - kGhost, j - kGhost, k - kGhost};
          cell[d] -= s;  // the cell inside the face
          rhs[cell_index(cell)] -= 2.0 * coefficient_[d][index(d, i, j, k)] * pressure / (h_ * h_);
        });
      }
    solve_pressure(rhs, report, step);
    // Corrector: u = u* - c grad p' on the unknown faces, row by row.
    for (int c = 0; c < 3; ++c) {
      const std::size_t cell_step = cell_stride(c);
      const bool periodic = faces_[2 * c].kind == FaceKind::Periodic;
      const double* star = star_[c].data();
      const double* correction = correction_[c].data();
      double* stress_out = stress_[c].data();
      double* u = u_[c].data();
      // grad p' on face (i, j, k) (padded) of component c, whose number along c is `along`.
      auto boundary_gradient = [&](int i, int j, int k, int along) {
        if (periodic) {
          const std::size_t above = cell_index({i - kGhost, j - kGhost, k - kGhost});
          return (p_[above] - p_[above + (static_cast<std::size_t>(n_[c]) - 1) * cell_step]) * inv_h_;
        }
        // An outflow face: against its fixed pressure, half a cell away.
        const std::size_t inside = cell_index({i - kGhost - (along == n_[c] && c == 0 ? 1 : 0),
                                               j - kGhost - (along == n_[c] && c == 1 ? 1 : 0),
                                               k - kGhost - (along == n_[c] && c == 2 ? 1 : 0)});
        const double outside = outflow_pressure(2 * c + (along == 0 ? 0 : 1));
        return 2.0 * (along == 0 ? p_[inside] - outside : outside - p_[inside]) / h_;
      };
      for_unknown_rows(c, [&](int first, int last, int j, int k) {
        const std::size_t row = index(c, first, j, k);
        const int count = last - first + 1;
        // The interior faces of the row: those between two cells along c.
        int inner_first = 0, inner_last = count - 1;
        if (c == 0) {
          inner_first = std::max(0, kGhost + 1 - first);
          inner_last = std::min(count - 1, kGhost + n_[0] - 1 - first);
        } else {
          const int along = (c == 1 ? j : k) - kGhost;
          if (!(along > 0 && along < n_[c])) inner_first = count;  // a row on a boundary face
        }
        for (int i = 0; i < count; ++i) {
          const std::size_t at = row + static_cast<std::size_t>(i);
          if (i == inner_first && inner_first <= inner_last) {
            // p' of the cells above and below the row's interior faces.
            const std::array<int, 3> face{first + i, j, k};
            const double* above =
                p_.data() + cell_index({face[0] - kGhost, face[1] - kGhost, face[2] - kGhost});
            correct_faces(u + at, stress_out + at, star + at, correction + at, above, above - cell_step,
                          inv_h_, inner_last - inner_first + 1);
            i = inner_last;
            continue;
          }
          const std::array<int, 3> ijk{first + i, j, k};
          const double gradient = boundary_gradient(ijk[0], ijk[1], ijk[2], ijk[c] - kGhost);
          stress_out[at] -= gradient;  // mu lap u from the predictor
          u[at] = star[at] - correction[at] * gradient;
        }
      });
    }
    set_boundary_faces(u_);
    fill_ghosts(u_);
    update_kinetic_energy();
    // The kinetic energy sums the square of every face velocity's cell mean: it is finite only
    // if every velocity is (or it overflows first, beyond 1e150 m/s).
    if (!std::isfinite(kinetic_energy_.x + kinetic_energy_.y + kinetic_energy_.z))
      throw ScriptError("the fluid velocity is not finite at step " + std::to_string(step) +
                        " (the fluid time step is too large for the grid and flow)");
    alpha_ = alpha_next_;
    return report;
  }

  Vec3 exchange_force_on_fluid() const override {
    Vec3 total;
    const double volume = h_ * h_ * h_;
    for (int c = 0; c < 3; ++c) {
      double sum = 0.0;
      for_unknown_rows(c, [&](int first, int last, int j, int k) {
        const std::size_t row = index(c, first, j, k);
        const double *ku = exchange_velocity_[c].data() + row, *kf = exchange_[c].data() + row,
                     *u = u_[c].data() + row;
        sum += sequential_sum(0, static_cast<std::size_t>(last - first + 1),
                              [&](std::size_t i) { return ku[i] - kf[i] * u[i]; });
      });
      total[c] = sum * volume;
    }
    return total;
  }

  FluidSnapshot snapshot() const override {
    FluidSnapshot s;
    s.cells = n_;
    s.origin = lo_;
    s.cell = h_;
    s.velocity.resize(cells());
    s.pressure.resize(cells());
    s.void_fraction = alpha_;
    s.particle_velocity.resize(cells());
    s.exchange.resize(cells());
    for (int k = 0; k < n_[2]; ++k)
      for (int j = 0; j < n_[1]; ++j)
        for (int i = 0; i < n_[0]; ++i) {
          const std::array<int, 3> cell{i, j, k};
          const std::size_t at = cell_index(cell);
          double exchange = 0.0;
          for (int c = 0; c < 3; ++c) {
            std::array<int, 3> lo{i + kGhost, j + kGhost, k + kGhost}, hi = lo;
            hi[c] += 1;
            const std::size_t a = index(c, lo[0], lo[1], lo[2]), b = index(c, hi[0], hi[1], hi[2]);
            s.velocity[at][c] = 0.5 * (u_[c][a] + u_[c][b]);
            const double k_sum = exchange_[c][a] + exchange_[c][b];
            s.particle_velocity[at][c] =
                k_sum > 0.0 ? (exchange_velocity_[c][a] + exchange_velocity_[c][b]) / k_sum : 0.0;
            exchange += k_sum / 6.0;
          }
          s.exchange[at] = exchange;
          const Vec3 centre{lo_.x + (i + 0.5) * h_, lo_.y + (j + 0.5) * h_, lo_.z + (k + 0.5) * h_};
          s.pressure[at] = p_[at] + settings_.density * dot(gravity_hydrostatic_, centre - top_);
        }
    return s;
  }

  Vec3 kinetic_energy() const override { return kinetic_energy_; }

  std::string save_state() const override {
    StateWriter out;
    for (int d = 0; d < 3; ++d) out.put<std::int32_t>(n_[d]);
    out.put(h_);
    for (int c = 0; c < 3; ++c) {
      out.put_vector(u_[c]);
      out.put_vector(stress_[c]);
      out.put_vector(exchange_[c]);
      out.put_vector(exchange_velocity_[c]);
    }
    out.put_vector(p_);
    out.put_vector(alpha_);
    out.put<std::uint8_t>(have_alpha_ ? 1 : 0);
    return out.bytes();
  }

  void restore_state(const std::string& bytes) override {
    centre_fields_changed();
    StateReader in(bytes, "the fluid state in the restart file");
    for (int d = 0; d < 3; ++d)
      if (in.get<std::int32_t>() != n_[d])
        throw ScriptError("the restart file's fluid grid has another number of cells than this fluid_grid");
    if (in.get<double>() != h_) throw ScriptError("the restart file's fluid grid has another cell size");
    for (int c = 0; c < 3; ++c) {
      u_[c] = in.get_vector<double>(u_[c].size());
      stress_[c] = in.get_vector<double>(u_[c].size());
      exchange_[c] = in.get_vector<double>(u_[c].size());
      exchange_velocity_[c] = in.get_vector<double>(u_[c].size());
    }
    p_ = in.get_vector<double>(cells());
    alpha_ = in.get_vector<double>(cells());
    have_alpha_ = in.get<std::uint8_t>() != 0;
    in.finish();
    update_kinetic_energy();
  }

 private:
  /// (1/2) V_fc rho_f sum over cells of the cell-centred velocity squared, per direction (Eq. 6b),
  /// summed in a fixed order; kept in kinetic_energy_ after every change of the velocity.
  __attribute__((target_clones("avx2", "default"))) void update_kinetic_energy() {
    const double factor = 0.5 * h_ * h_ * h_ * settings_.density;
    const std::size_t rows = static_cast<std::size_t>(n_[1]) * static_cast<std::size_t>(n_[2]);
    for (int c = 0; c < 3; ++c) {
      const std::size_t step = strides(c)[c];
      kinetic_energy_[c] = factor * ordered_sum(rows, [&](std::size_t row) {
                             const int j = static_cast<int>(row % static_cast<std::size_t>(n_[1]));
                             const int k = static_cast<int>(row / static_cast<std::size_t>(n_[1]));
                             const std::size_t first = index(c, kGhost, j + kGhost, k + kGhost);
                             double sum = 0.0;
                             for (int i = 0; i < n_[0]; ++i) {
                               const std::size_t lo = first + static_cast<std::size_t>(i);
                               const double v = 0.5 * (u_[c][lo] + u_[c][lo + step]);
                               sum += v * v;
                             }
                             return sum;
                           });
    }
  }

  [[nodiscard]] std::size_t cells() const { return static_cast<std::size_t>(n_[0]) * n_[1] * n_[2]; }
  [[nodiscard]] std::size_t cell_index(const std::array<int, 3>& cell) const {
    return static_cast<std::size_t>(cell[0]) +
           static_cast<std::size_t>(n_[0]) * (cell[1] + static_cast<std::size_t>(n_[1]) * cell[2]);
  }
  /// Index of padded node (i, j, k) of component c.
  [[nodiscard]] std::size_t index(int c, int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(dims_[c][0]) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(dims_[c][1]) * k);
  }

  /// The cell holding x (positions beyond a fixed boundary go to the boundary cell, beyond a
  /// periodic one wrap).
  [[nodiscard]] std::size_t cell_of(const Vec3& x) const {
    std::array<int, 3> cell{};
    for (int d = 0; d < 3; ++d) {
      int i = static_cast<int>(std::floor((x[d] - lo_[d]) / h_));
      if (faces_[2 * d].kind == FaceKind::Periodic)
        i = wrap_index(i, n_[d]);
      else
        i = std::clamp(i, 0, n_[d] - 1);
      cell[d] = i;
    }
    return cell_index(cell);
  }

  /// The range of unknown faces of component c along its own direction (padded indices).
  [[nodiscard]] std::pair<int, int> unknown_range(int c) const {
    if (faces_[2 * c].kind == FaceKind::Periodic) return {kGhost, kGhost + n_[c] - 1};
    const int first = kGhost + (faces_[2 * c].kind == FaceKind::Outflow ? 0 : 1);
    const int last = kGhost + n_[c] - (faces_[2 * c + 1].kind == FaceKind::Outflow ? 0 : 1);
    return {first, last};
  }

  /// Calls f(first, last, j, k) for every row of unknown faces of component c (faces
  /// (first..last, j, k), padded indices), in order.
  template <class F>
  void for_unknown_rows(int c, F&& f) const {
    std::array<int, 3> first{kGhost, kGhost, kGhost}, last{};
    for (int d = 0; d < 3; ++d) last[d] = kGhost + n_[d] - 1;
    std::tie(first[c], last[c]) = unknown_range(c);
    for (int k = first[2]; k <= last[2]; ++k)
      for (int j = first[1]; j <= last[1]; ++j) f(first[0], last[0], j, k);
  }

  /// Calls f(first, last, j, k) for every row of unknown faces of component c (faces
  /// (first..last, j, k), padded indices), the rows split over threads (each written by one).
  template <class F>
  void for_unknown_rows_parallel(int c, F&& f) const {
    std::array<int, 3> first{kGhost, kGhost, kGhost}, last{};
    for (int d = 0; d < 3; ++d) last[d] = kGhost + n_[d] - 1;
    std::tie(first[c], last[c]) = unknown_range(c);
    const int rows_j = last[1] - first[1] + 1, rows = rows_j * (last[2] - first[2] + 1);
    // Split over the threads from 8192 faces on.
    const std::ptrdiff_t row_length = last[0] - first[0] + 1;
    parallel_for(rows, (8192 + row_length - 1) / row_length, [&](std::ptrdiff_t row_index) {
      const int row = static_cast<int>(row_index);
      f(first[0], last[0], first[1] + row % rows_j, first[2] + row / rows_j);
    });
  }

  /// Index step between neighbouring cells along direction c (cell arrays, no ghosts).
  [[nodiscard]] std::size_t cell_stride(int c) const {
    return c == 0 ? 1 : c == 1 ? static_cast<std::size_t>(n_[0]) : static_cast<std::size_t>(n_[0]) * n_[1];
  }

  /// Index steps along x, y, z in the padded array of component c.
  [[nodiscard]] std::array<std::size_t, 3> strides(int c) const {
    return {1, static_cast<std::size_t>(dims_[c][0]),
            static_cast<std::size_t>(dims_[c][0]) * static_cast<std::size_t>(dims_[c][1])};
  }

  /// Calls f(i, j, k) for every face of component d on box side s (0 lo, 1 hi).
  template <class F>
  void for_boundary_face(int d, int s, F&& f) const {
    std::array<int, 3> first{kGhost, kGhost, kGhost}, last{};
    for (int e = 0; e < 3; ++e) last[e] = kGhost + n_[e] - 1;
    first[d] = last[d] = kGhost + (s == 0 ? 0 : n_[d]);
    for (int k = first[2]; k <= last[2]; ++k)
      for (int j = first[1]; j <= last[1]; ++j)
        for (int i = first[0]; i <= last[0]; ++i) f(i, j, k);
  }

  /// alpha_face_ from alpha_next_ on every face, by rows of x: an interior face takes the mean
  /// of its two cells, a boundary face its cell's (a periodic one the mean across the box).
  __attribute__((target_clones("avx2", "default"))) void set_face_void_fractions() {
    const std::vector<double>& alpha = alpha_next_;
    const auto nx = static_cast<std::size_t>(n_[0]);
    for (int c = 0; c < 3; ++c) {
      const std::size_t cell_step = cell_stride(c);
      const bool periodic = faces_[2 * c].kind == FaceKind::Periodic;
      const std::size_t face_step = strides(c)[c];
      const std::size_t across = (static_cast<std::size_t>(n_[c]) - 1) * cell_step;  // first to last cell
      double* out_all = alpha_face_[c].data();
      for (int k = 0; k < n_[2]; ++k)
        for (int j = 0; j < n_[1]; ++j) {
          const double* a = alpha.data() + cell_index({0, j, k});
          double* out = out_all + index(c, kGhost, j + kGhost, k + kGhost);
          if (c == 0) {
            out[0] = periodic ? 0.5 * (a[nx - 1] + a[0]) : a[0];
            for (std::size_t i = 1; i < nx; ++i) out[i] = 0.5 * (a[i - 1] + a[i]);
            out[nx] = periodic ? 0.5 * (a[nx - 1] + a[0]) : a[nx - 1];
            continue;
          }
          const int along = c == 1 ? j : k;
          if (along > 0) {
            const double* below = a - cell_step;
            for (std::size_t i = 0; i < nx; ++i) out[i] = 0.5 * (below[i] + a[i]);
          } else if (periodic) {
            const double* last = a + across;
            for (std::size_t i = 0; i < nx; ++i) out[i] = 0.5 * (last[i] + a[i]);
          } else {
            for (std::size_t i = 0; i < nx; ++i) out[i] = a[i];
          }
          if (along == n_[c] - 1) {  // the hi boundary faces
            double* hi = out + face_step;
            if (periodic) {
              const double* first_cell = a - across;
              for (std::size_t i = 0; i < nx; ++i) hi[i] = 0.5 * (a[i] + first_cell[i]);
            } else {
              for (std::size_t i = 0; i < nx; ++i) hi[i] = a[i];
            }
          }
        }
    }
  }

  /// The modified outflow pressure p' on face `face_index`.
  /// P is the pressure at the level of the grid's top; down the face it grows hydrostatically,
  /// so p' is P all over the face (a face parallel to gravity is in equilibrium with still water).
  [[nodiscard]] double outflow_pressure(int face_index) const {
    return faces_[static_cast<std::size_t>(face_index)].pressure;
  }

  /// The 7-point stencil of -div(beta grad p) with homogeneous boundaries, from coefficient_:
  /// per cell and direction the coupling beta / h^2 across its lo face (zero across a wall or
  /// an outflow face; across a periodic face, to the wrapped cell), and the diagonal (which
  /// counts 2 beta at an outflow face). The coupling across a cell's hi face is its
  /// neighbour's lo coupling (across a periodic box face, that of the cell at the other end).
  __attribute__((target_clones("avx2", "default"))) void build_operator() {
    const std::size_t n = cells();
    const double inv_h2 = 1.0 / (h_ * h_);
    const auto nx = static_cast<std::size_t>(n_[0]);
    if (diagonal_.size() != n) {
      for (auto& w : lo_weight_) w.assign(n, 0.0);
      diagonal_.assign(n, 0.0);
      zero_row_.assign(nx, 0.0);
    }
    // What a box face adds: the coupling to the wrapped cell (periodic: 1), 2 beta to the
    // diagonal and no coupling (outflow: the fixed pressure half a cell away), or nothing
    // (wall); an interior face couples its two cells (1).
    auto diagonal_scale = [&](int face) {
      const FaceKind kind = faces_[static_cast<std::size_t>(face)].kind;
      return kind == FaceKind::Periodic ? 1.0 : kind == FaceKind::Outflow ? 2.0 : 0.0;
    };
    auto lo_scale = [&](int face) {
      return faces_[static_cast<std::size_t>(face)].kind == FaceKind::Periodic ? 1.0 : 0.0;
    };
    // Along x, per cell of a row (the same for every row).
    std::vector<double>& x_scale = x_scale_;
    x_scale.assign(3 * nx, 1.0);  // lo coupling, lo diagonal, hi diagonal
    x_scale[0] = lo_scale(0);
    x_scale[nx] = diagonal_scale(0);
    x_scale[3 * nx - 1] = diagonal_scale(1);
    const double* __restrict x_lo_scale = x_scale.data();
    const double* __restrict x_lo_diagonal = x_scale.data() + nx;
    const double* __restrict x_hi_diagonal = x_scale.data() + 2 * nx;
    const std::size_t y_up = strides(1)[1], z_up = strides(2)[2];
    for (int k = 0; k < n_[2]; ++k)
      for (int j = 0; j < n_[1]; ++j) {
        // Along y and z the whole row has the same kinds of faces.
        const double y_lo = j > 0 ? 1.0 : lo_scale(2), y_lo_diagonal = j > 0 ? 1.0 : diagonal_scale(2),
                     y_hi_diagonal = j + 1 < n_[1] ? 1.0 : diagonal_scale(3);
        const double z_lo = k > 0 ? 1.0 : lo_scale(4), z_lo_diagonal = k > 0 ? 1.0 : diagonal_scale(4),
                     z_hi_diagonal = k + 1 < n_[2] ? 1.0 : diagonal_scale(5);
        const std::size_t row = cell_index({0, j, k});
        const double* __restrict cx = coefficient_[0].data() + index(0, kGhost, j + kGhost, k + kGhost);
        const double* __restrict cy = coefficient_[1].data() + index(1, kGhost, j + kGhost, k + kGhost);
        const double* __restrict cz = coefficient_[2].data() + index(2, kGhost, j + kGhost, k + kGhost);
        double* __restrict wx = lo_weight_[0].data() + row;
        double* __restrict wy = lo_weight_[1].data() + row;
        double* __restrict wz = lo_weight_[2].data() + row;
        double* __restrict diagonal = diagonal_.data() + row;
        for (std::size_t i = 0; i < nx; ++i) {
          const double bx_lo = cx[i] * inv_h2, bx_hi = cx[i + 1] * inv_h2;
          const double by_lo = cy[i] * inv_h2, by_hi = cy[i + y_up] * inv_h2;
          const double bz_lo = cz[i] * inv_h2, bz_hi = cz[i + z_up] * inv_h2;
          wx[i] = x_lo_scale[i] * bx_lo;
          wy[i] = y_lo * by_lo;
          wz[i] = z_lo * bz_lo;
          // Added in the order x lo, x hi, y lo, y hi, z lo, z hi.
          double sum = 0.0;
          sum += x_lo_diagonal[i] * bx_lo;
          sum += x_hi_diagonal[i] * bx_hi;
          sum += y_lo_diagonal * by_lo;
          sum += y_hi_diagonal * by_hi;
          sum += z_lo_diagonal * bz_lo;
          sum += z_hi_diagonal * bz_hi;
          diagonal[i] = sum;
        }
      }
  }

  /// y = -div(beta grad x) on the cells [begin, end), by pieces of x rows: along y and z the
  /// neighbours are whole rows (the wrapped row across a periodic face, the row itself with
  /// coupling zero at a wall), along x the next cells. The six couplings are added in the
  /// order x lo, x hi, y lo, y hi, z lo, z hi.
  void apply_operator_cells(const double* x, double* y, std::size_t begin, std::size_t end) const {
    const auto nx = static_cast<std::size_t>(n_[0]), ny = static_cast<std::size_t>(n_[1]),
               nz = static_cast<std::size_t>(n_[2]);
    const std::size_t plane = nx * ny;
    const bool periodic_x = faces_[0].kind == FaceKind::Periodic,
               periodic_y = faces_[2].kind == FaceKind::Periodic,
               periodic_z = faces_[4].kind == FaceKind::Periodic;
    const double *wx = lo_weight_[0].data(), *wy = lo_weight_[1].data(), *wz = lo_weight_[2].data();
    const double* diagonal = diagonal_.data();
    std::size_t at = begin;
    while (at < end) {
      const std::size_t row = at / nx, row_start = row * nx, j = row % ny, k = row / ny;
      const std::size_t first = at - row_start, last = std::min(nx, end - row_start);  // [first, last)
      // The neighbouring rows and their lo couplings (the row's hi couplings).
      auto below = [&](std::size_t c, std::size_t count, std::size_t step, bool periodic) {
        return c > 0 ? row_start - step : periodic ? row_start + (count - 1) * step : row_start;
      };
      auto above = [&](std::size_t c, std::size_t count, std::size_t step, bool periodic) {
        return c + 1 < count ? row_start + step : periodic ? row_start - (count - 1) * step : row_start;
      };
      const std::size_t y_lo = below(j, ny, nx, periodic_y), y_hi = above(j, ny, nx, periodic_y);
      const std::size_t z_lo = below(k, nz, plane, periodic_z), z_hi = above(k, nz, plane, periodic_z);
      const double* __restrict xr = x + row_start;
      const double* __restrict x_ylo = x + y_lo, * __restrict x_yhi = x + y_hi, * __restrict x_zlo = x + z_lo, * __restrict x_zhi = x + z_hi;
      const double* __restrict wxr = wx + row_start, * __restrict wyr = wy + row_start, * __restrict wzr = wz + row_start;
      const double* __restrict wy_hi = j + 1 < ny || periodic_y ? wy + y_hi : zero_row_.data();
      const double* __restrict wz_hi = k + 1 < nz || periodic_z ? wz + z_hi : zero_row_.data();
      const double* __restrict dr = diagonal + row_start;
      double* __restrict yr = y + row_start;
      // A row's two end cells: their x neighbours across the box faces.
      auto end_cell = [&](std::size_t i) {
        const double x_lo = i > 0 ? xr[i - 1] : periodic_x ? xr[nx - 1] : xr[i];
        const double x_hi = i + 1 < nx ? xr[i + 1] : periodic_x ? xr[0] : xr[i];
        const double w_hi = i + 1 < nx ? wxr[i + 1] : periodic_x ? wxr[0] : 0.0;
        yr[i] = dr[i] * xr[i] - (wxr[i] * x_lo + w_hi * x_hi + wyr[i] * x_ylo[i] + wy_hi[i] * x_yhi[i] +
                                 wzr[i] * x_zlo[i] + wz_hi[i] * x_zhi[i]);
      };
      std::size_t i = first;
      if (i == 0) end_cell(i++);
      const std::size_t inner_end = std::min(last, nx - 1);
      if (i < inner_end) {
        operator_row_inner(yr, dr, xr, x_ylo, x_yhi, x_zlo, x_zhi, wxr, wyr, wy_hi, wzr, wz_hi, i, inner_end);
        i = inner_end;
      }
      if (i < last) end_cell(i++);
      at = row_start + last;
    }
  }

  /// y = -div(beta grad x).
  void apply_operator(const std::vector<double>& x, std::vector<double>& y) const {
    const std::size_t n = cells(), blocks = (n + kSumBlock - 1) / kSumBlock;
    parallel_for(static_cast<std::ptrdiff_t>(blocks), kParallelBlocks, [&](std::ptrdiff_t b) {
      const std::size_t begin = static_cast<std::size_t>(b) * kSumBlock;
      apply_operator_cells(x.data(), y.data(), begin, std::min(n, begin + kSumBlock));
    });
  }

  /// y = -div(beta grad x), returning x . y (summed as ordered_sum sums).
  double apply_operator_dot(const std::vector<double>& x, std::vector<double>& y) const {
    return ordered_block_sum(cells(), [&](std::size_t begin, std::size_t end) {
      apply_operator_cells(x.data(), y.data(), begin, end);
      return block_dot(x.data(), y.data(), begin, end);
    });
  }

  /// Solves -div(beta grad p') = -rhs for p_ by conjugate gradients, preconditioned with the
  /// FFT solve for the mean coefficient, from the previous pressure.
  __attribute__((target_clones("avx2", "default"))) void solve_pressure(std::vector<double>& rhs,
                                                                        FluidStepReport& report,
                                                                        long long step) {
    const std::size_t n = cells();
    for (auto& value : rhs) value = -value;
    const bool singular = fft_->singular();
    auto remove_mean = [&](std::vector<double>& v) {
      if (!singular) return;
      const double mean = ordered_sum(n, [&](std::size_t i) { return v[i]; }) / static_cast<double>(n);
      for (auto& value : v) value -= mean;
    };
    remove_mean(rhs);
    double coefficient_sum = 0.0;
    long long coefficient_count = 0;
    for (int c = 0; c < 3; ++c)
      for_unknown_rows(c, [&](int first, int last, int j, int k) {
        const double* row = coefficient_[c].data() + index(c, first, j, k);
        const auto count = static_cast<std::size_t>(last - first + 1);
        coefficient_sum += sequential_sum(0, count, [&](std::size_t i) { return row[i]; });
        coefficient_count += static_cast<long long>(count);
      });
    const double mean_coefficient = coefficient_count > 0 ? coefficient_sum / coefficient_count : 1.0;
    build_operator();
    auto dot_product = [&](const std::vector<double>& a, const double* b) {
      return ordered_block_sum(
          n, [&](std::size_t begin, std::size_t end) { return block_dot(a.data(), b, begin, end); });
    };
    const double rhs_norm = std::sqrt(dot_product(rhs, rhs.data()));
    if (rhs_norm == 0.0) {
      std::fill(p_.begin(), p_.end(), 0.0);
      report.iterations = 0;
      report.residual = 0.0;
      return;
    }
    std::vector<double>&r = scratch_[0], &direction = scratch_[1], &q = scratch_[2];
    for (auto* v : {&r, &direction, &q}) v->resize(n);
    apply_operator(p_, q);
    for (std::size_t i = 0; i < n; ++i) r[i] = rhs[i] - q[i];
    remove_mean(r);
    // The preconditioned residual z lives in the FFT solver's buffer: the residual is copied
    // there as it is updated, and z is read from there (no copies in and out of the solve).
    double* z = fft_->buffer();
    const double target = settings_.tolerance * rhs_norm;
    double residual = std::sqrt(dot_product(r, r.data()));
    int iteration = 0;
    if (residual > target) {
      std::copy(r.begin(), r.end(), z);
      fft_->precondition_buffer(mean_coefficient, residual);
      direction.assign(z, z + n);
      double rz = dot_product(r, z);
      while (iteration < settings_.max_iterations) {
        ++iteration;
        const double curvature = apply_operator_dot(direction, q);
        if (!(curvature > 0.0)) break;
        const double step_length = rz / curvature;
        residual = std::sqrt(ordered_block_sum(n, [&](std::size_t begin, std::size_t end) {
          return cg_update(p_.data(), r.data(), z, direction.data(), q.data(), step_length, begin, end);
        }));
        if (residual <= target) break;
        fft_->precondition_buffer(mean_coefficient, residual);
        const double rz_next = dot_product(r, z);
        const double ratio = rz_next / rz;
        rz = rz_next;
        cg_direction(direction.data(), z, ratio, n);
      }
    }
    report.iterations = iteration;
    report.residual = residual / rhs_norm;
    if (!(residual <= target))
      throw ScriptError("the fluid pressure solver did not converge at step " + std::to_string(step) +
                        ": residual " + format_number("%.3g", report.residual) + " after " +
                        std::to_string(iteration) + " iterations (tolerance " +
                        format_number("%g", settings_.tolerance) +
                        "; raise max_iterations or reduce the time step)");
    remove_mean(p_);
  }

  /// Boundary faces with a prescribed normal velocity (walls 0, inflow V), and the periodic
  /// copy of the lo face at the hi end.
  void set_boundary_faces(std::array<std::vector<double>, 3>& field) const {
    for (int d = 0; d < 3; ++d)
      for (int s = 0; s < 2; ++s) {
        const FaceCondition& face = faces_[static_cast<std::size_t>(2 * d + s)];
        for_boundary_face(d, s, [&](int i, int j, int k) {
          double& value = field[d][index(d, i, j, k)];
          switch (face.kind) {
            case FaceKind::Wall:
            case FaceKind::Slip: value = 0.0; break;
            case FaceKind::Inflow: value = face.velocity[d]; break;
            case FaceKind::Outflow: break;
            case FaceKind::Periodic:
              if (s == 1) {
                std::array<int, 3> wrapped{i, j, k};
                wrapped[d] = kGhost;
                value = field[d][index(d, wrapped[0], wrapped[1], wrapped[2])];
              }
              break;
          }
        });
      }
  }

  /// Ghost layers of every component from the face conditions: mirrored about the boundary,
  /// with the sign that gives the boundary value (walls: zero velocity; slip and outflow: zero
  /// gradient of the tangential velocity; inflow: the inflow velocity), or wrapped.
  void fill_ghosts(std::array<std::vector<double>, 3>& field) const {
    for (int c = 0; c < 3; ++c) {
      std::vector<double>& f = field[c];
      for (int d = 0; d < 3; ++d) {
        const bool normal = d == c;
        const int faces = n_[d] + (normal ? 1 : 0);  // nodes along d without ghosts
        for (int s = 0; s < 2; ++s) {
          const FaceCondition& face = faces_[static_cast<std::size_t>(2 * d + s)];
          for (int g = 1; g <= kGhost; ++g) {
            int ghost = 0, mirror = 0, wrapped = 0;
            if (s == 0) {
              ghost = kGhost - g;
              mirror = normal ? kGhost + g : kGhost + g - 1;
              wrapped = normal ? kGhost + n_[d] - g : kGhost + n_[d] - g;
            } else {
              ghost = kGhost + faces - 1 + g;
              mirror = normal ? kGhost + n_[d] - g : kGhost + n_[d] - g;
              wrapped = normal ? kGhost + g : kGhost + g - 1;
            }
            double sign = 1.0, offset = 0.0;
            switch (face.kind) {
              case FaceKind::Periodic: break;
              case FaceKind::Wall: sign = -1.0; break;
              case FaceKind::Slip: sign = normal ? -1.0 : 1.0; break;
              case FaceKind::Outflow: sign = 1.0; break;
              case FaceKind::Inflow:
                sign = -1.0;
                offset = 2.0 * face.velocity[c];
                break;
            }
            // The cross-section normal to d, walked by strides.
            const std::array<std::size_t, 3> stride = strides(c);
            const int e1 = d == 0 ? 1 : 0, e2 = d == 2 ? 1 : 2;
            const std::size_t ghost_offset = static_cast<std::size_t>(ghost) * stride[d];
            const std::size_t source_offset =
                static_cast<std::size_t>(face.kind == FaceKind::Periodic ? wrapped : mirror) * stride[d];
            const bool periodic = face.kind == FaceKind::Periodic;
            for (int b = 0; b < dims_[c][e2]; ++b)
              for (int a = 0; a < dims_[c][e1]; ++a) {
                const std::size_t base =
                    static_cast<std::size_t>(a) * stride[e1] + static_cast<std::size_t>(b) * stride[e2];
                const double source = f[base + source_offset];
                f[base + ghost_offset] = periodic ? source : offset + sign * source;
              }
          }
        }
      }
    }
  }

  /// A particle's eight cells (those whose centres surround its centre, which are also those
  /// its sphere can overlap: the sphere is at most one cell across), with the trilinear
  /// weights of the cell centres at its centre and the share of its volume in each, for the
  /// position and diameter they were made for (reused while the particle stays put).
  struct ParticleStencil {
    Vec3 x{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
    double diameter = 0.0;
    std::array<std::uint32_t, 8> cell{};
    std::array<double, 8> weight{};  ///< trilinear weight of each cell centre (they sum to 1)
    std::array<double, 8> volume{};  ///< solid volume given to each cell (m3)
  };

  /// One cache slot per particle of the set a pass works on (a slot whose particle moved or
  /// changed is made again when it is used).
  void fit_stencil_cache(std::size_t count) const {
    if (stencil_cache_.size() != count) stencil_cache_.resize(count);
  }
  /// The stencil of particles[i], from the cache when the particle has not moved since it was
  /// made (the cache is fitted by the caller).
  [[nodiscard]] const ParticleStencil& cached_stencil(const std::vector<CoupledParticle>& particles,
                                                      std::size_t i) const {
    ParticleStencil& cached = stencil_cache_[i];
    if (!(same_point(cached.x, particles[i].x) && cached.diameter == particles[i].diameter))
      make_stencil(particles[i], cached);
    return cached;
  }

  /// Exact equality of two points (false when either holds a NaN).
  static bool same_point(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

  /// solid += each particle's volume split over its cells, in the order of the particles (an
  /// AVX2 clone too: the same operations).
  __attribute__((target_clones("avx2", "default"))) void add_divided_volumes(
      const std::vector<CoupledParticle>& particles, double* __restrict solid) {
    for (std::size_t i = 0; i < particles.size(); ++i) {
      const ParticleStencil& stencil = cached_stencil(particles, i);  // the frozen base keeps its own
      for (int m = 0; m < 8; ++m) solid[stencil.cell[m]] += stencil.volume[m];
    }
  }

  static double sphere_volume(double diameter) {
    return std::numbers::pi * diameter * diameter * diameter / 6.0;
  }
  /// The stencil of a particle, into `out` (out of line: the check in cached_stencil stays small
  /// in the loops that call it).
  /// Per axis the two cells are those on either side of the cell plane nearest the centre.
  /// - The volume split is the product of the sphere's exact volume fractions between the cell
  ///   planes along each axis: continuous in the position (so d alpha/dt is the rate at which
  ///   grains displace water) and exact for a sphere cut by the planes of one axis. Parts beyond
  ///   a face of the box go to the cell beside it; parts beyond a face of a region grid inside
  ///   the box are not in the fluid.
  /// - The weights are linear in the distance from the two cell centres, (1 - t, t) with t the
  ///   centre's offset from the lower cell's centre in cells. Beyond the first or last centre of
  ///   a fixed direction both cells are the boundary cell, which so takes all the weight; across
  ///   a periodic direction the cells wrap.
  __attribute__((noinline, target_clones("avx2", "default"))) void make_stencil(
      const CoupledParticle& particle, ParticleStencil& out) const {
    out.x = particle.x;
    out.diameter = particle.diameter;
    const double volume = sphere_volume(particle.diameter);
    const double r = 0.5 * particle.diameter;
    const double inverse_4r3 = 1.0 / (4.0 * r * r * r);
    // The three axes side by side (lane 3 idle), without a branch: where the plane falls is a
    // coin toss for a branch predictor.
    using Int4 = std::int32_t __attribute__((vector_size(16)));
    const Lane4 centre{particle.x.x, particle.x.y, particle.x.z, 0.0}, lower{lo_.x, lo_.y, lo_.z, 0.0};
    const Lane4 position = (centre - lower) * inv_h_;
    const Lane4 truncated = __builtin_convertvector(__builtin_convertvector(position, Int4), Lane4);
    // floor by truncation and a correction below zero (the baseline x86-64 target has no
    // rounding instruction); |position| < 2^31 cells.
    const Lane4 home = position < truncated ? truncated - 1.0 : truncated;
    // The plane nearest the centre; the sphere (r <= h / 2) crosses at most that one.
    const Lane4 plane = position - home >= 0.5 ? home + 1.0 : home;
    const Lane4 below = sphere_fraction_below((plane - position) * h_, r, inverse_4r3);
    const Lane4 t = (position - plane) + 0.5;  // the lower cell's centre is at plane - 1/2
    const Int4 plane_index = __builtin_convertvector(plane, Int4);
    // Each axis's lower [0] and upper [1] cell, share of the volume and trilinear weight.
    std::array<Int4, 2> cell{plane_index - 1, plane_index};
    std::array<Lane4, 2> share{below, 1.0 - below};
    const std::array<Lane4, 2> weight{1.0 - t, t};
    // Both cells inside the grid on every axis: nothing to wrap or clamp.
    const Int4 inside = (cell[0] >= 0) & (cell[1] < Int4{n_[0], n_[1], n_[2], 0});
    if (!(inside[0] && inside[1] && inside[2])) {
      for (int d = 0; d < 3; ++d)
        for (std::size_t side = 0; side < 2; ++side) {
          int c = cell[side][d];
          if (faces_[2 * d].kind == FaceKind::Periodic) {
            c = wrap_index(c, n_[d]);
          } else if (c < 0 || c >= n_[d]) {
            if (inside_box_[static_cast<std::size_t>(2 * d + (c < 0 ? 0 : 1))]) share[side][d] = 0.0;
            c = std::clamp(c, 0, n_[d] - 1);
          }
          cell[side][d] = c;
        }
    }
    const std::size_t nx = static_cast<std::size_t>(n_[0]), layer = nx * static_cast<std::size_t>(n_[1]);
    // Corner m = 4a + 2b + e (a, b, e: the x, y, z side, 0 the lower cell) takes share
    // x_a y_b z_e of the volume and weight x_a y_b z_e, multiplied in that order: the four
    // (a, b) products side by side, times z_0 and z_1, interleaved into corner order.
    using Index4 = long long __attribute__((vector_size(32)));
    const Index4 x_side{0, 0, 4, 4}, y_side{1, 5, 1, 5};
    const Lane4 share_xy =
        __builtin_shuffle(share[0], share[1], x_side) * __builtin_shuffle(share[0], share[1], y_side);
    const Lane4 weight_xy =
        __builtin_shuffle(weight[0], weight[1], x_side) * __builtin_shuffle(weight[0], weight[1], y_side);
    const Index4 first_half{0, 4, 1, 5}, second_half{2, 6, 3, 7};
    auto store_corners = [&](std::array<double, 8>& to, Lane4 z0, Lane4 z1) {
      store4(to.data(), __builtin_shuffle(z0, z1, first_half));
      store4(to.data() + 4, __builtin_shuffle(z0, z1, second_half));
    };
    // +0 where the sphere does not reach.
    store_corners(out.volume, share_xy * share[0][2] * volume, share_xy * share[1][2] * volume);
    store_corners(out.weight, weight_xy * weight[0][2], weight_xy * weight[1][2]);
    const std::size_t z0 = layer * static_cast<std::size_t>(cell[0][2]),
                      z1 = layer * static_cast<std::size_t>(cell[1][2]);
    const std::array<std::size_t, 2> x_cell{static_cast<std::size_t>(cell[0][0]),
                                            static_cast<std::size_t>(cell[1][0])},
        y_row{nx * static_cast<std::size_t>(cell[0][1]), nx * static_cast<std::size_t>(cell[1][1])};
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        const std::size_t row = x_cell[a] + y_row[b];
        out.cell[4 * a + 2 * b] = static_cast<std::uint32_t>(row + z0);
        out.cell[4 * a + 2 * b + 1] = static_cast<std::uint32_t>(row + z1);
      }
  }

  /// The eight terms of a gather added pairwise (three adds deep rather than a chain of eight).
  static Lane4 pairwise_sum(const std::array<Lane4, 8>& a) {
    return ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
  }
  /// sum_m w_m field[cell_m] of the first four doubles of each cell's entry in an interleaved
  /// cell field (kCentreWidth doubles per cell), added pairwise.
  static Lane4 gather4(const double* field, const ParticleStencil& s) {
    std::array<Lane4, 8> a;
    for (int m = 0; m < 8; ++m) a[m] = s.weight[m] * load4(field + kCentreWidth * s.cell[m]);
    return pairwise_sum(a);
  }
  /// gather4 of the first and the second four doubles of each entry (nodes and weights loaded once).
  static std::pair<Lane4, Lane4> gather8(const double* field, const ParticleStencil& s) {
    std::array<Lane4, 8> a, b;
    for (int m = 0; m < 8; ++m) {
      const double* cell = field + kCentreWidth * s.cell[m];
      a[m] = s.weight[m] * load4(cell);
      b[m] = s.weight[m] * load4(cell + 4);
    }
    return {pairwise_sum(a), pairwise_sum(b)};
  }

  /// The lo and hi faces along c of the cells of row (j, k) (along x), as pointers that step by
  /// one cell along the row, for a face field of component c = 1 or 2. The cell-centre value of
  /// the component is the mean of the two: for a cell against a fixed box face both are its
  /// one interior face (so the weights reach only faces that are unknowns, and the exchange
  /// spread with them is all felt by the fluid); across a periodic box face the last cell's hi
  /// face is the first face.
  struct RowFaces {
    const double *lo, *hi;
  };
  [[nodiscard]] RowFaces row_faces(int c, const std::vector<double>& field, int j, int k) const {
    const bool periodic = faces_[2 * c].kind == FaceKind::Periodic;
    const std::size_t up = strides(c)[c];
    const int n = n_[c], along = c == 1 ? j : k;
    const double* f = field.data() + index(c, kGhost, j + kGhost, k + kGhost);
    RowFaces faces{f, f + up};
    if (periodic && along == n - 1) faces.hi = f - static_cast<std::size_t>(n - 1) * up;
    if (!periodic && along == 0) faces.lo = faces.hi;
    if (!periodic && along == n - 1) faces.hi = faces.lo;
    return faces;
  }

  /// Lanes 0 to 2 (or 4 to 6) of one row of centre_ from the face field `u` of every
  /// component: the cell-centre values of row_faces, along x from the row's x faces `x` (the
  /// first and last cells as row_faces says); lane 3 (or 7) from `fourth`.
  void centre_row(const std::array<std::vector<double>, 3>& u, int j, int k, double* out) const {
    const auto nx = static_cast<std::size_t>(n_[0]);
    const double* x = u[0].data() + index(0, kGhost, j + kGhost, k + kGhost);
    const RowFaces y = row_faces(1, u[1], j, k), z = row_faces(2, u[2], j, k);
    for (std::size_t i = 0; i < nx; ++i) {
      double* cell = out + kCentreWidth * i;
      cell[0] = 0.5 * (x[i] + x[i + 1]);
      cell[1] = 0.5 * (y.lo[i] + y.hi[i]);
      cell[2] = 0.5 * (z.lo[i] + z.hi[i]);
    }
    const std::size_t last = nx - 1;
    if (faces_[0].kind == FaceKind::Periodic) {
      out[kCentreWidth * last] = 0.5 * (x[last] + x[0]);
    } else {
      out[0] = x[1];
      out[kCentreWidth * last] = x[last];
    }
  }

  /// centre_ for what `interpolate` gathers, row by row: per cell the centre velocity (lanes 0
  /// to 2), alpha_f (lane 3) and the centre stress div T - grad p' (lanes 4 to 6; lane 7 stays
  /// zero). Velocity and stress change only when the fluid does, so each is made once per
  /// fluid state: the velocity that the interpolation after a fluid step made serves the next
  /// coupling's first one, which takes the new alpha_f.
  void set_centre_fields(Gather what) const {
    const bool velocity = !centre_velocity_current_, stress = what != Gather::Drag && !centre_stress_current_;
    const bool alpha = what != Gather::Stress;  // alpha_ is another at every coupling
    if (!velocity && !stress && !alpha) return;
    centre_.resize(kCentreWidth * cells());
    for (int k = 0; k < n_[2]; ++k)
      for (int j = 0; j < n_[1]; ++j) {
        const std::size_t row = cell_index({0, j, k});
        double* out = centre_.data() + kCentreWidth * row;
        if (velocity) centre_row(u_, j, k, out);
        if (stress) centre_row(stress_, j, k, out + 4);
        if (alpha)
          for (std::size_t i = 0; i < static_cast<std::size_t>(n_[0]); ++i)
            out[kCentreWidth * i + 3] = alpha_[row + i];
      }
    centre_velocity_current_ = true;
    centre_stress_current_ = centre_stress_current_ || stress;
  }
  /// The fluid's velocity or stress changed: centre_ must be made again.
  void centre_fields_changed() { centre_velocity_current_ = centre_stress_current_ = false; }

  /// The exchange sums on the faces from those on the cells (cell_exchange_: K, K U_p per cell):
  /// each face takes the share of each of its two cells that row_faces and centre_row give the face, so
  /// that the spread is the exact transpose of the interpolation (and the exchange conserves
  /// momentum). Faces on a fixed box face, and a periodic direction's hi face (its lo face
  /// again), take none.
  void faces_from_cells() {
    const auto nx = static_cast<std::size_t>(n_[0]);
    const double* e = cell_exchange_.data();
    for (int c = 0; c < 3; ++c) {
      const bool periodic = faces_[2 * c].kind == FaceKind::Periodic;
      const int n = n_[c];
      // The share of the cell below (left) and above (right) face q, of 0 < q < n.
      const auto left = [&](int q) { return !periodic && q == 1 ? 1.0 : 0.5; };
      const auto right = [&](int q) { return !periodic && q == n - 1 ? 1.0 : 0.5; };
      for (int k = 0; k < n_[2] + (c == 2 ? 1 : 0); ++k)
        for (int j = 0; j < n_[1] + (c == 1 ? 1 : 0); ++j) {
          const std::size_t row = index(c, kGhost, j + kGhost, k + kGhost);
          double* K = exchange_[c].data() + row;
          double* KU = exchange_velocity_[c].data() + row;
          const std::size_t lane = 1 + static_cast<std::size_t>(c);
          if (c == 0) {
            const double* a = e + kCellExchangeWidth * cell_index({0, j, k});  // the row's first cell
            const double* last = a + kCellExchangeWidth * static_cast<std::size_t>(n - 1);
            // Face 0 is between the last cell (wrapped) and the first, or on the box face.
            K[0] = periodic ? 0.5 * last[0] + 0.5 * a[0] : 0.0;
            KU[0] = periodic ? 0.5 * last[lane] + 0.5 * a[lane] : 0.0;
            for (int q = 1; q < n; ++q, a += kCellExchangeWidth) {
              const double wl = left(q), wr = right(q);
              K[q] = wl * a[0] + wr * a[kCellExchangeWidth];
              KU[q] = wl * a[lane] + wr * a[kCellExchangeWidth + lane];
            }
            K[n] = KU[n] = 0.0;
            continue;
          }
          const int q = c == 1 ? j : k;
          if (q == n || (!periodic && q == 0)) {
            std::fill_n(K, nx, 0.0);
            std::fill_n(KU, nx, 0.0);
            continue;
          }
          std::array<int, 3> below{0, j, k}, above{0, j, k};
          below[c] = q == 0 ? n - 1 : q - 1;
          const double* a = e + kCellExchangeWidth * cell_index(below);
          const double* b = e + kCellExchangeWidth * cell_index(above);
          const double wl = left(q), wr = right(q);
          for (std::size_t i = 0; i < nx; ++i) {
            K[i] = wl * a[kCellExchangeWidth * i] + wr * b[kCellExchangeWidth * i];
            KU[i] = wl * a[kCellExchangeWidth * i + lane] + wr * b[kCellExchangeWidth * i + lane];
          }
        }
    }
  }

  /// Fraction of a sphere of radius r on the low side of a plane at signed distance zeta from
  /// its centre, per lane: (zeta + r)^2 (2r - zeta) / (4 r^3), 0 below -r and 1 above r;
  /// inverse_4r3 is 1 / (4 r^3). zeta clamped to [-r, r] gives exactly 0 at -r, and the
  /// selection exactly 1 from r on (lane-wise selections, no branch).
  static Lane4 sphere_fraction_below(Lane4 zeta, double r, double inverse_4r3) {
    const Lane4 zero{};
    const Lane4 above_low = zeta < -r ? zero - r : zeta;
    const Lane4 z = above_low > r ? zero + r : above_low;
    const Lane4 fraction = (z + r) * (z + r) * (2.0 * r - z) * inverse_4r3;
    return zeta >= r ? zero + 1.0 : fraction;
  }

  std::array<int, 3> n_{};
  double h_ = 0.0, inv_h_ = 0.0;      ///< cell edge and its inverse
  std::array<bool, 6> inside_box_{};  ///< per face: a face of a region grid inside the box
  Vec3 gravity_periodic_, gravity_hydrostatic_, top_;
  std::array<std::array<int, 3>, 3> dims_{};
  /// Per component, padded: velocity, predicted velocity, exchange K, K U_p, div T - grad p' (mu
  /// lap u between the predictor and the corrector), the corrector's c (u = u* - c grad p') and
  /// the pressure equation's coefficient alpha c.
  std::array<std::vector<double>, 3> u_, star_, exchange_, exchange_velocity_, stress_, coefficient_,
      correction_, alpha_face_;
  std::vector<double> alpha_, alpha_next_, p_;
  bool have_alpha_ = false;
  std::unique_ptr<PoissonFft> fft_;
  std::array<std::array<PressureEnd, 2>, 3> ends_{};
  /// The pressure operator's stencil (build_operator) and the solver's work vectors.
  std::array<std::vector<double>, 3> lo_weight_;  ///< per direction and cell: lo-face coupling
  std::vector<double> diagonal_, zero_row_;       ///< the diagonal; a row of zero couplings
  std::vector<double> x_scale_;                   ///< build_operator's factors along a row
  /// Work vectors kept between steps: CG residual, direction and operator product; solid volume
  /// per cell; pressure right-hand side.
  std::array<std::vector<double>, 5> scratch_;
  /// Per coupled particle, the stencil of its last position (reused while it stays put).
  mutable std::vector<ParticleStencil> stencil_cache_;
  /// Interleaved cell fields (kCentreWidth per cell) for interpolate(), and the exchange sums
  /// K, K U_p per cell (kCellExchangeWidth per cell) for set_exchange().
  mutable std::vector<double> centre_;
  mutable bool centre_velocity_current_ = false,
               centre_stress_current_ = false;  ///< centre_ is of u_, stress_
  std::vector<double> cell_exchange_;
  Vec3 kinetic_energy_;
};

}  // namespace

FluidGridRegistry make_fluid_grid_registry() {
  FluidGridRegistry registry("fluid grid style");
  registry.add("uniform", [](FluidGridContext& c) -> std::unique_ptr<FluidGrid> {
    return std::make_unique<UniformGrid>(c);
  });
  return registry;
}

}  // namespace talus
