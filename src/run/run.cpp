#include "run/run.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/error.h"
#include "core/parallel.h"
#include "core/signals.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "output/restart.h"
#include "output/thermo.h"
#include "script/interpreter.h"

namespace talus {
namespace {

/// Rayleigh time of a sphere of radius r: t_R = pi r sqrt(rho/G) / (0.1631 nu + 0.8766),
/// G = Y / (2 (1 + nu)) (Li, Xu & Thornton, Powder Technol. 160 (2005) 219).
double rayleigh_time(double radius, double density, double youngs, double poisson) {
  const double shear = youngs / (2.0 * (1.0 + poisson));
  return std::numbers::pi * radius * std::sqrt(density / shear) / (0.1631 * poisson + 0.8766);
}

/// Hertz contact duration t_c = 2.868 (m*^2 / (R* Y*^2 v))^(1/5) (Johnson, Contact Mechanics).
double hertz_time(double m_eff, double r_eff, double y_star, double speed) {
  return 2.868 * std::pow(m_eff * m_eff / (r_eff * y_star * y_star * speed), 0.2);
}

/// Prints the Rayleigh and Hertz time steps of the smallest particle and warns when dt is
/// larger than 20 % of the Rayleigh time.
void report_time_steps(Interpreter& in) {
  Simulation& sim = in.simulation();
  const ParticleStore& p = sim.particles;
  if (p.size() == 0 || !sim.pair) return;
  std::size_t smallest = 0;
  double max_speed = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.radius[i] < p.radius[smallest]) smallest = i;
    max_speed = std::max(max_speed, norm(p.v[i]));
  }
  const int type = p.type[smallest];
  const double youngs = sim.materials.youngs(type), poisson = sim.materials.poisson(type);
  const double t_rayleigh = rayleigh_time(p.radius[smallest], p.density[smallest], youngs, poisson);
  const double speed = std::max(max_speed, 0.1);
  const double y_star = sim.pair->coefficients(type, type).y_star;
  const double t_hertz = hertz_time(0.5 * p.mass[smallest], 0.5 * p.radius[smallest], y_star, speed);
  char line[256];
  std::snprintf(
      line, sizeof line,
      "Time steps: dt = %g s, Rayleigh time %g s (dt = %.1f %%), Hertz time %g s at %g m/s (dt = %.1f %%)\n",
      sim.dt, t_rayleigh, 100.0 * sim.dt / t_rayleigh, t_hertz, speed, 100.0 * sim.dt / t_hertz);
  in.output().print(line);
  if (sim.dt > 0.2 * t_rayleigh)
    in.output().warning("time step " + format_default(sim.dt) + " s exceeds 20 % of the Rayleigh time " +
                        format_default(t_rayleigh) + " s of the smallest particle");
}

/// Steps between two spatial sorts of the particles in memory.
constexpr long long kSortInterval = 1000;

/// Puts particles that are close in space close in memory (results do not change: forces are
/// summed in the order of global ids). Fixes with per-particle state follow by id.
void sort_particles(Simulation& sim) {
  double r_max = 0.0;
  for (double r : sim.particles.radius) r_max = std::max(r_max, r);
  sim.particles.permute(spatial_order(sim.particles, sim.domain, 2.0 * r_max + sim.neighbor_settings.skin));
  for (auto& fix : sim.fixes) fix->reorder(sim);
  sim.last_sort_step = sim.step;
}

bool uses_rolling(const Simulation& sim) {
  return sim.pair && sim.pair->settings().rolling != RollingModel::None;
}

/// The first fix to touch the forces of particles that are not frozen when it is a gravity
/// field, and its acceleration (else none): the Hertz pair loop may add it in the fix's place
/// (compute_forces). A fix before it that touches frozen particles only (fix freeze) works on
/// other particles than gravity, so the two give the same bits in either order.
std::pair<const Fix*, std::optional<BodyAcceleration>> first_gravity(const Simulation& sim) {
  const auto first = std::find_if(sim.fixes.begin(), sim.fixes.end(), [](const std::unique_ptr<Fix>& fix) {
    return fix->modifies_forces() && !fix->touches_only_frozen();
  });
  if (first != sim.fixes.end())
    if (const std::optional<Vec3> g = (*first)->gravity())
      return {first->get(), BodyAcceleration{*g, (*first)->group_bit()}};
  return {nullptr, std::nullopt};
}

/// Evaluates pair and fix forces at the current state, from zero: the pair style sets them
/// (without one they are zeroed), then the fixes add theirs.
/// When the first fix to touch the forces is a gravity field, the Hertz pair loop adds its
/// m g in its last pass over the particles (the bits the fix gives, one pass fewer per step).
void compute_forces(Simulation& sim) {
  const Fix* fused = nullptr;
  if (!sim.pair) {
    std::fill(sim.particles.f.begin(), sim.particles.f.end(), Vec3{});
    std::fill(sim.particles.torque.begin(), sim.particles.torque.end(), Vec3{});
  } else {
    const auto [gravity, body] = first_gravity(sim);
    if (sim.pair->compute_from_zero(sim, body ? &*body : nullptr)) fused = gravity;
  }
  for (auto& fix : sim.fixes)
    if (fix.get() != fused) fix->post_force(sim);
}

/// The fixes' post_force_rows, then (once no other thread reads the particles) their
/// final_integrate_rows, on a thread's rows of the pair loop (the gravity the pair loop added
/// is skipped). With `next_drift`, the integrator does its final_then_initial_rows instead,
/// followed by `next_drift`.
class FixRows final : public RowWork {
 public:
  FixRows(Simulation& sim, const Fix* fused, Fix* integrator, DriftFollowUp* next_drift,
          const std::vector<KineticTally*>& tallies)
      : sim_(sim), fused_(fused), integrator_(integrator), next_drift_(next_drift), tallies_(tallies) {}
  void after_sums(std::ptrdiff_t begin, std::ptrdiff_t end) const override {
    for (auto& fix : sim_.fixes)
      if (fix.get() != fused_) fix->post_force_rows(sim_, begin, end);
  }
  void after_reads(std::ptrdiff_t begin, std::ptrdiff_t end) const override {
    for (auto& fix : sim_.fixes)
      if (next_drift_ && fix.get() == integrator_)
        fix->final_then_initial_rows(sim_, begin, end, *next_drift_, tallies_);
      else
        fix->final_integrate_rows(sim_, begin, end);
  }

 private:
  Simulation& sim_;
  const Fix* fused_;
  Fix* integrator_;
  DriftFollowUp* next_drift_;
  const std::vector<KineticTally*>& tallies_;
};

/// The run's one integrator when it offers Fix::final_then_initial_rows and no other fix
/// integrates, else none.
Fix* fusing_integrator(const Simulation& sim) {
  Fix* integrator = nullptr;
  for (const auto& fix : sim.fixes) {
    if (!fix->integrates()) continue;
    if (integrator) return nullptr;
    integrator = fix.get();
  }
  return integrator && integrator->fuses_steps() ? integrator : nullptr;
}

/// The step's forces (compute_forces), then every fix's final_integrate. When the pair style has
/// the Hertz loop and every fix acts per particle (Fix::acts_per_particle), the fixes'
/// post_force and final_integrate run on each thread's rows in the pair loop's parallel region
/// (PairGranular::compute_from_zero_then), the same bits: one parallel region instead of three
/// or four a step, and the forces and velocities of a thread's particles stay in its core's
/// cache between the pair loop and the integration.
/// With `next_drift`, the integrator may also do the next step's first half (its
/// final_then_initial_rows, each piece followed by `next_drift`) on each thread's rows in that
/// region, and fill `tallies` (Fix::tallies_kinetic); returns whether it did (the next step then
/// starts after its drift).
bool forces_and_final_integrate(Simulation& sim, DriftFollowUp* next_drift,
                                const std::vector<KineticTally*>& tallies = {}) {
  const bool per_particle = sim.pair && sim.pair->has_row_loop() &&
                            std::all_of(sim.fixes.begin(), sim.fixes.end(),
                                        [&](const auto& fix) { return fix->acts_per_particle(sim); });
  if (per_particle) {
    const auto [gravity, body] = first_gravity(sim);
    const Fix* fused = body ? gravity : nullptr;
    Fix* integrator = next_drift ? fusing_integrator(sim) : nullptr;
    if (integrator && !tallies.empty() && !integrator->tallies_kinetic()) integrator = nullptr;
    for (auto& fix : sim.fixes)
      if (fix.get() != fused) fix->before_rows(sim);
    const FixRows rows(sim, fused, integrator, integrator ? next_drift : nullptr, tallies);
    if (sim.pair->compute_from_zero_then(sim, body ? &*body : nullptr, rows)) return integrator != nullptr;
  }
  compute_forces(sim);
  for (auto& fix : sim.fixes) fix->final_integrate(sim);
  return false;
}

/// Whether anything reads the state at the end of step `sim.step`: thermo output, a restart
/// file, a dump, a compute or a fix (their acts_at_step_end). A compute that reads only a
/// kinetic tally (Compute::kinetic_tally) does not count; its tally goes to `tallies`.
bool state_read_at_step_end(Simulation& sim, std::vector<KineticTally*>& tallies) {
  const long long step = sim.step;
  tallies.clear();
  if (sim.thermo.every > 0 && step % sim.thermo.every == 0) return true;
  if (sim.restart.every > 0 && step % sim.restart.every == 0) return true;
  if (std::any_of(sim.dumps.begin(), sim.dumps.end(), [&](const auto& dump) { return dump->due(step); }) ||
      std::any_of(sim.fixes.begin(), sim.fixes.end(),
                  [&](const auto& fix) { return fix->acts_at_step_end(sim); }))
    return true;
  for (auto& compute : sim.computes) {
    if (!compute->acts_at_step_end(sim)) continue;
    KineticTally* tally = compute->kinetic_tally(sim);
    if (!tally) return true;
    tallies.push_back(tally);
  }
  return false;
}

/// The first half of a step's integration: every fix's initial_integrate, then the follow-up
/// of the drift (DriftFollowUp: periodic wrap and, when `check_moved`, the test for a neighbour
/// rebuild), done by the last integrator on its pieces of particles or else in a pass here.
/// Returns whether a particle moved too far (always false without `check_moved`).
bool integrate_first_half(Simulation& sim, bool check_moved) {
  ParticleStore& p = sim.particles;
  const Domain& domain = sim.domain;
  const NeighborList& list = sim.neighbors;
  // A changed particle count means a rebuild anyway (and no per-particle comparison).
  const bool count_changed = check_moved && !list.built_for(p.size());
  DriftFollowUp follow_up = list.drift_follow_up(domain, check_moved && !count_changed);
  Fix* last_integrator = nullptr;
  for (auto& fix : sim.fixes)
    if (fix->integrates()) last_integrator = fix.get();
  bool followed = false;
  for (auto& fix : sim.fixes) {
    if (fix.get() == last_integrator && fix->initial_integrate_then(sim, follow_up))
      followed = true;
    else
      fix->initial_integrate(sim);
  }
  if (!followed) {
    const auto n = static_cast<std::ptrdiff_t>(p.size());
    parallel_region(n, kParallelMinimum, [&](const TeamMember& member) {
      const auto [begin, end] = member.slab(n);
      follow_up.apply(p.x.data(), begin, end);
    });
  }
  return count_changed || follow_up.moved.load(std::memory_order_relaxed);
}

/// Deletes particles outside fixed boundaries (lost ignore) or reports the first one (error);
/// always reports non-finite positions. Returns true when particles were deleted.
bool check_particles(Simulation& sim) {
  ParticleStore& p = sim.particles;
  std::vector<bool> lost;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = p.x[i];
    if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z) || !std::isfinite(p.v[i].x) ||
        !std::isfinite(p.v[i].y) || !std::isfinite(p.v[i].z))
      throw ScriptError("particle " + std::to_string(p.id[i]) +
                        " has a non-finite position or velocity at step " + std::to_string(sim.step) +
                        " (is the time step too large?)");
    for (int d = 0; d < 3; ++d) {
      if (sim.domain.periodic[d] || (x[d] >= sim.domain.lo[d] && x[d] <= sim.domain.hi[d])) continue;
      if (!sim.thermo.lost_ignore)
        throw ScriptError("particle " + std::to_string(p.id[i]) + " left the box through the " +
                          std::string(1, char('x' + d)) + " boundary (" + std::string(1, char('x' + d)) +
                          " = " + format_default(x[d]) + " m) at step " + std::to_string(sim.step) +
                          "; thermo_modify lost ignore deletes lost particles instead");
      if (lost.empty()) lost.assign(p.size(), false);
      lost[i] = true;
    }
  }
  if (lost.empty()) return false;
  const auto count = std::count(lost.begin(), lost.end(), true);
  sim.lost += count;
  p.remove_if(lost);
  return true;
}

/// The live progress line on a terminal and a line every 10 % in the log.
class Progress {
 public:
  Progress(Interpreter& in, long long total) : in_(in), total_(total), start_(wall_seconds()), last_(start_) {
    terminal_ = ::isatty(STDOUT_FILENO) != 0;
  }
  void update(long long done) {
    const double now = wall_seconds();
    const bool log_line = total_ >= 10 && done * 10 / total_ > logged_tenths_;
    if (!log_line && !(terminal_ && now - last_ > 0.5)) return;
    const double elapsed = now - start_;
    const double rate = elapsed > 0 ? done / elapsed : 0.0;
    const double eta = rate > 0 ? (total_ - done) / rate : 0.0;
    const Simulation& sim = in_.simulation();
    char line[256];
    std::snprintf(line, sizeof line,
                  "progress: step %lld (%lld/%lld, %3.0f%%), t = %.6g s, %.3g particle-steps/s, ETA %d:%02d",
                  sim.step, done, total_, 100.0 * done / total_, sim.time, rate * sim.particles.size(),
                  static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
    if (log_line) {
      logged_tenths_ = done * 10 / total_;
      in_.output().print_log(std::string(line) + "\n");
    }
    if (terminal_) {
      std::fprintf(stdout, "\r%s   ", line);
      std::fflush(stdout);
      shown_ = true;
    }
    last_ = now;
  }
  void finish() {
    if (shown_) std::fprintf(stdout, "\r%*s\r", 110, "");
  }

 private:
  Interpreter& in_;
  long long total_;
  double start_, last_;
  long long logged_tenths_ = 0;
  bool terminal_ = false, shown_ = false;
};

/// The collapse summary block: what each compute reports at the end of a run.
void print_summary(Interpreter& in) {
  Simulation& sim = in.simulation();
  std::vector<std::string> lines;
  for (auto& compute : sim.computes) compute->end_of_run(sim, lines);
  if (lines.empty()) return;
  std::string block = "Collapse summary at step " + std::to_string(sim.step) +
                      ", t = " + format_number("%.6g", sim.time) + " s:\n";
  for (const auto& line : lines) block += "  " + line + "\n";
  in.output().print(block);
}

void setup_run(Interpreter& in) {
  Simulation& sim = in.simulation();
  sim.require_box("run");
  if (sim.pair) {
    // LIGGGHTS scripts give the Hooke speed as fix property/global characteristicVelocity.
    if (sim.pair->settings().normal == NormalModel::Hooke && sim.characteristic_velocity > 0.0)
      sim.pair->set_characteristic_velocity(sim.characteristic_velocity);
    sim.pair->setup(sim.materials);
  }
  check_particles(sim);
  // Frozen flags are set afresh by the freeze fixes present now.
  std::fill(sim.particles.frozen.begin(), sim.particles.frozen.end(), std::uint8_t{0});
  for (auto& fix : sim.fixes) fix->setup(sim);
  bool integrated = false;
  for (auto& fix : sim.fixes) integrated = integrated || fix->integrates();
  if (!integrated && sim.particles.size() > 0)
    in.output().warning("no fix integrates the particles (fix nve/sphere)");
  for (auto& x : sim.particles.x) sim.domain.wrap(x);
  ++sim.state_version;  // wrapped positions, frozen velocities, removed particles
  // Sorted on the same schedule as within a run (so a run continued by another, or from a
  // restart file, keeps the memory order, and with it every sum taken in memory order).
  if (sim.last_sort_step < 0 || sim.step - sim.last_sort_step >= kSortInterval) sort_particles(sim);
  sim.neighbors.build(sim.particles, sim.domain, sim.neighbor_settings.skin, uses_rolling(sim));
  report_time_steps(in);
}

}  // namespace

void run_steps(Interpreter& in, long long steps) {
  const std::size_t fluid_cells = in.simulation().fluid ? in.simulation().fluid->cell_count() : 0;
  if (in.safe_mode() &&
      steps * static_cast<long long>(in.simulation().particles.size() + fluid_cells + 1) > 2'000'000)
    throw ScriptError(
        "runs longer than 2e6 particle-steps (fluid cells counted as particles) are not allowed in safe "
        "mode");
  setup_run(in);
  Simulation& sim = in.simulation();
  // After read_restart: the saved step's forces, while the particles are those that were read.
  if (sim.have_restored_forces && !sim.forces_current &&
      particle_state_hash(sim.particles) == sim.restored_particles_hash)
    sim.forces_current = true;
  sim.have_restored_forces = false;
  if (!sim.forces_current) {
    // Forces of the current state without advancing the contact histories (dt = 0 in the
    // tangential and rolling springs): every run step advances them exactly once.
    struct RestoreTimestep {
      Simulation& sim;
      double dt;
      ~RestoreTimestep() { sim.dt = dt; }
    } restore{sim, sim.dt};
    sim.dt = 0.0;
    compute_forces(sim);
  }
  RunClock& clock = sim.clock;
  clock.run_start = wall_seconds();
  clock.last_output = clock.run_start;
  clock.run_start_step = sim.step;
  clock.last_output_step = sim.step;
  print_thermo_header(in);
  print_thermo_line(in);
  // Output fixes see the first state of a run as LAMMPS's setup does (each guards against
  // writing the same step twice when one run continues another).
  sim.halt_requested = false;
  for (auto& fix : sim.fixes) fix->end_of_step(sim);
  for (auto& dump : sim.dumps) dump->maybe_write(sim);
  Progress progress(in, steps);
  const NeighborSettings& neighbor = sim.neighbor_settings;
  long long last_build = sim.step;
  const double run_start = clock.run_start;
  const long long first_step = sim.step;
  const long long builds_before = sim.neighbors.builds();
  // Whether the step's first half was done with the previous step's second half (then
  // `drift_moved` says whether a particle moved too far).
  bool drifted = false, drift_moved = false;
  std::vector<KineticTally*> tallies;  // the computes' tallies for the fused steps
  auto rebuild_due = [&](long long step) {
    return step - last_build >= neighbor.delay && step % neighbor.every == 0;
  };
  for (long long k = 1; k <= steps && !sim.halt_requested; ++k) {
    const bool due = rebuild_due(sim.step + 1);
    const bool moved = drifted ? drift_moved : integrate_first_half(sim, due && neighbor.check);
    drifted = false;
    ++sim.step;
    sim.time += sim.dt;
    if (due && (!neighbor.check || moved)) {
      // Lost and non-finite particles are looked for whenever the list is rebuilt (as LAMMPS
      // does); a particle cannot get further than skin/2 beyond a boundary before that.
      if (check_particles(sim)) {
        std::fill(sim.particles.frozen.begin(), sim.particles.frozen.end(), std::uint8_t{0});
        for (auto& fix : sim.fixes) fix->setup(sim);
      }
      if (sim.step - sim.last_sort_step >= kSortInterval) sort_particles(sim);
      sim.neighbors.build(sim.particles, sim.domain, neighbor.skin, uses_rolling(sim));
      last_build = sim.step;
    }
    // When nothing reads the state between this step and the next, the next step's drift is done
    // with this step's second half kick (one parallel region a step instead of two). Not while
    // a signal waits: its handler needs the end of a step.
    if (k < steps && !state_read_at_step_end(sim, tallies) && pending_signal() == 0) {
      const bool check = rebuild_due(sim.step + 1) && neighbor.check;
      // A changed particle count means a rebuild anyway (integrate_first_half).
      const bool count_changed = check && !sim.neighbors.built_for(sim.particles.size());
      DriftFollowUp follow_up = sim.neighbors.drift_follow_up(sim.domain, check && !count_changed);
      drifted = forces_and_final_integrate(sim, &follow_up, tallies);
      drift_moved = count_changed || follow_up.moved.load(std::memory_order_relaxed);
      if (drifted)
        for (KineticTally* tally : tallies) tally->step = sim.step;
    } else {
      forces_and_final_integrate(sim, nullptr);
    }
    ++sim.state_version;
    for (auto& compute : sim.computes) compute->end_of_step(sim);
    for (auto& fix : sim.fixes) fix->end_of_step(sim);
    if ((sim.thermo.every > 0 && sim.step % sim.thermo.every == 0) || k == steps || sim.halt_requested)
      print_thermo_line(in);
    for (auto& dump : sim.dumps) dump->maybe_write(sim);
    if (sim.restart.every > 0 && sim.step % sim.restart.every == 0)
      write_periodic_restart(sim, true);  // end of a step: forces current
    progress.update(k);
    if (const int signal = drifted ? 0 : pending_signal()) {
      progress.finish();
      sim.forces_current = true;
      throw ScriptError(interrupt_message(sim, signal));
    }
  }
  progress.finish();
  sim.forces_current = true;
  const double seconds = wall_seconds() - run_start;
  char line[256];
  std::snprintf(
      line, sizeof line,
      "Loop time of %g on 1 procs for %lld steps with %zu atoms (%.4g particle-steps/s, %lld neighbour "
      "builds, %zu pairs, %zu contacts)\n",
      seconds, sim.step - first_step, sim.particles.size(),
      seconds > 0
          ? static_cast<double>(sim.particles.size()) * static_cast<double>(sim.step - first_step) / seconds
          : 0.0,
      sim.neighbors.builds() - builds_before, sim.neighbors.pair_count(), sim.neighbors.touching_count());
  in.output().print(line);
  for (auto& fix : sim.fixes)
    if (const std::string report = fix->run_report(sim); !report.empty()) in.output().print(report);
  if (sim.lost > 0) in.output().print("Lost particles so far: " + std::to_string(sim.lost) + "\n");
  print_summary(in);
}

void register_run_commands(Interpreter& interpreter) {
  interpreter.add_command("timestep", [](Interpreter& in, Arguments& args) {
    in.simulation().dt = args.positive("time step");
    args.finish();
  });
  interpreter.add_command(
      "run",
      [](Interpreter& in, Arguments& args) {
        long long steps = args.integer_at_least("number of steps", 0);
        bool upto = false;
        long long every = 0;
        std::vector<std::string> commands;
        while (!args.done()) {
          const std::string keyword = args.keyword("run keyword", {"upto", "every"});
          if (keyword == "upto") {
            upto = true;
          } else {
            every = args.integer_at_least("run every M", 1);
            commands = args.rest();
          }
        }
        Simulation& sim = in.simulation();
        if (upto) {
          if (steps < sim.step)
            throw ScriptError("run upto " + std::to_string(steps) + " is before the current step " +
                              std::to_string(sim.step));
          steps -= sim.step;
        }
        if (every == 0) {
          run_steps(in, steps);
          return;
        }
        for (long long done = 0; done < steps;) {
          const long long chunk = std::min(every, steps - done);
          run_steps(in, chunk);
          done += chunk;
          if (in.simulation().halt_requested) break;  // fix halt ended the run
          for (const auto& command : commands) {
            if (command == "NULL") continue;
            in.execute(command);
          }
        }
      },
      Interpreter::Effect::KeepsState);
}

}  // namespace talus
