#include "region/region_commands.h"

#include "core/error.h"
#include "core/simulation.h"
#include "script/interpreter.h"

namespace talus {

void register_region_commands(Interpreter& interpreter) {
  interpreter.add_command("region", [](Interpreter& in, Arguments& args) {
    static const RegionRegistry registry = make_region_registry();
    Simulation& sim = in.simulation();
    const std::string id = args.word("region ID");
    const std::string style = args.word("region style");
    if (style == "delete") {
      args.finish();
      if (sim.regions.erase(id) == 0) throw ScriptError("region '" + id + "' does not exist");
      return;
    }
    if (sim.regions.count(id) > 0) throw ScriptError("region '" + id + "' already exists");
    // Style arguments first, then the common keywords.
    std::vector<std::string> words = args.rest();
    std::vector<std::string> shape_words, keyword_words;
    for (std::size_t k = 0; k < words.size(); ++k) {
      if ((words[k] == "side" || words[k] == "units") && k + 1 < words.size()) {
        keyword_words.push_back(words[k]);
        keyword_words.push_back(words[k + 1]);
        ++k;
      } else {
        shape_words.push_back(words[k]);
      }
    }
    Arguments shape_args("region", shape_words);
    std::unique_ptr<Region> region = registry.create(style, shape_args, sim);
    shape_args.finish();
    Arguments keywords("region", keyword_words);
    while (!keywords.done()) {
      const std::string keyword = keywords.keyword("region keyword", {"side", "units"});
      if (keyword == "side")
        region->set_outside(keywords.keyword("side", {"in", "out"}) == "out");
      else
        keywords.keyword("units (Talus regions are always in box units)", {"box"});
    }
    sim.regions[id] = std::move(region);
  });
}

}  // namespace talus
