#include "script/lexer.h"

#include <cctype>

#include "core/error.h"

namespace talus {
namespace {

bool is_space(char c) {
  return std::isspace(static_cast<unsigned char>(c)) != 0;
}

/// Walks a command's characters and knows, at each one, whether it lies inside quotes.
/// Quotes open only at the start of a word (after white space or at the beginning).
class QuoteScanner {
 public:
  explicit QuoteScanner(std::string_view text) : text_(text) {}

  /// Length of the opening quote at `i` (3 for `"""`, 1 for `"` or `'`), or 0.
  [[nodiscard]] std::size_t opening_at(std::size_t i) const {
    if (i > 0 && !is_space(text_[i - 1])) return 0;
    if (text_.substr(i, 3) == "\"\"\"") return 3;
    if (text_[i] == '"' || text_[i] == '\'') return 1;
    return 0;
  }

  /// Position of the quote closing the one of length `length` opened at `i`, or npos.
  [[nodiscard]] std::size_t closing_for(std::size_t i, std::size_t length) const {
    if (length == 3) return text_.find("\"\"\"", i + 3);
    return text_.find(text_[i], i + 1);
  }

 private:
  std::string_view text_;
};

}  // namespace

bool has_open_triple_quote(std::string_view text) {
  QuoteScanner scanner(text);
  for (std::size_t i = 0; i < text.size(); ++i) {
    const std::size_t length = scanner.opening_at(i);
    if (length == 0) {
      if (text[i] == '#') return false;  // the rest is a comment
      continue;
    }
    const std::size_t close = scanner.closing_for(i, length);
    if (close == std::string_view::npos) return length == 3;
    i = close + length - 1;
  }
  return false;
}

bool CommandReader::next(std::string& text, int& first_line) {
  text.clear();
  std::string physical;
  bool started = false;
  while (std::getline(*stream_, physical)) {
    ++line_;
    if (!physical.empty() && physical.back() == '\r') physical.pop_back();
    if (!started) {
      first_line = line_;
      started = true;
    }
    if (has_open_triple_quote(text + physical)) {
      text += physical;
      text += '\n';
      continue;
    }
    // A trailing '&' (last printable character) continues the command on the next line.
    std::size_t last = physical.find_last_not_of(" \t");
    if (last != std::string::npos && physical[last] == '&' &&
        strip_comment(text + physical).size() == text.size() + physical.size()) {
      text += physical.substr(0, last);
      text += ' ';
      continue;
    }
    text += physical;
    return true;
  }
  return started;  // a file ending inside a continuation still yields what was read
}

void CommandReader::rewind() {
  stream_->clear();
  stream_->seekg(0);
  if (!*stream_) throw ScriptError("cannot rewind this input (standard input cannot jump)");
  line_ = 0;
}

std::string strip_comment(std::string_view text) {
  QuoteScanner scanner(text);
  for (std::size_t i = 0; i < text.size(); ++i) {
    const std::size_t length = scanner.opening_at(i);
    if (length > 0) {
      const std::size_t close = scanner.closing_for(i, length);
      if (close == std::string_view::npos) return std::string(text);  // split_words reports it
      i = close + length - 1;
      continue;
    }
    if (text[i] == '#') return std::string(text.substr(0, i));
  }
  return std::string(text);
}

std::vector<std::string> split_words(std::string_view text) {
  std::vector<std::string> words;
  QuoteScanner scanner(text);
  std::size_t i = 0;
  while (i < text.size()) {
    if (is_space(text[i])) {
      ++i;
      continue;
    }
    const std::size_t length = scanner.opening_at(i);
    if (length > 0) {
      const std::size_t close = scanner.closing_for(i, length);
      if (close == std::string_view::npos)
        throw ScriptError("unbalanced quotes: " + std::string(text.substr(i, 3 * length)) +
                          "... is never closed");
      const std::size_t after = close + length;
      if (after < text.size() && !is_space(text[after]))
        throw ScriptError("closing quote must be followed by white space in '" +
                          std::string(text.substr(i, after - i + 1)) + "'");
      words.emplace_back(text.substr(i + length, close - i - length));
      i = after;
      continue;
    }
    std::size_t end = i;
    while (end < text.size() && !is_space(text[end])) ++end;
    words.emplace_back(text.substr(i, end - i));
    i = end;
  }
  return words;
}

std::string substitute(std::string_view text, const std::function<std::string(const std::string&)>& variable,
                       const std::function<std::string(const std::string&, const std::string&)>& immediate,
                       bool& changed) {
  changed = false;
  std::string result;
  result.reserve(text.size());
  QuoteScanner scanner(text);
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t length = scanner.opening_at(i);
    if (length > 0) {
      std::size_t close = scanner.closing_for(i, length);
      const std::size_t end = close == std::string_view::npos ? text.size() : close + length;
      result.append(text.substr(i, end - i));
      i = end;
      continue;
    }
    if (text[i] != '$') {
      result += text[i++];
      continue;
    }
    if (i + 1 >= text.size()) throw ScriptError("'$' at the end of the line names no variable");
    const char next = text[i + 1];
    if (next == '{') {
      const std::size_t close = text.find('}', i + 2);
      if (close == std::string_view::npos)
        throw ScriptError("'${' without a closing '}' in '" + std::string(text.substr(i)) + "'");
      const std::string name(text.substr(i + 2, close - i - 2));
      if (name.empty()) throw ScriptError("empty variable name in '${}'");
      result += variable(name);
      i = close + 1;
    } else if (next == '(') {
      // Immediate expression: find the matching parenthesis, allowing nesting.
      int depth = 0;
      std::size_t close = std::string_view::npos;
      for (std::size_t j = i + 1; j < text.size(); ++j) {
        if (text[j] == '(') ++depth;
        if (text[j] == ')' && --depth == 0) {
          close = j;
          break;
        }
      }
      if (close == std::string_view::npos)
        throw ScriptError("'$(' without a matching ')' in '" + std::string(text.substr(i)) + "'");
      std::string expression(text.substr(i + 2, close - i - 2));
      std::string format;
      // A trailing ":%..." is the output format (a ':' outside any bracket).
      const std::size_t colon = expression.rfind(':');
      if (colon != std::string::npos && expression.find('%', colon) != std::string::npos) {
        format = expression.substr(colon + 1);
        expression.resize(colon);
      }
      result += immediate(expression, format);
      i = close + 1;
    } else if (is_space(next)) {
      throw ScriptError("'$' followed by white space names no variable");
    } else {
      result += variable(std::string(1, next));
      i += 2;
    }
    changed = true;
  }
  return result;
}

}  // namespace talus
