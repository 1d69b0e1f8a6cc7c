/// \brief The simulation box: bounds, periodic flags (`boundary`), number of material types
/// (`create_box`). Distances across periodic directions use the minimum image.
#pragma once

#include <array>
#include <cmath>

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

  /// The minimum-image displacement for `delta` = b - a.
  [[nodiscard]] Vec3 minimum_image(Vec3 delta) const {
    if (periodic[0]) delta.x = MinimumImage::fold(delta.x, hi.x - lo.x);
    if (periodic[1]) delta.y = MinimumImage::fold(delta.y, hi.y - lo.y);
    if (periodic[2]) delta.z = MinimumImage::fold(delta.z, hi.z - lo.z);
    return delta;
  }
  /// The minimum image as a value (for loops).
  [[nodiscard]] MinimumImage image() const { return {periodic, Vec3{hi.x - lo.x, hi.y - lo.y, hi.z - lo.z}}; }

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

}  // namespace talus
