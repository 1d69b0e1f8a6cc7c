/// \brief `compute ID GROUP STYLE ARGS...`, `uncompute ID`, `compute_modify ID reset`, and
/// `c_ID[name]` / `c_ID[i]` in expressions and thermo.
#include "core/error.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "script/interpreter.h"

namespace talus {

std::unique_ptr<Compute> make_compute_energy(ComputeContext& context);
std::unique_ptr<Compute> make_compute_front(ComputeContext& context);
std::unique_ptr<Compute> make_compute_deposit(ComputeContext& context);

ComputeRegistry make_compute_registry() {
  ComputeRegistry registry("compute style");
  registry.add("energy", make_compute_energy);
  registry.add("front", make_compute_front);
  registry.add("deposit", make_compute_deposit);
  return registry;
}

std::size_t Compute::index_of(const std::string& name) const {
  const std::vector<std::string>& entries = names();
  for (std::size_t k = 0; k < entries.size(); ++k)
    if (entries[k] == name) return k;
  if (!name.empty() && name.find_first_not_of("0123456789") == std::string::npos) {
    const std::size_t number = name.size() > 6 ? 0 : std::stoul(name);
    if (number >= 1 && number <= entries.size()) return number - 1;
    throw ScriptError("c_" + id() + "[" + name + "]: compute " + style() + " has entries 1 to " +
                      std::to_string(entries.size()));
  }
  throw ScriptError("c_" + id() + "[" + name +
                    "]: " + unknown_name_message("entry of compute " + std::string(style()), name, entries));
}

namespace {

Compute& find_or_throw(Simulation& sim, const std::string& id, const std::string& what) {
  Compute* compute = sim.find_compute(id);
  if (compute != nullptr) return *compute;
  std::vector<std::string> ids;
  for (const auto& c : sim.computes) ids.push_back(c->id());
  throw ScriptError(what + ": " + unknown_name_message("compute ID", id, ids));
}

}  // namespace

void register_compute_commands(Interpreter& interpreter) {
  interpreter.add_command(
      "compute",
      [](Interpreter& in, Arguments& args) {
        static const ComputeRegistry registry = make_compute_registry();
        Simulation& sim = in.simulation();
        const std::string id = args.word("compute ID");
        const std::string group = args.word("group ID");
        const std::string style = args.word("compute style");
        if (sim.find_compute(id) != nullptr)
          throw ScriptError("compute ID '" + id + "' is already used (uncompute it first)");
        const unsigned bit = sim.groups.bit(group);
        std::vector<std::string> rest = args.rest();
        Arguments style_args("compute " + style, rest);
        ComputeContext context{id, group, bit, style_args, sim, in};
        std::unique_ptr<Compute> compute = registry.create(style, context);
        style_args.finish();
        // After read_restart, a compute of a saved ID and style takes its saved state back.
        if (const auto saved = sim.take_pending_state("compute " + id, style)) compute->restore_state(*saved);
        sim.computes.push_back(std::move(compute));
      },
      Interpreter::Effect::KeepsState);
  interpreter.add_command(
      "uncompute",
      [](Interpreter& in, Arguments& args) {
        Simulation& sim = in.simulation();
        const std::string id = args.word("compute ID");
        args.finish();
        find_or_throw(sim, id, "uncompute");
        std::erase_if(sim.computes, [&id](const auto& compute) { return compute->id() == id; });
      },
      Interpreter::Effect::KeepsState);
  interpreter.add_command(
      "compute_modify",
      [](Interpreter& in, Arguments& args) {
        Simulation& sim = in.simulation();
        Compute& compute = find_or_throw(sim, args.word("compute ID"), "compute_modify");
        if (args.done()) throw ScriptError("compute_modify needs a keyword: reset");
        while (!args.done()) {
          args.keyword("compute_modify keyword", {"reset"});
          compute.reset(sim);
        }
      },
      Interpreter::Effect::KeepsState);
  interpreter.on_clear([](Interpreter& in) {
    in.evaluator().add_reference("c_", [&in](const std::string& id, const std::string& index) {
      Simulation& sim = in.simulation();
      Compute& compute = find_or_throw(sim, id, "c_" + id);
      if (index.empty())
        throw ScriptError("c_" + id + ": compute " + compute.style() + " has no scalar; use c_" + id +
                          "[name] with name one of " + join(compute.names(), ", "));
      return compute.value(sim, compute.index_of(index));
    });
  });
}

}  // namespace talus
