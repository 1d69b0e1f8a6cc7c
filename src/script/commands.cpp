/// \brief The commands of the input language itself: variable, next, jump, label, if, include,
/// print, log, echo, shell, clear, quit, units. Semantics follow the LAMMPS manual pages.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/strings.h"
#include "script/interpreter.h"

namespace talus {
namespace {

/// `print "text" [file F | append F] [screen yes|no] [universe yes|no]`
void print_command(Interpreter& in, Arguments& args) {
  const std::string text = in.substitute_text(args.word("text to print"), false);
  std::string file;
  bool append = false;
  bool screen = true;
  while (!args.done()) {
    const std::string keyword = args.keyword("print keyword", {"file", "append", "screen", "universe"});
    if (keyword == "file" || keyword == "append") {
      file = args.word("file name after '" + keyword + "'");
      append = keyword == "append";
    } else if (keyword == "screen") {
      screen = args.yes_no("screen");
    } else {
      args.yes_no("universe");  // one partition: same as screen output
    }
  }
  if (screen) {
    in.output().print(text + "\n");
  } else {
    in.output().print_log(text + "\n");
  }
  if (!file.empty()) {
    in.require_unsafe("print to a file");
    std::ofstream stream(file, append ? std::ios::app : std::ios::trunc);
    if (!stream) throw ScriptError("cannot open '" + file + "' for writing");
    stream << text << '\n';
  }
}

/// `if "condition" then "cmd" ... [elif "condition" "cmd" ...]... [else "cmd" ...]`
void if_command(Interpreter& in, Arguments& args) {
  const std::vector<std::string> words = args.rest();
  if (words.size() < 2 || words[1] != "then")
    throw ScriptError("expected 'if \"CONDITION\" then \"COMMAND\" ...'");
  // Parse the branches first, so that a malformed tail is reported even when not taken.
  struct Branch {
    std::string condition;  // empty for else
    std::vector<std::string> commands;
  };
  std::vector<Branch> branches{{words[0], {}}};
  bool seen_else = false;
  for (std::size_t i = 2; i < words.size(); ++i) {
    if (words[i] == "elif") {
      if (seen_else) throw ScriptError("'elif' after 'else'");
      if (i + 1 >= words.size()) throw ScriptError("'elif' without a condition");
      branches.push_back({words[++i], {}});
    } else if (words[i] == "else") {
      if (seen_else) throw ScriptError("more than one 'else'");
      seen_else = true;
      branches.push_back({"", {}});
    } else {
      branches.back().commands.push_back(words[i]);
    }
  }
  for (std::size_t b = 0; b < branches.size(); ++b) {
    const bool is_else = seen_else && b + 1 == branches.size();
    if (!is_else && !in.evaluate_condition(branches[b].condition)) continue;
    for (const auto& command : branches[b].commands) in.execute(command);
    return;
  }
}

/// `shell mkdir|rmdir|rm|cd|putenv ARGS...`, or any other shell command line.
void shell_command(Interpreter& in, Arguments& args) {
  in.require_unsafe("shell");
  const std::string action = args.word("shell command");
  namespace fs = std::filesystem;
  std::error_code error;
  if (action == "mkdir") {
    if (args.done()) throw ScriptError("shell mkdir needs at least one directory");
    for (const auto& dir : args.rest()) {
      fs::create_directories(dir, error);
      if (error) throw ScriptError("shell mkdir " + dir + ": " + error.message());
    }
  } else if (action == "rmdir" || action == "rm") {
    for (const auto& path : args.rest()) {
      if (action == "rmdir" && !fs::is_directory(path, error))
        throw ScriptError("shell rmdir " + path + ": not a directory");
      fs::remove_all(path, error);
      if (error) throw ScriptError("shell " + action + " " + path + ": " + error.message());
    }
  } else if (action == "cd") {
    const std::string dir = args.word("directory");
    args.finish();
    fs::current_path(dir, error);
    if (error) throw ScriptError("shell cd " + dir + ": " + error.message());
  } else if (action == "putenv") {
    for (const auto& assignment : args.rest()) {
      const auto equal = assignment.find('=');
      if (equal == std::string::npos || equal == 0)
        throw ScriptError("shell putenv expects NAME=VALUE, got '" + assignment + "'");
      ::setenv(assignment.substr(0, equal).c_str(), assignment.substr(equal + 1).c_str(), 1);
    }
  } else {
    std::string line = action;
    for (const auto& word : args.rest()) line += " " + word;
    in.output().flush();
    const int raw = std::system(line.c_str());
    const int status = raw != -1 && WIFEXITED(raw) ? WEXITSTATUS(raw) : raw;
    if (status != 0)
      in.output().warning("shell command '" + line + "' exited with status " + std::to_string(status));
  }
}

}  // namespace

void register_script_commands(Interpreter& interpreter) {
  constexpr auto kKeeps = Interpreter::Effect::KeepsState;
  interpreter.add_command(
      "variable", [](Interpreter& in, Arguments& args) { in.variables().define(args.rest()); }, kKeeps);
  interpreter.add_command(
      "next",
      [](Interpreter& in, Arguments& args) {
        if (in.variables().next(args.rest())) in.set_skip_next_jump();
      },
      kKeeps);
  interpreter.add_command(
      "jump",
      [](Interpreter& in, Arguments& args) {
        const std::string file = args.word("file (or SELF)");
        const std::string label = args.done() ? std::string() : args.word("label");
        args.finish();
        in.jump(file, label);
      },
      kKeeps);
  interpreter.add_command(
      "label",
      [](Interpreter&, Arguments& args) {
        args.word("label name");
        args.finish();
      },
      kKeeps);
  interpreter.add_command("if", if_command, kKeeps);
  interpreter.add_command(
      "include",
      [](Interpreter& in, Arguments& args) {
        const std::string file = args.word("file name");
        args.finish();
        in.include(file);
      },
      kKeeps);
  interpreter.add_command("print", print_command, kKeeps);
  interpreter.add_command(
      "log",
      [](Interpreter& in, Arguments& args) {
        const std::string file = args.word("log file name (or none)");
        const bool append = args.accept("append");
        args.finish();
        in.require_unsafe("log");
        in.output().open_log(file, append);
      },
      kKeeps);
  interpreter.add_command(
      "echo",
      [](Interpreter& in, Arguments& args) {
        const std::string mode = args.keyword("echo mode", {"none", "screen", "log", "both"});
        args.finish();
        in.set_echo(mode == "none"     ? EchoMode::None
                    : mode == "screen" ? EchoMode::Screen
                    : mode == "log"    ? EchoMode::Log
                                       : EchoMode::Both);
      },
      kKeeps);
  interpreter.add_command("shell", shell_command, kKeeps);
  interpreter.add_command("clear", [](Interpreter& in, Arguments& args) {
    args.finish();
    in.clear_simulation();
  });
  interpreter.add_command(
      "quit",
      [](Interpreter& in, Arguments& args) {
        const long long status = args.done() ? 0 : args.integer_at_least("exit status", 0);
        if (status > 255) throw ScriptError("exit status must be in 0..255, got " + std::to_string(status));
        args.finish();
        in.output().flush();
        throw QuitRequest(static_cast<int>(status));
      },
      kKeeps);
  interpreter.add_command("units", [](Interpreter& in, Arguments& args) {
    const std::string style = args.word("unit style");
    args.finish();
    if (style != "si")
      throw ScriptError("unit style '" + style +
                        "' is not supported; Talus works in SI units only (units si)");
    in.simulation().units = style;
  });
}

}  // namespace talus
