/// \brief Atom-style variables (`variable NAME atom FORMULA`, as in LAMMPS): a formula of the
/// per-particle keywords id, type, x, y, z, vx, vy, vz, fx, fy, fz, omegax, omegay, omegaz,
/// radius, diameter, mass, density (and anything an equal-style formula may use), evaluated for
/// each particle, for dump vtk and dump custom (`v_NAME`).
#pragma once

#include <string>
#include <vector>

namespace talus {

class Interpreter;

/// Throws ScriptError unless `name` is an atom-style variable.
void check_atom_variable(Interpreter& in, const std::string& name);
/// The value of atom-style variable `name` for every particle, in memory order.
std::vector<double> evaluate_atom_variable(Interpreter& in, const std::string& name);
/// Registers the per-particle keywords in expressions (each `clear`).
void register_atom_keywords(Interpreter& interpreter);

}  // namespace talus
