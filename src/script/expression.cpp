#include "script/expression.h"

#include <cctype>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/strings.h"

namespace talus {

/// Recursive-descent parser over one expression; evaluates as it parses.
class ExpressionParser {
 public:
  ExpressionParser(Evaluator& evaluator, std::string_view text) : evaluator_(evaluator), text_(text) {}

  double parse() {
    const double value = parse_or();
    skip_space();
    if (position_ < text_.size())
      fail("unexpected '" + std::string(text_.substr(position_, 1)) + "' at position " +
           std::to_string(position_ + 1));
    return value;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw ScriptError("in expression '" + std::string(text_) + "': " + what);
  }

  void skip_space() {
    while (position_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[position_])))
      ++position_;
  }

  bool accept(std::string_view token) {
    skip_space();
    if (text_.substr(position_, token.size()) != token) return false;
    position_ += token.size();
    return true;
  }

  double parse_or() {
    double value = parse_and();
    while (true) {
      if (accept("||")) {
        const double right = parse_and();
        value = (value != 0.0 || right != 0.0) ? 1.0 : 0.0;
      } else if (accept("|^")) {
        const double right = parse_and();
        value = ((value != 0.0) != (right != 0.0)) ? 1.0 : 0.0;
      } else {
        return value;
      }
    }
  }

  double parse_and() {
    double value = parse_equality();
    while (accept("&&")) {
      const double right = parse_equality();
      value = (value != 0.0 && right != 0.0) ? 1.0 : 0.0;
    }
    return value;
  }

  double parse_equality() {
    double value = parse_relational();
    while (true) {
      if (accept("==")) {
        value = value == parse_relational() ? 1.0 : 0.0;
      } else if (accept("!=")) {
        value = value != parse_relational() ? 1.0 : 0.0;
      } else {
        return value;
      }
    }
  }

  double parse_relational() {
    double value = parse_additive();
    while (true) {
      if (accept("<=")) {
        value = value <= parse_additive() ? 1.0 : 0.0;
      } else if (accept(">=")) {
        value = value >= parse_additive() ? 1.0 : 0.0;
      } else if (accept("<")) {
        value = value < parse_additive() ? 1.0 : 0.0;
      } else if (accept(">")) {
        value = value > parse_additive() ? 1.0 : 0.0;
      } else {
        return value;
      }
    }
  }

  double parse_additive() {
    double value = parse_multiplicative();
    while (true) {
      if (accept("+")) {
        value += parse_multiplicative();
      } else if (accept("-")) {
        value -= parse_multiplicative();
      } else {
        return value;
      }
    }
  }

  double parse_multiplicative() {
    double value = parse_power();
    while (true) {
      if (accept("*")) {
        value *= parse_power();
      } else if (accept("/")) {
        const double divisor = parse_power();
        if (divisor == 0.0) fail("division by zero");
        value /= divisor;
      } else if (accept("%")) {
        const double divisor = parse_power();
        if (divisor == 0.0) fail("modulo by zero");
        value = std::fmod(value, divisor);
      } else {
        return value;
      }
    }
  }

  double parse_power() {
    double value = parse_unary();
    while (accept("^")) {
      const double exponent = parse_unary();
      if (value == 0.0 && exponent < 0.0) fail("zero to a negative power");
      value = std::pow(value, exponent);
      if (std::isnan(value)) fail("negative number to a fractional power");
    }
    return value;
  }

  double parse_unary() {
    if (accept("-")) return -parse_unary();
    skip_space();
    if (text_.substr(position_, 2) != "!=" && accept("!")) return parse_unary() == 0.0 ? 1.0 : 0.0;
    if (accept("+")) return parse_unary();
    return parse_primary();
  }

  double parse_primary() {
    skip_space();
    if (position_ >= text_.size()) fail("unexpected end, a value is missing");
    const char c = text_[position_];
    if (c == '(') {
      ++position_;
      const double value = parse_or();
      if (!accept(")")) fail("missing ')'");
      return value;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') return parse_number();
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') return parse_name();
    fail("unexpected '" + std::string(1, c) + "' at position " + std::to_string(position_ + 1));
  }

  double parse_number() {
    const std::size_t start = position_;
    while (position_ < text_.size() &&
           (std::isdigit(static_cast<unsigned char>(text_[position_])) || text_[position_] == '.'))
      ++position_;
    if (position_ < text_.size() && (text_[position_] == 'e' || text_[position_] == 'E')) {
      std::size_t exponent = position_ + 1;
      if (exponent < text_.size() && (text_[exponent] == '+' || text_[exponent] == '-')) ++exponent;
      if (exponent < text_.size() && std::isdigit(static_cast<unsigned char>(text_[exponent]))) {
        position_ = exponent;
        while (position_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[position_])))
          ++position_;
      }
    }
    const auto number = parse_double(text_.substr(start, position_ - start));
    if (!number) fail("malformed number '" + std::string(text_.substr(start, position_ - start)) + "'");
    return *number;
  }

  /// Reads the text between a bracket at `position_` and its match, advancing past it.
  std::string take_bracketed(char open, char close) {
    int depth = 0;
    const std::size_t start = position_;
    for (; position_ < text_.size(); ++position_) {
      if (text_[position_] == open) ++depth;
      if (text_[position_] == close && --depth == 0) {
        ++position_;
        return std::string(text_.substr(start + 1, position_ - start - 2));
      }
    }
    fail(std::string("missing '") + close + "'");
  }

  /// Splits function arguments at top-level commas.
  static std::vector<std::string> split_arguments(const std::string& inside) {
    std::vector<std::string> arguments;
    int depth = 0;
    std::string current;
    for (char c : inside) {
      if (c == '(' || c == '[') ++depth;
      if (c == ')' || c == ']') --depth;
      if (c == ',' && depth == 0) {
        arguments.push_back(current);
        current.clear();
      } else {
        current += c;
      }
    }
    arguments.push_back(current);
    for (auto& argument : arguments) {
      const auto first = argument.find_first_not_of(" \t");
      const auto last = argument.find_last_not_of(" \t");
      argument = first == std::string::npos ? std::string() : argument.substr(first, last - first + 1);
    }
    if (arguments.size() == 1 && arguments[0].empty()) arguments.clear();
    return arguments;
  }

  double parse_name() {
    const std::size_t start = position_;
    while (position_ < text_.size() &&
           (std::isalnum(static_cast<unsigned char>(text_[position_])) || text_[position_] == '_'))
      ++position_;
    const std::string name(text_.substr(start, position_ - start));

    if (position_ < text_.size() && text_[position_] == '(') {
      const auto arguments = split_arguments(take_bracketed('(', ')'));
      return call_function(name, arguments);
    }
    if (name == "PI") return std::numbers::pi;
    if (const auto keyword = evaluator_.keywords_.find(name); keyword != evaluator_.keywords_.end())
      return keyword->second();
    if (name.size() > 2 && name.compare(0, 2, "v_") == 0) {
      if (!evaluator_.variable_lookup_) fail("variables are not available here");
      return evaluator_.variable_lookup_(name.substr(2));
    }
    for (const auto& [prefix, lookup] : evaluator_.references_) {
      if (name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0) {
        std::string index;
        if (position_ < text_.size() && text_[position_] == '[') index = take_bracketed('[', ']');
        return lookup(name.substr(prefix.size()), index);
      }
    }
    fail("unknown name '" + name + "'");
  }

  double call_function(const std::string& name, const std::vector<std::string>& arguments) {
    const ExpressionFunction* function = nullptr;
    if (auto it = evaluator_.functions_.find(name); it != evaluator_.functions_.end())
      function = &it->second;
    else if (auto builtin = evaluator_.builtin_functions_.find(name);
             builtin != evaluator_.builtin_functions_.end())
      function = &builtin->second;
    if (function == nullptr) {
      std::vector<std::string> known;
      for (const auto& entry : evaluator_.builtin_functions_) known.push_back(entry.first);
      for (const auto& entry : evaluator_.functions_) known.push_back(entry.first);
      const std::string suggestion = closest_match(name, known);
      fail("unknown function '" + name + "()'" +
           (suggestion.empty() ? std::string() : "; did you mean '" + suggestion + "()'?"));
    }
    const int count = static_cast<int>(arguments.size());
    if (count < function->min_args || count > function->max_args) {
      const std::string expected =
          function->min_args == function->max_args
              ? std::to_string(function->min_args)
              : std::to_string(function->min_args) + " to " + std::to_string(function->max_args);
      fail(name + "() takes " + expected + " argument(s), got " + std::to_string(count));
    }
    for (const auto& argument : arguments)
      if (argument.empty()) fail(name + "() has an empty argument");
    return function->call(evaluator_, arguments);
  }

  Evaluator& evaluator_;
  std::string_view text_;
  std::size_t position_ = 0;
};

Evaluator::Evaluator() {
  add_builtin_functions();
}

double Evaluator::evaluate(std::string_view expression) {
  if (depth_ > 64)
    throw ScriptError("expression nesting deeper than 64 levels (does a variable refer to itself?)");
  ++depth_;
  struct DepthGuard {
    int& depth;
    ~DepthGuard() { --depth; }
  } guard{depth_};
  const double value = ExpressionParser(*this, expression).parse();
  if (!std::isfinite(value))
    throw ScriptError("in expression '" + std::string(expression) + "': result is not finite");
  return value;
}

void Evaluator::add_keyword(const std::string& name, std::function<double()> value) {
  keywords_[name] = std::move(value);
}

void Evaluator::add_reference(const std::string& prefix, ReferenceLookup lookup) {
  references_[prefix] = std::move(lookup);
}

void Evaluator::add_function(const std::string& name, ExpressionFunction function) {
  functions_[name] = std::move(function);
}

void Evaluator::reset_extensions() {
  keywords_.clear();
  references_.clear();
  functions_.clear();
}

bool Evaluator::has_function(const std::string& name) const {
  return functions_.count(name) > 0 || builtin_functions_.count(name) > 0;
}

bool Evaluator::has_keyword(const std::string& name) const {
  return keywords_.count(name) > 0;
}

void Evaluator::add_builtin_functions() {
  using Check = bool (*)(double);
  // One-argument functions with a domain check; the message says what the domain is.
  struct Unary {
    const char* name;
    double (*function)(double);
    Check valid;
    const char* domain;
  };
  static const Unary unary[] = {
      {"sqrt", [](double x) { return std::sqrt(x); }, [](double x) { return x >= 0.0; }, "x >= 0"},
      {"exp", [](double x) { return std::exp(x); }, nullptr, ""},
      {"ln", [](double x) { return std::log(x); }, [](double x) { return x > 0.0; }, "x > 0"},
      {"log", [](double x) { return std::log10(x); }, [](double x) { return x > 0.0; }, "x > 0"},
      {"abs", [](double x) { return std::fabs(x); }, nullptr, ""},
      {"sin", [](double x) { return std::sin(x); }, nullptr, ""},
      {"cos", [](double x) { return std::cos(x); }, nullptr, ""},
      {"tan", [](double x) { return std::tan(x); }, nullptr, ""},
      {"asin", [](double x) { return std::asin(x); }, [](double x) { return x >= -1.0 && x <= 1.0; },
       "-1 <= x <= 1"},
      {"acos", [](double x) { return std::acos(x); }, [](double x) { return x >= -1.0 && x <= 1.0; },
       "-1 <= x <= 1"},
      {"atan", [](double x) { return std::atan(x); }, nullptr, ""},
      {"floor", [](double x) { return std::floor(x); }, nullptr, ""},
      {"ceil", [](double x) { return std::ceil(x); }, nullptr, ""},
      {"round", [](double x) { return std::round(x); }, nullptr, ""},
  };
  for (const Unary& entry : unary) {
    builtin_functions_[entry.name] = {
        1, 1, [entry](Evaluator& evaluator, const std::vector<std::string>& arguments) {
          const double x = evaluator.evaluate(arguments[0]);
          if (entry.valid != nullptr && !entry.valid(x))
            throw ScriptError(std::string(entry.name) + "(" + format_default(x) + "): argument must be " +
                              entry.domain);
          return entry.function(x);
        }};
  }
  builtin_functions_["atan2"] = {2, 2, [](Evaluator& evaluator, const std::vector<std::string>& arguments) {
                                   return std::atan2(evaluator.evaluate(arguments[0]),
                                                     evaluator.evaluate(arguments[1]));
                                 }};
  builtin_functions_["min"] = {2, 2, [](Evaluator& evaluator, const std::vector<std::string>& arguments) {
                                 return std::min(evaluator.evaluate(arguments[0]),
                                                 evaluator.evaluate(arguments[1]));
                               }};
  builtin_functions_["max"] = {2, 2, [](Evaluator& evaluator, const std::vector<std::string>& arguments) {
                                 return std::max(evaluator.evaluate(arguments[0]),
                                                 evaluator.evaluate(arguments[1]));
                               }};
}

}  // namespace talus
