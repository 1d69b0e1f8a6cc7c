#include "compute/collapse_frame.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>

#include "core/error.h"
#include "core/parallel.h"
#include "core/simulation.h"
#include "core/strings.h"

namespace talus {
namespace {

int parse_axis(const std::string& word, const std::string& what) {
  if (word == "x") return 0;
  if (word == "y") return 1;
  if (word == "z") return 2;
  throw ScriptError(what + " must be x, y or z, got '" + word + "'");
}

}  // namespace

void CollapseFrame::require_initial(const std::string& what) const {
  if (!has_initial()) throw ScriptError(what + " needs the initial column: keyword 'initial L H'");
}

void parse_frame_keyword(const std::string& keyword, Arguments& args, CollapseFrame& frame,
                         FrameKeywords& given) {
  if (keyword == "direction") {
    std::string word = args.word("spreading direction (x, -x, y, -y, z or -z)");
    frame.sign = 1.0;
    if (!word.empty() && (word[0] == '-' || word[0] == '+')) {
      frame.sign = word[0] == '-' ? -1.0 : 1.0;
      word = word.substr(1);
    }
    frame.direction = parse_axis(word, "spreading direction");
  } else if (keyword == "vertical") {
    frame.vertical = parse_axis(args.word("vertical axis"), "vertical axis");
    given.vertical = true;
  } else if (keyword == "origin") {
    frame.origin = args.number("origin of the spreading direction");
  } else if (keyword == "base") {
    frame.base = args.number("base height");
    given.base = true;
  } else if (keyword == "gap") {
    frame.gap = args.number_in("cluster gap", 0.0, HUGE_VAL);
    given.gap = true;
  } else if (keyword == "initial") {
    frame.initial_length = args.positive("initial column length l_i");
    frame.initial_height = args.positive("initial column height h_i");
  } else if (keyword == "gravity") {
    frame.gravity = args.positive("gravitational acceleration g");
    given.gravity = true;
  } else if (keyword == "fluid_density") {
    frame.fluid_density = args.number_in("fluid density", 0.0, HUGE_VAL);
  } else {
    throw std::logic_error("not a frame keyword: " + keyword);
  }
}

void resolve_frame(CollapseFrame& frame, const FrameKeywords& given, const Simulation& sim,
                   unsigned group_bit, const std::string& group) {
  const Fix* gravity_fix = nullptr;
  for (const auto& fix : sim.fixes)
    if (fix->gravity()) gravity_fix = fix.get();
  if (!given.gravity) {
    if (gravity_fix == nullptr)
      throw ScriptError("no fix gravity is defined: define it first or give the keyword 'gravity G'");
    frame.gravity = norm(*gravity_fix->gravity());
  }
  if (gravity_fix != nullptr) {
    const Vec3 g = *gravity_fix->gravity();
    if (!given.vertical) {
      frame.vertical = 0;
      for (int d = 1; d < 3; ++d)
        if (std::fabs(g[d]) > std::fabs(g[frame.vertical])) frame.vertical = d;
    }
    frame.up = g[frame.vertical] > 0.0 ? -1.0 : 1.0;
    frame.down = (1.0 / norm(g)) * g;
  } else {
    frame.down = Vec3{};
    frame.down[frame.vertical] = -frame.up;
  }
  if (frame.vertical == frame.direction)
    throw ScriptError("the spreading direction and the vertical axis must differ (both are " +
                      std::string(1, char('x' + frame.vertical)) + ")");
  if (!given.base)
    frame.base = frame.up > 0.0 ? sim.domain.lo[frame.vertical] : sim.domain.hi[frame.vertical];
  const ParticleStore& p = sim.particles;
  double diameters = 0.0, mass = 0.0, volume = 0.0;
  long long count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p.mask[i] & group_bit)) continue;
    diameters += 2.0 * p.radius[i];
    mass += p.mass[i];
    volume += 4.0 / 3.0 * std::numbers::pi * p.radius[i] * p.radius[i] * p.radius[i];
    ++count;
  }
  if (count == 0)
    throw ScriptError("group '" + group + "' has no particles (define the compute after creating them)");
  frame.mean_diameter = diameters / static_cast<double>(count);
  frame.particle_density = mass / volume;
  if (!given.gap) frame.gap = frame.mean_diameter;
  if (frame.fluid_density >= frame.particle_density)
    throw ScriptError("fluid density " + format_default(frame.fluid_density) +
                      " kg/m^3 is not below the particle density " + format_default(frame.particle_density) +
                      " kg/m^3 (no reduced gravity)");
}

namespace {

/// Disjoint sets with path halving and union by size.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  std::uint32_t find(std::uint32_t a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }
  [[nodiscard]] std::uint32_t size(std::uint32_t root) const { return size_[root]; }

 private:
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> size_;
};

}  // namespace

std::vector<std::uint8_t> main_cluster(const Simulation& sim, unsigned group_bit, double gap) {
  const ParticleStore& p = sim.particles;
  const Domain& domain = sim.domain;
  std::vector<std::uint32_t> members;
  double r_max = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p.mask[i] & group_bit)) continue;
    members.push_back(static_cast<std::uint32_t>(i));
    r_max = std::max(r_max, p.radius[i]);
  }
  std::vector<std::uint8_t> result(p.size(), 0);
  if (members.empty()) return result;
  // Cells no smaller than the largest link distance, so links only join neighbouring cells;
  // made coarser when the box would need far more cells than there are particles.
  double cell = 2.0 * r_max + gap;
  std::array<long long, 3> cells{};
  for (;;) {
    double total = 1.0;  // in double: the product of three large counts must not overflow
    for (int d = 0; d < 3; ++d) {
      cells[d] = static_cast<long long>(std::clamp(std::floor(domain.length(d) / cell), 1.0, 1e6));
      total *= static_cast<double>(cells[d]);
    }
    if (total <= 8.0 * static_cast<double>(members.size()) + 1000.0) break;
    cell *= 2.0;
  }
  auto cell_coordinate = [&](const Vec3& x, int d) {
    const long long c =
        static_cast<long long>(std::floor((x[d] - domain.lo[d]) / domain.length(d) * cells[d]));
    return std::clamp(c, 0LL, cells[d] - 1);
  };
  const auto cell_count = static_cast<std::size_t>(cells[0] * cells[1] * cells[2]);
  // Cells numbered x-major, so that a slab of x layers is one range of cells, and of particles.
  auto cell_index = [&](long long cx, long long cy, long long cz) {
    return static_cast<std::size_t>((cx * cells[1] + cy) * cells[2] + cz);
  };
  // The members sorted by cell (a counting sort), with their positions and radii in that order,
  // so that a cell's particles lie together in memory.
  const std::size_t count = members.size();
  std::vector<std::uint32_t> cell_of(count), cell_start(cell_count + 1, 0);
  for (std::size_t m = 0; m < count; ++m) {
    const Vec3& x = p.x[members[m]];
    cell_of[m] = static_cast<std::uint32_t>(
        cell_index(cell_coordinate(x, 0), cell_coordinate(x, 1), cell_coordinate(x, 2)));
    ++cell_start[cell_of[m] + 1];
  }
  for (std::size_t c = 0; c < cell_count; ++c) cell_start[c + 1] += cell_start[c];
  std::vector<std::uint32_t> sorted(count);
  std::vector<Vec3> position(count);
  std::vector<double> radius(count);
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t m = 0; m < count; ++m) {
      const std::uint32_t s = fill[cell_of[m]]++;
      sorted[s] = members[m];
      position[s] = p.x[members[m]];
      radius[s] = p.radius[members[m]];
    }
  }
  // Linked when the surface gap is below `gap`: |x_a - x_b| < r_a + r_b + gap (minimum image).
  DisjointSets sets(count);
  const MinimumImage image = domain.image();
  // The links of particles [a_begin, a_end) to those of cell `neighbour`; with `after`, only
  // to those after them in sorted order (within one cell, or a cell visited from both sides).
  auto link_cells = [&](std::uint32_t a_begin, std::uint32_t a_end, std::size_t neighbour, bool after) {
    const std::uint32_t b_end = cell_start[neighbour + 1];
    for (std::uint32_t a = a_begin; a < a_end; ++a) {
      const Vec3 xa = position[a];
      const double ra = radius[a];
      std::uint32_t root = sets.find(a);
      for (std::uint32_t b = after ? std::max(a + 1, cell_start[neighbour]) : cell_start[neighbour];
           b < b_end; ++b) {
        if (sets.find(b) == root) continue;  // joined already: the distance cannot change that
        const double reach = ra + radius[b] + gap;
        if (norm2(image(xa - position[b])) < reach * reach) {
          sets.unite(a, b);
          root = sets.find(a);
        }
      }
    }
  };
  // Each pair of cells once: a cell with itself and with the 13 neighbours after it in
  // (x, y, z) order. Along a periodic axis of fewer than three cells the neighbours would
  // repeat; there only the offsets that reach distinct cells (0 for one cell, 0 and 1 for two)
  // are taken, every neighbouring cell is visited from both sides, and each particle pair from
  // its first member (in sorted order) only.
  bool repeats = false;
  std::array<std::vector<int>, 3> offsets;
  for (int d = 0; d < 3; ++d) {
    const bool few = domain.periodic[d] && cells[d] < 3;
    repeats = repeats || few;
    offsets[d] = !few            ? std::vector<int>{-1, 0, 1}
                 : cells[d] == 1 ? std::vector<int>{0}
                                 : std::vector<int>{0, 1};
  }
  // The links of the cells in x layers [x_begin, x_end): with `across` false, those to cells in
  // the same layers, else those to cells outside them. The disjoint sets of particles in
  // different slabs share no element, so slabs can be linked at once on several threads.
  auto link_slab = [&](long long x_begin, long long x_end, bool across) {
    for (long long cx = x_begin; cx < x_end; ++cx)
      for (long long cy = 0; cy < cells[1]; ++cy)
        for (long long cz = 0; cz < cells[2]; ++cz) {
          const std::size_t c = cell_index(cx, cy, cz);
          const std::uint32_t c_begin = cell_start[c], c_end = cell_start[c + 1];
          if (c_begin == c_end) continue;
          if (!repeats && !across) link_cells(c_begin, c_end, c, true);
          for (const int dx : offsets[0])
            for (const int dy : offsets[1])
              for (const int dz : offsets[2]) {
                const bool forward = dx > 0 || (dx == 0 && (dy > 0 || (dy == 0 && dz > 0)));
                if (!repeats && !forward) continue;
                long long n[3] = {cx + dx, cy + dy, cz + dz};
                bool inside = true;
                for (int d = 0; d < 3; ++d) {
                  if (n[d] >= 0 && n[d] < cells[d]) continue;
                  if (domain.periodic[d])
                    n[d] = (n[d] + cells[d]) % cells[d];
                  else
                    inside = false;
                }
                if (!inside) continue;
                if ((n[0] >= x_begin && n[0] < x_end) == across) continue;
                link_cells(c_begin, c_end, cell_index(n[0], n[1], n[2]), repeats);
              }
        }
  };
  // Slabs of x layers with about as many particles each on the team's threads, then the links
  // between slabs on this one.
  const int threads = team_threads(static_cast<std::ptrdiff_t>(count), kParallelMinimum);
  if (threads > 1) {
    std::vector<long long> slab_start(static_cast<std::size_t>(threads) + 1, cells[0]);
    slab_start[0] = 0;
    for (int t = 1; t < threads; ++t) {
      const std::size_t target = count * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
      long long layer = slab_start[static_cast<std::size_t>(t) - 1];
      while (layer < cells[0] && cell_start[cell_index(layer, 0, 0)] < target) ++layer;
      slab_start[static_cast<std::size_t>(t)] = layer;
    }
    ThreadTeam::instance().run(threads, [&](const TeamMember& member) {
      const auto t = static_cast<std::size_t>(member.thread());
      link_slab(slab_start[t], slab_start[t + 1], false);
    });
    for (std::size_t t = 0; t < static_cast<std::size_t>(threads); ++t)
      link_slab(slab_start[t], slab_start[t + 1], true);
  } else {
    link_slab(0, cells[0], false);
  }
  std::uint32_t best_root = 0;
  long long best_size = -1;
  ParticleStore::Id best_id = 0;
  std::vector<ParticleStore::Id> lowest_id(count, 0);
  std::vector<std::uint8_t> seen(count, 0);
  for (std::size_t m = 0; m < count; ++m) {
    const std::uint32_t root = sets.find(static_cast<std::uint32_t>(m));
    const ParticleStore::Id id = p.id[sorted[m]];
    if (!seen[root] || id < lowest_id[root]) lowest_id[root] = id;
    seen[root] = 1;
  }
  for (std::size_t m = 0; m < count; ++m) {
    const std::uint32_t root = sets.find(static_cast<std::uint32_t>(m));
    if (root != m) continue;
    const long long size = sets.size(root);
    if (size > best_size || (size == best_size && lowest_id[root] < best_id)) {
      best_root = root;
      best_size = size;
      best_id = lowest_id[root];
    }
  }
  for (std::size_t m = 0; m < count; ++m)
    if (sets.find(static_cast<std::uint32_t>(m)) == best_root) result[sorted[m]] = 1;
  return result;
}

double sphere_slab_volume(double centre, double radius, double lo, double hi) {
  const double a = std::max(lo, centre - radius) - centre;
  const double b = std::min(hi, centre + radius) - centre;
  if (b <= a) return 0.0;
  return std::numbers::pi * (radius * radius * (b - a) - (b * b * b - a * a * a) / 3.0);
}

void StoppageDetector::add(double time, double front) {
  if (state_.stopped) return;
  if (!state_.have_anchor || std::fabs(front - state_.anchor_front) > tolerance_) {
    state_.have_anchor = 1;
    state_.anchor_time = time;
    state_.anchor_front = front;
    return;
  }
  if (time - state_.anchor_time >= window_) state_.stopped = 1;
}

double leading_edge(const Simulation& sim, const CollapseFrame& frame,
                    const std::vector<std::uint8_t>& members) {
  const ParticleStore& p = sim.particles;
  double front = 0.0;
  bool any = false;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!members[i]) continue;
    const double edge = frame.along(p.x[i][frame.direction]) + p.radius[i];
    front = any ? std::max(front, edge) : edge;
    any = true;
  }
  return front;
}

}  // namespace talus
