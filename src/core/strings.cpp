#include "core/strings.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/error.h"

namespace talus {

std::optional<double> parse_double(std::string_view text) {
  if (text.empty() || text.size() > 400) return std::nullopt;
  std::string copy(text);
  // strtod accepts leading white space and hex floats; LAMMPS-style numbers never have either.
  const char first = copy.front();
  if (!(std::isdigit(static_cast<unsigned char>(first)) || first == '-' || first == '+' || first == '.'))
    return std::nullopt;
  if (copy.find_first_of("xXpP") != std::string::npos) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(copy.c_str(), &end);
  if (end != copy.c_str() + copy.size()) return std::nullopt;
  if (errno == ERANGE && std::isinf(value)) return std::nullopt;
  return value;
}

std::optional<long long> parse_integer(std::string_view text) {
  if (text.empty() || text.size() > 40) return std::nullopt;
  std::string copy(text);
  const char first = copy.front();
  if (!(std::isdigit(static_cast<unsigned char>(first)) || first == '-' || first == '+')) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(copy.c_str(), &end, 10);
  if (end != copy.c_str() + copy.size() || errno == ERANGE) return std::nullopt;
  return value;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> previous(b.size() + 1), current(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitution});
    }
    std::swap(previous, current);
  }
  return previous[b.size()];
}

std::string closest_match(std::string_view word, std::span<const std::string> candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& candidate : candidates) {
    const std::size_t distance = edit_distance(word, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  }
  return best;
}

std::string join(std::span<const std::string> items, std::string_view separator) {
  std::string text;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) text += separator;
    text += items[i];
  }
  return text;
}

std::string format_number(std::string_view format, double value) {
  // Validate: text, one '%' conversion [flags][width][.precision]conversion, text; '%%' allowed.
  std::size_t conversions = 0;
  char conversion = 0;
  for (std::size_t i = 0; i < format.size(); ++i) {
    if (format[i] != '%') continue;
    if (i + 1 < format.size() && format[i + 1] == '%') {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < format.size() && std::string_view("-+ #0").find(format[j]) != std::string_view::npos) ++j;
    std::size_t digits = 0;
    while (j < format.size() && std::isdigit(static_cast<unsigned char>(format[j]))) ++j, ++digits;
    if (digits > 3) throw ScriptError("format '" + std::string(format) + "': width too large");
    if (j < format.size() && format[j] == '.') {
      ++j;
      digits = 0;
      while (j < format.size() && std::isdigit(static_cast<unsigned char>(format[j]))) ++j, ++digits;
      if (digits > 2) throw ScriptError("format '" + std::string(format) + "': precision too large");
    }
    if (j >= format.size() || std::string_view("feEgGdi").find(format[j]) == std::string_view::npos)
      throw ScriptError("format '" + std::string(format) +
                        "' must contain one conversion among %f %e %g %E %G %d %i");
    conversion = format[j];
    ++conversions;
    i = j;
  }
  if (conversions != 1)
    throw ScriptError("format '" + std::string(format) + "' must contain exactly one conversion");
  const std::string spec(format);
  std::vector<char> buffer(512 + format.size());
  int written = 0;
  if (conversion == 'd' || conversion == 'i') {
    // Integer conversion: replace the conversion letter by "lld" and round the value.
    std::string integer_spec = spec;
    const std::size_t at = integer_spec.find_last_of("di");
    integer_spec.replace(at, 1, "lld");
    if (!std::isfinite(value) || std::fabs(value) > 9.2e18)
      throw ScriptError("format '" + spec + "': value " + format_default(value) + " does not fit an integer");
    written = std::snprintf(buffer.data(), buffer.size(), integer_spec.c_str(),
                            static_cast<long long>(std::llround(value)));
  } else {
    written = std::snprintf(buffer.data(), buffer.size(), spec.c_str(), value);
  }
  if (written < 0) throw ScriptError("format '" + spec + "' failed");
  return std::string(buffer.data(), std::min<std::size_t>(written, buffer.size() - 1));
}

std::pair<long long, long long> parse_range(const std::string& text, long long lo, long long hi,
                                            const std::string& what) {
  auto number = [&](const std::string& part) {
    const auto value = parse_integer(part);
    if (!value) throw ScriptError(what + " must be an integer or a range N:M, got '" + text + "'");
    return *value;
  };
  if (text.empty()) throw ScriptError(what + " must not be empty");
  if (text == "*") return {lo, hi};
  std::pair<long long, long long> range;
  const auto colon = text.find(':');
  const auto star = text.find('*');
  if (colon != std::string::npos)
    range = {number(text.substr(0, colon)), number(text.substr(colon + 1))};
  else if (star == 0)
    range = {lo, number(text.substr(1))};
  else if (star == text.size() - 1)
    range = {number(text.substr(0, star)), hi};
  else if (star != std::string::npos)
    range = {number(text.substr(0, star)), number(text.substr(star + 1))};
  else
    range = {number(text), number(text)};
  if (range.second < range.first)
    throw ScriptError(what + " range '" + text + "' is empty (end before start)");
  return range;
}

std::string format_default(double value) {
  char buffer[64];
  const int written = std::snprintf(buffer, sizeof buffer, "%.15g", value);
  return std::string(buffer, written);
}

}  // namespace talus
