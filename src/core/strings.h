/// \brief Small string helpers shared by the interpreter and the styles: number parsing that
/// rejects trailing junk, edit distance for "did you mean" suggestions, joining.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace talus {

/// Parses the whole of `text` as a floating-point number (no trailing characters, finite or
/// not); nullopt when it is not one.
std::optional<double> parse_double(std::string_view text);

/// Parses the whole of `text` as a base-10 integer; nullopt on junk or overflow.
std::optional<long long> parse_integer(std::string_view text);

/// Levenshtein edit distance between two words (used to suggest the closest known name).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `word` by edit distance, when it is close enough to be a plausible
/// typo (distance at most max(2, |word|/3)); empty otherwise.
std::string closest_match(std::string_view word, std::span<const std::string> candidates);

/// `items` joined with `separator`.
std::string join(std::span<const std::string> items, std::string_view separator);

/// Formats a double with printf-style `format`, which must hold exactly one conversion among
/// f, e, g, E, G (a double) or d, i (rounded to an integer), with optional flags, width and
/// precision. Throws ScriptError for any other format (never passes it to printf unchecked).
std::string format_number(std::string_view format, double value);

/// Parses an index range as LAMMPS writes them, "N", "N:M", "N*M", "N*", "*N" or "*", into an
/// inclusive [first, last] with "*" ends meaning `lo` and `hi`. `what` names the argument in
/// errors (not an integer, empty, end before start).
std::pair<long long, long long> parse_range(const std::string& text, long long lo, long long hi,
                                            const std::string& what);

/// The default text of a number substituted into a script: "%.15g".
std::string format_default(double value);

}  // namespace talus
