/// \brief `fluid_grid STYLE ...` (or `fluid_grid none`) and `fluid_boundary FACE KIND ...`.
#include <array>

#include "core/error.h"
#include "core/simulation.h"
#include "fluid/fluid_grid.h"
#include "script/interpreter.h"

namespace talus {

namespace {
constexpr std::array<const char*, 6> kFaceNames{"xlo", "xhi", "ylo", "yhi", "zlo", "zhi"};
}

int face_index(const std::string& name) {
  for (std::size_t i = 0; i < kFaceNames.size(); ++i)
    if (name == kFaceNames[i]) return static_cast<int>(i);
  return -1;
}

const char* face_name(int index) {
  return kFaceNames.at(static_cast<std::size_t>(index));
}

void register_fluid_commands(Interpreter& interpreter) {
  interpreter.add_command("fluid_grid", [](Interpreter& in, Arguments& args) {
    static const FluidGridRegistry registry = make_fluid_grid_registry();
    Simulation& sim = in.simulation();
    sim.require_box("fluid_grid");
    const std::string style = args.word("fluid grid style");
    if (style == "none") {
      args.finish();
      for (const auto& fix : sim.fixes)
        if (std::string(fix->style()) == "fluid/couple")
          throw ScriptError("fluid_grid none: fix " + fix->id() +
                            " (fluid/couple) still uses the fluid; unfix it first");
      sim.fluid.reset();
      return;
    }
    std::vector<std::string> rest = args.rest();
    Arguments style_args("fluid_grid " + style, rest);
    FluidGridContext context{style_args, sim};
    std::unique_ptr<FluidGrid> grid = registry.create(style, context);
    style_args.finish();
    if (in.safe_mode() && grid->cell_count() > 20000)
      throw ScriptError("fluid grids of more than 2e4 cells are not allowed in safe mode");
    for (const auto& fix : sim.fixes)
      if (std::string(fix->style()) == "fluid/couple")
        throw ScriptError(
            "fluid_grid: fix " + fix->id() +
            " (fluid/couple) is coupled to the present fluid; unfix it before defining another");
    sim.fluid = std::move(grid);
  });

  interpreter.add_command("fluid_boundary", [](Interpreter& in, Arguments& args) {
    Simulation& sim = in.simulation();
    if (!sim.fluid) throw ScriptError("fluid_boundary needs a fluid: define fluid_grid first");
    if (args.done())
      throw ScriptError("fluid_boundary needs FACE KIND pairs, e.g. 'fluid_boundary zhi slip'");
    // Checked in full before any face changes.
    std::vector<std::pair<int, FaceCondition>> changes;
    while (!args.done()) {
      const std::string face = args.word("face (xlo xhi ylo yhi zlo zhi)");
      const int index = face_index(face);
      if (index < 0)
        throw ScriptError("fluid_boundary: unknown face '" + face +
                          "' (known: xlo, xhi, ylo, yhi, zlo, zhi)");
      FaceCondition condition;
      const std::string kind =
          args.keyword("fluid boundary kind", {"wall", "slip", "periodic", "inflow", "outflow"});
      if (kind == "wall") {
        condition.kind = FaceKind::Wall;
      } else if (kind == "slip") {
        condition.kind = FaceKind::Slip;
      } else if (kind == "periodic") {
        condition.kind = FaceKind::Periodic;
      } else if (kind == "inflow") {
        condition.kind = FaceKind::Inflow;
        condition.velocity.x = args.number("inflow velocity x");
        condition.velocity.y = args.number("inflow velocity y");
        condition.velocity.z = args.number("inflow velocity z");
        const int d = index / 2;
        const double normal = condition.velocity[d] * (index % 2 == 0 ? 1.0 : -1.0);
        if (!(normal > 0.0))
          throw ScriptError("fluid_boundary " + face + " inflow: the velocity must point into the box (its " +
                            std::string(1, "xyz"[d]) + " component " + (index % 2 == 0 ? "> 0" : "< 0") +
                            ")");
      } else {
        condition.kind = FaceKind::Outflow;
        condition.pressure = args.number("outflow pressure");
      }
      changes.emplace_back(index, condition);
    }
    for (const auto& [index, condition] : changes) {
      const bool periodic = condition.kind == FaceKind::Periodic;
      if (periodic != sim.domain.periodic[static_cast<std::size_t>(index / 2)])
        throw ScriptError("fluid_boundary " + std::string(face_name(index)) + ": " +
                          (periodic ? "periodic needs the particle boundary to be p in "
                                    : "the particle boundary is p in ") +
                          std::string(1, "xyz"[index / 2]) +
                          (periodic ? "" : ", so the fluid must be periodic there too"));
    }
    for (const auto& [index, condition] : changes) sim.fluid->set_face(index, condition);
  });
}

}  // namespace talus
