/// \brief Where the program's text goes: the screen (standard output, a file, or nowhere) and
/// the log file. Everything printed reaches both, so the log holds all the screen shows.
#pragma once

#include <fstream>
#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>

namespace talus {

/// The screen and log streams. Owned by the application; the interpreter and all styles print
/// through it. Flushing is explicit (`flush`) and also happens on destruction.
class Output {
 public:
  /// Screen to standard output, no log until `open_log`.
  Output();
  ~Output();
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;

  /// Sends the screen to `path`, or nowhere when `path` is "none".
  void set_screen(const std::string& path);
  /// Sends the screen to an external stream (tests capture output this way).
  void set_screen_stream(std::ostream* stream);
  /// Opens (or, with `append`, appends to) the log file; "none" closes it.
  void open_log(const std::string& path, bool append);
  [[nodiscard]] bool has_log() const { return log_ != nullptr; }

  /// Text to both screen and log. A newline is not added.
  void print(std::string_view text);
  /// Text to the screen only.
  void print_screen(std::string_view text);
  /// Text to the log only.
  void print_log(std::string_view text);
  /// An error line to screen and log, and to standard error when the screen is not stdout.
  void print_error(std::string_view line);
  void warning(std::string_view message);
  void flush();

 private:
  std::ostream* screen_;
  std::unique_ptr<std::ofstream> screen_file_;
  std::unique_ptr<std::ofstream> log_;
};

}  // namespace talus
