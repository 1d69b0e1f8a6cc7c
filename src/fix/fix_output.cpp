/// \brief Output fixes: `fix ID GROUP ave/time NEVERY NREPEAT NFREQ VALUES... [file F] [ave one|running]
/// [start S]` (time averages with LAMMPS semantics, written as CSV with a header row) and
/// `fix ID GROUP print N "text" [file F | append F] [screen yes|no] [title T]`.
#include "fix/fix_output.h"

#include <cstdio>
#include <fstream>
#include <limits>

#include "core/error.h"
#include "core/serialize.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "output/thermo.h"
#include "script/interpreter.h"

namespace talus {
namespace {

/// Checks that a value of fix ave/time is a plain reference to something that exists now (as
/// LAMMPS requires): c_ID[name|I], f_ID, f_ID[I] or v_name.
void check_reference(Interpreter& in, const std::string& value) {
  const std::string prefix = value.substr(0, 2);
  const std::size_t bracket = value.find('[');
  const std::string id =
      value.size() < 3 ? std::string()
                       : value.substr(2, bracket == std::string::npos ? std::string::npos : bracket - 2);
  const std::string index =
      bracket == std::string::npos ? std::string() : value.substr(bracket + 1, value.size() - bracket - 2);
  const bool plain_id =
      !id.empty() &&
      id.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") ==
          std::string::npos;
  const bool closed = bracket == std::string::npos || (value.back() == ']' && !index.empty());
  if ((prefix != "c_" && prefix != "f_" && prefix != "v_") || !plain_id || !closed ||
      (prefix == "v_" && bracket != std::string::npos))
    throw ScriptError("fix ave/time: value '" + value +
                      "' must be c_ID[name], c_ID[I], f_ID, f_ID[I] or v_name");
  Simulation& sim = in.simulation();
  if (prefix == "c_") {
    const Compute* compute = sim.find_compute(id);
    if (compute == nullptr) throw ScriptError("fix ave/time: no compute with ID '" + id + "'");
    if (index.empty())
      throw ScriptError("fix ave/time: compute " + id + " has no scalar; name an entry, c_" + id + "[name]");
    (void)compute->index_of(index);  // throws for an unknown entry
  } else if (prefix == "f_") {
    if (sim.find_fix(id) == nullptr) throw ScriptError("fix ave/time: no fix with ID '" + id + "'");
  } else if (in.variables().find(id) == nullptr) {
    throw ScriptError("fix ave/time: no variable named '" + id + "'");
  }
}

/// Time averages of values sampled every NEVERY steps, NREPEAT samples ending on each multiple
/// of NFREQ (LAMMPS fix ave/time, scalar mode): out = (1/NREPEAT) sum of the samples, or with
/// `ave running` the mean of all those outputs so far.
class FixAveTime : public Fix {
 public:
  explicit FixAveTime(FixContext& c) : Fix(c.id, c.group, c.group_bit), in_(c.interpreter) {
    every_ = c.args.integer_at_least("ave/time Nevery", 1);
    repeat_ = c.args.integer_at_least("ave/time Nrepeat", 1);
    frequency_ = c.args.integer_at_least("ave/time Nfreq", 1);
    if (frequency_ % every_ != 0 || repeat_ > frequency_ / every_)  // (no overflowing product)
      throw ScriptError("fix ave/time needs Nfreq a multiple of Nevery and Nrepeat * Nevery <= Nfreq (got " +
                        std::to_string(every_) + " " + std::to_string(repeat_) + " " +
                        std::to_string(frequency_) + ")");
    std::string file;
    long long start = 0;
    while (!c.args.done()) {
      const std::string word = c.args.word("ave/time value or keyword");
      if (word == "file") {
        file = c.args.word("ave/time file name");
      } else if (word == "ave") {
        running_ = c.args.keyword("ave/time ave", {"one", "running"}) == "running";
      } else if (word == "start") {
        start = c.args.integer_at_least("ave/time start step", 0);
      } else {
        check_reference(in_, word);
        values_.push_back(word);
      }
    }
    if (values_.empty()) throw ScriptError("fix ave/time needs at least one value (c_ID, f_ID or v_name)");
    sums_.assign(values_.size(), 0.0);
    averages_.assign(values_.size(), std::numeric_limits<double>::quiet_NaN());
    totals_.assign(values_.size(), 0.0);
    next_output_ = first_output(std::max(start, c.sim.step));
    if (!file.empty()) {
      in_.require_unsafe("fix ave/time file");
      stream_ = std::make_unique<std::ofstream>(file);
      if (!*stream_) throw ScriptError("fix ave/time: cannot open '" + file + "' for writing");
      *stream_ << "step,time";
      for (const auto& value : values_) *stream_ << ',' << value;
      *stream_ << '\n';
      stream_->flush();
    }
  }
  const char* style() const override { return "ave/time"; }
  bool modifies_forces() const override { return false; }
  // No post_force, no final_integrate.
  bool acts_per_particle(const Simulation&) const override { return true; }

  bool acts_at_step_end(const Simulation& sim) const override {
    return sim.step >= next_output_ - (repeat_ - 1) * every_ && (next_output_ - sim.step) % every_ == 0;
  }
  void end_of_step(Simulation& sim) override {
    if (!acts_at_step_end(sim)) return;
    if (sim.step == last_sample_step_) return;  // the first step of a run that follows another
    last_sample_step_ = sim.step;
    for (std::size_t k = 0; k < values_.size(); ++k) sums_[k] += in_.evaluator().evaluate(values_[k]);
    ++samples_;
    if (sim.step < next_output_) return;
    ++outputs_;
    for (std::size_t k = 0; k < values_.size(); ++k) {
      const double mean = sums_[k] / static_cast<double>(samples_);
      totals_[k] += mean;
      averages_[k] = running_ ? totals_[k] / static_cast<double>(outputs_) : mean;
      sums_[k] = 0.0;
    }
    samples_ = 0;
    next_output_ += frequency_;
    if (stream_) {
      char cell[64];
      std::snprintf(cell, sizeof cell, "%lld,%.10g", sim.step, sim.time);
      *stream_ << cell;
      for (double average : averages_) {
        std::snprintf(cell, sizeof cell, ",%.10g", average);
        *stream_ << cell;
      }
      *stream_ << '\n';
      stream_->flush();
      if (!*stream_) throw ScriptError("fix ave/time " + id() + ": writing its file failed");
    }
  }

  /// The averaging in progress, for restart files (the CSV file itself is not reopened).
  std::string save_state(const Simulation&) const override {
    StateWriter out;
    out.put_vector(sums_);
    out.put_vector(averages_);
    out.put_vector(totals_);
    out.put<std::int64_t>(samples_);
    out.put<std::int64_t>(outputs_);
    out.put<std::int64_t>(next_output_);
    out.put<std::int64_t>(last_sample_step_);
    return out.bytes();
  }
  void restore_state(Simulation&, const std::string& bytes) override {
    StateReader in(bytes, "the state of fix " + id() + " in the restart file");
    std::vector<double> sums = in.get_vector<double>(), averages = in.get_vector<double>(),
                        totals = in.get_vector<double>();
    const auto samples = in.get<std::int64_t>(), outputs = in.get<std::int64_t>();
    const auto next_output = in.get<std::int64_t>(), last_sample_step = in.get<std::int64_t>();
    in.finish();
    // Defined again with other values: the averages start afresh.
    if (sums.size() != values_.size() || averages.size() != values_.size() || totals.size() != values_.size())
      return;
    sums_ = std::move(sums);
    averages_ = std::move(averages);
    totals_ = std::move(totals);
    samples_ = samples;
    outputs_ = outputs;
    next_output_ = next_output;
    last_sample_step_ = last_sample_step;
  }

  std::optional<double> scalar(const Simulation&) const override { return value(0); }
  std::optional<double> vector_value(const Simulation&, std::size_t index) const override {
    if (index < 1 || index > values_.size()) return std::nullopt;
    return value(index - 1);
  }

 private:
  /// The first multiple of Nfreq whose whole sampling window starts at or after `step`.
  long long first_output(long long step) const {
    long long output = (step + frequency_ - 1) / frequency_ * frequency_;
    if (output - (repeat_ - 1) * every_ < step) output += frequency_;
    return output;
  }

  std::optional<double> value(std::size_t k) const {
    if (outputs_ == 0)
      throw ScriptError("f_" + id() + ": fix ave/time has no average yet (its first is at step " +
                        std::to_string(next_output_) + ")");
    return averages_[k];
  }

  Interpreter& in_;
  long long every_ = 1, repeat_ = 1, frequency_ = 1;
  bool running_ = false;
  std::vector<std::string> values_;
  std::vector<double> sums_, averages_, totals_;
  long long samples_ = 0, outputs_ = 0, next_output_ = 0, last_sample_step_ = -1;
  std::unique_ptr<std::ofstream> stream_;
};

/// `fix print`: every N steps, the text with its variables substituted then.
class FixPrint : public Fix {
 public:
  explicit FixPrint(FixContext& c) : Fix(c.id, c.group, c.group_bit), in_(c.interpreter) {
    every_ = c.args.integer_at_least("print interval N", 1);
    text_ = c.args.word("text to print");
    std::string file, title;
    bool append = false, have_title = false;
    while (!c.args.done()) {
      const std::string keyword = c.args.keyword("fix print keyword", {"file", "append", "screen", "title"});
      if (keyword == "file" || keyword == "append") {
        file = c.args.word("file name after '" + keyword + "'");
        append = keyword == "append";
      } else if (keyword == "screen") {
        screen_ = c.args.yes_no("screen");
      } else {
        title = c.args.word("title");
        have_title = true;
      }
    }
    if (!file.empty()) {
      in_.require_unsafe("fix print file");
      stream_ = std::make_unique<std::ofstream>(file, append ? std::ios::app : std::ios::trunc);
      if (!*stream_) throw ScriptError("fix print: cannot open '" + file + "' for writing");
      if (!append || have_title)
        *stream_ << (have_title ? title : "# Fix print output for fix " + id()) << '\n';
      stream_->flush();
    }
  }
  const char* style() const override { return "print"; }
  bool modifies_forces() const override { return false; }
  // No post_force, no final_integrate.
  bool acts_per_particle(const Simulation&) const override { return true; }

  bool acts_at_step_end(const Simulation& sim) const override { return sim.step % every_ == 0; }
  void end_of_step(Simulation& sim) override {
    if (sim.step % every_ != 0 || sim.step == last_step_) return;
    last_step_ = sim.step;
    const std::string line = in_.substitute_text(text_, false) + "\n";
    if (screen_)
      in_.output().print(line);
    else
      in_.output().print_log(line);
    if (stream_) {
      *stream_ << line;
      stream_->flush();
      if (!*stream_) throw ScriptError("fix print " + id() + ": writing its file failed");
    }
  }

 private:
  Interpreter& in_;
  long long every_ = 1;
  std::string text_;
  bool screen_ = true;
  long long last_step_ = -1;
  std::unique_ptr<std::ofstream> stream_;
};

/// Ends a run early when a condition holds (LAMMPS fix halt): every N steps it compares an
/// equal-style variable, or the wall-clock seconds of the run (`tlimit`), with a value. With
/// `error hard` the script stops with an error; with `error continue` the run ends after that
/// step and the script goes on with its next command.
class FixHalt : public Fix {
 public:
  explicit FixHalt(FixContext& c) : Fix(c.id, c.group, c.group_bit), in_(c.interpreter) {
    every_ = c.args.integer_at_least("halt interval N", 1);
    attribute_ = c.args.word("halt attribute (v_name or tlimit)");
    if (attribute_ != "tlimit") {
      if (attribute_.rfind("v_", 0) != 0 || attribute_.size() < 3)
        throw ScriptError("fix halt: attribute must be v_name or tlimit; got '" + attribute_ + "'");
      if (in_.variables().find(attribute_.substr(2)) == nullptr)
        throw ScriptError("fix halt: no variable named '" + attribute_.substr(2) + "'");
    }
    operator_ = c.args.keyword("halt operator", {"<", "<=", ">", ">=", "==", "!="});
    value_ = c.args.number("halt value");
    while (!c.args.done()) {
      const std::string keyword = c.args.keyword("fix halt keyword", {"error", "message"});
      if (keyword == "error") {
        const std::string mode = c.args.keyword("halt error", {"hard", "continue"});
        hard_ = mode == "hard";
      } else {
        message_ = c.args.yes_no("message");
      }
    }
  }
  const char* style() const override { return "halt"; }
  bool modifies_forces() const override { return false; }
  // No post_force, no final_integrate.
  bool acts_per_particle(const Simulation&) const override { return true; }

  bool acts_at_step_end(const Simulation& sim) const override { return sim.step % every_ == 0; }
  void end_of_step(Simulation& sim) override {
    // Checked on the steps of a run, not on its first state (as LAMMPS does).
    if (sim.step % every_ != 0 || sim.step == sim.clock.run_start_step) return;
    const double current =
        attribute_ == "tlimit" ? wall_seconds() - sim.clock.run_start : in_.evaluator().evaluate(attribute_);
    if (!holds(current)) return;
    char text[256];
    std::snprintf(text, sizeof text, "fix halt %s: %s = %.10g %s %.10g at step %lld", id().c_str(),
                  attribute_.c_str(), current, operator_.c_str(), value_, sim.step);
    if (hard_) throw ScriptError(text);
    sim.halt_requested = true;
    if (message_) in_.output().print(std::string(text) + ": the run ends here\n");
  }

 private:
  [[nodiscard]] bool holds(double current) const {
    if (operator_ == "<") return current < value_;
    if (operator_ == "<=") return current <= value_;
    if (operator_ == ">") return current > value_;
    if (operator_ == ">=") return current >= value_;
    if (operator_ == "==") return current == value_;
    return current != value_;
  }

  Interpreter& in_;
  long long every_ = 1;
  std::string attribute_, operator_;
  double value_ = 0.0;
  bool hard_ = true, message_ = true;
};

}  // namespace

std::unique_ptr<Fix> make_fix_ave_time(FixContext& context) {
  return std::make_unique<FixAveTime>(context);
}
std::unique_ptr<Fix> make_fix_print(FixContext& context) {
  return std::make_unique<FixPrint>(context);
}
std::unique_ptr<Fix> make_fix_halt(FixContext& context) {
  return std::make_unique<FixHalt>(context);
}

}  // namespace talus
