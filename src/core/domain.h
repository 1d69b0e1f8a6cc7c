/// \brief The simulation box: bounds, periodic flags (`boundary`), number of material types
/// (`create_box`). Distances across periodic directions use the minimum image.
#pragma once

#include <array>

#include "core/vec3.h"

namespace talus {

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
    if (periodic[0]) delta.x = fold(delta.x, hi.x - lo.x);
    if (periodic[1]) delta.y = fold(delta.y, hi.y - lo.y);
    if (periodic[2]) delta.z = fold(delta.z, hi.z - lo.z);
    return delta;
  }

  /// One component of the minimum image: brings delta into [-l/2, l/2].
  static double fold(double delta, double l) {
    if (delta > 0.5 * l) return delta - l;
    if (delta < -0.5 * l) return delta + l;
    return delta;
  }

  /// Wraps a position back into the box along periodic directions.
  void wrap(Vec3& p) const {
    if (periodic[0]) wrap_axis(p.x, lo.x, hi.x);
    if (periodic[1]) wrap_axis(p.y, lo.y, hi.y);
    if (periodic[2]) wrap_axis(p.z, lo.z, hi.z);
  }
  /// One coordinate brought into [lo, hi) by whole box lengths.
  static void wrap_axis(double& c, double lo, double hi) {
    const double l = hi - lo;
    while (c >= hi) c -= l;
    while (c < lo) c += l;
  }
};

}  // namespace talus
