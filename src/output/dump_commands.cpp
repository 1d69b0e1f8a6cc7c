#include "core/error.h"
#include "core/simulation.h"
#include "output/dump.h"
#include "script/interpreter.h"

namespace talus {

void register_dump_commands(Interpreter& interpreter) {
  constexpr auto kKeeps = Interpreter::Effect::KeepsState;
  interpreter.add_command(
      "dump",
      [](Interpreter& in, Arguments& args) {
        static const DumpRegistry registry = make_dump_registry();
        in.require_unsafe("dump");
        Simulation& sim = in.simulation();
        const std::string id = args.word("dump ID");
        const std::string group = args.word("group ID");
        const std::string style = args.word("dump style");
        const long long every = args.integer_at_least("dump interval N", 1);
        const std::string file = args.word("file name");
        for (const auto& dump : sim.dumps)
          if (dump->id() == id) throw ScriptError("dump '" + id + "' already exists (undump it first)");
        std::vector<std::string> rest = args.rest();
        Arguments style_args("dump " + style, rest);
        DumpContext context{id, group, sim.groups.bit(group), every, file, style_args, in};
        sim.dumps.push_back(registry.create(style, context));
      },
      kKeeps);
  interpreter.add_command(
      "dump_modify",
      [](Interpreter& in, Arguments& args) {
        Simulation& sim = in.simulation();
        const std::string id = args.word("dump ID");
        Dump* dump = nullptr;
        for (const auto& candidate : sim.dumps)
          if (candidate->id() == id) dump = candidate.get();
        if (dump == nullptr) throw ScriptError("no dump with ID '" + id + "'");
        if (args.done()) throw ScriptError("dump_modify needs a keyword");
        while (!args.done()) {
          const std::string keyword = args.word("dump_modify keyword");
          if (keyword == "every")
            dump->set_every(args.integer_at_least("every", 1));
          else if (!dump->modify(keyword, args))
            throw ScriptError("dump_modify keyword '" + keyword + "' is not known for dump " + id +
                              " (known: every, and for custom precision, for vtk precision, frozen, "
                              "compression, fields, fluid)");
        }
      },
      kKeeps);
  interpreter.add_command(
      "undump",
      [](Interpreter& in, Arguments& args) {
        Simulation& sim = in.simulation();
        const std::string id = args.word("dump ID");
        args.finish();
        for (auto it = sim.dumps.begin(); it != sim.dumps.end(); ++it) {
          if ((*it)->id() == id) {
            (*it)->close();
            sim.dumps.erase(it);
            return;
          }
        }
        throw ScriptError("no dump with ID '" + id + "'");
      },
      kKeeps);
}

}  // namespace talus
