/// \brief Computes: diagnostics of a group of particles, read as `c_ID[name]` or `c_ID[i]` in
/// thermo, variables and fix ave/time (LAMMPS semantics: a compute's values are those of the
/// current state). Computes that follow a quantity in time (averages, peaks, stoppage) sample it
/// at the end of run steps through end_of_step, before fixes' end_of_step runs.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/kinetic_tally.h"
#include "core/registry.h"
#include "script/arguments.h"

namespace talus {

struct Simulation;
class Interpreter;

/// Base of every compute style. Its values form a named vector.
class Compute {
 public:
  Compute(std::string id, std::string group, unsigned group_bit)
      : id_(std::move(id)), group_(std::move(group)), group_bit_(group_bit) {}
  virtual ~Compute() = default;

  [[nodiscard]] const std::string& id() const { return id_; }
  [[nodiscard]] const std::string& group() const { return group_; }
  [[nodiscard]] unsigned group_bit() const { return group_bit_; }
  [[nodiscard]] virtual const char* style() const = 0;

  /// Names of the vector entries, in index order (c_ID[1] is names()[0]).
  [[nodiscard]] virtual const std::vector<std::string>& names() const = 0;
  /// Entry `k` (0-based) at the current state. Throws ScriptError when it cannot be given (a
  /// normalised value without the scales it needs).
  virtual double value(Simulation& sim, std::size_t k) = 0;
  /// Index of entry `name`, or of the 1-based number `name`; ScriptError naming the entries otherwise.
  [[nodiscard]] std::size_t index_of(const std::string& name) const;

  /// At the end of every run step. A compute that overrides it must also override
  /// acts_at_step_end.
  virtual void end_of_step(Simulation&) {}
  /// Whether end_of_step reads the state at the end of step `sim.step` (as
  /// Fix::acts_at_step_end: the default, false, is for computes without end_of_step).
  [[nodiscard]] virtual bool acts_at_step_end(const Simulation&) const { return false; }
  /// When all that end_of_step reads at the end of step `sim.step` is the kinetic energy of a
  /// group, the tally it takes it from (its group and axes set, its blocks sized), else null: an
  /// integrator that fuses the step with the next one then fills it (Fix::tallies_kinetic).
  virtual KineticTally* kinetic_tally(const Simulation&) { return nullptr; }
  /// At the end of every run: files written, and the lines this compute adds to the summary
  /// block of the log (none by default).
  virtual void end_of_run(Simulation&, std::vector<std::string>& /*summary*/) {}
  /// The compute's state for a restart file (its time origin, averages, histories), given back to
  /// a compute of the same ID and style defined after read_restart.
  [[nodiscard]] virtual std::string save_state() const { return {}; }
  virtual void restore_state(const std::string& /*bytes*/) {}
  /// `compute_modify ID reset`: the time origin, reference energy and averages start again now.
  virtual void reset(Simulation&) {}

 private:
  std::string id_;
  std::string group_;
  unsigned group_bit_;
};

/// What a compute constructor gets.
struct ComputeContext {
  std::string id;
  std::string group;
  unsigned group_bit;
  Arguments& args;
  Simulation& sim;
  Interpreter& interpreter;  ///< safe-mode checks for styles that write files
};

using ComputeRegistry = Registry<Compute, ComputeContext&>;
ComputeRegistry make_compute_registry();

/// Registers compute, uncompute, compute_modify and `c_ID` in expressions.
void register_compute_commands(Interpreter& interpreter);

}  // namespace talus
