/// \brief The command interpreter: reads scripts (files, standard input, strings), substitutes
/// variables, dispatches each command to its handler, and runs the flow-control commands (jump,
/// label, include, if, next). Every ScriptError thrown by a command leaves here as a LocatedError
/// naming the file, the line and the command.
#pragma once

#include <functional>
#include <istream>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/output.h"
#include "core/simulation.h"
#include "script/arguments.h"
#include "script/expression.h"
#include "script/lexer.h"
#include "script/variables.h"

namespace talus {

/// Where echoed commands go (the `echo` command and the `-echo` switch).
enum class EchoMode { None, Screen, Log, Both };

/// Runs scripts. Commands are registered by name; each module adds its own with a
/// `register_*_commands(Interpreter&)` function.
class Interpreter {
 public:
  using Command = std::function<void(Interpreter&, Arguments&)>;

  explicit Interpreter(Output& output);
  ~Interpreter();
  Interpreter(const Interpreter&) = delete;
  Interpreter& operator=(const Interpreter&) = delete;

  /// Whether a command can change the simulation state (and so invalidate its forces).
  enum class Effect { ChangesState, KeepsState };
  /// Registers a command; a duplicate name is a programming error (std::logic_error).
  void add_command(const std::string& name, Command handler, Effect effect = Effect::ChangesState);
  [[nodiscard]] bool has_command(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> command_names() const;

  /// Runs a script file to its end (or to `quit`). A missing file is a ScriptError.
  void run_file(const std::string& path);
  /// Runs commands from a stream (standard input); `name` is used in messages.
  void run_stream(std::istream& stream, const std::string& name);
  /// Runs the text of a script held in memory (tests, the fuzzer).
  void run_string(const std::string& text, const std::string& name = "<string>");
  /// Executes one command line: comment removal, substitution, splitting, dispatch. Used by
  /// `if`, `run every` and the like; errors carry the location of the line being executed.
  void execute(std::string_view line);

  /// `$`-substitution of `text` (as the interpreter does for a command line). With
  /// `respect_quotes` false, quoted text is substituted too (print and if do that).
  std::string substitute_text(std::string_view text, bool respect_quotes = true);
  /// Evaluates an `if` condition: a numeric expression, or `A == B` / `A != B` between words.
  bool evaluate_condition(const std::string& condition);

  Output& output() { return *output_; }
  VariableStore& variables() { return variables_; }
  Evaluator& evaluator() { return evaluator_; }
  Simulation& simulation() { return *simulation_; }

  /// Replaces the simulation with a fresh one; variables stay (the `clear` command).
  void clear_simulation();
  /// Called after each `clear` (and at start): modules re-add their evaluator extensions here.
  void on_clear(std::function<void(Interpreter&)> hook);

  void set_echo(EchoMode mode) { echo_ = mode; }
  [[nodiscard]] EchoMode echo() const { return echo_; }
  /// Safe mode (the fuzzer): no shell, no file access, a cap on the number of commands.
  void set_safe_mode(bool safe) { safe_mode_ = safe; }
  [[nodiscard]] bool safe_mode() const { return safe_mode_; }
  /// Throws ScriptError in safe mode; `what` names the refused action.
  void require_unsafe(const std::string& what) const;

  /// Flow control used by the built-in commands.
  void jump(const std::string& file, const std::string& label);
  void include(const std::string& path);
  void set_skip_next_jump() { skip_next_jump_ = true; }

  /// The file and line of the command being executed.
  [[nodiscard]] const std::string& current_file() const { return current_file_; }
  [[nodiscard]] int current_line() const { return current_line_; }

 private:
  struct Source;
  void run_sources();
  void dispatch(std::vector<std::string> words);
  std::unique_ptr<Source> open_file(const std::string& path);

  Output* output_;
  Evaluator evaluator_;
  VariableStore variables_;
  std::unique_ptr<Simulation> simulation_;
  struct CommandEntry {
    Command handler;
    Effect effect;
  };
  std::map<std::string, CommandEntry, std::less<>> commands_;
  std::vector<std::function<void(Interpreter&)>> clear_hooks_;
  std::vector<std::unique_ptr<Source>> sources_;

  EchoMode echo_ = EchoMode::Log;
  bool safe_mode_ = false;
  long long commands_run_ = 0;
  bool skip_next_jump_ = false;
  std::string label_wanted_;
  std::string jump_file_;
  int jump_line_ = 0;
  std::string current_file_ = "<none>";
  int current_line_ = 0;
};

/// Registers the commands of the input language itself (variable, next, jump, label, if,
/// include, print, log, echo, shell, clear, quit, units).
void register_script_commands(Interpreter& interpreter);

}  // namespace talus
