/// \brief The simulation box: bounds, periodic flags (`boundary`), number of material types
/// (`create_box`). Distances across periodic directions use the minimum image.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <type_traits>

#include "core/vec3.h"

namespace talus {

/// The minimum-image displacement of a box, with its periodic flags and lengths held by value:
/// a hot loop makes one and keeps it in registers (a Domain reached through a reference is
/// read again after every byte store, which may alias it). Same bits as Domain::minimum_image.
struct MinimumImage {
  std::array<bool, 3> periodic{false, false, false};
  Vec3 length;

  /// One component brought into [-l/2, l/2]: delta - l above l/2, delta + l below -l/2 (two
  /// selections, which a loop can make without branches).
  static double fold(double delta, double l) {
    const double half = 0.5 * l;
    double folded = delta;
    folded = delta > half ? delta - l : folded;
    folded = delta < -half ? delta + l : folded;
    return folded;
  }
  /// |fold(delta, l)| to the bit, as min(|delta|, ||delta| - l|): no selection, so a loop that
  /// needs only the distance runs without a branch on which side of the face a pair lies (a
  /// coin toss the branch predictor loses).
  static double folded_magnitude(double delta, double l) {
    const double a = std::fabs(delta);
    return std::min(a, std::fabs(a - l));
  }
  [[nodiscard]] Vec3 operator()(Vec3 delta) const {
    if (periodic[0]) delta.x = fold(delta.x, length.x);
    if (periodic[1]) delta.y = fold(delta.y, length.y);
    if (periodic[2]) delta.z = fold(delta.z, length.z);
    return delta;
  }
};

/// An axis-aligned box; `p` directions wrap, `f` directions are fixed (leaving is an error).
struct Domain {
  bool created = false;
  int ntypes = 0;
  Vec3 lo, hi;
  std::array<bool, 3> periodic{false, false, false};

  [[nodiscard]] double length(int d) const { return hi[d] - lo[d]; }
  [[nodiscard]] double volume() const { return length(0) * length(1) * length(2); }
  [[nodiscard]] bool inside(const Vec3& p) const {
    for (int d = 0; d < 3; ++d)
      if (p[d] < lo[d] || p[d] >= hi[d]) return false;
    return true;
  }

  /// The minimum image as a value (for loops).
  [[nodiscard]] MinimumImage image() const { return {periodic, Vec3{hi.x - lo.x, hi.y - lo.y, hi.z - lo.z}}; }
  /// The minimum-image displacement for `delta` = b - a.
  [[nodiscard]] Vec3 minimum_image(Vec3 delta) const { return image()(delta); }

  /// Wraps a position back into the box along periodic directions.
  void wrap(Vec3& p) const {
    if (periodic[0]) wrap_axis(p.x, lo.x, hi.x);
    if (periodic[1]) wrap_axis(p.y, lo.y, hi.y);
    if (periodic[2]) wrap_axis(p.z, lo.z, hi.z);
  }
  /// wrap_axis for a coordinate at most about one box length out, by selections (for loops
  /// over particles): c - l at or above hi, c + l below lo. Where that does not land in [lo,
  /// hi), c is returned as it was (for wrap_axis) and `outside` is set; where it does, the
  /// result is wrap_axis's to the bit.
  static double wrap_axis_once(double c, double lo, double hi, bool& outside) {
    const double l = hi - lo;
    double wrapped = c >= hi ? c - l : c;
    wrapped = wrapped < lo ? wrapped + l : wrapped;
    const bool landed = wrapped >= lo && wrapped < hi;
    outside |= !landed;
    return landed ? wrapped : c;
  }
  /// One coordinate brought into [lo, hi) by whole box lengths, one at a time. A coordinate
  /// that is not finite is left as it is (the run's particle check reports it), and one more
  /// than 16 box lengths out (a blown-up particle) is folded by fmod instead of a long loop.
  static void wrap_axis(double& c, double lo, double hi) {
    const double l = hi - lo;
    if (!std::isfinite(c)) return;
    if (std::fabs(c - lo) > 16.0 * l) {
      c = lo + std::fmod(c - lo, l);
      if (c < lo) c += l;
      if (c >= hi) c = lo;
      return;
    }
    while (c >= hi) c -= l;
    while (c < lo) c += l;
  }
};

/// What follows the drift of a step on every particle, before the forces: positions wrapped
/// into the periodic directions (the bits of Domain::wrap) and, when `check`, whether one moved
/// more than sqrt(limit2) from its position at the last neighbour build (minimum image), the
/// run loop's test for a rebuild. The last integrator of a step does it on each piece of its
/// particles right after drifting them, while they are in cache (Fix::initial_integrate_then);
/// without one the run loop does it in a pass of its own.
struct DriftFollowUp {
  Vec3 lo, hi;
  MinimumImage image;
  const Vec3* built = nullptr;  ///< positions at the last build (read only when `check`)
  double limit2 = 0.0;
  bool check = false;
  std::atomic<bool> moved{false};  ///< set when a particle moved past the limit (or is NaN)

  /// On the particles [begin, end) of x (any thread, any split).
  void apply(Vec3* x, std::ptrdiff_t begin, std::ptrdiff_t end) {
    const int pattern =
        (image.periodic[0] ? 1 : 0) | (image.periodic[1] ? 2 : 0) | (image.periodic[2] ? 4 : 0);
    using Yes = std::true_type;
    using No = std::false_type;
    switch (pattern) {
      case 0: return apply_in<No, No, No>(x, begin, end);
      case 1: return apply_in<Yes, No, No>(x, begin, end);
      case 2: return apply_in<No, Yes, No>(x, begin, end);
      case 3: return apply_in<Yes, Yes, No>(x, begin, end);
      case 4: return apply_in<No, No, Yes>(x, begin, end);
      case 5: return apply_in<Yes, No, Yes>(x, begin, end);
      case 6: return apply_in<No, Yes, Yes>(x, begin, end);
      default: return apply_in<Yes, Yes, Yes>(x, begin, end);
    }
  }

 private:
  /// apply() with the periodic directions known at compile time (one loop per pattern).
  template <class PX, class PY, class PZ>
  void apply_in(Vec3* __restrict x, std::ptrdiff_t begin, std::ptrdiff_t end) {
    // The box by value: nothing stored through x can change it.
    const Vec3 box_lo = lo, box_hi = hi, length = image.length;
    bool outside = false;
    if constexpr (PX::value || PY::value || PZ::value) {
      for (std::ptrdiff_t i = begin; i < end; ++i) {
        if constexpr (PX::value) x[i].x = Domain::wrap_axis_once(x[i].x, box_lo.x, box_hi.x, outside);
        if constexpr (PY::value) x[i].y = Domain::wrap_axis_once(x[i].y, box_lo.y, box_hi.y, outside);
        if constexpr (PZ::value) x[i].z = Domain::wrap_axis_once(x[i].z, box_lo.z, box_hi.z, outside);
      }
      if (outside)  // a particle more than a box length out: the loops of Domain::wrap_axis
        for (std::ptrdiff_t i = begin; i < end; ++i) {
          if constexpr (PX::value) Domain::wrap_axis(x[i].x, box_lo.x, box_hi.x);
          if constexpr (PY::value) Domain::wrap_axis(x[i].y, box_lo.y, box_hi.y);
          if constexpr (PZ::value) Domain::wrap_axis(x[i].z, box_lo.z, box_hi.z);
        }
    }
    if (!check) return;
    const Vec3* __restrict at_build = built;
    const double limit = limit2;
    unsigned far = 0;
    for (std::ptrdiff_t i = begin; i < end; ++i) {
      double dx = x[i].x - at_build[i].x, dy = x[i].y - at_build[i].y, dz = x[i].z - at_build[i].z;
      if constexpr (PX::value) dx = MinimumImage::folded_magnitude(dx, length.x);
      if constexpr (PY::value) dy = MinimumImage::folded_magnitude(dy, length.y);
      if constexpr (PZ::value) dz = MinimumImage::folded_magnitude(dz, length.z);
      // "!(d2 <= limit)" is also true for NaN: a blown-up particle forces a rebuild.
      far |= static_cast<unsigned>(!(dx * dx + dy * dy + dz * dz <= limit));
    }
    if (far != 0) moved.store(true, std::memory_order_relaxed);
  }
};

}  // namespace talus
