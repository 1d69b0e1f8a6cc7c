/// \brief Test helper: runs script text through a fresh interpreter with all built-in commands,
/// capturing what it prints, the way LAMMPS's unit tests drive `command("...")`.
#pragma once

#include <sstream>
#include <string>

#include "app/application.h"
#include "core/error.h"
#include "core/output.h"
#include "script/interpreter.h"

namespace talus::testing {

/// A fresh interpreter whose screen output goes to a string.
class ScriptRunner {
 public:
  ScriptRunner() : interpreter_(output_) {
    output_.set_screen_stream(&screen_);
    register_builtin_commands(interpreter_);
    interpreter_.set_echo(EchoMode::None);
  }

  /// Runs `text` as a script named `name`; returns the screen output.
  std::string run(const std::string& text, const std::string& name = "in.test") {
    interpreter_.run_string(text, name);
    return take_output();
  }

  /// Runs `text` and returns the error message it must raise (empty string when none).
  std::string error_of(const std::string& text, const std::string& name = "in.test") {
    try {
      interpreter_.run_string(text, name);
    } catch (const LocatedError& error) {
      return error.what();
    }
    return {};
  }

  std::string take_output() {
    std::string text = screen_.str();
    screen_.str({});
    return text;
  }

  Interpreter& interpreter() { return interpreter_; }

 private:
  std::ostringstream screen_;
  Output output_;
  Interpreter interpreter_;
};

}  // namespace talus::testing
