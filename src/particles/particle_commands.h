/// \brief Registration of the particle and box commands, the data-file commands and the group
/// functions of expressions.
#pragma once

#include "core/vec3.h"

namespace talus {

class Interpreter;
struct Simulation;

/// Creates the box [lo, hi] with `ntypes` particle types (create_box and read_data).
void set_box(Simulation& sim, const Vec3& lo, const Vec3& hi, int ntypes);

void register_particle_commands(Interpreter& interpreter);
/// read_data and write_data (LAMMPS data format, atom style sphere).
void register_data_commands(Interpreter& interpreter);
/// count(), mass(), xcm(), vcm(), bound() in expressions.
void register_group_functions(Interpreter& interpreter);

}  // namespace talus
