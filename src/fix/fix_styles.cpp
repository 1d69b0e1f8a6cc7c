/// \brief The basic fix styles: nve/sphere, gravity, freeze, viscous, and the LIGGGHTS material
/// definition property/global. Walls are in fix_wall_gran.cpp.
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "core/parallel.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "fix/fix.h"
#include "fix/fix_output.h"
#include "fix/fix_wall_gran.h"
#include "fluid/fix_fluid_couple.h"

namespace talus {
namespace {

/// Half a step of velocity Verlet for the items [begin, end) that are in the group `bit` and
/// not frozen: v += (dt/2) F/m, omega += (dt/2) T/I, and in the first half (Drift) then
/// x += dt v. Every item is written (the others get their own values back, selected without a
/// branch). The callers pass the moving ranges (NeighborList::for_moving), so the frozen test
/// matters only when the list was not built for these particles; the group test always does.
template <bool Drift>
void verlet_half(Vec3* __restrict x, Vec3* __restrict v, Vec3* __restrict omega, const Vec3* __restrict f,
                 const Vec3* __restrict torque, const double* __restrict inv_mass,
                 const double* __restrict inv_inertia, const unsigned* __restrict mask,
                 const std::uint8_t* __restrict frozen, unsigned bit, double half, double dt,
                 std::ptrdiff_t begin, std::ptrdiff_t end) {
  for (std::ptrdiff_t i = begin; i < end; ++i) {
    const bool active = (mask[i] & bit) != 0 && frozen[i] == 0;
    const Vec3 v_new = v[i] + (half * inv_mass[i]) * f[i];
    const Vec3 omega_new = omega[i] + (half * inv_inertia[i]) * torque[i];
    for (int d = 0; d < 3; ++d) {
      if constexpr (Drift) x[i][d] = active ? x[i][d] + dt * v_new[d] : x[i][d];
      v[i][d] = active ? v_new[d] : v[i][d];
      omega[i][d] = active ? omega_new[d] : omega[i][d];
    }
  }
}

/// Particles drifted before their follow-up runs on them (DriftFollowUp: while they are in cache).
constexpr std::ptrdiff_t kDriftPiece = 256;

/// A step's second half kick and the next step's first half kick and drift on [begin, end),
/// for a fix whose forces do not change between them: for each particle the operations of
/// verlet_half<false> then verlet_half<true>, in their order (the same bits), with its data
/// loaded and stored once. `end_of_step(i, v)` sees each particle's velocity between the two
/// (unless it is NoObserver). Not inlined: inlined into its caller, the __restrict of its
/// arrays was lost (7 % more instructions in the loop, callgrind).
struct NoObserver {};
template <class EndOfStep>
__attribute__((noinline)) void verlet_second_then_first(
    Vec3* __restrict x, Vec3* __restrict v, Vec3* __restrict omega, const Vec3* __restrict f,
    const Vec3* __restrict torque, const double* __restrict inv_mass, const double* __restrict inv_inertia,
    const unsigned* __restrict mask, const std::uint8_t* __restrict frozen, unsigned bit, double half,
    double dt, std::ptrdiff_t begin, std::ptrdiff_t end, EndOfStep&& end_of_step) {
  for (std::ptrdiff_t i = begin; i < end; ++i) {
    const bool active = (mask[i] & bit) != 0 && frozen[i] == 0;
    const Vec3 kick = (half * inv_mass[i]) * f[i];
    const Vec3 spin_kick = (half * inv_inertia[i]) * torque[i];
    if constexpr (!std::is_same_v<std::decay_t<EndOfStep>, NoObserver>)
      end_of_step(i, active ? v[i] + kick : v[i]);
    const Vec3 v_new = (v[i] + kick) + kick;
    const Vec3 omega_new = (omega[i] + spin_kick) + spin_kick;
    for (int d = 0; d < 3; ++d) {
      x[i][d] = active ? x[i][d] + dt * v_new[d] : x[i][d];
      v[i][d] = active ? v_new[d] : v[i][d];
      omega[i][d] = active ? omega_new[d] : omega[i][d];
    }
  }
}

/// `fix ID group nve/sphere`: velocity Verlet for translation and rotation of spheres,
///   v(t+dt/2) = v(t) + dt/2 F/m,  x(t+dt) = x(t) + dt v(t+dt/2),  w(t+dt/2) = w(t) + dt/2 T/I,
/// then after the forces at t+dt, v(t+dt) = v(t+dt/2) + dt/2 F/m (and likewise w).
class FixNveSphere : public Fix {
 public:
  explicit FixNveSphere(FixContext& c) : Fix(c.id, c.group, c.group_bit) {
    if (!c.args.done())
      throw ScriptError("nve/sphere takes no options here (update dipole and disc are not supported)");
  }
  const char* style() const override { return "nve/sphere"; }
  bool modifies_forces() const override { return false; }
  bool integrates() const override { return true; }

  void initial_integrate(Simulation& sim) override { drift(sim, nullptr); }
  bool initial_integrate_then(Simulation& sim, DriftFollowUp& follow_up) override {
    drift(sim, &follow_up);
    return true;
  }

  void final_integrate(Simulation& sim) override {
    const auto n = static_cast<std::ptrdiff_t>(sim.particles.size());
    parallel_region(n, kParallelMinimum, [&](const TeamMember& member) {
      const auto [begin, end] = sim.neighbors.particle_share(member.thread(), member.threads(), n);
      final_integrate_rows(sim, begin, end);
    });
  }
  bool acts_per_particle(const Simulation&) const override { return true; }
  void final_integrate_rows(Simulation& sim, std::ptrdiff_t begin, std::ptrdiff_t end) override {
    ParticleStore& p = sim.particles;
    const double half = 0.5 * sim.dt;
    const unsigned bit = group_bit();
    const auto n = static_cast<std::ptrdiff_t>(p.size());
    sim.neighbors.for_moving(begin, end, n, [&](std::ptrdiff_t lo, std::ptrdiff_t hi) {
      verlet_half<false>(p.x.data(), p.v.data(), p.omega.data(), p.f.data(), p.torque.data(),
                         p.inv_mass.data(), p.inv_inertia.data(), p.mask.data(), p.frozen.data(), bit, half,
                         sim.dt, lo, hi);
    });
  }
  bool fuses_steps() const override { return true; }
  bool tallies_kinetic() const override { return true; }
  void final_then_initial_rows(Simulation& sim, std::ptrdiff_t begin, std::ptrdiff_t end,
                               DriftFollowUp& follow_up, const std::vector<KineticTally*>& tallies) override {
    ParticleStore& p = sim.particles;
    const double half = 0.5 * sim.dt;
    const double dt = sim.dt;
    const unsigned bit = group_bit();
    const auto n = static_cast<std::ptrdiff_t>(p.size());
    // The tallies' blocks of these rows from +0; the particles left out below (frozen ones, at
    // rest) would add +0, which changes no sum that starts from +0.
    constexpr auto kBlock = static_cast<std::ptrdiff_t>(NeighborList::kRowAlignment);
    for (KineticTally* tally : tallies)
      for (std::ptrdiff_t block = begin / kBlock; block < (end + kBlock - 1) / kBlock; ++block)
        tally->blocks[static_cast<std::size_t>(block)] = {0.0, 0.0, 0.0};
    // The kinetic energy at the end of the step, 1/2 m u^2 along each tally's axes, with the
    // operations of compute energy's own sums.
    auto tally = [&](std::ptrdiff_t i, const Vec3& u) {
      const double half_mass = 0.5 * p.mass[i];
      for (KineticTally* t : tallies) {
        if (!(p.mask[i] & t->group_bit)) continue;
        std::array<double, 3>& block = t->blocks[static_cast<std::size_t>(i / kBlock)];
        block[0] += half_mass * u[t->axis_x] * u[t->axis_x];
        block[1] += half_mass * u[t->axis_y] * u[t->axis_y];
      }
    };
    sim.neighbors.for_moving(begin, end, n, [&](std::ptrdiff_t lo, std::ptrdiff_t hi) {
      for (std::ptrdiff_t piece = lo; piece < hi; piece += kDriftPiece) {
        const std::ptrdiff_t piece_end = std::min(hi, piece + kDriftPiece);
        auto step = [&](auto&& end_of_step) {
          verlet_second_then_first(p.x.data(), p.v.data(), p.omega.data(), p.f.data(), p.torque.data(),
                                   p.inv_mass.data(), p.inv_inertia.data(), p.mask.data(), p.frozen.data(),
                                   bit, half, dt, piece, piece_end, end_of_step);
        };
        if (tallies.empty())
          step(NoObserver{});
        else
          step(tally);
        follow_up.apply(p.x.data(), piece, piece_end);
      }
    });
  }

 private:
  /// The first half step, each piece of a thread's slab followed by `follow_up` (when given)
  /// while its positions are in cache.
  void drift(Simulation& sim, DriftFollowUp* follow_up) const {
    ParticleStore& p = sim.particles;
    const double half = 0.5 * sim.dt;
    const double dt = sim.dt;
    const unsigned bit = group_bit();
    const auto n = static_cast<std::ptrdiff_t>(p.size());
    parallel_region(n, kParallelMinimum, [&](const TeamMember& member) {
      const auto [begin, end] = sim.neighbors.particle_share(member.thread(), member.threads(), n);
      sim.neighbors.for_moving(begin, end, n, [&](std::ptrdiff_t lo, std::ptrdiff_t hi) {
        for (std::ptrdiff_t piece = lo; piece < hi; piece += kDriftPiece) {
          const std::ptrdiff_t piece_end = std::min(hi, piece + kDriftPiece);
          verlet_half<true>(p.x.data(), p.v.data(), p.omega.data(), p.f.data(), p.torque.data(),
                            p.inv_mass.data(), p.inv_inertia.data(), p.mask.data(), p.frozen.data(), bit,
                            half, dt, piece, piece_end);
          if (follow_up) follow_up->apply(p.x.data(), piece, piece_end);
        }
      });
    });
  }
};

/// `fix ID group gravity MAGNITUDE vector X Y Z`: F += m g, with g = MAGNITUDE * (X,Y,Z)/|(X,Y,Z)|
/// (frozen particles are skipped: their forces are discarded anyway).
class FixGravity : public Fix {
 public:
  explicit FixGravity(FixContext& c) : Fix(c.id, c.group, c.group_bit) {
    magnitude_ = c.args.number("gravity magnitude");
    const std::string style = c.args.keyword("gravity direction style", {"vector"});
    (void)style;
    Vec3 direction;
    direction.x = c.args.number("gravity vector x");
    direction.y = c.args.number("gravity vector y");
    direction.z = c.args.number("gravity vector z");
    c.args.finish();
    const double length = norm(direction);
    if (length == 0.0) throw ScriptError("gravity direction vector must not be zero");
    acceleration_ = (magnitude_ / length) * direction;
  }
  const char* style() const override { return "gravity"; }

  void post_force(Simulation& sim) override {
    const auto n = static_cast<std::ptrdiff_t>(sim.particles.size());
    parallel_region(n, kParallelMinimum, [&](const TeamMember& member) {
      const auto [begin, end] = member.slab(n);
      post_force_rows(sim, begin, end);
    });
  }
  bool acts_per_particle(const Simulation&) const override { return true; }
  void post_force_rows(Simulation& sim, std::ptrdiff_t begin, std::ptrdiff_t end) override {
    ParticleStore& p = sim.particles;
    const unsigned bit = group_bit();
    for (std::ptrdiff_t i = begin; i < end; ++i)
      if ((p.mask[i] & bit) && !p.frozen[i]) p.f[i] += p.mass[i] * acceleration_;
  }
  std::optional<double> scalar(const Simulation&) const override { return norm(acceleration_); }
  std::optional<Vec3> gravity() const override { return acceleration_; }

 private:
  double magnitude_;
  Vec3 acceleration_;
};

/// `fix ID group freeze`: the group never moves (velocity, spin, force and torque zero) and
/// counts as infinitely heavy in contacts (m* = mass of the other particle).
/// f_ID is the magnitude of the total force the group felt before it was zeroed.
class FixFreeze : public Fix {
 public:
  explicit FixFreeze(FixContext& c) : Fix(c.id, c.group, c.group_bit) { c.args.finish(); }
  const char* style() const override { return "freeze"; }
  bool touches_only_frozen() const override { return true; }

  void setup(Simulation& sim) override {
    ParticleStore& p = sim.particles;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!(p.mask[i] & group_bit())) continue;
      p.frozen[i] = 1;
      p.v[i] = Vec3{};
      p.omega[i] = Vec3{};
    }
  }
  /// Zeroes the group's forces and torques, keeping the total force for f_ID: summed in blocks
  /// of NeighborList::kRowAlignment particles in memory order, then block by block, whatever
  /// the thread count (each block is one thread's in post_force_rows too: the pair loop's
  /// thread borders are multiples of it). Only the frozen particles are looked at (the group's
  /// are all frozen: setup).
  void post_force(Simulation& sim) override {
    before_rows(sim);
    const auto n = static_cast<std::ptrdiff_t>(sim.particles.size());
    const auto blocks = static_cast<std::ptrdiff_t>(block_force_.size());
    parallel_for(blocks, kParallelMinimum / kBlock,
                 [&](std::ptrdiff_t b) { post_force_rows(sim, b * kBlock, std::min(n, (b + 1) * kBlock)); });
  }
  bool acts_per_particle(const Simulation&) const override { return true; }
  void before_rows(Simulation& sim) override {
    const std::size_t n = sim.particles.size();
    block_force_.resize((n + kBlock - 1) / kBlock);  // every block is written by post_force_rows
  }
  /// The blocks of [begin, end), which starts at a multiple of kBlock and ends at one or at n:
  /// one walk over the frozen particles, each block's sum kept until the walk leaves it.
  void post_force_rows(Simulation& sim, std::ptrdiff_t begin, std::ptrdiff_t end) override {
    ParticleStore& p = sim.particles;
    const auto n = static_cast<std::ptrdiff_t>(p.size());
    const unsigned bit = group_bit();
    std::fill(block_force_.begin() + begin / kBlock, block_force_.begin() + (end + kBlock - 1) / kBlock,
              Vec3{});
    std::ptrdiff_t block = begin / kBlock;
    Vec3 sum;
    sim.neighbors.for_frozen(begin, end, n, [&](std::ptrdiff_t lo, std::ptrdiff_t hi) {
      for (std::ptrdiff_t piece = lo; piece < hi;) {  // the piece's part in each block
        if (piece / kBlock != block) {
          block_force_[static_cast<std::size_t>(block)] = sum;
          block = piece / kBlock;
          sum = Vec3{};
        }
        const std::ptrdiff_t piece_end = std::min(hi, (block + 1) * kBlock);
        for (std::ptrdiff_t i = piece; i < piece_end; ++i) {
          if (!(p.mask[i] & bit)) continue;
          sum += p.f[i];
          p.f[i] = Vec3{};
          p.torque[i] = Vec3{};
        }
        piece = piece_end;
      }
    });
    if (begin < end) block_force_[static_cast<std::size_t>(block)] = sum;
  }
  // Unfix needs nothing: each run clears the frozen flags and the freeze fixes set them again.
  /// The blocks' sums are added here, when asked for: they are written by the threads that own
  /// the blocks, and reading them all every step would pass their cache lines between cores.
  std::optional<double> scalar(const Simulation&) const override {
    Vec3 total;
    for (const Vec3& sum : block_force_) total += sum;
    return norm(total);
  }

 private:
  static constexpr auto kBlock = static_cast<std::ptrdiff_t>(NeighborList::kRowAlignment);
  std::vector<Vec3> block_force_;  ///< per block of particles at the last post_force
};

/// `fix ID group viscous GAMMA`: a drag F = -GAMMA v (N s/m), as in LAMMPS.
class FixViscous : public Fix {
 public:
  explicit FixViscous(FixContext& c) : Fix(c.id, c.group, c.group_bit) {
    gamma_ = c.args.number("viscous damping coefficient gamma");
    if (gamma_ < 0.0)
      throw ScriptError("viscous damping coefficient must be >= 0, got " + format_default(gamma_));
    c.args.finish();
  }
  const char* style() const override { return "viscous"; }
  void post_force(Simulation& sim) override {
    post_force_rows(sim, 0, static_cast<std::ptrdiff_t>(sim.particles.size()));
  }
  bool acts_per_particle(const Simulation&) const override { return true; }
  void post_force_rows(Simulation& sim, std::ptrdiff_t begin, std::ptrdiff_t end) override {
    ParticleStore& p = sim.particles;
    const unsigned bit = group_bit();
    for (std::ptrdiff_t i = begin; i < end; ++i)
      if (p.mask[i] & bit) p.f[i] -= gamma_ * p.v[i];
  }

 private:
  double gamma_;
};

/// LIGGGHTS material definitions: `fix ID all property/global NAME peratomtype V1 .. VN`,
/// `... NAME peratomtypepair N V11 V12 .. VNN`, `... characteristicVelocity scalar V`.
/// They write into the simulation's MaterialTable when defined.
class FixPropertyGlobal : public Fix {
 public:
  explicit FixPropertyGlobal(FixContext& c) : Fix(c.id, c.group, c.group_bit) {
    Simulation& sim = c.sim;
    name_ = c.args.word("property/global property name");
    const std::string kind =
        c.args.keyword("property/global style", {"peratomtype", "peratomtypepair", "scalar"});
    const int n = sim.materials.ntypes();
    if (n == 0) throw ScriptError("property/global needs the box first (create_box or read_data)");
    if (kind == "scalar") {
      const double value = c.args.number(name_);
      c.args.finish();
      if (name_ != "characteristicVelocity")
        throw ScriptError("property/global scalar '" + name_ +
                          "' is not used by Talus (known: characteristicVelocity)");
      if (!(value > 0.0)) throw ScriptError("characteristicVelocity must be > 0");
      sim.characteristic_velocity = value;
      return;
    }
    if (kind == "peratomtype") {
      std::vector<double> values;
      for (int t = 1; t <= n; ++t) values.push_back(c.args.number(name_ + " of type " + std::to_string(t)));
      c.args.finish();
      for (int t = 1; t <= n; ++t) {
        if (name_ == "youngsModulus")
          sim.materials.set_youngs(t, values[t - 1]);
        else if (name_ == "poissonsRatio")
          sim.materials.set_poisson(t, values[t - 1]);
        else
          throw ScriptError("property/global peratomtype '" + name_ +
                            "' is not known (known: youngsModulus, poissonsRatio)");
      }
      return;
    }
    const long long count = c.args.integer(name_ + " matrix size");
    if (count != n)
      throw ScriptError(name_ + " matrix size " + std::to_string(count) + " does not match the " +
                        std::to_string(n) + " atom types of the box");
    std::vector<double> values;
    for (int k = 0; k < n * n; ++k)
      values.push_back(c.args.number(name_ + " entry " + std::to_string(k + 1)));
    c.args.finish();
    for (int i = 1; i <= n; ++i) {
      for (int j = 1; j <= n; ++j) {
        const double v = values[(i - 1) * n + (j - 1)];
        if (v != values[(j - 1) * n + (i - 1)])
          throw ScriptError(name_ + " matrix must be symmetric (entries " + std::to_string(i) + "," +
                            std::to_string(j) + " and " + std::to_string(j) + "," + std::to_string(i) +
                            " differ)");
        if (name_ == "coefficientRestitution")
          sim.materials.set_restitution(i, j, v);
        else if (name_ == "coefficientFriction")
          sim.materials.set_friction(i, j, v);
        else if (name_ == "coefficientRollingFriction")
          sim.materials.set_rolling_friction(i, j, v);
        else if (name_ == "coefficientRollingViscousDamping")
          sim.materials.set_rolling_damping(i, j, v);
        else
          throw ScriptError("property/global peratomtypepair '" + name_ +
                            "' is not known (known: coefficientRestitution, coefficientFriction, "
                            "coefficientRollingFriction, coefficientRollingViscousDamping)");
      }
    }
  }
  const char* style() const override { return "property/global"; }
  bool modifies_forces() const override { return false; }
  // No post_force, no final_integrate.
  bool acts_per_particle(const Simulation&) const override { return true; }

 private:
  std::string name_;
};

template <class T>
std::unique_ptr<Fix> make(FixContext& context) {
  return std::make_unique<T>(context);
}

}  // namespace

FixRegistry make_fix_registry() {
  FixRegistry registry("fix style");
  registry.add("nve/sphere", make<FixNveSphere>);
  registry.add("gravity", make<FixGravity>);
  registry.add("freeze", make<FixFreeze>);
  registry.add("viscous", make<FixViscous>);
  registry.add("property/global", make<FixPropertyGlobal>);
  registry.add("wall/gran", make_wall_gran);
  registry.add("ave/time", make_fix_ave_time);
  registry.add("print", make_fix_print);
  registry.add("halt", make_fix_halt);
  registry.add("fluid/couple", make_fix_fluid_couple);
  return registry;
}

}  // namespace talus
