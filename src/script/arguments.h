/// \brief Reads a command's words in order with typed accessors, so that commands never do index
/// arithmetic and every bad argument gets the same clear message:
/// `auto y = args.number("youngs"); auto side = args.keyword("side", {"in", "out"}); args.finish();`
#pragma once

#include <initializer_list>
#include <string>
#include <vector>

namespace talus {

/// The arguments of one command (the command's own name excluded), consumed front to back.
class Arguments {
 public:
  Arguments(std::string command, std::vector<std::string> words)
      : command_(std::move(command)), words_(std::move(words)) {}

  [[nodiscard]] const std::string& command() const { return command_; }
  [[nodiscard]] std::size_t size() const { return words_.size(); }
  [[nodiscard]] std::size_t remaining() const { return words_.size() - next_; }
  [[nodiscard]] bool done() const { return next_ >= words_.size(); }
  [[nodiscard]] const std::vector<std::string>& all() const { return words_; }
  /// Every word not yet consumed; consumes them.
  std::vector<std::string> rest();

  /// The next word without consuming it (empty at the end).
  [[nodiscard]] std::string peek() const { return done() ? std::string() : words_[next_]; }
  /// The next word; `what` names it in the error when it is missing.
  std::string word(const std::string& what);
  /// The next word as a finite number.
  double number(const std::string& what);
  /// The next word as a number within [low, high].
  double number_in(const std::string& what, double low, double high);
  /// The next word as a number > 0.
  double positive(const std::string& what);
  /// The next word as an integer.
  long long integer(const std::string& what);
  /// The next word as an integer >= minimum.
  long long integer_at_least(const std::string& what, long long minimum);
  /// The next word, which must be one of `choices`.
  std::string keyword(const std::string& what, std::initializer_list<const char*> choices);
  /// The next word as yes/no (also on/off, true/false).
  bool yes_no(const std::string& what);
  /// Consumes the next word when it equals `word`.
  bool accept(const std::string& word);
  /// Error unless every word was consumed.
  void finish() const;

 private:
  std::string command_;
  std::vector<std::string> words_;
  std::size_t next_ = 0;
};

}  // namespace talus
