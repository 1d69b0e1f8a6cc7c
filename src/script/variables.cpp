#include "script/variables.h"

#include <cctype>
#include <cstdio>
#include <cstdlib>

#include "core/error.h"
#include "core/strings.h"
#include "script/expression.h"

namespace talus {
namespace {

bool valid_name(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

const char* style_name(Variable::Style style) {
  switch (style) {
    case Variable::Style::Index: return "index";
    case Variable::Style::Loop: return "loop";
    case Variable::Style::Equal: return "equal";
    case Variable::Style::String: return "string";
    case Variable::Style::Format: return "format";
    case Variable::Style::Getenv: return "getenv";
    case Variable::Style::Atom: return "atom";
  }
  return "?";
}

long long loop_bound(const std::string& text, const char* what) {
  const auto value = parse_integer(text);
  if (!value) throw ScriptError(std::string("loop ") + what + " must be an integer, got '" + text + "'");
  return *value;
}

}  // namespace

void VariableStore::define(const std::vector<std::string>& arguments) {
  if (arguments.size() < 2)
    throw ScriptError("expected 'variable NAME STYLE ARGS...' or 'variable NAME delete'");
  const std::string& name = arguments[0];
  const std::string& style = arguments[1];
  if (!valid_name(name))
    throw ScriptError("variable name '" + name + "' must use only letters, digits and '_'");
  const std::vector<std::string> values(arguments.begin() + 2, arguments.end());
  const Variable* existing = find(name);

  auto require_count = [&](std::size_t count, const char* usage) {
    if (values.size() != count)
      throw ScriptError(std::string("expected 'variable ") + name + " " + usage + "', got " +
                        std::to_string(values.size()) + " argument(s) after the style");
  };
  auto replace_check = [&](Variable::Style new_style) {
    if (existing != nullptr && existing->style != new_style)
      throw ScriptError("cannot redefine " + std::string(style_name(existing->style)) + " variable '" + name +
                        "' as " + style_name(new_style));
  };

  if (style == "delete") {
    if (!values.empty()) throw ScriptError("'variable NAME delete' takes no further arguments");
    variables_.erase(name);
    return;
  }
  Variable variable;
  if (style == "index") {
    if (values.empty()) throw ScriptError("index variable '" + name + "' needs at least one value");
    if (existing != nullptr) return;  // LAMMPS rule: an existing index variable is kept
    variable.style = Variable::Style::Index;
    variable.values = values;
  } else if (style == "loop") {
    std::vector<std::string> bounds = values;
    if (!bounds.empty() && bounds.back() == "pad") bounds.pop_back();
    const bool pad = bounds.size() != values.size();
    if (bounds.size() == 1) {
      variable.loop_first = 1;
      variable.loop_last = loop_bound(bounds[0], "count N");
    } else if (bounds.size() == 2) {
      variable.loop_first = loop_bound(bounds[0], "start N1");
      variable.loop_last = loop_bound(bounds[1], "end N2");
    } else {
      throw ScriptError("expected 'variable " + name + " loop N [pad]' or 'loop N1 N2 [pad]'");
    }
    if (variable.loop_last < variable.loop_first)
      throw ScriptError("loop variable '" + name + "' runs from " + std::to_string(variable.loop_first) +
                        " to " + std::to_string(variable.loop_last) + ": the end is before the start");
    if (existing != nullptr) return;  // kept, like index (after checking the arguments)
    variable.style = Variable::Style::Loop;
    variable.loop_value = variable.loop_first;
    if (pad) variable.pad_width = static_cast<int>(std::to_string(variable.loop_last).size());
  } else if (style == "equal") {
    require_count(1, "equal FORMULA");
    replace_check(Variable::Style::Equal);
    variable.style = Variable::Style::Equal;
    variable.values = values;
  } else if (style == "atom") {
    require_count(1, "atom FORMULA");
    replace_check(Variable::Style::Atom);
    variable.style = Variable::Style::Atom;
    variable.values = values;
  } else if (style == "string") {
    require_count(1, "string TEXT");
    replace_check(Variable::Style::String);
    variable.style = Variable::Style::String;
    variable.values = values;
  } else if (style == "format") {
    require_count(2, "format EQUAL_VARIABLE FORMAT");
    replace_check(Variable::Style::Format);
    format_number(values[1], 0.0);  // validates the format now, not at first use
    variable.style = Variable::Style::Format;
    variable.format_source = values[0];
    variable.format_spec = values[1];
  } else if (style == "getenv") {
    require_count(1, "getenv ENVIRONMENT_VARIABLE");
    replace_check(Variable::Style::Getenv);
    variable.style = Variable::Style::Getenv;
    variable.values = values;
  } else {
    static const std::vector<std::string> styles{"index",  "loop",   "equal", "string",
                                                 "format", "getenv", "atom",  "delete"};
    std::string message = "unknown variable style '" + style + "'";
    const std::string suggestion = closest_match(style, styles);
    if (!suggestion.empty()) message += "; did you mean '" + suggestion + "'?";
    throw ScriptError(message + "; known: " + join(styles, ", "));
  }
  variables_[name] = std::move(variable);
}

void VariableStore::define_index(const std::string& name, const std::vector<std::string>& values) {
  std::vector<std::string> arguments{name, "index"};
  arguments.insert(arguments.end(), values.begin(), values.end());
  define(arguments);
}

void VariableStore::define_string(const std::string& name, const std::string& value) {
  define({name, "string", value});
}

bool VariableStore::next(const std::vector<std::string>& names) {
  if (names.empty()) throw ScriptError("expected 'next VARIABLE...'");
  for (const auto& name : names) {  // check all before advancing any
    const Variable* variable = find(name);
    if (variable == nullptr) undefined(name);
    if (variable->style != Variable::Style::Index && variable->style != Variable::Style::Loop)
      throw ScriptError("variable '" + name + "' is of style " + style_name(variable->style) +
                        "; only index and loop variables can be advanced with next");
  }
  bool exhausted = false;
  for (const auto& name : names) {
    auto it = variables_.find(name);
    if (it == variables_.end()) undefined(name);
    Variable& variable = it->second;
    if (variable.style == Variable::Style::Index) {
      if (++variable.current >= variable.values.size()) {
        variables_.erase(it);
        exhausted = true;
      }
    } else if (variable.style == Variable::Style::Loop) {
      if (++variable.loop_value > variable.loop_last) {
        variables_.erase(it);
        exhausted = true;
      }
    } else {
      throw ScriptError("variable '" + name + "' is of style " + style_name(variable.style) +
                        "; only index and loop variables can be advanced with next");
    }
  }
  return exhausted;
}

const Variable* VariableStore::find(const std::string& name) const {
  const auto it = variables_.find(name);
  return it == variables_.end() ? nullptr : &it->second;
}

std::vector<std::string> VariableStore::names() const {
  std::vector<std::string> result;
  for (const auto& entry : variables_) result.push_back(entry.first);
  return result;
}

void VariableStore::undefined(const std::string& name) const {
  std::string message = "undefined variable '" + name + "'";
  const std::string suggestion = closest_match(name, names());
  if (!suggestion.empty()) message += "; did you mean '" + suggestion + "'?";
  throw ScriptError(message);
}

std::string VariableStore::text(const std::string& name) const {
  const Variable* variable = find(name);
  if (variable == nullptr) undefined(name);
  switch (variable->style) {
    case Variable::Style::Index: return variable->values[variable->current];
    case Variable::Style::Loop: {
      std::string digits = std::to_string(variable->loop_value);
      if (static_cast<int>(digits.size()) < variable->pad_width)
        digits.insert(0, variable->pad_width - digits.size(), '0');
      return digits;
    }
    case Variable::Style::String: return variable->values[0];
    case Variable::Style::Equal: return format_default(evaluator_->evaluate(variable->values[0]));
    case Variable::Style::Format:
      return format_number(variable->format_spec, number(variable->format_source));
    case Variable::Style::Getenv: {
      const char* value = std::getenv(variable->values[0].c_str());
      return value == nullptr ? std::string() : std::string(value);
    }
    case Variable::Style::Atom:
      throw ScriptError("atom-style variable '" + name + "' has one value per particle: use it as v_" + name +
                        " in dump vtk or dump custom");
  }
  return {};
}

double VariableStore::number(const std::string& name) const {
  const Variable* variable = find(name);
  if (variable == nullptr) undefined(name);
  switch (variable->style) {
    case Variable::Style::Equal: return evaluator_->evaluate(variable->values[0]);
    case Variable::Style::Format: return number(variable->format_source);
    case Variable::Style::Loop: return static_cast<double>(variable->loop_value);
    case Variable::Style::Atom: (void)text(name); return 0.0;  // text throws: no single value
    default: {
      const std::string value = text(name);
      const auto parsed = parse_double(value);
      if (!parsed)
        throw ScriptError("variable '" + name + "' has the value '" + value + "', which is not a number");
      return *parsed;
    }
  }
}

}  // namespace talus
