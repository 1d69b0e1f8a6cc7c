/// \brief The drag correlations. Notation: alpha the void fraction, phi = 1 - alpha, d the
/// diameter, w = |u_f - u_p| the interstitial slip, V = pi d^3 / 6.
#include "fluid/drag_law.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/elementary.h"
#include "core/error.h"
#include "core/registry.h"

namespace talus {
namespace {

constexpr double kPi = std::numbers::pi;

/// Di Felice (1994), Jing et al. (2018) Eqs. A5 to A7 with the model-A exponent (2 - chi):
///   F = (1/8) C_d rho pi d^2 alpha^(2-chi) w^2,  C_d = (0.63 + 4.8 / sqrt(Re))^2,
///   chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2),  Re = alpha rho d w / mu.
/// C_d w is written (0.63 sqrt(w) + 4.8 sqrt(mu / (alpha rho d)))^2, finite at w = 0; log10 Re
/// is ln Re / ln 10 and alpha^(2-chi) is exp((2 - chi) ln alpha), both by the arithmetic exp
/// and ln of core/elementary.h (within a few units of the last place), so that a loop over
/// particles vectorises. Without a branch: Re below 1e-30 (a grain at rest in still water)
/// is taken as 1e-30, where the Gaussian is e^-496 and chi is 3.7 to the last bit.
inline double di_felice(double diameter, double void_fraction, double slip, double density,
                        double viscosity) {
  const double a = void_fraction;
  const double re = std::max(a * density * diameter * slip / viscosity, 1e-30);
  const double log10_re = log_arithmetic(re) * (1.0 / std::numbers::ln10);
  const double chi = 3.7 - 0.65 * exp_arithmetic(-0.5 * (1.5 - log10_re) * (1.5 - log10_re));
  const double root = 0.63 * std::sqrt(slip) + 4.8 * std::sqrt(viscosity / (a * density * diameter));
  return 0.125 * root * root * density * kPi * diameter * diameter *
         exp_arithmetic((2.0 - chi) * log_arithmetic(a));
}
double di_felice(const DragInput& in) {
  return di_felice(in.diameter, in.void_fraction, in.slip, in.density, in.viscosity);
}

/// The Di Felice law over a batch; one clone per instruction set (the same bits in each: no
/// fused multiply-adds, and lanes compute what the scalar code computes).
__attribute__((target_clones("avx512f", "avx2", "default"))) void di_felice_batch(
    std::size_t count, const double* __restrict diameter, const double* __restrict void_fraction,
    const double* __restrict slip, double density, double viscosity, double* __restrict beta) {
  for (std::size_t k = 0; k < count; ++k)
    beta[k] = di_felice(diameter[k], void_fraction[k], slip[k], density, viscosity);
}

/// Gidaspow (1994): Ergun below alpha = 0.8, Wen & Yu above, as the exchange coefficient per
/// volume B of the two-fluid model (force density B (u_f - u_p)), per particle beta = B V / phi:
///   Ergun:  B = 150 phi^2 mu / (alpha d^2) + 1.75 phi rho w / d
///   Wen-Yu: B = (3/4) C_d alpha phi rho w alpha^-2.65 / d,
///           C_d = 24 / (alpha Re) (1 + 0.15 (alpha Re)^0.687) (0.44 above alpha Re = 1000), Re = rho d w /
///           mu.
double gidaspow(const DragInput& in) {
  const double a = in.void_fraction, phi = 1.0 - a, d = in.diameter;
  const double volume = kPi * d * d * d / 6.0;
  if (a < 0.8) return (150.0 * phi * in.viscosity / (a * d * d) + 1.75 * in.density * in.slip / d) * volume;
  const double are = a * in.density * d * in.slip / in.viscosity;
  // C_d w, finite at w = 0.
  const double cd_w = are < 1000.0
                          ? 24.0 * in.viscosity / (a * in.density * d) * (1.0 + 0.15 * std::pow(are, 0.687))
                          : 0.44 * in.slip;
  return 0.75 * cd_w * a * in.density * std::pow(a, -2.65) / d * volume;
}

/// Beetstra, van der Hoef & Kuipers (2007), as the drag without the mean pressure gradient,
/// beta = 3 pi mu d alpha F with Re = alpha rho d w / mu and
///   F = 10 phi / alpha^2 + alpha^2 (1 + 1.5 sqrt(phi))
///       + 0.413 Re / (24 alpha^2) (1/alpha + 3 alpha phi + 8.4 Re^-0.343) / (1 + 10^(3 phi) Re^-(1 + 4
///       phi)/2).
double beetstra(const DragInput& in) {
  const double a = in.void_fraction, phi = 1.0 - a;
  const double re = a * in.density * in.diameter * in.slip / in.viscosity;
  double f = 10.0 * phi / (a * a) + a * a * (1.0 + 1.5 * std::sqrt(phi));
  if (re > 0.0)
    f += 0.413 * re / (24.0 * a * a) * (1.0 / a + 3.0 * a * phi + 8.4 * std::pow(re, -0.343)) /
         (1.0 + std::pow(10.0, 3.0 * phi) * std::pow(re, -0.5 * (1.0 + 4.0 * phi)));
  return 3.0 * kPi * in.viscosity * in.diameter * a * f;
}

/// Koch & Hill (2001), whose F is the total force normalised by the Stokes drag at the
/// superficial slip, beta = 3 pi mu d alpha^2 F with F = F0 + F3 Re / 2, Re = alpha rho d w / (2 mu),
///   F0 = (1 + 3 sqrt(phi/2) + (135/64) phi ln phi + 16.14 phi) / (1 + 0.681 phi - 8.48 phi^2 + 8.16 phi^3)
///        for phi < 0.4, 10 phi / alpha^3 above;  F3 = 0.0673 + 0.212 phi + 0.0232 / alpha^5.
double koch_hill(const DragInput& in) {
  const double a = in.void_fraction, phi = 1.0 - a;
  double f0 = 1.0;
  if (phi >= 0.4)
    f0 = 10.0 * phi / (a * a * a);
  else if (phi > 0.0)
    f0 = (1.0 + 3.0 * std::sqrt(0.5 * phi) + 135.0 / 64.0 * phi * std::log(phi) + 16.14 * phi) /
         (1.0 + 0.681 * phi - 8.48 * phi * phi + 8.16 * phi * phi * phi);
  const double f3 = 0.0673 + 0.212 * phi + 0.0232 / std::pow(a, 5);
  const double re = a * in.density * in.diameter * in.slip / (2.0 * in.viscosity);
  return 3.0 * kPi * in.viscosity * in.diameter * a * a * (f0 + 0.5 * f3 * re);
}

}  // namespace

double drag_coefficient(DragLaw law, const DragInput& in) {
  switch (law) {
    case DragLaw::DiFelice: return di_felice(in);
    case DragLaw::Gidaspow: return gidaspow(in);
    case DragLaw::Beetstra: return beetstra(in);
    case DragLaw::KochHill: return koch_hill(in);
  }
  return 0.0;
}

void drag_coefficients(DragLaw law, const DragBatch& in, double* beta) {
  if (law == DragLaw::DiFelice) {
    di_felice_batch(in.count, in.diameter, in.void_fraction, in.slip, in.density, in.viscosity, beta);
    return;
  }
  for (std::size_t k = 0; k < in.count; ++k)
    beta[k] =
        drag_coefficient(law, {in.diameter[k], in.void_fraction[k], in.slip[k], in.density, in.viscosity});
}

const std::vector<std::string>& drag_law_names() {
  static const std::vector<std::string> names{"beetstra", "difelice", "gidaspow", "kochhill"};
  return names;
}

DragLaw drag_law_named(const std::string& name) {
  if (name == "difelice") return DragLaw::DiFelice;
  if (name == "gidaspow") return DragLaw::Gidaspow;
  if (name == "beetstra") return DragLaw::Beetstra;
  if (name == "kochhill") return DragLaw::KochHill;
  throw ScriptError(unknown_name_message("drag law", name, drag_law_names()));
}

const char* drag_law_name(DragLaw law) {
  switch (law) {
    case DragLaw::DiFelice: return "difelice";
    case DragLaw::Gidaspow: return "gidaspow";
    case DragLaw::Beetstra: return "beetstra";
    case DragLaw::KochHill: return "kochhill";
  }
  return "?";
}

}  // namespace talus
