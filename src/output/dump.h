/// \brief Particle dumps (`dump ID GROUP STYLE N FILE ...`, `dump_modify`, `undump`): a
/// registry of dump styles, written at every N-th step of a run (and at its start when the
/// step is a multiple of N, unless already written for that step).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/registry.h"
#include "script/arguments.h"

namespace talus {

class Interpreter;
struct Simulation;

/// Base of every dump style.
class Dump {
 public:
  Dump(std::string id, std::string group, unsigned group_bit, long long every, std::string file)
      : id_(std::move(id)),
        group_(std::move(group)),
        group_bit_(group_bit),
        every_(every),
        file_(std::move(file)) {}
  virtual ~Dump() = default;

  [[nodiscard]] const std::string& id() const { return id_; }
  [[nodiscard]] long long every() const { return every_; }
  void set_every(long long every) { every_ = every; }
  /// Writes a snapshot when `sim.step` is due and was not written yet.
  void maybe_write(const Simulation& sim);
  /// Whether maybe_write writes at `step`.
  [[nodiscard]] bool due(long long step) const {
    return every_ > 0 && step % every_ == 0 && step != last_written_;
  }
  /// Applies one dump_modify keyword (with its arguments) that the style understands.
  virtual bool modify(const std::string& keyword, Arguments& args) = 0;
  /// Flushes and closes open files (at the end of the program or on undump).
  virtual void close() {}

 protected:
  /// Writes one snapshot of the group at the current step.
  virtual void write(const Simulation& sim) = 0;
  /// The file name for this step: `*` replaced by the step number.
  [[nodiscard]] std::string file_for_step(long long step) const;
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] unsigned group_bit() const { return group_bit_; }

 private:
  std::string id_;
  std::string group_;
  unsigned group_bit_;
  long long every_;
  std::string file_;
  long long last_written_ = -1;
};

/// What a dump constructor gets.
struct DumpContext {
  std::string id;
  std::string group;
  unsigned group_bit;
  long long every;
  std::string file;
  Arguments& args;
  Interpreter& interpreter;  ///< for v_NAME fields (atom-style variables)
};

using DumpRegistry = Registry<Dump, DumpContext&>;
DumpRegistry make_dump_registry();

/// Registers dump, dump_modify, undump.
void register_dump_commands(Interpreter& interpreter);

}  // namespace talus
