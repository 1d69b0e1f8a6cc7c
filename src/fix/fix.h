/// \brief Fixes: operations applied to a group of particles during a run (integrators, body
/// forces, walls, constraints). A run calls each fix's hooks once per step, in the order the
/// fixes were defined, as LAMMPS does; a virtual call per fix and step, never per particle pair.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "core/domain.h"
#include "core/kinetic_tally.h"
#include "core/registry.h"
#include "core/vec3.h"
#include "script/arguments.h"

namespace talus {

struct Simulation;
class Interpreter;

/// Base of every fix style.
class Fix {
 public:
  Fix(std::string id, std::string group, unsigned group_bit)
      : id_(std::move(id)), group_(std::move(group)), group_bit_(group_bit) {}
  virtual ~Fix() = default;

  [[nodiscard]] const std::string& id() const { return id_; }
  [[nodiscard]] const std::string& group() const { return group_; }
  [[nodiscard]] unsigned group_bit() const { return group_bit_; }
  [[nodiscard]] virtual const char* style() const = 0;

  /// Before the first step of every run (particles, materials and pair style are known).
  virtual void setup(Simulation&) {}
  /// First half of velocity Verlet: half kick and drift. A fix with this hook must say it
  /// integrates() (the run loop asks the last such fix for initial_integrate_then).
  virtual void initial_integrate(Simulation&) {}
  /// initial_integrate, then `follow_up` on every particle (not only the group's), piece by
  /// piece right after the drift; returns false, having done nothing, when the fix does not
  /// offer it (the run loop then calls initial_integrate and does the follow-up itself).
  virtual bool initial_integrate_then(Simulation&, DriftFollowUp&) { return false; }
  /// After the pair forces: body forces, walls, constraints.
  virtual void post_force(Simulation&) {}
  /// Second half kick. Like initial_integrate, only for fixes that say integrates().
  virtual void final_integrate(Simulation&) {}
  /// At the end of every step, after the computes' own end_of_step (output and averaging fixes).
  /// A fix that overrides it must also override acts_at_step_end.
  virtual void end_of_step(Simulation&) {}
  /// Whether end_of_step does anything (reads the state, writes, ends the run) at the end of
  /// step `sim.step`: an override answers true when in doubt; the default, false, is for fixes
  /// without end_of_step. When no fix, compute or output acts there, the run may
  /// do the next step's initial_integrate together with this step's final_integrate
  /// (final_then_initial_rows), and end_of_step then sees the state after that drift.
  [[nodiscard]] virtual bool acts_at_step_end(const Simulation&) const { return false; }
  /// After the particles were reordered in memory (per-particle state must follow the ids).
  virtual void reorder(Simulation&) {}
  /// When the fix is removed (`unfix`).
  virtual void on_remove(Simulation&) {}
  /// Value for `f_ID` in expressions and thermo (nullopt: the fix has none).
  [[nodiscard]] virtual std::optional<double> scalar(const Simulation&) const { return std::nullopt; }
  /// The acceleration this fix applies to its group, for styles that are a gravity field: their
  /// post_force adds exactly m a to each of the group's particles that are not frozen, which
  /// the pair loop may do in the fix's place (compute_forces).
  [[nodiscard]] virtual std::optional<Vec3> gravity() const { return std::nullopt; }
  /// Entry `index` (1-based) of the fix's vector for `f_ID[i]` (nullopt: no such entry).
  [[nodiscard]] virtual std::optional<double> vector_value(const Simulation&, std::size_t) const {
    return std::nullopt;
  }
  /// The fix's state for a restart file (empty: none). A fix of the same ID and style defined
  /// after read_restart gets it back through restore_state.
  [[nodiscard]] virtual std::string save_state(const Simulation&) const { return {}; }
  virtual void restore_state(Simulation&, const std::string& /*bytes*/) {}
  /// A line for the log after each run (empty: none); statistics restart after it.
  virtual std::string run_report(const Simulation&) { return {}; }
  /// False for a fix whose post_force never touches forces or torques (the default, true, is
  /// the safe answer): a run then knows which fix is the first to add to the pair forces.
  [[nodiscard]] virtual bool modifies_forces() const { return true; }
  /// True for a fix whose post_force reads and writes the forces of frozen particles only (fix
  /// freeze): a gravity field, which skips them, may then be applied before it.
  [[nodiscard]] virtual bool touches_only_frozen() const { return false; }
  /// True for time integrators (a run warns when no fix moves the particles).
  [[nodiscard]] virtual bool integrates() const { return false; }
  /// True for a fix whose post_force and final_integrate, in the step about to be computed
  /// (sim.step, already advanced), act on each particle alone: what they
  /// read of a particle is its own state (and the fix's own data for it), what they write its
  /// own force, torque, velocity and spin. The run may then call, on each thread, before_rows
  /// once (on the calling thread, before the pair loop), post_force_rows for that thread's rows
  /// [begin, end) of the pair loop and final_integrate_rows for pieces of them (each starting at
  /// a multiple of NeighborList::kRowAlignment, once the other threads' pairs no longer read
  /// their particles), in place of post_force and final_integrate (run_steps: one parallel
  /// region a step instead of three). The rows of all threads cover every particle once; the
  /// results must be those of post_force and final_integrate, to the bit. The row hooks must
  /// not throw (the other threads would wait for ever).
  [[nodiscard]] virtual bool acts_per_particle(const Simulation&) const { return false; }
  virtual void before_rows(Simulation&) {}
  virtual void post_force_rows(Simulation&, std::ptrdiff_t /*begin*/, std::ptrdiff_t /*end*/) {}
  virtual void final_integrate_rows(Simulation&, std::ptrdiff_t /*begin*/, std::ptrdiff_t /*end*/) {}
  /// True for an integrator that offers final_then_initial_rows.
  [[nodiscard]] virtual bool fuses_steps() const { return false; }
  /// True when its final_then_initial_rows also fills the `tallies` it is given.
  [[nodiscard]] virtual bool tallies_kinetic() const { return false; }
  /// final_integrate_rows on [begin, end), then the next step's initial_integrate on the same
  /// rows, each piece followed by `follow_up` (initial_integrate_then): the bits of the two
  /// hooks called one after the other. With tallies_kinetic, it also sets each tally's blocks
  /// of those rows (the rows start at a multiple of the block size) from the velocities
  /// between the two halves. Must not throw (see acts_per_particle).
  virtual void final_then_initial_rows(Simulation&, std::ptrdiff_t /*begin*/, std::ptrdiff_t /*end*/,
                                       DriftFollowUp& /*follow_up*/,
                                       const std::vector<KineticTally*>& /*tallies*/) {}

 private:
  std::string id_;
  std::string group_;
  unsigned group_bit_;
};

/// What a fix constructor gets: its id and group, the arguments after the style, the simulation.
struct FixContext {
  std::string id;
  std::string group;
  unsigned group_bit;
  Arguments& args;
  Simulation& sim;
  Interpreter& interpreter;  ///< for fixes that evaluate expressions or print (ave/time, print)
};

using FixRegistry = Registry<Fix, FixContext&>;
FixRegistry make_fix_registry();

}  // namespace talus
