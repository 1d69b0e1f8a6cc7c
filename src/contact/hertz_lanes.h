/// \brief Eight Hertz-Mindlin contacts (tangential history, Coulomb limit, no rolling
/// resistance) evaluated side by side in SIMD lanes. The arithmetic is that of
/// evaluate_contact<Hertz, None> (contact_law.h), operation for operation and without fused
/// multiply-adds, so a contact gives the same bits in a lane as in the scalar code; the Coulomb
/// branch becomes a select. Compiled for AVX-512, AVX2 and baseline x86-64, chosen at run time.
#pragma once

namespace talus {

/// The inputs and outputs of one block of contacts, one array entry per lane (structure of arrays).
struct HertzLanes {
  static constexpr int kWidth = 8;
  alignas(64) double dx[kWidth], dy[kWidth], dz[kWidth];  ///< x_i - x_j, minimum image
  alignas(64) double radius_i[kWidth], radius_j[kWidth];
  alignas(64) double inverse_mass_i[kWidth], inverse_mass_j[kWidth];  ///< 0 for frozen particles
  alignas(64) double vx[kWidth], vy[kWidth], vz[kWidth];              ///< v_i - v_j
  alignas(64) double wx[kWidth], wy[kWidth], wz[kWidth];              ///< r_i w_i + r_j w_j
  alignas(64) double y_star[kWidth], g_star[kWidth], damping_n[kWidth], damping_t[kWidth], friction[kWidth];
  alignas(64) double sx[kWidth], sy[kWidth], sz[kWidth];  ///< tangential history, updated in place
  alignas(64) double fx[kWidth], fy[kWidth], fz[kWidth];  ///< force on i
  alignas(64) double lx[kWidth], ly[kWidth], lz[kWidth];  ///< lever of the tangential force
};

/// Evaluates all kWidth lanes (padding lanes must hold a valid contact: their results are unused).
void evaluate_hertz_lanes(HertzLanes& lanes, double dt);

}  // namespace talus
