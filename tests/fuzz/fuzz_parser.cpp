/// \brief libFuzzer harness for the script parser: any byte string is run as a script in safe
/// mode (no shell, no files, bounded command count). A script error is fine; a crash, a
/// sanitizer report or an exception other than the documented ones is a bug.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "app/application.h"
#include "core/error.h"
#include "core/output.h"
#include "script/interpreter.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;
  std::ostringstream sink;
  talus::Output output;
  output.set_screen_stream(&sink);
  talus::Interpreter interpreter(output);
  talus::register_builtin_commands(interpreter);
  interpreter.set_safe_mode(true);
  try {
    interpreter.run_string(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const talus::LocatedError&) {
  } catch (const talus::QuitRequest&) {
  }
  return 0;
}
