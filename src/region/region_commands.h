/// \brief The `region` command and the region style registry.
#pragma once

#include "core/registry.h"
#include "region/region.h"
#include "script/arguments.h"

namespace talus {

class Interpreter;
struct Simulation;

using RegionRegistry = Registry<Region, Arguments&, const Simulation&>;
RegionRegistry make_region_registry();

/// Registers `region ID STYLE ARGS... [side in|out] [units box]` and `region ID delete`.
void register_region_commands(Interpreter& interpreter);

}  // namespace talus
