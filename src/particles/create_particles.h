/// \brief Particle creation without overlaps (`create_particles`): random positions (N
/// particles), random packing to a target volume fraction, and close-packed lattice layers.
/// Sizes: constant, Gaussian (truncated at 3 sigma, as a continuous distribution) or uniform.
#pragma once

#include <cstdint>
#include <string>

namespace talus {

class Interpreter;
struct Simulation;
class Region;
class RandomStream;

/// A particle size distribution.
struct DiameterDistribution {
  enum class Kind { Constant, Gaussian, Uniform } kind = Kind::Constant;
  double a = 0.0;  ///< constant: D; gaussian: mean; uniform: Dmin
  double b = 0.0;  ///< gaussian: sigma; uniform: Dmax
  [[nodiscard]] double max() const;
  double sample(RandomStream& random) const;
};

/// Registers create_particles (and its LIGGGHTS-style alias create_atoms is not provided).
void register_create_particles(Interpreter& interpreter);

}  // namespace talus
