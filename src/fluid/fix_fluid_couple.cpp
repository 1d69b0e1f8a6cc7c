/// \brief `fix ID GROUP fluid/couple`: unresolved CFD-DEM coupling of the group's particles to
/// the fluid_grid (Jing et al. 2018, Appendix; CFDEMcoupling's scheme). Every N DEM steps:
///   1. the void fraction of every cell from the particles;
///   2. beta_i of the drag law at the particle from the fluid velocity of the last step;
///   3. the fluid advanced by N dt with the exchange sum_i beta_i (u_f - u_i) implicit (A3, A4);
///   4. the force on each particle from the new fluid,
///        F_i = beta_i (u_f(x_i) - u_i) - rho_f V_i g_h + [model A] V_i (-grad p' + div T),
///      where -rho_f V_i g_h is the buoyancy of the hydrostatic pressure (g_h: gravity along
///      the non-periodic directions) and grad p' the rest of the pressure gradient;
///      under model B beta_i is divided by alpha_f and the bracket is left out.
/// The force is applied unchanged at every DEM step until the next coupling. The drag on the
/// particles and its reaction on the fluid are spread with the same interpolation weights,
/// so their sums cancel to rounding (checked by the tests through f_ID[4..9]).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/serialize.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "fix/fix.h"
#include "fluid/drag_law.h"
#include "fluid/fluid_grid.h"
#include "script/interpreter.h"

namespace talus {
namespace {

/// f_i += add_i for i < n, two particles (six values) at a time so that the loop vectorises.
__attribute__((target_clones("avx2", "default"))) void add_forces(Vec3* __restrict f,
                                                                  const Vec3* __restrict add, std::size_t n) {
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) {
    f[i].x += add[i].x;
    f[i].y += add[i].y;
    f[i].z += add[i].z;
    f[i + 1].x += add[i + 1].x;
    f[i + 1].y += add[i + 1].y;
    f[i + 1].z += add[i + 1].z;
  }
  if (i < n) f[i] += add[i];
}

class FixFluidCouple : public Fix {
 public:
  explicit FixFluidCouple(FixContext& c) : Fix(c.id, c.group, c.group_bit), in_(c.interpreter) {
    if (!c.sim.fluid) throw ScriptError("fix fluid/couple needs a fluid: define fluid_grid first");
    for (const auto& fix : c.sim.fixes)
      if (std::string(fix->style()) == "fluid/couple" && fix->id() != c.id)
        throw ScriptError("fix " + fix->id() + " already couples the fluid (one fix fluid/couple at a time)");
    while (!c.args.done()) {
      const std::string key = c.args.word("fluid/couple keyword");
      if (key == "every") {
        every_ = c.args.integer_at_least("coupling interval", 1);
      } else if (key == "drag") {
        law_ = drag_law_named(c.args.word("drag law"));
      } else if (key == "void_fraction") {
        mode_ = c.args.keyword("void fraction", {"divided", "centre", "center"}) == "divided"
                    ? VoidFractionMode::Divided
                    : VoidFractionMode::Centre;
      } else if (key == "alpha_min") {
        alpha_min_ = c.args.number_in("alpha_min", 0.01, 0.99);
      } else if (key == "cfl") {
        cfl_warn_ = c.args.positive("CFL warning limit");
        cfl_max_ = c.args.positive("CFL error limit");
        if (cfl_max_ < cfl_warn_)
          throw ScriptError("fix fluid/couple cfl: the error limit must not be below the warning limit");
      } else {
        throw ScriptError("unknown fix fluid/couple keyword '" + key +
                          "' (known: every, drag, void_fraction, alpha_min, cfl)");
      }
    }
  }
  const char* style() const override { return "fluid/couple"; }

  void setup(Simulation& sim) override {
    FluidGrid& fluid = *sim.fluid;
    Vec3 gravity;
    for (const auto& fix : sim.fixes)
      if (const auto g = fix->gravity()) gravity += *g;
    fluid.setup(sim.domain, gravity);
    gravity_hydrostatic_ = Vec3{};
    for (int d = 0; d < 3; ++d)
      if (!sim.domain.periodic[d]) gravity_hydrostatic_[d] = gravity[d];
    const ParticleStore& p = sim.particles;
    double largest = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.mask[i] & group_bit()) largest = std::max(largest, 2.0 * p.radius[i]);
    const double cell = fluid.min_cell();
    if (largest > cell)
      throw ScriptError("fix fluid/couple: the fluid cell (" + format_number("%g", cell) +
                        " m) is smaller than the largest particle (" + format_number("%g", largest) +
                        " m); unresolved CFD-DEM needs cells of at least 1.5 diameters");
    if (largest > cell / 1.5 && !warned_cell_) {
      in_.output().warning("fix fluid/couple: the fluid cell is less than 1.5 particle diameters (" +
                           format_number("%.3g", cell / largest) + " d); void fractions will be noisy");
      warned_cell_ = true;
    }
    const double fluid_dt = static_cast<double>(every_) * sim.dt;
    const double nu = fluid.settings().viscosity / fluid.settings().density;
    const double viscous_number = 6.0 * nu * fluid_dt / (cell * cell);
    if (viscous_number > 1.0)
      throw ScriptError("fix fluid/couple: the fluid time step (" + format_number("%g", fluid_dt) +
                        " s = every x timestep) exceeds the explicit viscous limit h^2/(6 nu) = " +
                        format_number("%g", cell * cell / (6.0 * nu)) + " s");
    if (last_fluid_step_ < 0) {
      last_fluid_step_ = sim.step;
      last_fluid_time_ = sim.time;
    }
    // Forces for the particles present now, unless they are those the forces were made for.
    if (group_ids(p) != owner_ || owner_index_ != p.id) {
      couple(sim, false);
      // The particles changed since the last fluid step: their void fraction is the fluid's
      // now (a d alpha/dt across the change would be a spurious pressure source).
      fluid.accept_void_fraction();
    }
  }

  void post_force(Simulation& sim) override {
    if (couples_at(sim)) {
      const auto start = std::chrono::steady_clock::now();
      couple(sim, true);
      coupling_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    post_force_rows(sim, 0, static_cast<std::ptrdiff_t>(sim.particles.size()));
  }
  /// Between fluid steps the fix only adds each particle's kept force.
  bool acts_per_particle(const Simulation& sim) const override { return !couples_at(sim); }
  void post_force_rows(Simulation& sim, std::ptrdiff_t begin, std::ptrdiff_t end) override {
    ParticleStore& p = sim.particles;
    const auto n = std::min(static_cast<std::ptrdiff_t>(force_.size()), end);
    if (begin >= n) return;
    if (group_bit() == 1u) {  // group all (bit 0): every particle, no test
      add_forces(p.f.data() + begin, force_.data() + begin, static_cast<std::size_t>(n - begin));
      return;
    }
    for (std::ptrdiff_t i = begin; i < n; ++i)
      if (p.mask[i] & group_bit()) p.f[i] += force_[i];
  }

  void reorder(Simulation& sim) override {
    const ParticleStore& p = sim.particles;
    std::vector<Vec3> force(p.size());
    for (std::size_t k = 0; k < force_.size() && k < owner_index_.size(); ++k) {
      const long long i = p.local_index(owner_index_[k]);
      if (i >= 0) force[static_cast<std::size_t>(i)] = force_[k];
    }
    force_ = std::move(force);
    owner_index_ = p.id;
    group_ids(p, owner_);
  }

  std::optional<double> scalar(const Simulation& sim) const override {
    const Vec3 e = sim.fluid->kinetic_energy();
    return e.x + e.y + e.z;
  }

  std::optional<double> vector_value(const Simulation& sim, std::size_t index) const override {
    switch (index) {
      case 1: return last_.iterations;
      case 2: return last_.residual;
      case 3: return static_cast<double>(clamped_);
      case 4:
      case 5:
      case 6: return drag_on_particles_[static_cast<int>(index - 4)];
      case 7:
      case 8:
      case 9: return drag_on_fluid(sim)[static_cast<int>(index - 7)];
      case 10: return last_.cfl;
      case 11:
      case 12:
      case 13: return total_on_particles_[static_cast<int>(index - 11)];
      case 14: return *scalar(sim);
      default: return std::nullopt;
    }
  }

  std::string run_report(const Simulation&) override {
    if (fluid_steps_ == 0) return {};
    char line[512];
    std::snprintf(
        line, sizeof line,
        "Fluid (fix %s, drag %s): %lld fluid steps, pressure iterations %.3g mean %lld max, last residual "
        "%.3g; cells clamped to alpha_min %g: at most %lld; largest CFL %.3g; coupling time %.3g s\n",
        id().c_str(), drag_law_name(law_), fluid_steps_,
        static_cast<double>(iterations_) / static_cast<double>(fluid_steps_), max_iterations_, last_.residual,
        alpha_min_, max_clamped_, max_cfl_, coupling_seconds_);
    fluid_steps_ = iterations_ = max_iterations_ = max_clamped_ = 0;
    max_cfl_ = coupling_seconds_ = 0.0;
    return line;
  }

  std::string save_state(const Simulation& sim) const override {
    StateWriter out;
    out.put_string(sim.fluid->save_state());
    out.put(last_fluid_step_);
    out.put(last_fluid_time_);
    out.put_vector(force_);
    out.put_vector(owner_index_);
    out.put_vector(owner_);
    out.put(static_cast<std::int64_t>(last_.iterations));
    out.put(last_.residual);
    out.put(last_.clamped_cells);
    out.put(last_.cfl);
    out.put(clamped_);
    out.put(drag_on_particles_);
    out.put(drag_on_fluid(sim));
    out.put(total_on_particles_);
    return out.bytes();
  }

  void restore_state(Simulation& sim, const std::string& bytes) override {
    StateReader in(bytes, "fix " + id() + " fluid/couple state");
    sim.fluid->restore_state(in.get_string());
    last_fluid_step_ = in.get<long long>();
    last_fluid_time_ = in.get<double>();
    force_ = in.get_vector<Vec3>();
    owner_index_ = in.get_vector<std::int64_t>();
    owner_ = in.get_vector<std::int64_t>();
    last_.iterations = static_cast<int>(in.get<std::int64_t>());
    last_.residual = in.get<double>();
    last_.clamped_cells = in.get<long long>();
    last_.cfl = in.get<double>();
    clamped_ = in.get<long long>();
    drag_on_particles_ = in.get<Vec3>();
    drag_on_fluid_ = in.get<Vec3>();
    drag_on_fluid_pending_ = false;
    total_on_particles_ = in.get<Vec3>();
    in.finish();
    if (force_.size() != owner_index_.size()) in.corrupt();
  }

 private:
  /// Whether this step's post_force runs a fluid step (every N steps, once per step).
  [[nodiscard]] bool couples_at(const Simulation& sim) const {
    return sim.dt > 0.0 && sim.step % every_ == 0 && sim.step > last_fluid_step_;
  }
  /// The drag's reaction on the fluid after the last fluid step (f_ID[7..9]), summed over the
  /// fluid the first time it is asked for: the exchange and the velocity it is made of change
  /// only at the next fluid step.
  const Vec3& drag_on_fluid(const Simulation& sim) const {
    if (drag_on_fluid_pending_) {
      drag_on_fluid_ = sim.fluid->exchange_force_on_fluid();
      drag_on_fluid_pending_ = false;
    }
    return drag_on_fluid_;
  }

  /// The ids of the group's particles, in memory order, into `ids` (its memory reused).
  void group_ids(const ParticleStore& p, std::vector<std::int64_t>& ids) const {
    ids.clear();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.mask[i] & group_bit()) ids.push_back(p.id[i]);
  }
  [[nodiscard]] std::vector<std::int64_t> group_ids(const ParticleStore& p) const {
    std::vector<std::int64_t> ids;
    group_ids(p, ids);
    return ids;
  }

  /// Steps 1 to 4 of the header (step 3 only when `advance`).
  __attribute__((target_clones("avx2", "default"))) void couple(Simulation& sim, bool advance) {
    FluidGrid& fluid = *sim.fluid;
    const FluidSettings& settings = fluid.settings();
    ParticleStore& p = sim.particles;
    // Work arrays kept between couplings (their memory is reused).
    // Grains whose centre the grid covers are coupled; grains that only reach into it (through
    // a face of a region grid) take up their volume there, so that it changes continuously.
    std::vector<std::size_t>& members = members_;
    std::vector<CoupledParticle>& particles = particles_;
    std::vector<CoupledParticle>& volumes = volume_particles_;
    members.clear();
    particles.clear();
    volumes.clear();
    // The particles in the order of their ids, whatever their order in memory (which the
    // neighbour list's sorting changes, at times that depend on the run's history): the grid's
    // sums over particles (void fraction, exchange) then take the same order in a run split by
    // a restart or a second `run` as in one run, and so give the same bits.
    if (id_order_ids_ != p.id) {
      id_order_.resize(p.size());
      for (std::size_t i = 0; i < p.size(); ++i) id_order_[i] = i;
      std::sort(id_order_.begin(), id_order_.end(),
                [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
      id_order_ids_ = p.id;
    }
    // `volumes` is made only once a grain reaches into the grid without its centre in it
    // (until then it would be `particles` again).
    bool split = false;
    for (const std::size_t i : id_order_) {
      if (!(p.mask[i] & group_bit())) continue;
      const bool inside = fluid.contains(p.x[i]);  // (then it overlaps too)
      if (!inside && !fluid.overlaps(p.x[i], p.radius[i])) continue;
      const CoupledParticle particle{p.x[i], p.v[i], 2.0 * p.radius[i]};
      if (!inside) {
        if (!split) volumes = particles;
        split = true;
        volumes.push_back(particle);
        continue;
      }
      members.push_back(i);
      particles.push_back(particle);
      if (split) volumes.push_back(particle);
    }
    clamped_ = fluid.set_void_fraction(split ? volumes : particles, mode_, alpha_min_);
    max_clamped_ = std::max(max_clamped_, clamped_);
    std::vector<FluidGrid::AtParticle>& at = at_;
    std::vector<double>& beta = beta_;
    beta.resize(particles.size());
    fluid.interpolate(particles, at, advance ? FluidGrid::Gather::Drag : FluidGrid::Gather::All);
    set_drag_coefficients(settings);
    if (advance) {
      fluid.set_exchange(particles, beta);
      const double dt = sim.time - last_fluid_time_;
      last_ = fluid.advance(dt, sim.step);
      last_fluid_step_ = sim.step;
      last_fluid_time_ = sim.time;
      ++fluid_steps_;
      iterations_ += last_.iterations;
      max_iterations_ = std::max<long long>(max_iterations_, last_.iterations);
      max_cfl_ = std::max(max_cfl_, last_.cfl);
      if (last_.cfl > cfl_max_)
        throw ScriptError("fix fluid/couple: the fluid CFL number " + format_number("%.3g", last_.cfl) +
                          " at step " + std::to_string(sim.step) + " exceeds " +
                          format_number("%g", cfl_max_) + " (reduce the time step or the coupling interval)");
      if (last_.cfl > cfl_warn_ && !warned_cfl_) {
        in_.output().warning("fix fluid/couple: the fluid CFL number reached " +
                             format_number("%.3g", last_.cfl) + " at step " + std::to_string(sim.step));
        warned_cfl_ = true;
      }
      drag_on_fluid_pending_ = true;  // summed when asked for (the fluid stays as it is until then)
      fluid.interpolate(particles, at, FluidGrid::Gather::Stress);
    }
    force_.assign(p.size(), Vec3{});
    const bool model_a = settings.model == FluidModel::A;
    // The sums in locals (stores to force_ could otherwise be taken to change them, and each
    // addition would wait for the last one's store).
    Vec3 drag_sum, total_sum;
    const Vec3 hydrostatic = gravity_hydrostatic_;
    const double density = settings.density;
    Vec3* __restrict force_out = force_.data();
    for (std::size_t k = 0; k < particles.size(); ++k) {
      const double d = particles[k].diameter;
      const double volume = std::numbers::pi * d * d * d / 6.0;
      const Vec3 drag = beta[k] * (at[k].velocity - particles[k].v);
      Vec3 force = drag - (density * volume) * hydrostatic;
      if (model_a) force += volume * at[k].stress;
      force_out[members[k]] = force;
      drag_sum += drag;
      total_sum += force;
    }
    drag_on_particles_ = drag_sum;
    total_on_particles_ = total_sum;
    // A force that is not finite makes the sums infinite or NaN (inf - inf is NaN): only then
    // are the forces searched for the first such particle.
    const auto finite = [](const Vec3& f) {
      return std::isfinite(f.x) && std::isfinite(f.y) && std::isfinite(f.z);
    };
    if (!finite(drag_on_particles_) || !finite(total_on_particles_))
      for (std::size_t k = 0; k < particles.size(); ++k)
        if (!finite(force_[members[k]]))
          throw ScriptError("fix fluid/couple: the fluid force on particle " +
                            std::to_string(p.id[members[k]]) + " is not finite at step " +
                            std::to_string(sim.step));
    // The particles the forces are for (within a run the group does not change: only the ids,
    // when particles are lost).
    if (!advance || owner_index_ != p.id) {
      owner_index_ = p.id;
      group_ids(p, owner_);
    }
  }

  /// beta_ of every coupled particle from the fluid at it (at_), the law over the whole set.
  __attribute__((target_clones("avx2", "default"))) void set_drag_coefficients(
      const FluidSettings& settings) {
    const std::size_t count = particles_.size();
    diameter_.resize(count);
    alpha_.resize(count);
    slip_.resize(count);
    for (std::size_t k = 0; k < count; ++k) {
      diameter_[k] = particles_[k].diameter;
      alpha_[k] = std::clamp(at_[k].void_fraction, alpha_min_, 1.0);
      slip_[k] = norm(at_[k].velocity - particles_[k].v);
    }
    drag_coefficients(
        law_, {count, diameter_.data(), alpha_.data(), slip_.data(), settings.density, settings.viscosity},
        beta_.data());
    if (settings.model == FluidModel::B)
      for (std::size_t k = 0; k < count; ++k) beta_[k] /= alpha_[k];
  }

  Interpreter& in_;
  long long every_ = 10;
  DragLaw law_ = DragLaw::DiFelice;
  VoidFractionMode mode_ = VoidFractionMode::Divided;
  double alpha_min_ = 0.3;
  double cfl_warn_ = 0.5, cfl_max_ = 1.0;
  Vec3 gravity_hydrostatic_;
  std::vector<Vec3> force_;                ///< fluid force on each particle (memory order)
  std::vector<std::int64_t> owner_index_;  ///< ids in force_'s order
  std::vector<std::int64_t> owner_;        ///< ids of the group's particles the forces were made for
  long long last_fluid_step_ = -1;         ///< step of the fluid state
  double last_fluid_time_ = 0.0;           ///< simulated time of the fluid state
  FluidStepReport last_;
  long long clamped_ = 0;
  Vec3 drag_on_particles_, total_on_particles_;
  mutable Vec3 drag_on_fluid_;                  ///< see drag_on_fluid()
  mutable bool drag_on_fluid_pending_ = false;  ///< drag_on_fluid_ is of an earlier fluid step
  long long fluid_steps_ = 0, iterations_ = 0, max_iterations_ = 0, max_clamped_ = 0;
  double max_cfl_ = 0.0;
  double coupling_seconds_ = 0.0;  ///< wall time spent coupling since the last run report
  std::vector<std::size_t> members_;
  std::vector<std::size_t> id_order_;       ///< memory indices sorted by id
  std::vector<std::int64_t> id_order_ids_;  ///< the ids (memory order) id_order_ was made for
  std::vector<CoupledParticle> particles_, volume_particles_;
  std::vector<FluidGrid::AtParticle> at_;
  std::vector<double> beta_;
  std::vector<double> diameter_, alpha_, slip_;  ///< the drag laws' inputs per coupled particle
  bool warned_cell_ = false, warned_cfl_ = false;
};

}  // namespace

std::unique_ptr<Fix> make_fix_fluid_couple(FixContext& context) {
  return std::make_unique<FixFluidCouple>(context);
}

}  // namespace talus
