/// \brief The state a script builds up between `clear` commands. The interpreter owns one
/// Simulation and replaces it on `clear`; subsystems (particles, contacts, fixes, fluid, outputs)
/// hang off it as they are added, each owned through std::unique_ptr or by value.
#pragma once

#include <string>

namespace talus {

/// Everything `clear` resets. Variables are not part of it: they survive `clear`, as in LAMMPS.
struct Simulation {
  std::string units = "si";  ///< the only unit system: SI (m, kg, s)
};

}  // namespace talus
