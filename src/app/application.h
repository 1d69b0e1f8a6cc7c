/// \brief The `talus` program: command-line switches, the log, the banner, and the mapping of
/// errors to exit codes. main() only calls run_application, so tests can drive it in-process.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace talus {

class Interpreter;

/// The version printed by `-version` and in the banner.
extern const char* const kVersion;

/// Registers every built-in command and style with `interpreter`.
void register_builtin_commands(Interpreter& interpreter);

/// Runs the program with `arguments` (argv without the program name). `standard_input` is read
/// when no input file is given. Returns the exit status: 0 on success, 1 on a script or
/// command-line error, the `quit` status otherwise.
int run_application(const std::vector<std::string>& arguments, std::istream& standard_input);

}  // namespace talus
