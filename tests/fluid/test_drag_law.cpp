// Drag laws against their published forms: Stokes drag in the dilute, slow limit; Di Felice's
// single sphere; Gidaspow's Ergun branch against the Ergun pressure drop; Beetstra and Koch-Hill
// against the Carman-Kozeny form 10 phi / alpha^2 they share at low Reynolds number.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.h"
#include "fluid/drag_law.h"

namespace talus {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kD = 1e-3, kRho = 1000.0, kMu = 1e-3;

TEST(DragLaw, DiFeliceSingleSphereIsTheStandardDragCurve) {
  // alpha = 1: F = (1/8) C_d rho pi d^2 w^2 with C_d = (0.63 + 4.8 / sqrt(Re))^2, Re = rho d w / mu.
  for (double w : {1e-3, 0.05, 0.142, 1.0}) {
    const double re = kRho * kD * w / kMu;
    const double cd = std::pow(0.63 + 4.8 / std::sqrt(re), 2);
    const double expected = 0.125 * cd * kRho * kPi * kD * kD * w;
    EXPECT_NEAR(drag_coefficient(DragLaw::DiFelice, {kD, 1.0, w, kRho, kMu}) / expected, 1.0, 1e-12) << w;
  }
}

TEST(DragLaw, DiFeliceVoidFractionExponentIsTwoMinusChi) {
  // Re = alpha rho d w / mu = 31.6 gives log10 Re = 1.5 and chi = 3.7 - 0.65 = 3.05.
  const double alpha = 0.5, re = std::pow(10.0, 1.5), w = re * kMu / (alpha * kRho * kD);
  const double cd = std::pow(0.63 + 4.8 / std::sqrt(re), 2);
  const double expected = 0.125 * cd * kRho * kPi * kD * kD * w * std::pow(alpha, 2.0 - 3.05);
  EXPECT_NEAR(drag_coefficient(DragLaw::DiFelice, {kD, alpha, w, kRho, kMu}) / expected, 1.0, 1e-12);
}

TEST(DragLaw, AllLawsGiveStokesDragForOneSlowSphere) {
  const double stokes = 3.0 * kPi * kMu * kD;
  for (DragLaw law : {DragLaw::Gidaspow, DragLaw::Beetstra, DragLaw::KochHill})
    EXPECT_NEAR(drag_coefficient(law, {kD, 1.0, 1e-14, kRho, kMu}) / stokes, 1.0, 1e-6) << drag_law_name(law);
  // Di Felice's curve is 4.8^2 / 24 = 0.96 of Stokes at Re -> 0.
  EXPECT_NEAR(drag_coefficient(DragLaw::DiFelice, {kD, 1.0, 1e-12, kRho, kMu}) / stokes, 4.8 * 4.8 / 24.0,
              1e-4);
}

TEST(DragLaw, GidaspowBelowPointEightIsErgun) {
  // A bed of n = phi / V particles per volume with beta / alpha per particle balancing
  // dP/L = 150 mu phi^2 U / (alpha^3 d^2) + 1.75 rho phi U^2 / (alpha^3 d) at U = alpha w.
  const double alpha = 0.45, phi = 0.55, w = 0.02, u = alpha * w;
  const double volume = kPi * kD * kD * kD / 6.0;
  const double beta = drag_coefficient(DragLaw::Gidaspow, {kD, alpha, w, kRho, kMu});
  const double gradient = phi / volume * beta * w / alpha;
  const double ergun = 150.0 * kMu * phi * phi * u / (std::pow(alpha, 3) * kD * kD) +
                       1.75 * kRho * phi * u * u / (std::pow(alpha, 3) * kD);
  EXPECT_NEAR(gradient / ergun, 1.0, 1e-12);
}

TEST(DragLaw, BeetstraAndKochHillShareTheCarmanLimitInDenseBeds) {
  // Both reduce to beta = 3 pi mu d (10 phi / alpha) + (Beetstra) alpha^3 (1 + 1.5 sqrt(phi)) at Re -> 0.
  const double alpha = 0.5, phi = 0.5;
  const double koch = drag_coefficient(DragLaw::KochHill, {kD, alpha, 1e-12, kRho, kMu});
  EXPECT_NEAR(koch / (3.0 * kPi * kMu * kD * 10.0 * phi / alpha), 1.0, 1e-6);
  const double beetstra = drag_coefficient(DragLaw::Beetstra, {kD, alpha, 1e-12, kRho, kMu});
  const double expected = 3.0 * kPi * kMu * kD * alpha *
                          (10.0 * phi / (alpha * alpha) + alpha * alpha * (1.0 + 1.5 * std::sqrt(phi)));
  EXPECT_NEAR(beetstra / expected, 1.0, 1e-6);
}

// The batch form gives every law's single-particle value to the last bit, for a spread of
// void fractions and slips (zero slip among them: a grain at rest in still water).
TEST(DragLaw, BatchGivesTheSingleParticleBits) {
  std::vector<double> diameter, alpha, slip;
  for (int i = 0; i < 37; ++i) {
    diameter.push_back(kD * (0.8 + 0.01 * i));
    alpha.push_back(0.3 + 0.7 * i / 36.0);
    slip.push_back(i == 0 ? 0.0 : 1e-6 * std::pow(1.6, i));
  }
  for (DragLaw law : {DragLaw::DiFelice, DragLaw::Gidaspow, DragLaw::Beetstra, DragLaw::KochHill}) {
    std::vector<double> beta(diameter.size());
    drag_coefficients(law, {diameter.size(), diameter.data(), alpha.data(), slip.data(), kRho, kMu},
                      beta.data());
    for (std::size_t k = 0; k < beta.size(); ++k)
      EXPECT_EQ(beta[k], drag_coefficient(law, {diameter[k], alpha[k], slip[k], kRho, kMu}))
          << drag_law_name(law) << " " << k;
  }
  // Di Felice at zero slip: chi = 3.7, so alpha^-1.7 times the Stokes-limit curve.
  const double beta0 = drag_coefficient(DragLaw::DiFelice, {kD, 0.5, 0.0, kRho, kMu});
  const double root = 4.8 * std::sqrt(kMu / (0.5 * kRho * kD));
  EXPECT_NEAR(beta0 / (0.125 * root * root * kRho * kPi * kD * kD * std::pow(0.5, -1.7)), 1.0, 1e-13);
}

TEST(DragLaw, UnknownNameSuggestsTheClosest) {
  try {
    drag_law_named("difelic");
    FAIL();
  } catch (const ScriptError& error) {
    EXPECT_NE(std::string(error.what()).find("did you mean 'difelice'"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace talus
