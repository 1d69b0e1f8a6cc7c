#include "script/interpreter.h"

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/registry.h"
#include "core/signals.h"
#include "core/strings.h"

namespace talus {
namespace {
constexpr std::size_t kMaxCommandLength = 1 << 20;  // after substitution
constexpr std::size_t kMaxIncludeDepth = 64;
constexpr long long kSafeModeCommandLimit = 20000;
}  // namespace

/// One input being read: a file, standard input or a string, with its line counter.
struct Interpreter::Source {
  std::string name;
  std::unique_ptr<std::istream> owned;
  std::istream* stream;
  CommandReader reader;
  bool rewindable;

  Source(std::string source_name, std::unique_ptr<std::istream> owned_stream, std::istream* external,
         bool can_rewind)
      : name(std::move(source_name)),
        owned(std::move(owned_stream)),
        stream(owned ? owned.get() : external),
        reader(*stream),
        rewindable(can_rewind) {}
};

Interpreter::Interpreter(Output& output)
    : output_(&output), variables_(evaluator_), simulation_(std::make_unique<Simulation>()) {
  evaluator_.set_variable_lookup([this](const std::string& name) { return variables_.number(name); });
}

Interpreter::~Interpreter() = default;

void Interpreter::add_command(const std::string& name, Command handler, Effect effect) {
  if (!commands_.emplace(name, CommandEntry{std::move(handler), effect}).second)
    throw std::logic_error("duplicate command '" + name + "'");
}

bool Interpreter::has_command(const std::string& name) const {
  return commands_.count(name) > 0;
}

std::vector<std::string> Interpreter::command_names() const {
  std::vector<std::string> names;
  for (const auto& entry : commands_) names.push_back(entry.first);
  return names;
}

std::unique_ptr<Interpreter::Source> Interpreter::open_file(const std::string& path) {
  auto file = std::make_unique<std::ifstream>(path);
  if (!*file) throw ScriptError("cannot open input file '" + path + "'");
  return std::make_unique<Source>(path, std::move(file), nullptr, true);
}

void Interpreter::run_file(const std::string& path) {
  sources_.push_back(open_file(path));
  run_sources();
}

void Interpreter::run_stream(std::istream& stream, const std::string& name) {
  sources_.push_back(std::make_unique<Source>(name, nullptr, &stream, false));
  run_sources();
}

void Interpreter::run_string(const std::string& text, const std::string& name) {
  sources_.push_back(
      std::make_unique<Source>(name, std::make_unique<std::istringstream>(text), nullptr, true));
  run_sources();
}

void Interpreter::run_sources() {
  const std::size_t depth = sources_.size();
  // Restores the caller's location and pops whatever this call pushed, even on an error.
  struct Restore {
    Interpreter& self;
    std::size_t depth;
    std::string file;
    int line;
    ~Restore() {
      while (self.sources_.size() >= depth) self.sources_.pop_back();
      self.current_file_ = file;
      self.current_line_ = line;
    }
  } restore{*this, depth, current_file_, current_line_};

  std::string text;
  int line = 0;
  while (sources_.size() >= depth) {
    Source& source = *sources_.back();
    if (!source.reader.next(text, line)) {
      if (!label_wanted_.empty()) {
        const std::string label = label_wanted_;
        label_wanted_.clear();
        throw LocatedError(jump_file_, jump_line_, "jump",
                           "label '" + label + "' not found in " + source.name);
      }
      if (sources_.size() == depth) break;
      sources_.pop_back();
      continue;
    }
    current_file_ = source.name;
    current_line_ = line;
    if (!label_wanted_.empty()) {
      // Skipping ahead to a label: commands are read, not executed (nor substituted).
      std::vector<std::string> words;
      try {
        words = split_words(strip_comment(text));
      } catch (const ScriptError&) {
        continue;
      }
      if (words.size() == 2 && words[0] == "label" && words[1] == label_wanted_) label_wanted_.clear();
      continue;
    }
    execute(text);
  }
}

std::string Interpreter::substitute_text(std::string_view text, bool respect_quotes) {
  bool changed = false;
  auto variable = [this](const std::string& name) { return variables_.text(name); };
  auto immediate = [this](const std::string& expression, const std::string& format) {
    const double value = evaluator_.evaluate(expression);
    return format.empty() ? format_default(value) : format_number(format, value);
  };
  if (respect_quotes) return substitute(text, variable, immediate, changed);
  // Quotes do not protect here: substitute piece by piece between the quote characters.
  std::string result;
  std::string piece;
  for (char c : text) {
    if (c == '"' || c == '\'') {
      result += substitute(piece, variable, immediate, changed);
      result += c;
      piece.clear();
    } else {
      piece += c;
    }
  }
  result += substitute(piece, variable, immediate, changed);
  return result;
}

void Interpreter::execute(std::string_view line) {
  std::vector<std::string> words;
  std::string command_name;
  try {
    const std::string uncommented = strip_comment(line);
    // Name the command in errors raised while substituting, before the line is split.
    {
      const auto first = uncommented.find_first_not_of(" \t\n");
      if (first != std::string::npos) {
        const auto end = uncommented.find_first_of(" \t\n", first);
        command_name = uncommented.substr(first, end == std::string::npos ? std::string::npos : end - first);
      }
    }
    const std::string substituted = substitute_text(uncommented);
    if (substituted.size() > kMaxCommandLength)
      throw ScriptError("command longer than " + std::to_string(kMaxCommandLength) +
                        " characters after substitution");
    words = split_words(substituted);
    if (words.empty()) return;
    command_name = words[0];
    if (echo_ != EchoMode::None) {
      const std::string echoed = substituted + "\n";
      if (echo_ == EchoMode::Screen || echo_ == EchoMode::Both) output_->print_screen(echoed);
      if (echo_ == EchoMode::Log || echo_ == EchoMode::Both) output_->print_log(echoed);
    }
    if (safe_mode_ && ++commands_run_ > kSafeModeCommandLimit)
      throw ScriptError("more than " + std::to_string(kSafeModeCommandLimit) + " commands in safe mode");
    dispatch(std::move(words));
  } catch (const ScriptError& error) {
    throw LocatedError(current_file_, current_line_, command_name, error.what());
  }
}

void Interpreter::dispatch(std::vector<std::string> words) {
  const std::string name = words[0];
  const auto it = commands_.find(name);
  if (it == commands_.end()) throw ScriptError(unknown_name_message("command", name, command_names()));
  Arguments arguments(name, std::vector<std::string>(words.begin() + 1, words.end()));
  if (const int signal = pending_signal())
    throw ScriptError(std::string("interrupted by ") + signal_name(signal) + " before this command");
  const bool changes_state = it->second.effect == Effect::ChangesState;
  if (changes_state) {
    simulation_->forces_current = false;
    ++simulation_->state_version;
  }
  it->second.handler(*this, arguments);
  // Also after: the command may have read a compute (through a variable) before changing the
  // particles, and that cached value must not pass for the new state.
  if (changes_state) ++simulation_->state_version;
}

bool Interpreter::evaluate_condition(const std::string& condition) {
  const std::string text = substitute_text(condition, false);
  try {
    return evaluator_.evaluate(text) != 0.0;
  } catch (const ScriptError&) {
    // Not a numeric expression: LAMMPS also allows comparing two words, "A == B" or "A != B".
    const auto words = split_words(text);
    if (words.size() == 3 && (words[1] == "==" || words[1] == "!=")) {
      const bool equal = words[0] == words[2];
      return words[1] == "==" ? equal : !equal;
    }
    throw;
  }
}

void Interpreter::clear_simulation() {
  simulation_ = std::make_unique<Simulation>();
  evaluator_.reset_extensions();
  for (auto& hook : clear_hooks_) hook(*this);
}

void Interpreter::on_clear(std::function<void(Interpreter&)> hook) {
  hook(*this);
  clear_hooks_.push_back(std::move(hook));
}

void Interpreter::require_unsafe(const std::string& what) const {
  if (safe_mode_) throw ScriptError(what + " is not allowed in safe mode");
}

void Interpreter::jump(const std::string& file, const std::string& label) {
  if (skip_next_jump_) {  // a `next` ran out of values: this jump ends the loop
    skip_next_jump_ = false;
    return;
  }
  if (sources_.empty()) throw ScriptError("jump can only be used while reading a script");
  if (file == "SELF") {
    Source& source = *sources_.back();
    if (!source.rewindable)
      throw ScriptError("jump SELF cannot rewind " + source.name + "; run the script with -in FILE");
    source.reader.rewind();
  } else {
    require_unsafe("jump to another file");
    sources_.back() = open_file(file);
  }
  if (!label.empty()) {
    label_wanted_ = label;
    jump_file_ = current_file_;
    jump_line_ = current_line_;
  }
}

void Interpreter::include(const std::string& path) {
  require_unsafe("include");
  if (sources_.size() >= kMaxIncludeDepth)
    throw ScriptError("include files nested deeper than " + std::to_string(kMaxIncludeDepth) +
                      " levels (does a file include itself?)");
  sources_.push_back(open_file(path));
  run_sources();
}

}  // namespace talus
