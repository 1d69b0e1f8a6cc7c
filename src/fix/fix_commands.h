/// \brief Registration of fix and unfix.
#pragma once

namespace talus {
class Interpreter;
void register_fix_commands(Interpreter& interpreter);
}  // namespace talus
