#include "output/thermo.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "script/interpreter.h"

namespace talus {

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double kinetic_energy(const Simulation& sim) {
  const ParticleStore& p = sim.particles;
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += 0.5 * p.mass[i] * norm2(p.v[i]);
  return sum;
}

double rotational_energy(const Simulation& sim) {
  const ParticleStore& p = sim.particles;
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += 0.5 * norm2(p.omega[i]) / p.inv_inertia[i];
  return sum;
}

namespace {

bool is_integer_keyword(const std::string& keyword) {
  return keyword == "step" || keyword == "elapsed" || keyword == "atoms";
}

}  // namespace

double thermo_value(Interpreter& in, const std::string& keyword) {
  Simulation& sim = in.simulation();
  const RunClock& clock = sim.clock;
  const double atoms = static_cast<double>(sim.particles.size());
  double value = 0.0;
  if (keyword == "step") return static_cast<double>(sim.step);
  if (keyword == "elapsed") return static_cast<double>(sim.step - clock.run_start_step);
  if (keyword == "time") return sim.time;
  if (keyword == "dt") return sim.dt;
  if (keyword == "atoms") return atoms;
  if (keyword == "cpu") return clock.run_start > 0.0 ? wall_seconds() - clock.run_start : 0.0;
  if (keyword == "spcpu") {
    const double seconds = wall_seconds() - clock.last_output;
    const long long steps = sim.step - clock.last_output_step;
    return (clock.last_output > 0.0 && seconds > 0.0 && steps > 0) ? steps / seconds : 0.0;
  }
  if (keyword == "ke")
    value = kinetic_energy(sim);
  else if (keyword == "erot")
    value = rotational_energy(sim);
  else
    return in.evaluator().evaluate(keyword);  // c_ID, v_name, f_ID and anything evaluable
  if (sim.thermo.normalize && atoms > 0.0) value /= atoms;
  return value;
}

void check_thermo_keywords(Interpreter& in, const std::vector<std::string>& keywords) {
  static const std::vector<std::string> known{"step", "elapsed", "time", "dt",   "atoms",
                                              "ke",   "erot",    "cpu",  "spcpu"};
  for (const auto& keyword : keywords) {
    bool found = false;
    for (const auto& name : known) found = found || name == keyword;
    if (found) continue;
    if (keyword.rfind("c_", 0) == 0 || keyword.rfind("v_", 0) == 0 || keyword.rfind("f_", 0) == 0) continue;
    throw ScriptError(unknown_name_message("thermo keyword", keyword, known) + ", c_ID, v_name, f_ID");
  }
  (void)in;
}

void print_thermo_header(Interpreter& in) {
  std::string line;
  for (const auto& keyword : in.simulation().thermo.keywords) {
    char cell[64];
    std::snprintf(cell, sizeof cell, is_integer_keyword(keyword) ? "%10s " : "%14s ", keyword.c_str());
    line += cell;
  }
  line.back() = '\n';
  in.output().print(line);
}

void print_thermo_line(Interpreter& in) {
  std::string line;
  for (const auto& keyword : in.simulation().thermo.keywords) {
    const double value = thermo_value(in, keyword);
    char cell[64];
    if (is_integer_keyword(keyword))
      std::snprintf(cell, sizeof cell, "%10lld ", static_cast<long long>(value));
    else
      std::snprintf(cell, sizeof cell, "%14.7g ", value);
    line += cell;
  }
  line.back() = '\n';
  in.output().print(line);
  if (in.simulation().thermo.flush) in.output().flush();
  RunClock& clock = in.simulation().clock;
  clock.last_output = wall_seconds();
  clock.last_output_step = in.simulation().step;
}

void register_thermo_commands(Interpreter& interpreter) {
  interpreter.add_command("thermo", [](Interpreter& in, Arguments& args) {
    in.simulation().thermo.every = args.integer_at_least("thermo output interval N", 0);
    args.finish();
  });
  interpreter.add_command("thermo_style", [](Interpreter& in, Arguments& args) {
    const std::string style = args.keyword("thermo style", {"custom", "one"});
    std::vector<std::string> keywords =
        style == "one" ? std::vector<std::string>{"step", "atoms", "ke", "cpu"} : args.rest();
    args.finish();
    if (keywords.empty()) throw ScriptError("thermo_style custom needs at least one keyword");
    check_thermo_keywords(in, keywords);
    in.simulation().thermo.keywords = keywords;
  });
  interpreter.add_command("thermo_modify", [](Interpreter& in, Arguments& args) {
    if (args.done()) throw ScriptError("thermo_modify needs a keyword: lost, norm, flush");
    ThermoSettings& thermo = in.simulation().thermo;
    while (!args.done()) {
      const std::string keyword = args.keyword("thermo_modify keyword", {"lost", "norm", "flush"});
      if (keyword == "lost")
        thermo.lost_ignore = args.keyword("lost", {"ignore", "error"}) == "ignore";
      else if (keyword == "norm")
        thermo.normalize = args.yes_no("norm");
      else
        thermo.flush = args.yes_no("flush");
    }
  });
  interpreter.on_clear([](Interpreter& in) {
    for (const char* keyword : {"step", "elapsed", "time", "dt", "atoms", "ke", "erot", "cpu", "spcpu"}) {
      const std::string name = keyword;
      in.evaluator().add_keyword(name, [&in, name] { return thermo_value(in, name); });
    }
  });
}

}  // namespace talus
