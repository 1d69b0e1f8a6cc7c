/// \brief Drag laws of fix fluid/couple, a style family chosen once per run (`drag NAME`).
/// Each gives beta, the drag force per unit slip velocity on one particle under model A
/// (F_d = beta (u_f - u_p), the pressure gradient applied separately); model B uses beta /
/// alpha_f, so that a uniform bed feels the same total force under both models.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace talus {

enum class DragLaw { DiFelice, Gidaspow, Beetstra, KochHill };

/// What the laws need about one particle and its fluid.
struct DragInput {
  double diameter;       ///< d (m)
  double void_fraction;  ///< alpha_f at the particle
  double slip;           ///< |u_f - u_p| (m/s), interstitial
  double density;        ///< rho_f (kg/m3)
  double viscosity;      ///< mu_f (Pa s)
};

/// beta (kg/s) for the model-A drag of `law`.
double drag_coefficient(DragLaw law, const DragInput& in);

/// The particles of one coupling step, as arrays (structure of arrays), in one fluid.
struct DragBatch {
  std::size_t count = 0;
  const double* diameter = nullptr;       ///< d (m)
  const double* void_fraction = nullptr;  ///< alpha_f at each particle
  const double* slip = nullptr;           ///< |u_f - u_p| (m/s)
  double density = 0.0;                   ///< rho_f (kg/m3)
  double viscosity = 0.0;                 ///< mu_f (Pa s)
};
/// beta[k] = drag_coefficient(law, particle k) for every particle of the batch, to the same
/// bits (the law chosen once, the loop vectorised).
void drag_coefficients(DragLaw law, const DragBatch& in, double* beta);

/// The law named `name` (difelice, gidaspow, beetstra, kochhill); ScriptError otherwise.
DragLaw drag_law_named(const std::string& name);
const char* drag_law_name(DragLaw law);
const std::vector<std::string>& drag_law_names();

}  // namespace talus
