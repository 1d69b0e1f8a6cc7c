/// \brief `fix wall/gran`: a flat frictional wall (a plane x, y or z = const) that touches
/// particles with the same contact law as particle pairs (R* = r_i, m* = m_i, the wall's
/// material from its type), with tangential history per particle.
#pragma once

#include <memory>

#include "fix/fix.h"

namespace talus {

std::unique_ptr<Fix> make_wall_gran(FixContext& context);

}  // namespace talus
