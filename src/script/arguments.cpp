#include "script/arguments.h"

#include <cmath>

#include "core/error.h"
#include "core/strings.h"

namespace talus {

std::vector<std::string> Arguments::rest() {
  std::vector<std::string> result(words_.begin() + static_cast<std::ptrdiff_t>(next_), words_.end());
  next_ = words_.size();
  return result;
}

std::string Arguments::word(const std::string& what) {
  if (done()) throw ScriptError("missing argument: " + what);
  return words_[next_++];
}

double Arguments::number(const std::string& what) {
  const std::string text = word(what);
  const auto value = parse_double(text);
  if (!value || !std::isfinite(*value)) throw ScriptError(what + " must be a number, got '" + text + "'");
  return *value;
}

double Arguments::number_in(const std::string& what, double low, double high) {
  const double value = number(what);
  if (value < low || value > high)
    throw ScriptError(what + " must be in [" + format_default(low) + ", " + format_default(high) + "], got " +
                      format_default(value));
  return value;
}

double Arguments::positive(const std::string& what) {
  const double value = number(what);
  if (value <= 0.0) throw ScriptError(what + " must be > 0, got " + format_default(value));
  return value;
}

long long Arguments::integer(const std::string& what) {
  const std::string text = word(what);
  const auto value = parse_integer(text);
  if (!value) throw ScriptError(what + " must be an integer, got '" + text + "'");
  return *value;
}

long long Arguments::integer_at_least(const std::string& what, long long minimum) {
  const long long value = integer(what);
  if (value < minimum)
    throw ScriptError(what + " must be >= " + std::to_string(minimum) + ", got " + std::to_string(value));
  return value;
}

std::string Arguments::keyword(const std::string& what, std::initializer_list<const char*> choices) {
  const std::string text = word(what);
  std::vector<std::string> known;
  for (const char* choice : choices) {
    if (text == choice) return text;
    known.emplace_back(choice);
  }
  std::string message = what + " must be one of " + join(known, ", ") + "; got '" + text + "'";
  const std::string suggestion = closest_match(text, known);
  if (!suggestion.empty()) message += " (did you mean '" + suggestion + "'?)";
  throw ScriptError(message);
}

bool Arguments::yes_no(const std::string& what) {
  const std::string text = keyword(what, {"yes", "no", "on", "off", "true", "false"});
  return text == "yes" || text == "on" || text == "true";
}

bool Arguments::accept(const std::string& word) {
  if (done() || words_[next_] != word) return false;
  ++next_;
  return true;
}

void Arguments::finish() const {
  if (done()) return;
  std::vector<std::string> extra(words_.begin() + static_cast<std::ptrdiff_t>(next_), words_.end());
  throw ScriptError("unexpected extra argument(s): " + join(extra, " "));
}

}  // namespace talus
