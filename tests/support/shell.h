/// \brief Test helper: runs a shell command (usually the `talus` binary) and returns its exit
/// status and everything it printed on stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace talus::testing {

/// The result of a shell command.
struct CommandResult {
  int status;          ///< exit status, -1 when it did not exit normally
  std::string output;  ///< stdout and stderr
};

/// Runs `command` with /bin/sh, capturing stdout and stderr.
inline CommandResult run_command(const std::string& command) {
  CommandResult result{0, {}};
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return {-1, "popen failed"};
  char buffer[4096];
  std::size_t count = 0;
  while ((count = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, count);
  const int status = ::pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace talus::testing
