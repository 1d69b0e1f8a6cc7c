/// \brief Commands for materials and the contact law: the native `material` and `contact`
/// commands, `pair_style` and `pair_coeff` (which also reads parameter files from potentials/).
#include "contact/contact_commands.h"

#include <filesystem>

#include "core/error.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "script/interpreter.h"

namespace talus {
namespace {

/// Expands a type argument "*", "N", "N*", "*N", "N:M" into [first, last] within 1..ntypes.
std::pair<int, int> checked_type_range(const std::string& text, int ntypes) {
  const auto [first, last] = parse_range(text, 1, ntypes, "type");
  if (first < 1 || last > ntypes)
    throw ScriptError("type '" + text + "' must be in 1.." + std::to_string(ntypes) +
                      " or a range like * or 1*2");
  return {static_cast<int>(first), static_cast<int>(last)};
}

/// `material TYPES youngs Y poisson NU`
void material(Interpreter& in, Arguments& args) {
  Simulation& sim = in.simulation();
  sim.require_box("material");
  const auto [first, last] = checked_type_range(args.word("particle type(s)"), sim.domain.ntypes);
  if (args.done()) throw ScriptError("material needs youngs Y and/or poisson NU");
  while (!args.done()) {
    const std::string keyword = args.keyword("material keyword", {"youngs", "poisson"});
    const double value = args.number(keyword == "youngs" ? "Young's modulus" : "Poisson's ratio");
    for (int t = first; t <= last; ++t) {
      if (keyword == "youngs")
        sim.materials.set_youngs(t, value);
      else
        sim.materials.set_poisson(t, value);
    }
  }
}

/// Reads `restitution E friction MU rolling_friction MUR rolling_damping ETA` for types I J.
void pair_values(Simulation& sim, const std::string& types_i, const std::string& types_j, Arguments& args) {
  const auto [i0, i1] = checked_type_range(types_i, sim.domain.ntypes);
  const auto [j0, j1] = checked_type_range(types_j, sim.domain.ntypes);
  if (args.done())
    throw ScriptError("expected restitution, friction, rolling_friction or rolling_damping values");
  while (!args.done()) {
    const std::string keyword =
        args.keyword("contact keyword", {"restitution", "friction", "rolling_friction", "rolling_damping"});
    const double value = args.number(keyword);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        if (keyword == "restitution")
          sim.materials.set_restitution(i, j, value);
        else if (keyword == "friction")
          sim.materials.set_friction(i, j, value);
        else if (keyword == "rolling_friction")
          sim.materials.set_rolling_friction(i, j, value);
        else
          sim.materials.set_rolling_damping(i, j, value);
      }
  }
}

void contact(Interpreter& in, Arguments& args) {
  Simulation& sim = in.simulation();
  sim.require_box("contact");
  const std::string i = args.word("first type(s) I");
  const std::string j = args.word("second type(s) J");
  pair_values(sim, i, j, args);
}

void pair_style(Interpreter& in, Arguments& args) {
  static const PairRegistry registry = make_pair_registry();
  const std::string style = args.word("pair style");
  in.simulation().pair = registry.create(style, args);
  args.finish();
}

/// `pair_coeff * *` (LIGGGHTS: materials come from fix property/global), `pair_coeff I J
/// restitution E friction MU ...`, or `pair_coeff * * FILE` to run a parameter file.
void pair_coeff(Interpreter& in, Arguments& args) {
  Simulation& sim = in.simulation();
  sim.require_box("pair_coeff");
  if (!sim.pair) throw ScriptError("pair_coeff needs a pair_style first");
  const std::string i = args.word("first type(s) I");
  const std::string j = args.word("second type(s) J");
  checked_type_range(i, sim.domain.ntypes);
  checked_type_range(j, sim.domain.ntypes);
  if (args.done()) return;
  const std::string next = args.peek();
  if (next != "restitution" && next != "friction" && next != "rolling_friction" &&
      next != "rolling_damping") {
    const std::string file = args.word("parameter file");
    args.finish();
    if (i != "*" || j != "*") throw ScriptError("a parameter file is read with 'pair_coeff * * FILE'");
    std::string path = file;
    if (!std::filesystem::exists(path)) {
      // Look in potentials/ of the source tree too, like LAMMPS's LAMMPS_POTENTIALS.
      const char* potentials = std::getenv("TALUS_POTENTIALS");
      const std::string dir = potentials != nullptr ? potentials : TALUS_DEFAULT_POTENTIALS;
      if (std::filesystem::exists(dir + "/" + file)) path = dir + "/" + file;
    }
    in.include(path);
    return;
  }
  pair_values(sim, i, j, args);
}

void neighbor(Interpreter& in, Arguments& args) {
  in.simulation().neighbor_settings.skin = args.positive("neighbour skin");
  args.keyword("neighbour list style", {"bin"});
  args.finish();
}

void neigh_modify(Interpreter& in, Arguments& args) {
  NeighborSettings& settings = in.simulation().neighbor_settings;
  if (args.done()) throw ScriptError("neigh_modify needs a keyword: every, delay, check");
  while (!args.done()) {
    const std::string keyword =
        args.keyword("neigh_modify keyword", {"every", "delay", "check", "one", "page"});
    if (keyword == "every")
      settings.every = static_cast<int>(args.integer_at_least("every", 1));
    else if (keyword == "delay")
      settings.delay = static_cast<int>(args.integer_at_least("delay", 0));
    else if (keyword == "check")
      settings.check = args.yes_no("check");
    else
      args.integer_at_least(keyword, 1);  // LAMMPS memory limits: not needed here
  }
}

}  // namespace

void register_contact_commands(Interpreter& interpreter) {
  interpreter.add_command("material", material);
  interpreter.add_command("contact", contact);
  interpreter.add_command("pair_style", pair_style);
  interpreter.add_command("pair_coeff", pair_coeff);
  interpreter.add_command("neighbor", neighbor);
  interpreter.add_command("neigh_modify", neigh_modify);
}

}  // namespace talus
