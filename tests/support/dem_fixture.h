/// \brief Helpers for DEM tests: script preambles with the paper's glass beads and access to
/// the particles after a run.
#pragma once

#include <string>

#include "core/simulation.h"
#include "support/script_runner.h"

namespace talus::testing {

/// Box, one or two types of the paper's material (Y = 5 GPa, nu = 0.24, rho = 2650), Hertz.
inline std::string glass_preamble(const std::string& box, const std::string& boundary, double restitution,
                                  double friction, int ntypes = 1) {
  std::string text = "units si\natom_style sphere\nboundary " + boundary + "\nregion box block " + box +
                     "\ncreate_box " + std::to_string(ntypes) + " box\n";
  text += "material * youngs 5e9 poisson 0.24\n";
  text += "contact * * restitution " + std::to_string(restitution) + " friction " + std::to_string(friction) +
          "\n";
  text += "pair_style hertz/history\nneighbor 0.0001 bin\nthermo 0\n";
  return text;
}

/// A pile of 2,400 grains of 1 mm (enough for the pair loop to use two threads) on a frozen
/// base of type 2 (group base, fix glue), with gravity and walls at x = 0 and 0.021 (fixes g,
/// back and front); the caller adds the rest of its fixes and runs it.
inline std::string two_thread_pile_script() {
  return "units si\natom_style sphere\nboundary f f p\nregion box block 0 0.06 0 0.03 0 0.006\n"
         "create_box 2 box\nmaterial * youngs 5e9 poisson 0.24\ncontact * * restitution 0.5 friction 0.5\n"
         "pair_style hertz/history\nneighbor 0.0002 bin\ntimestep 1e-6\nthermo 0\n"
         "region base block 0 0.06 0 0.001 0 0.006\n"
         "create_particles 2 lattice base diameter constant 0.001 density 2650\n"
         "region column block 0 0.02 0.001 0.02 0 0.006\n"
         "create_particles 1 lattice column diameter constant 0.001 density 2650\n"
         "group base type 2\nfix glue base freeze\nfix g all gravity 9.81 vector 0 -1 0\n"
         "fix back all wall/gran xplane 0 type 1\nfix front all wall/gran xplane 0.021 type 1\n";
}

/// The particle with global id `id`.
inline std::size_t index_of(const Simulation& sim, long long id) {
  return static_cast<std::size_t>(sim.particles.local_index(id));
}

}  // namespace talus::testing
