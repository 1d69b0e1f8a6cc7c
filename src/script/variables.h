/// \brief Script variables, with the styles and redefinition rules of the LAMMPS `variable`
/// command: index, loop, equal, string, format, getenv, atom (and `delete`).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace talus {

class Evaluator;

/// One variable. Index and loop variables step through values with `next`; equal variables
/// hold a formula evaluated each time they are used; format and getenv are evaluated on use;
/// atom variables hold a formula evaluated once per particle (in dumps, see atom_variables.h).
struct Variable {
  enum class Style { Index, Loop, Equal, String, Format, Getenv, Atom };
  Style style = Style::String;
  std::vector<std::string> values;  ///< index: the list; string/equal/getenv: one entry
  std::size_t current = 0;          ///< index: position in `values`
  long long loop_first = 1;         ///< loop: first value
  long long loop_last = 1;          ///< loop: last value
  long long loop_value = 1;         ///< loop: current value
  int pad_width = 0;                ///< loop with `pad`: zero-padded width
  std::string format_source;        ///< format: the equal variable formatted
  std::string format_spec;          ///< format: the printf format
};

/// All variables by name, with the rules for defining, reading and advancing them.
class VariableStore {
 public:
  explicit VariableStore(Evaluator& evaluator) : evaluator_(&evaluator) {}

  /// Executes the arguments of a `variable` command (name style args...).
  void define(const std::vector<std::string>& arguments);
  /// Defines an index variable unless one of that name exists (what `-var` does).
  void define_index(const std::string& name, const std::vector<std::string>& values);
  void define_string(const std::string& name, const std::string& value);

  /// Advances each named variable (the `next` command). Returns true when at least one of them
  /// ran out of values; exhausted variables are deleted.
  bool next(const std::vector<std::string>& names);

  [[nodiscard]] bool exists(const std::string& name) const { return variables_.count(name) > 0; }
  /// The text that `${name}` substitutes. Throws ScriptError for an undefined name.
  [[nodiscard]] std::string text(const std::string& name) const;
  /// The number that `v_name` yields. Throws ScriptError for an undefined or non-numeric one.
  [[nodiscard]] double number(const std::string& name) const;
  [[nodiscard]] const Variable* find(const std::string& name) const;
  void remove(const std::string& name) { variables_.erase(name); }
  [[nodiscard]] std::vector<std::string> names() const;

 private:
  [[noreturn]] void undefined(const std::string& name) const;
  Evaluator* evaluator_;
  std::map<std::string, Variable> variables_;
};

}  // namespace talus
