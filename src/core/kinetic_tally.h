/// \brief The kinetic energy of a group at the end of a step, summed by the integrator when it
/// does that step's second half kick together with the next step's drift
/// (Fix::final_then_initial_rows): a compute that samples it at every step (compute energy) then
/// does not keep the run from fusing the two steps.
#pragma once

#include <array>
#include <vector>

namespace talus {

/// 1/2 sum m_i u_i^2 over the particles of a group along two axes, per block of
/// NeighborList::kRowAlignment particles: each block's particles in memory order, from +0 (the
/// sums compute energy makes itself when no integrator made them).
struct KineticTally {
  unsigned group_bit = 0;
  int axis_x = 0, axis_y = 1;
  std::vector<std::array<double, 3>> blocks;  ///< [0] and [1]: along axis_x and axis_y
  long long step = -1;                        ///< the step whose end the blocks hold (set by the run)
};

}  // namespace talus
