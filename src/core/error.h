/// \brief Error types. Every user-facing failure is an exception that the interpreter tags with
/// the script file, line and command before it reaches the top level (see doc/dev/ARCHITECTURE.md).
#pragma once

#include <stdexcept>
#include <string>

namespace talus {

/// A problem with the user's input: thrown anywhere, annotated with the script location by the
/// interpreter, printed as `ERROR: FILE:LINE: COMMAND: message` and turned into exit status 1.
class ScriptError : public std::runtime_error {
 public:
  explicit ScriptError(const std::string& message) : std::runtime_error(message) {}
};

/// A ScriptError that already carries its location (file, line, command).
class LocatedError : public std::runtime_error {
 public:
  LocatedError(std::string file, int line, std::string command, const std::string& message)
      : std::runtime_error(format(file, line, command, message)),
        file_(std::move(file)),
        line_(line),
        command_(std::move(command)),
        message_(message) {}

  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] const std::string& command() const { return command_; }
  /// The message without the location prefix.
  [[nodiscard]] const std::string& message() const { return message_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& command,
                            const std::string& message) {
    std::string text = "ERROR: " + file + ":" + std::to_string(line) + ": ";
    if (!command.empty()) text += command + ": ";
    return text + message;
  }
  std::string file_;
  int line_;
  std::string command_;
  std::string message_;
};

/// Thrown by the `quit` command; unwinds the interpreter cleanly with an exit status.
class QuitRequest : public std::exception {
 public:
  explicit QuitRequest(int status) : status_(status) {}
  [[nodiscard]] int status() const { return status_; }
  [[nodiscard]] const char* what() const noexcept override { return "quit"; }

 private:
  int status_;
};

}  // namespace talus
