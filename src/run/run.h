/// \brief The time loop (`run N [upto] [every M "commands"]`): setup (materials, fixes,
/// neighbour list, forces), then per step: fixes' first half kick and drift, neighbour check
/// and rebuild, pair and fix forces, second half kick, thermo and progress output.
#pragma once

namespace talus {

class Interpreter;

/// Runs `steps` steps on the interpreter's simulation.
void run_steps(Interpreter& in, long long steps);

/// Registers run and timestep.
void register_run_commands(Interpreter& interpreter);

}  // namespace talus
