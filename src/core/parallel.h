/// \brief Threading policy. Loops over particles run on the thread team (thread_team.h) only
/// when there are enough particles for the threads to pay off; below that the fork-join costs
/// more than it saves. Results never depend on this choice (every parallel loop writes disjoint data and
/// sums in a fixed order).
#pragma once

#include <cstddef>

#include "core/thread_team.h"

namespace talus {

/// Fewest loop items for which a loop is split across threads.
inline constexpr std::ptrdiff_t kParallelMinimum = 2048;

}  // namespace talus
