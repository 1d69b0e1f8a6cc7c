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

/// The particle with global id `id`.
inline std::size_t index_of(const Simulation& sim, long long id) {
  return static_cast<std::size_t>(sim.particles.local_index(id));
}

}  // namespace talus::testing
