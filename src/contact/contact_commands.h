/// \brief Registration of material, contact, pair_style, pair_coeff, neighbor, neigh_modify.
#pragma once

namespace talus {
class Interpreter;
void register_contact_commands(Interpreter& interpreter);
}  // namespace talus
