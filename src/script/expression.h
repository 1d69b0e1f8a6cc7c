/// \brief The equal-style expression language of LAMMPS variables: numbers, + - * / ^ %,
/// comparisons, && || !, parentheses, math functions, the constant PI and `v_name` references.
/// Later modules extend it without touching the parser: thermo keywords (`step`), prefixed
/// references (`c_ID`, `c_ID[i]`, `f_ID`) and functions with word arguments (`count(group)`).
#pragma once

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace talus {

class Evaluator;

/// A function callable from expressions. It receives its arguments unevaluated (as text) so
/// that group functions can take names; numeric functions call `evaluator.evaluate(arg)`.
struct ExpressionFunction {
  int min_args;
  int max_args;
  std::function<double(Evaluator&, const std::vector<std::string>&)> call;
};

/// Evaluates expressions. Precedence follows LAMMPS: unary - and ! highest, then ^ (left to
/// right), * / %, + -, < <= > >=, == !=, &&, ||. Every failure (syntax, unknown name, division
/// by zero, a result that is not finite) throws ScriptError naming the expression.
class Evaluator {
 public:
  /// Numeric value of variable `name` (for `v_name`); installed by the interpreter.
  using VariableLookup = std::function<double(const std::string& name)>;
  /// Value of a prefixed reference such as `c_ID` (`index` empty) or `c_ID[2]`.
  using ReferenceLookup = std::function<double(const std::string& id, const std::string& index)>;

  Evaluator();

  double evaluate(std::string_view expression);

  void set_variable_lookup(VariableLookup lookup) { variable_lookup_ = std::move(lookup); }
  /// Adds a bare keyword (thermo keywords: step, time, atoms, ...).
  void add_keyword(const std::string& name, std::function<double()> value);
  /// Adds a prefix such as "c_" or "f_" with the function that resolves it.
  void add_reference(const std::string& prefix, ReferenceLookup lookup);
  /// Adds a function; replaces one of the same name.
  void add_function(const std::string& name, ExpressionFunction function);
  /// Removes every keyword, reference and function added after construction (`clear`).
  void reset_extensions();

  [[nodiscard]] bool has_function(const std::string& name) const;
  [[nodiscard]] bool has_keyword(const std::string& name) const;

 private:
  friend class ExpressionParser;
  void add_builtin_functions();

  VariableLookup variable_lookup_;
  std::map<std::string, std::function<double()>> keywords_;
  std::map<std::string, ReferenceLookup> references_;
  std::map<std::string, ExpressionFunction> functions_;
  std::map<std::string, ExpressionFunction> builtin_functions_;
  int depth_ = 0;
};

}  // namespace talus
