/// \brief Factory of `fix fluid/couple` (CFD-DEM coupling, fix_fluid_couple.cpp).
#pragma once

#include <memory>

#include "fix/fix.h"

namespace talus {

std::unique_ptr<Fix> make_fix_fluid_couple(FixContext& context);

}  // namespace talus
