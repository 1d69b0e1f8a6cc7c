/// \brief The region styles (LAMMPS `region` syntax): block, sphere, cylinder, union, intersect.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/error.h"
#include "core/simulation.h"
#include "region/region_commands.h"

namespace talus {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Reads a bound that may be INF/-INF/EDGE (EDGE: the box face, so the box must exist).
double read_bound(Arguments& args, const std::string& what, const Domain& domain, int dim, bool upper) {
  const std::string word = args.peek();
  if (word == "INF" || word == "-INF" || word == "EDGE") {
    args.word(what);
    if (word == "EDGE") {
      if (!domain.created) throw ScriptError(what + " EDGE needs the box (create_box or read_data first)");
      return upper ? domain.hi[dim] : domain.lo[dim];
    }
    if (word == "INF") return upper ? kInf : -kInf;
    return -kInf;
  }
  return args.number(what);
}

/// `block xlo xhi ylo yhi zlo zhi`: signed distance to an axis-aligned box.
class BlockRegion : public Region {
 public:
  BlockRegion(Vec3 lo, Vec3 hi) : lo_(lo), hi_(hi) {}
  double shape_distance(const Vec3& p) const override {
    // Inside: minus the distance to the nearest face; outside: Euclidean distance to the box.
    double outside2 = 0.0;
    double inside = -kInf;
    for (int d = 0; d < 3; ++d) {
      const double below = lo_[d] - p[d];
      const double above = p[d] - hi_[d];
      const double gap = std::max(below, above);  // > 0 outside this slab
      if (gap > 0.0) outside2 += gap * gap;
      inside = std::max(inside, gap);
    }
    return outside2 > 0.0 ? std::sqrt(outside2) : inside;
  }
  Bounds shape_bounds() const override { return {lo_, hi_}; }

 private:
  Vec3 lo_, hi_;
};

/// `sphere x y z radius`.
class SphereRegion : public Region {
 public:
  SphereRegion(Vec3 centre, double radius) : centre_(centre), radius_(radius) {}
  double shape_distance(const Vec3& p) const override { return norm(p - centre_) - radius_; }
  Bounds shape_bounds() const override {
    const Vec3 r{radius_, radius_, radius_};
    return {centre_ - r, centre_ + r};
  }

 private:
  Vec3 centre_;
  double radius_;
};

/// `cylinder dim c1 c2 radius lo hi`: axis along dim; (c1, c2) are the axis coordinates in the
/// two other dimensions in x, y, z order (as in LAMMPS: dim y takes c1 = x, c2 = z).
class CylinderRegion : public Region {
 public:
  CylinderRegion(int axis, double c1, double c2, double radius, double lo, double hi)
      : axis_(axis),
        first_dim_(axis == 0 ? 1 : 0),
        second_dim_(axis == 2 ? 1 : 2),
        c1_(c1),
        c2_(c2),
        radius_(radius),
        lo_(lo),
        hi_(hi) {}
  double shape_distance(const Vec3& p) const override {
    const double radial = std::hypot(p[first_dim_] - c1_, p[second_dim_] - c2_) - radius_;
    const double axial = std::max(lo_ - p[axis_], p[axis_] - hi_);
    if (radial > 0.0 && axial > 0.0) return std::hypot(radial, axial);
    return std::max(radial, axial);
  }
  Bounds shape_bounds() const override {
    Bounds bounds;
    bounds.lo[axis_] = lo_;
    bounds.hi[axis_] = hi_;
    bounds.lo[first_dim_] = c1_ - radius_;
    bounds.hi[first_dim_] = c1_ + radius_;
    bounds.lo[second_dim_] = c2_ - radius_;
    bounds.hi[second_dim_] = c2_ + radius_;
    return bounds;
  }

 private:
  int axis_, first_dim_, second_dim_;
  double c1_, c2_, radius_, lo_, hi_;
};

/// `union N id1 id2 ...` and `intersect N id1 id2 ...`.
class CompoundRegion : public Region {
 public:
  CompoundRegion(std::vector<std::shared_ptr<const Region>> parts, bool is_union)
      : parts_(std::move(parts)), union_(is_union) {}
  double shape_distance(const Vec3& p) const override {
    double result = union_ ? kInf : -kInf;
    for (const auto& part : parts_)
      result = union_ ? std::min(result, part->distance(p)) : std::max(result, part->distance(p));
    return result;
  }
  Bounds shape_bounds() const override {
    Bounds result;
    if (union_) {
      result.lo = Vec3{kInf, kInf, kInf};
      result.hi = Vec3{-kInf, -kInf, -kInf};
    }
    for (const auto& part : parts_) {
      const Bounds b = part->bounds();
      for (int d = 0; d < 3; ++d) {
        result.lo[d] = union_ ? std::min(result.lo[d], b.lo[d]) : std::max(result.lo[d], b.lo[d]);
        result.hi[d] = union_ ? std::max(result.hi[d], b.hi[d]) : std::min(result.hi[d], b.hi[d]);
      }
    }
    return result;
  }

 private:
  std::vector<std::shared_ptr<const Region>> parts_;
  bool union_;
};

std::unique_ptr<Region> make_block(Arguments& args, const Simulation& sim) {
  Vec3 lo, hi;
  const char* names[] = {"xlo", "xhi", "ylo", "yhi", "zlo", "zhi"};
  for (int d = 0; d < 3; ++d) {
    lo[d] = read_bound(args, std::string("block ") + names[2 * d], sim.domain, d, false);
    hi[d] = read_bound(args, std::string("block ") + names[2 * d + 1], sim.domain, d, true);
    if (!(hi[d] > lo[d]))
      throw ScriptError(std::string("block ") + names[2 * d + 1] + " must be greater than " + names[2 * d]);
  }
  return std::make_unique<BlockRegion>(lo, hi);
}

std::unique_ptr<Region> make_sphere(Arguments& args, const Simulation&) {
  const double x = args.number("sphere centre x");
  const double y = args.number("sphere centre y");
  const double z = args.number("sphere centre z");
  const double radius = args.positive("sphere radius");
  return std::make_unique<SphereRegion>(Vec3{x, y, z}, radius);
}

std::unique_ptr<Region> make_cylinder(Arguments& args, const Simulation& sim) {
  const std::string dim = args.keyword("cylinder axis", {"x", "y", "z"});
  const int axis = dim[0] - 'x';
  const double c1 = args.number("cylinder c1");
  const double c2 = args.number("cylinder c2");
  const double radius = args.positive("cylinder radius");
  const double lo = read_bound(args, "cylinder lo", sim.domain, axis, false);
  const double hi = read_bound(args, "cylinder hi", sim.domain, axis, true);
  if (!(hi > lo)) throw ScriptError("cylinder hi must be greater than lo");
  return std::make_unique<CylinderRegion>(axis, c1, c2, radius, lo, hi);
}

std::unique_ptr<Region> make_compound(Arguments& args, const Simulation& sim, bool is_union) {
  const std::string style = is_union ? "union" : "intersect";
  const long long count = args.integer_at_least(style + " count N", 2);
  std::vector<std::shared_ptr<const Region>> parts;
  for (long long k = 0; k < count; ++k) {
    const std::string id = args.word(style + " region ID " + std::to_string(k + 1));
    const auto it = sim.regions.find(id);
    if (it == sim.regions.end())
      throw ScriptError(style + " refers to region '" + id + "', which does not exist");
    parts.push_back(it->second);
  }
  return std::make_unique<CompoundRegion>(std::move(parts), is_union);
}

}  // namespace

RegionRegistry make_region_registry() {
  RegionRegistry registry("region style");
  registry.add("block", make_block);
  registry.add("sphere", make_sphere);
  registry.add("cylinder", make_cylinder);
  registry.add("union",
               [](Arguments& args, const Simulation& sim) { return make_compound(args, sim, true); });
  registry.add("intersect",
               [](Arguments& args, const Simulation& sim) { return make_compound(args, sim, false); });
  return registry;
}

}  // namespace talus
