/// \brief `compute ID GROUP energy`: the energy budget of a collapse (Jing et al. 2018, Sec. V):
///   E_p = sum m_i g h_ci (Eq. 3), E_0 = E_p(0), dE_p = E_0 - E_p (Eq. 4),
///   E_k^p = 1/2 sum m_i |u_i|^2 (6a) and its parts along x, y, z (7a, 7b), E_r = 1/2 sum I_i w_i^2,
///   E_k^f and its parts (6b, 8a, 8b: zero until a fluid exists),
///   E'_p = sum m_i g' h_ci = sum (m_i - rho_f V_i) g h_ci (9a), dE'_p = E'_p(0) - E'_p (9b),
///   E_d = dE_p - E_k^p - E_k^f (Eq. 5),
///   eps_x = <E_kx^p> / E_0, eps_y = <E_ky^p> / E_0 with <E> = (1/t) int_0^t E dt (Eq. 10),
/// and the peaks of E_kx^p and E_ky^p with their times. "x" is the spreading direction and "y"
/// the vertical of the collapse frame; t counts from the definition (or compute_modify reset).
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "compute/collapse_frame.h"
#include "compute/compute.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/serialize.h"
#include "core/simulation.h"
#include "core/strings.h"

namespace talus {
namespace {

/// Sums over the group at one state.
struct EnergySums {
  double potential = 0.0;               ///< E_p
  double reduced_potential = 0.0;       ///< E'_p
  double kinetic[3] = {0.0, 0.0, 0.0};  ///< along spreading, vertical, third axis
  double rotational = 0.0;
};

class ComputeEnergy : public Compute {
 public:
  explicit ComputeEnergy(ComputeContext& c) : Compute(c.id, c.group, c.group_bit) {
    FrameKeywords given;
    while (!c.args.done()) {
      const std::string keyword =
          c.args.keyword("compute energy keyword",
                         {"normalize", "direction", "vertical", "base", "gravity", "fluid_density"});
      if (keyword == "normalize")
        normalize_ = c.args.yes_no("normalize");
      else
        parse_frame_keyword(keyword, c.args, frame_, given);
    }
    resolve_frame(frame_, given, c.sim, group_bit(), group());
    reset(c.sim);
  }
  const char* style() const override { return "energy"; }

  const std::vector<std::string>& names() const override {
    static const std::vector<std::string> names{
        "ep",   "e0",   "dep",      "ekp",       "ekxp",     "ekyp",      "ekzp",
        "erot", "ekf",  "ekxf",     "ekyf",      "epr",      "depr",      "ed",
        "epsx", "epsy", "ekxp_max", "ekxp_tmax", "ekyp_max", "ekyp_tmax", "t"};
    return names;
  }

  double value(Simulation& sim, std::size_t k) override {
    const EnergySums& s = current(sim);
    const double kinetic = s.kinetic[0] + s.kinetic[1] + s.kinetic[2];
    // Eq. 6b over the fluid cells, split along the spreading and vertical axes (8a, 8b).
    const Vec3 fluid = sim.fluid ? sim.fluid->kinetic_energy() : Vec3{};
    const double fluid_kinetic = fluid.x + fluid.y + fluid.z;
    const double fluid_x = fluid[frame_.direction], fluid_y = fluid[frame_.vertical];
    const std::string& name = names()[k];
    double v = 0.0;
    bool energy = true;
    if (name == "ep")
      v = s.potential;
    else if (name == "e0")
      v = e0_;
    else if (name == "dep")
      v = e0_ - s.potential;
    else if (name == "ekp")
      v = kinetic;
    else if (name == "ekxp")
      v = s.kinetic[0];
    else if (name == "ekyp")
      v = s.kinetic[1];
    else if (name == "ekzp")
      v = s.kinetic[2];
    else if (name == "erot")
      v = s.rotational;
    else if (name == "ekf")
      v = fluid_kinetic;
    else if (name == "ekxf")
      v = fluid_x;
    else if (name == "ekyf")
      v = fluid_y;
    else if (name == "epr")
      v = s.reduced_potential;
    else if (name == "depr")
      v = reduced_e0_ - s.reduced_potential;
    else if (name == "ed")
      v = e0_ - s.potential - kinetic - fluid_kinetic;
    else if (name == "ekxp_max")
      v = peak_[0];
    else if (name == "ekyp_max")
      v = peak_[1];
    else {
      energy = false;
      if (name == "epsx")
        v = restitution(0);
      else if (name == "epsy")
        v = restitution(1);
      else if (name == "ekxp_tmax")
        v = peak_time_[0];
      else if (name == "ekyp_tmax")
        v = peak_time_[1];
      else
        v = sim.time - t0_;  // "t"
    }
    if (energy && normalize_) v /= reference_energy();
    return v;
  }

  void end_of_step(Simulation& sim) override { sample(sim); }
  bool acts_at_step_end(const Simulation&) const override { return true; }  // every step
  /// The sample reads E_kx^p and E_ky^p only: an integrator that fuses the step with the next
  /// may sum them for it, in the blocks of kinetic_sums.
  KineticTally* kinetic_tally(const Simulation& sim) override {
    constexpr std::size_t kBlock = NeighborList::kRowAlignment;
    tally_.group_bit = group_bit();
    tally_.axis_x = frame_.direction;
    tally_.axis_y = frame_.vertical;
    tally_.blocks.resize((sim.particles.size() + kBlock - 1) / kBlock);
    return &tally_;
  }

  void reset(Simulation& sim) override {
    const EnergySums& s = current(sim);
    e0_ = s.potential;
    reduced_e0_ = s.reduced_potential;
    t0_ = sim.time;
    for (int a = 0; a < 2; ++a) {
      integral_[a] = 0.0;
      last_[a] = s.kinetic[a];
      peak_[a] = s.kinetic[a];
      peak_time_[a] = 0.0;
    }
    last_time_ = 0.0;
  }

  std::string save_state() const override {
    StateWriter out;
    out.put(e0_);
    out.put(reduced_e0_);
    out.put(t0_);
    for (int a = 0; a < 2; ++a) {
      out.put(integral_[a]);
      out.put(last_[a]);
      out.put(peak_[a]);
      out.put(peak_time_[a]);
    }
    out.put(last_time_);
    return out.bytes();
  }
  void restore_state(const std::string& bytes) override {
    StateReader in(bytes, "the state of compute " + id() + " in the restart file");
    e0_ = in.get<double>();
    reduced_e0_ = in.get<double>();
    t0_ = in.get<double>();
    for (int a = 0; a < 2; ++a) {
      integral_[a] = in.get<double>();
      last_[a] = in.get<double>();
      peak_[a] = in.get<double>();
      peak_time_[a] = in.get<double>();
    }
    last_time_ = in.get<double>();
    in.finish();
  }

  void end_of_run(Simulation& sim, std::vector<std::string>& summary) override {
    const EnergySums& s = current(sim);
    char line[320];
    if (!(std::fabs(e0_) > 0.0)) {
      summary.push_back("energy (compute " + id() + ", group " + group() +
                        "): E_0 = 0 (every particle at the base height), no budget relative to E_0");
      return;
    }
    const double e0 = e0_;
    const Vec3 fluid = sim.fluid ? sim.fluid->kinetic_energy() : Vec3{};
    const double fluid_kinetic = fluid.x + fluid.y + fluid.z;
    std::snprintf(
        line, sizeof line,
        "energy (compute %s, group %s): E_0 = %.6g J, dE_p/E_0 = %.4f, E_k^p/E_0 = %.3g, E_d/E_0 = %.4f",
        id().c_str(), group().c_str(), e0_, (e0_ - s.potential) / e0,
        (s.kinetic[0] + s.kinetic[1] + s.kinetic[2]) / e0,
        (e0_ - s.potential - s.kinetic[0] - s.kinetic[1] - s.kinetic[2] - fluid_kinetic) / e0);
    summary.emplace_back(line);
    if (sim.fluid) {
      std::snprintf(line, sizeof line,
                    "  fluid kinetic energy E_k^f/E_0 = %.3g (Eq. 6b), reduced dE'_p/E_0 = %.4f",
                    fluid_kinetic / e0, (reduced_e0_ - s.reduced_potential) / e0);
      summary.emplace_back(line);
    }
    std::snprintf(line, sizeof line,
                  "  peak E_kx^p/E_0 = %.4g at t = %.4g s, peak E_ky^p/E_0 = %.4g at t = %.4g s (ratio %.3f)",
                  peak_[0] / e0, peak_time_[0], peak_[1] / e0, peak_time_[1],
                  peak_[1] > 0.0 ? peak_[0] / peak_[1] : 0.0);
    summary.emplace_back(line);
    std::snprintf(line, sizeof line,
                  "  effective restitution eps_x = %.4g, eps_y = %.4g (Eq. 10, over %.4g s)", restitution(0),
                  restitution(1), last_time_);
    summary.emplace_back(line);
  }

 private:
  /// The sums at the current state, recomputed when the particles changed.
  const EnergySums& current(const Simulation& sim) {
    if (cached_version_ == sim.state_version) return cache_;  // every change of the particles advances it
    const ParticleStore& p = sim.particles;
    EnergySums s;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!(p.mask[i] & group_bit())) continue;
      const double height = frame_.potential_height(p.x[i]);
      const double volume = 4.0 / 3.0 * std::numbers::pi * p.radius[i] * p.radius[i] * p.radius[i];
      s.potential += p.mass[i] * frame_.gravity * height;
      s.reduced_potential += (p.mass[i] - frame_.fluid_density * volume) * frame_.gravity * height;
      s.rotational += 0.5 * norm2(p.omega[i]) / p.inv_inertia[i];
    }
    const std::array<double, 3> kinetic = kinetic_sums(sim);
    for (int a = 0; a < 3; ++a) s.kinetic[a] = kinetic[static_cast<std::size_t>(a)];
    cache_ = s;
    cached_version_ = sim.state_version;
    return cache_;
  }

  /// 1/2 sum m_i u_i^2 over the group along the spreading, vertical and third axes, summed in
  /// blocks of kBlock particles and then over the blocks in memory order: the same bits for any
  /// number of threads. The blocks follow the pair loop's rows (NeighborList::particle_share,
  /// whose split points are multiples of kBlock), so that each thread reads the velocities its
  /// own core wrote last; summed on the calling thread, they would pass between the cores at
  /// every step (the sample runs at every step).
  /// (The first `Axes` of them: the sample at every step needs two.)
  template <int Axes = 3>
  std::array<double, 3> kinetic_sums(const Simulation& sim) {
    constexpr auto kBlock = static_cast<std::ptrdiff_t>(NeighborList::kRowAlignment);
    const ParticleStore& p = sim.particles;
    const auto n = static_cast<std::ptrdiff_t>(p.size());
    const int ax = frame_.direction, ay = frame_.vertical, az = 3 - frame_.direction - frame_.vertical;
    const unsigned bit = group_bit();
    const Vec3* const v = p.v.data();
    const double* const mass = p.mass.data();
    const unsigned* const mask = p.mask.data();
    block_kinetic_.resize(static_cast<std::size_t>((n + kBlock - 1) / kBlock));
    std::array<double, 3>* const blocks = block_kinetic_.data();
    parallel_region(n, kParallelMinimum, [&](const TeamMember& member) {
      auto [begin, end] = sim.neighbors.particle_share(member.thread(), member.threads(), n);
      // Whole blocks (the share's bounds are multiples of kBlock unless the list has no split
      // for these particles; rounded, the threads' blocks still cover each block once).
      begin = (begin + kBlock - 1) / kBlock * kBlock;
      end = end == n ? n : (end + kBlock - 1) / kBlock * kBlock;
      for (std::ptrdiff_t block = begin; block < end; block += kBlock) {
        double sx = 0.0, sy = 0.0, sz = 0.0;
        const std::ptrdiff_t stop = std::min(end, block + kBlock);
        for (std::ptrdiff_t i = block; i < stop; ++i) {
          if (!(mask[i] & bit)) continue;
          const double half_mass = 0.5 * mass[i];
          sx += half_mass * v[i][ax] * v[i][ax];
          sy += half_mass * v[i][ay] * v[i][ay];
          if constexpr (Axes == 3) sz += half_mass * v[i][az] * v[i][az];
        }
        blocks[block / kBlock] = {sx, sy, sz};
      }
    });
    return sum_blocks(block_kinetic_);
  }

  /// The blocks' sums added in memory order.
  static std::array<double, 3> sum_blocks(const std::vector<std::array<double, 3>>& blocks) {
    std::array<double, 3> total{0.0, 0.0, 0.0};
    for (const std::array<double, 3>& sum : blocks)
      for (std::size_t a = 0; a < 3; ++a) total[a] += sum[a];
    return total;
  }

  /// Trapezoidal time integrals of E_kx^p and E_ky^p and their peaks.
  void sample(const Simulation& sim) {
    std::array<double, 3> kinetic{0.0, 0.0, 0.0};
    if (tally_.step == sim.step) {  // summed by the integrator for this step, in the same blocks
      kinetic = sum_blocks(tally_.blocks);
      tally_.step = -1;  // used once
    } else if (cached_version_ == sim.state_version) {
      kinetic = {cache_.kinetic[0], cache_.kinetic[1], cache_.kinetic[2]};
    } else {
      kinetic = kinetic_sums<2>(sim);
    }
    const double t = sim.time - t0_;
    for (int a = 0; a < 2; ++a) {
      integral_[a] += 0.5 * (last_[a] + kinetic[a]) * (t - last_time_);
      last_[a] = kinetic[a];
      if (kinetic[a] > peak_[a]) {
        peak_[a] = kinetic[a];
        peak_time_[a] = t;
      }
    }
    last_time_ = t;
  }

  double reference_energy() const {
    if (!(std::fabs(e0_) > 0.0))
      throw ScriptError(
          "compute " + id() +
          ": E_0 is zero (every particle at the base height), so energies cannot be normalised");
    return e0_;
  }

  /// eps = <E_k> / E_0 over the sampled time (at t = 0 the instantaneous value).
  double restitution(int axis) const {
    const double average = last_time_ > 0.0 ? integral_[axis] / last_time_ : last_[axis];
    return average / reference_energy();
  }

  CollapseFrame frame_;
  bool normalize_ = false;
  double e0_ = 0.0, reduced_e0_ = 0.0, t0_ = 0.0;
  double integral_[2] = {0.0, 0.0}, last_[2] = {0.0, 0.0}, peak_[2] = {0.0, 0.0}, peak_time_[2] = {0.0, 0.0};
  double last_time_ = 0.0;
  EnergySums cache_;
  long long cached_version_ = -1;
  std::vector<std::array<double, 3>> block_kinetic_;  ///< kinetic_sums' per block
  KineticTally tally_;
};

}  // namespace

std::unique_ptr<Compute> make_compute_energy(ComputeContext& context) {
  return std::make_unique<ComputeEnergy>(context);
}

}  // namespace talus
