/// \brief Thermodynamic output (`thermo`, `thermo_style custom`, `thermo_modify`): a header and
/// one line of columns every N steps, the values of the keywords step, elapsed, time, dt, atoms,
/// ke, erot, cpu, spcpu and the references c_ID, v_name, f_ID. Keywords are also available to
/// expressions (`v_x equal ke/atoms`).
#pragma once

#include <string>
#include <vector>

namespace talus {

class Interpreter;
struct Simulation;

/// Total translational kinetic energy sum 1/2 m v^2 (J).
double kinetic_energy(const Simulation& sim);
/// Total rotational kinetic energy sum 1/2 I w^2 (J).
double rotational_energy(const Simulation& sim);
/// Wall-clock seconds since an arbitrary origin (steady clock).
double wall_seconds();

/// Value of one thermo keyword.
double thermo_value(Interpreter& in, const std::string& keyword);
/// Checks that every keyword is known (at thermo_style time).
void check_thermo_keywords(Interpreter& in, const std::vector<std::string>& keywords);
/// Prints the header line and returns it.
void print_thermo_header(Interpreter& in);
/// Prints one line of values (and marks the time of it for spcpu).
void print_thermo_line(Interpreter& in);

/// Registers thermo, thermo_style, thermo_modify and the thermo keywords in expressions.
void register_thermo_commands(Interpreter& interpreter);

}  // namespace talus
