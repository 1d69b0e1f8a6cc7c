/// \brief Restart files (`write_restart`, `read_restart`, `restart N FILE`): the whole state a run
/// continues from, so that a run stopped at step K and restarted from its file reproduces the
/// uninterrupted run to the last bit. A file is a header (magic "TALUSRST", format version,
/// payload size, FNV-1a 64 checksum of the payload) and the payload: box, step, time, time step,
/// groups, every particle field including the forces of the saved step, the contact history by
/// global ids, and the states of fixes (wall histories) and computes (time origins, averages).
/// Pair style, materials, fixes and computes themselves are defined again by the script, as in
/// LAMMPS; those of the same ID and style take their saved state back.
#pragma once

#include <cstdint>
#include <string>

namespace talus {

class Interpreter;
struct Simulation;
class ParticleStore;

/// Writes the state to `path` (through a temporary file and a rename). `forces_current`: the
/// particles' forces are those of their state (true at the end of a run step).
void write_restart_file(const std::string& path, const Simulation& sim, bool forces_current);
/// Reads a restart file into a simulation that has no box yet.
void read_restart_file(const std::string& path, Simulation& sim);
/// The periodic restart file of `restart N FILE` for the current step (keeps the last two).
/// Returns the file written.
std::string write_periodic_restart(Simulation& sim, bool forces_current);
/// The message of a stop by `signal` (SIGINT, SIGTERM) at the current step; writes the final
/// restart file first when `restart` is active (a failure to write it is added to the message).
std::string interrupt_message(Simulation& sim, int signal);
/// An order-independent hash of the particle state that determines the forces.
std::uint64_t particle_state_hash(const ParticleStore& particles);

/// Registers write_restart, read_restart and restart.
void register_restart_commands(Interpreter& interpreter);

}  // namespace talus
