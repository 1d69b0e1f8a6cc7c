/// \brief The input language's lexical rules, as LAMMPS defines them (doc "Parsing rules for
/// input scripts"): a trailing `&` continues a command, `#` starts a comment, `$` substitutes a
/// variable, and single, double or triple quotes keep words together. `#` and `$` inside quotes
/// are plain characters; triple quotes may span lines. A quote opens only at the start of a word.
#pragma once

#include <functional>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace talus {

/// Reads one command at a time from a stream: joins `&` continuations and multi-line triple
/// quotes, and counts lines so that errors can name where a command started.
class CommandReader {
 public:
  explicit CommandReader(std::istream& stream) : stream_(&stream) {}

  /// Reads the next command (raw text, comments not yet removed) into `text`. Returns false at
  /// the end of the stream. `first_line` is the 1-based line on which the command starts.
  bool next(std::string& text, int& first_line);

  /// Starts again from the beginning of the stream (jump SELF).
  void rewind();
  [[nodiscard]] int line() const { return line_; }

 private:
  std::istream* stream_;
  int line_ = 0;
};

/// The text with everything from the first unquoted `#` removed.
std::string strip_comment(std::string_view text);

/// Splits a command into words at white space; quoted words keep their spaces and lose their
/// quotes. Throws ScriptError on an unbalanced quote or a closing quote not followed by white
/// space.
std::vector<std::string> split_words(std::string_view text);

/// Replaces every unquoted `$x`, `${name}` and `$(expression[:format])` in `text`. `variable`
/// returns the text of a named variable; `immediate` evaluates an expression with an optional
/// format (empty when none). Substituted text is not scanned again. Sets `changed` when any
/// substitution happened. Throws ScriptError for a malformed reference.
std::string substitute(std::string_view text, const std::function<std::string(const std::string&)>& variable,
                       const std::function<std::string(const std::string&, const std::string&)>& immediate,
                       bool& changed);

/// True when `text` has an unbalanced quote (used by the reader for triple quotes).
bool has_open_triple_quote(std::string_view text);

}  // namespace talus
