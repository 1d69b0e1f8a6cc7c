#include "app/application.h"

#include <chrono>
#include <cstdio>
#include <iostream>

#include "compute/compute.h"
#include "contact/contact_commands.h"
#include "core/error.h"
#include "core/output.h"
#include "core/signals.h"
#include "core/strings.h"
#include "fix/fix_commands.h"
#include "fluid/fluid_grid.h"
#include "output/dump.h"
#include "output/restart.h"
#include "output/thermo.h"
#include "particles/create_particles.h"
#include "particles/particle_commands.h"
#include "region/region_commands.h"
#include "run/run.h"
#include "script/interpreter.h"

namespace talus {

const char* const kVersion = "0.1.0";

void register_builtin_commands(Interpreter& interpreter) {
  register_script_commands(interpreter);
  register_particle_commands(interpreter);
  register_region_commands(interpreter);
  register_create_particles(interpreter);
  register_contact_commands(interpreter);
  register_fix_commands(interpreter);
  register_compute_commands(interpreter);
  register_thermo_commands(interpreter);
  register_dump_commands(interpreter);
  register_restart_commands(interpreter);
  register_fluid_commands(interpreter);
  register_run_commands(interpreter);
}

namespace {

const char* const kUsage =
    "Usage: talus [-in FILE | FILE] [options]\n"
    "Runs a Talus (LAMMPS/LIGGGHTS-style) input script; reads standard input when no file is given.\n"
    "  -in FILE, -i FILE       input script\n"
    "  -var NAME VALUE...      define an index variable (-v)\n"
    "  -log FILE|none          log file (default log.talus) (-l)\n"
    "  -echo none|screen|log|both   echo commands (default log) (-e)\n"
    "  -screen none|FILE       redirect screen output (-sc)\n"
    "  -help, -h               this text and the list of commands\n"
    "  -version                print the version\n";

/// The parsed command line.
struct Options {
  std::string input;
  std::string log = "log.talus";
  std::string screen;
  std::string echo;
  std::vector<std::vector<std::string>> variables;  // name, values...
  bool help = false;
  bool version = false;
};

Options parse_options(const std::vector<std::string>& arguments) {
  Options options;
  auto value_of = [&](std::size_t& i, const std::string& option) {
    if (i + 1 >= arguments.size()) throw ScriptError("option " + option + " needs a value");
    return arguments[++i];
  };
  for (std::size_t i = 0; i < arguments.size(); ++i) {
    const std::string& option = arguments[i];
    if (option == "-in" || option == "-i") {
      options.input = value_of(i, option);
    } else if (option == "-var" || option == "-v") {
      std::vector<std::string> variable{value_of(i, option)};
      while (i + 1 < arguments.size() &&
             (arguments[i + 1].empty() || arguments[i + 1][0] != '-' || parse_double(arguments[i + 1])))
        variable.push_back(arguments[++i]);
      if (variable.size() < 2) throw ScriptError("option -var " + variable[0] + " needs at least one value");
      options.variables.push_back(variable);
    } else if (option == "-log" || option == "-l") {
      options.log = value_of(i, option);
    } else if (option == "-echo" || option == "-e") {
      options.echo = value_of(i, option);
      if (options.echo != "none" && options.echo != "screen" && options.echo != "log" &&
          options.echo != "both")
        throw ScriptError("option -echo must be none, screen, log or both, got '" + options.echo + "'");
    } else if (option == "-screen" || option == "-sc") {
      options.screen = value_of(i, option);
    } else if (option == "-help" || option == "-h" || option == "--help") {
      options.help = true;
    } else if (option == "-version" || option == "--version") {
      options.version = true;
    } else if (!option.empty() && option[0] != '-' && options.input.empty()) {
      options.input = option;
    } else {
      throw ScriptError("unknown option '" + option + "' (talus -help lists the options)");
    }
  }
  return options;
}

}  // namespace

int run_application(const std::vector<std::string>& arguments, std::istream& standard_input) {
  const auto start = std::chrono::steady_clock::now();
  Output output;
  Options options;
  try {
    options = parse_options(arguments);
  } catch (const ScriptError& error) {
    std::cerr << "ERROR: command line: " << error.what() << '\n';
    return 1;
  }
  if (options.version) {
    std::cout << "Talus " << kVersion << '\n';
    return 0;
  }
  Interpreter interpreter(output);
  register_builtin_commands(interpreter);
  install_interrupt_handlers();
  if (options.help) {
    std::cout << kUsage << "\nCommands: " << join(interpreter.command_names(), " ") << '\n';
    return 0;
  }
  try {
    if (!options.screen.empty()) output.set_screen(options.screen);
    output.open_log(options.log, false);
  } catch (const ScriptError& error) {
    std::cerr << "ERROR: command line: " << error.what() << '\n';
    return 1;
  }
  if (options.echo == "none") interpreter.set_echo(EchoMode::None);
  if (options.echo == "screen") interpreter.set_echo(EchoMode::Screen);
  if (options.echo == "both") interpreter.set_echo(EchoMode::Both);
  output.print(std::string("Talus ") + kVersion + "\n");

  try {
    for (const auto& variable : options.variables) {
      try {
        interpreter.variables().define_index(variable[0], {variable.begin() + 1, variable.end()});
      } catch (const ScriptError& error) {
        throw LocatedError("command line", 0, "-var", error.what());
      }
    }
    if (options.input.empty()) {
      interpreter.run_stream(standard_input, "<stdin>");
    } else {
      try {
        interpreter.run_file(options.input);
      } catch (const ScriptError& error) {
        throw LocatedError("command line", 0, "-in", error.what());
      }
    }
    // A signal during the last command: the script ends, but not as a success.
    if (const int signal = pending_signal())
      throw LocatedError(interpreter.current_file(), interpreter.current_line(), "end of input",
                         interrupt_message(interpreter.simulation(), signal));
  } catch (const LocatedError& error) {
    output.print_error(error.file() == "command line"
                           ? "ERROR: command line: " + error.command() + ": " + error.message()
                           : std::string(error.what()));
    return 1;
  } catch (const QuitRequest& quit) {
    output.flush();
    return quit.status();
  } catch (const std::exception& error) {
    output.print_error(std::string("ERROR: internal error (please report): ") + error.what());
    return 2;
  }
  const long long seconds =
      static_cast<long long>(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  char wall[64];
  std::snprintf(wall, sizeof wall, "Total wall time: %lld:%02lld:%02lld\n", seconds / 3600, seconds / 60 % 60,
                seconds % 60);
  output.print(wall);
  output.flush();
  return 0;
}

}  // namespace talus
