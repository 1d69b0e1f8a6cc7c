/// \brief `fix ID GROUP STYLE ARGS...` and `unfix ID`, plus `f_ID` in expressions.
#include "fix/fix_commands.h"

#include "core/error.h"
#include "core/simulation.h"
#include "script/interpreter.h"

namespace talus {

void register_fix_commands(Interpreter& interpreter) {
  interpreter.add_command("fix", [](Interpreter& in, Arguments& args) {
    static const FixRegistry registry = make_fix_registry();
    Simulation& sim = in.simulation();
    const std::string id = args.word("fix ID");
    const std::string group = args.word("group ID");
    const std::string style = args.word("fix style");
    const unsigned bit = sim.groups.bit(group);
    std::vector<std::string> rest = args.rest();
    Arguments style_args("fix " + style, rest);
    FixContext context{id, group, bit, style_args, sim, in};
    std::unique_ptr<Fix> fix = registry.create(style, context);
    style_args.finish();
    // After read_restart, a fix of a saved ID and style takes its saved state back.
    if (const auto saved = sim.take_pending_state("fix " + id, style)) fix->restore_state(sim, *saved);
    // Redefining an existing ID replaces that fix in place, as in LAMMPS.
    for (auto& existing : sim.fixes) {
      if (existing->id() == id) {
        existing->on_remove(sim);
        existing = std::move(fix);
        return;
      }
    }
    sim.fixes.push_back(std::move(fix));
  });
  interpreter.add_command("unfix", [](Interpreter& in, Arguments& args) {
    Simulation& sim = in.simulation();
    const std::string id = args.word("fix ID");
    args.finish();
    for (auto it = sim.fixes.begin(); it != sim.fixes.end(); ++it) {
      if ((*it)->id() == id) {
        (*it)->on_remove(sim);
        sim.fixes.erase(it);
        return;
      }
    }
    std::vector<std::string> ids;
    for (const auto& fix : sim.fixes) ids.push_back(fix->id());
    throw ScriptError(unknown_name_message("fix ID", id, ids));
  });
  interpreter.on_clear([](Interpreter& in) {
    in.evaluator().add_reference("f_", [&in](const std::string& id, const std::string& index) {
      const Fix* fix = in.simulation().find_fix(id);
      if (fix == nullptr) throw ScriptError("f_" + id + ": no fix with ID '" + id + "'");
      if (!index.empty()) {
        long long entry = 0;
        try {
          std::size_t used = 0;
          entry = std::stoll(index, &used);
          if (used != index.size()) entry = 0;
        } catch (const std::exception&) {
          entry = 0;
        }
        const auto value =
            entry > 0 ? fix->vector_value(in.simulation(), static_cast<std::size_t>(entry)) : std::nullopt;
        if (!value)
          throw ScriptError("f_" + id + "[" + index + "]: fix " + fix->style() + " has no vector entry " +
                            index);
        return *value;
      }
      const auto value = fix->scalar(in.simulation());
      if (!value) throw ScriptError("f_" + id + ": fix " + fix->style() + " has no scalar value");
      return *value;
    });
  });
}

}  // namespace talus
