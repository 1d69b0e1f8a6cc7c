#include "particles/create_particles.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "core/error.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "particles/random.h"
#include "script/interpreter.h"

namespace talus {

double DiameterDistribution::max() const {
  switch (kind) {
    case Kind::Constant: return a;
    case Kind::Gaussian: return a + 3.0 * b;
    case Kind::Uniform: return b;
  }
  return a;
}

double DiameterDistribution::sample(RandomStream& random) const {
  switch (kind) {
    case Kind::Constant: return a;
    case Kind::Gaussian: {
      // Normal(mean, sigma) truncated to [mean - 3 sigma, mean + 3 sigma] by rejection.
      while (true) {
        const double z = random.normal();
        if (std::fabs(z) <= 3.0) return a + b * z;
      }
    }
    case Kind::Uniform: return random.uniform(a, b);
  }
  return a;
}

namespace {

/// Spheres already placed (existing particles and new ones), hashed on a grid of cells at least
/// one largest diameter wide, for overlap tests with the minimum image in periodic directions.
class OverlapGrid {
 public:
  OverlapGrid(const Domain& domain, double cell) : domain_(domain) {
    for (int d = 0; d < 3; ++d) {
      bins_[d] = std::max(1, static_cast<int>(std::min(2.0e3, std::floor(domain.length(d) / cell))));
      size_[d] = domain.length(d) / bins_[d];
    }
  }

  void add(const Vec3& x, double r) {
    centres_.push_back(x);
    radii_.push_back(r);
    cells_[key(x)].push_back(static_cast<std::uint32_t>(centres_.size() - 1));
  }

  /// True when a sphere (x, r) touches none of the stored spheres.
  [[nodiscard]] bool free(const Vec3& x, double r) const {
    int c[3];
    for (int d = 0; d < 3; ++d) c[d] = coordinate(x, d);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          int n[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
          bool valid = true;
          for (int d = 0; d < 3; ++d) {
            if (domain_.periodic[d])
              n[d] = (n[d] % bins_[d] + bins_[d]) % bins_[d];
            else if (n[d] < 0 || n[d] >= bins_[d])
              valid = false;
          }
          if (!valid) continue;
          const auto it = cells_.find(pack(n));
          if (it == cells_.end()) continue;
          for (std::uint32_t k : it->second) {
            const double reach = r + radii_[k];
            if (norm2(domain_.minimum_image(x - centres_[k])) < reach * reach) return false;
          }
        }
    return true;
  }

 private:
  int coordinate(const Vec3& x, int d) const {
    return std::clamp(static_cast<int>(std::floor((x[d] - domain_.lo[d]) / size_[d])), 0, bins_[d] - 1);
  }
  static std::int64_t pack(const int n[3]) {
    return (static_cast<std::int64_t>(n[2]) * 4096 + n[1]) * 4096 + n[0];
  }
  std::int64_t key(const Vec3& x) const {
    const int n[3] = {coordinate(x, 0), coordinate(x, 1), coordinate(x, 2)};
    return pack(n);
  }
  const Domain& domain_;
  int bins_[3];
  double size_[3];
  std::vector<Vec3> centres_;
  std::vector<double> radii_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells_;
};

/// The region's bounding box clipped to the simulation box.
Bounds placement_bounds(const Region& region, const Domain& domain) {
  Bounds b = region.bounds();
  for (int d = 0; d < 3; ++d) {
    b.lo[d] = std::max(b.lo[d], domain.lo[d]);
    b.hi[d] = std::min(b.hi[d], domain.hi[d]);
  }
  return b;
}

/// True when a sphere at x of radius r may be placed: wholly in the region and, along fixed
/// boundaries, wholly in the box.
bool admissible(const Region& region, const Domain& domain, const Vec3& x, double r) {
  if (!region.contains_sphere(x, r)) return false;
  for (int d = 0; d < 3; ++d)
    if (!domain.periodic[d] && (x[d] - r < domain.lo[d] || x[d] + r > domain.hi[d])) return false;
  return domain.inside(x);
}

/// Volume of the region within the box, by a regular grid of sample points (exact for boxes
/// aligned with the grid, within 1 % otherwise).
double region_volume(const Region& region, const Domain& domain) {
  const Bounds b = placement_bounds(region, domain);
  constexpr int kSamples = 96;
  long long inside = 0;
  for (int k = 0; k < kSamples; ++k)
    for (int j = 0; j < kSamples; ++j)
      for (int i = 0; i < kSamples; ++i) {
        const Vec3 x{b.lo.x + (i + 0.5) * (b.hi.x - b.lo.x) / kSamples,
                     b.lo.y + (j + 0.5) * (b.hi.y - b.lo.y) / kSamples,
                     b.lo.z + (k + 0.5) * (b.hi.z - b.lo.z) / kSamples};
        if (region.contains(x)) ++inside;
      }
  return (b.hi.x - b.lo.x) * (b.hi.y - b.lo.y) * (b.hi.z - b.lo.z) * static_cast<double>(inside) /
         (static_cast<double>(kSamples) * kSamples * kSamples);
}

DiameterDistribution read_distribution(Arguments& args) {
  DiameterDistribution dist;
  const std::string kind = args.keyword("diameter distribution", {"constant", "gaussian", "uniform"});
  if (kind == "constant") {
    dist.a = args.positive("diameter");
  } else if (kind == "gaussian") {
    dist.kind = DiameterDistribution::Kind::Gaussian;
    dist.a = args.positive("gaussian mean diameter");
    dist.b = args.positive("gaussian standard deviation");
    if (dist.a - 3.0 * dist.b <= 0.0)
      throw ScriptError(
          "gaussian diameter: mean - 3 sigma must be > 0 (the distribution is truncated at 3 sigma), got " +
          format_default(dist.a - 3.0 * dist.b));
  } else {
    dist.kind = DiameterDistribution::Kind::Uniform;
    dist.a = args.positive("uniform minimum diameter");
    dist.b = args.positive("uniform maximum diameter");
    if (dist.b < dist.a) throw ScriptError("uniform diameter: DMAX must be >= DMIN");
  }
  return dist;
}

/// The smallest diameter a distribution can produce.
double smallest_diameter(const DiameterDistribution& dist) {
  switch (dist.kind) {
    case DiameterDistribution::Kind::Constant: return dist.a;
    case DiameterDistribution::Kind::Gaussian: return dist.a - 3.0 * dist.b;
    case DiameterDistribution::Kind::Uniform: return dist.a;
  }
  return dist.a;
}

/// `create_particles TYPE random N SEED REGION [...]`, `create_particles TYPE pack REGION
/// volume_fraction PHI SEED [...]`, `create_particles TYPE lattice REGION [...]`; options
/// `diameter constant D|gaussian MEAN SIGMA|uniform DMIN DMAX`, `density RHO`, `attempts K`.
void create_particles(Interpreter& in, Arguments& args) {
  Simulation& sim = in.simulation();
  sim.require_box("create_particles");
  const int type = static_cast<int>(args.integer_at_least("particle type", 1));
  if (type > sim.domain.ntypes)
    throw ScriptError("particle type " + std::to_string(type) + " is out of range 1.." +
                      std::to_string(sim.domain.ntypes));
  const std::string mode = args.keyword("create_particles mode", {"random", "pack", "lattice", "single"});
  long long count = 0;
  double fraction = 0.0;
  std::uint64_t seed = 1;
  std::string region_id;
  if (mode == "random") {
    count = args.integer_at_least("number of particles N", 0);
    seed = static_cast<std::uint64_t>(args.integer_at_least("random seed", 1));
    region_id = args.word("region ID");
  } else if (mode == "pack") {
    region_id = args.word("region ID");
    args.keyword("pack keyword", {"volume_fraction"});
    fraction = args.number_in("volume fraction", 0.0, 0.74);
    seed = static_cast<std::uint64_t>(args.integer_at_least("random seed", 1));
  } else if (mode == "lattice") {
    region_id = args.word("region ID");
  }
  Vec3 single_position;
  if (mode == "single") single_position = Vec3{args.number("x"), args.number("y"), args.number("z")};
  DiameterDistribution dist;
  dist.a = 1.0e-3;
  double density = 2500.0;
  long long attempts = 1000;
  while (!args.done()) {
    const std::string keyword = args.keyword("create_particles keyword", {"diameter", "density", "attempts"});
    if (keyword == "diameter")
      dist = read_distribution(args);
    else if (keyword == "density")
      density = args.positive("density");
    else
      attempts = args.integer_at_least("attempts per particle", 1);
  }
  if (mode == "single") {
    // One particle at a given point (as LAMMPS create_atoms single): an overlap is allowed,
    // with a warning, so that a contact can be set up on purpose.
    if (dist.kind != DiameterDistribution::Kind::Constant)
      throw ScriptError("single needs a constant diameter");
    const double r = 0.5 * dist.a;
    ParticleStore& particles = sim.particles;
    if (!sim.domain.inside(single_position)) throw ScriptError("single: the point lies outside the box");
    for (int d = 0; d < 3; ++d)
      if (!sim.domain.periodic[d] &&
          (single_position[d] - r < sim.domain.lo[d] || single_position[d] + r > sim.domain.hi[d]))
        throw ScriptError(std::string("single: the particle crosses the fixed ") + char('x' + d) +
                          " boundary");
    for (std::size_t i = 0; i < particles.size(); ++i) {
      const double reach = r + particles.radius[i];
      if (norm2(sim.domain.minimum_image(single_position - particles.x[i])) < reach * reach) {
        in.output().warning("create_particles single: the new particle overlaps particle " +
                            std::to_string(particles.id[i]));
        break;
      }
    }
    const auto id = particles.max_id() + 1;
    particles.add(id, type, dist.a, density, single_position);
    in.output().print("Created particle " + std::to_string(id) + " of type " + std::to_string(type) + "\n");
    return;
  }
  if (in.safe_mode() && (count > 20000 || smallest_diameter(dist) < 1e-5))
    throw ScriptError("more than 2e4 particles or diameters below 10 um are not allowed in safe mode");
  const auto region_it = sim.regions.find(region_id);
  if (region_it == sim.regions.end()) throw ScriptError("region '" + region_id + "' does not exist");
  const Region& region = *region_it->second;
  const Domain& domain = sim.domain;
  ParticleStore& particles = sim.particles;

  double d_max = dist.max();
  for (double r : particles.radius) d_max = std::max(d_max, 2.0 * r);
  OverlapGrid grid(domain, d_max);
  for (std::size_t i = 0; i < particles.size(); ++i) grid.add(particles.x[i], particles.radius[i]);
  const Bounds bounds = placement_bounds(region, domain);
  for (int d = 0; d < 3; ++d)
    if (!(bounds.hi[d] > bounds.lo[d]))
      throw ScriptError("region '" + region_id + "' does not overlap the box");
  ParticleStore::Id next_id = particles.max_id() + 1;
  const std::size_t before = particles.size();

  auto place_random = [&](RandomStream& random, double diameter) {
    const double r = 0.5 * diameter;
    for (long long attempt = 0; attempt < attempts; ++attempt) {
      const Vec3 x{random.uniform(bounds.lo.x, bounds.hi.x), random.uniform(bounds.lo.y, bounds.hi.y),
                   random.uniform(bounds.lo.z, bounds.hi.z)};
      if (!admissible(region, domain, x, r) || !grid.free(x, r)) continue;
      grid.add(x, r);
      particles.add(next_id++, type, diameter, density, x);
      return true;
    }
    return false;
  };

  if (mode == "random") {
    RandomStream random(seed);
    for (long long k = 0; k < count; ++k) {
      if (!place_random(random, dist.sample(random)))
        throw ScriptError("placed only " + std::to_string(k) + " of " + std::to_string(count) +
                          " particles without overlap in region '" + region_id + "' (" +
                          std::to_string(attempts) +
                          " attempts each); use a larger region or fewer particles");
    }
  } else if (mode == "pack") {
    // Draw sizes until their volume reaches PHI times the region volume, place largest first.
    RandomStream random(seed);
    const double target = fraction * region_volume(region, domain);
    std::vector<double> diameters;
    double volume = 0.0;
    while (volume < target) {
      const double d = dist.sample(random);
      diameters.push_back(d);
      volume += std::numbers::pi / 6.0 * d * d * d;
      if (diameters.size() > (in.safe_mode() ? 20'000u : 50'000'000u))
        throw ScriptError("pack would create more than " +
                          std::string(in.safe_mode() ? "2e4 (safe mode)" : "5e7") + " particles");
    }
    std::sort(diameters.begin(), diameters.end(), std::greater<>());
    double placed_volume = 0.0;
    for (std::size_t k = 0; k < diameters.size(); ++k) {
      if (!place_random(random, diameters[k]))
        throw ScriptError("volume fraction " + format_default(fraction) + " cannot be reached in region '" +
                          region_id + "' by random placement: reached " +
                          format_default(placed_volume / (target / fraction)) + " after " +
                          std::to_string(k) +
                          " particles; random packing without overlap stops near 0.3, "
                          "so insert looser and let the particles settle under gravity");
      placed_volume += std::numbers::pi / 6.0 * diameters[k] * diameters[k] * diameters[k];
    }
  } else {
    // Close-packed lattice: hexagonal layers in the plane of the two widest directions of
    // the region, stacked ABC along the narrowest, nearest neighbours one diameter apart.
    if (dist.kind != DiameterDistribution::Kind::Constant)
      throw ScriptError("lattice needs a constant diameter");
    const double d = dist.a;
    int normal = 0;
    for (int k = 1; k < 3; ++k)
      if (bounds.hi[k] - bounds.lo[k] < bounds.hi[normal] - bounds.lo[normal]) normal = k;
    const int u = normal == 0 ? 1 : 0;
    const int w = normal == 2 ? 1 : 2;
    const double sites =
        (bounds.hi.x - bounds.lo.x) * (bounds.hi.y - bounds.lo.y) * (bounds.hi.z - bounds.lo.z) / (d * d * d);
    if (sites > (in.safe_mode() ? 2e4 : 5e7))
      throw ScriptError("lattice would create about " + format_default(std::round(sites)) +
                        " particles, more than " + (in.safe_mode() ? "2e4 (safe mode)" : "5e7"));
    const double row = d * std::sqrt(3.0) / 2.0;
    const double layer = d * std::sqrt(2.0 / 3.0);
    const double r = 0.5 * d;
    for (int k = 0;; ++k) {
      const double c = bounds.lo[normal] + r + k * layer;
      if (c + r > bounds.hi[normal] + 1e-12 * d) break;
      const double shift_u = (k % 3) * 0.5 * d, shift_w = (k % 3) * row / 3.0;
      for (int j = 0;; ++j) {
        const double pw = bounds.lo[w] + r + shift_w + j * row;
        if (pw + r > bounds.hi[w] + 1e-12 * d) break;
        for (int i = 0;; ++i) {
          const double pu = bounds.lo[u] + r + (j % 2) * 0.5 * d + shift_u + i * d;
          if (pu + r > bounds.hi[u] + 1e-12 * d) break;
          Vec3 x;
          x[normal] = c;
          x[u] = pu;
          x[w] = pw;
          if (!admissible(region, domain, x, r * (1.0 - 1e-12)) || !grid.free(x, r * (1.0 - 1e-9))) continue;
          grid.add(x, r);
          particles.add(next_id++, type, d, density, x);
        }
      }
    }
  }
  in.output().print("Created " + std::to_string(particles.size() - before) + " particles of type " +
                    std::to_string(type) + " in region " + region_id + "\n");
}

}  // namespace

void register_create_particles(Interpreter& interpreter) {
  interpreter.add_command("create_particles", create_particles);
}

}  // namespace talus
