/// \brief Geometric regions (`region` command): block, sphere, cylinder, union, intersect, each
/// with `side in|out`. Regions answer "is this point inside" and, for placing particles, "is
/// this whole sphere inside" through a signed distance (negative inside the shape).
#pragma once

#include <limits>
#include <memory>
#include <string>

#include "core/vec3.h"

namespace talus {

/// An axis-aligned bounding box; components may be infinite.
struct Bounds {
  Vec3 lo{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()};
  Vec3 hi{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
};

/// Base of every region style. Not used per contact, so virtual calls are fine here.
class Region {
 public:
  virtual ~Region() = default;

  /// Signed distance from `p` to the surface of the shape: < 0 inside, > 0 outside. Exact for
  /// spheres and planes, a lower bound in magnitude elsewhere (good enough for "fully inside").
  [[nodiscard]] virtual double shape_distance(const Vec3& p) const = 0;
  /// Bounding box of the shape (before `side`).
  [[nodiscard]] virtual Bounds shape_bounds() const = 0;

  /// Signed distance to the region after `side`: negative in the region.
  [[nodiscard]] double distance(const Vec3& p) const {
    return outside_ ? -shape_distance(p) : shape_distance(p);
  }
  [[nodiscard]] bool contains(const Vec3& p) const { return distance(p) <= 0.0; }
  /// True when a sphere of radius r centred at p lies wholly in the region.
  [[nodiscard]] bool contains_sphere(const Vec3& p, double r) const { return distance(p) <= -r; }
  /// Bounding box of the region (infinite for side out).
  [[nodiscard]] Bounds bounds() const { return outside_ ? Bounds{} : shape_bounds(); }

  void set_outside(bool outside) { outside_ = outside; }
  [[nodiscard]] bool outside() const { return outside_; }

 private:
  bool outside_ = false;
};

}  // namespace talus
