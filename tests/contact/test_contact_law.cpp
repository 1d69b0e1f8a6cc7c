#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "contact/contact_law.h"
#include "contact/pair_granular.h"

namespace talus {
namespace {

// Paper material (Jing et al. 2018, Sec. II B): Y = 5 GPa, nu = 0.24, e = 0.5, mu = 0.5.
PairCoefficients glass() {
  return make_pair_coefficients(5e9, 0.24, 5e9, 0.24, 0.5, 0.5, 0.0, 0.0);
}

TEST(ContactLaw, EffectiveModuliFollowValidationFormulas) {
  const PairCoefficients c = glass();
  EXPECT_NEAR(c.y_star, 1.0 / (2.0 * (1.0 - 0.24 * 0.24) / 5e9), 1e-3);
  EXPECT_NEAR(c.g_star, 1.0 / (2.0 * 2.0 * (2.0 - 0.24) * (1.0 + 0.24) / 5e9), 1e-3);
  const double ln = std::log(0.5);
  EXPECT_NEAR(c.beta, ln / std::sqrt(ln * ln + std::numbers::pi * std::numbers::pi), 1e-15);
}

TEST(ContactLaw, StaticHertzForceIsFourThirdsYStarRootRDeltaToTheThreeHalves) {
  const PairCoefficients c = glass();
  ContactState s{};
  s.n = Vec3{1, 0, 0};
  s.delta = 1e-6;
  s.r_eff = 2.5e-4;
  s.m_eff = 1e-6;
  Vec3 shear, roll;
  const ContactResult r =
      evaluate_contact<NormalModel::Hertz, RollingModel::None>(s, c, 0.0, 1e-7, shear, roll);
  const double expected = 4.0 / 3.0 * c.y_star * std::sqrt(s.r_eff) * std::pow(s.delta, 1.5);
  EXPECT_NEAR(r.force.x, expected, 1e-12 * expected);
  EXPECT_EQ(r.force.y, 0.0);
}

TEST(ContactLaw, NormalDampingOpposesApproach) {
  const PairCoefficients c = glass();
  ContactState s{};
  s.n = Vec3{1, 0, 0};
  s.delta = 1e-6;
  s.r_eff = 2.5e-4;
  s.m_eff = 1e-6;
  s.v_rel = Vec3{-0.1, 0, 0};  // approaching: i moves towards j
  Vec3 shear, roll;
  const ContactResult r =
      evaluate_contact<NormalModel::Hertz, RollingModel::None>(s, c, 0.0, 1e-7, shear, roll);
  const double root = std::sqrt(s.r_eff * s.delta);
  const double gamma_n = -2.0 * std::sqrt(5.0 / 6.0) * c.beta * std::sqrt(2.0 * c.y_star * root * s.m_eff);
  const double expected = 4.0 / 3.0 * c.y_star * root * s.delta + gamma_n * 0.1;
  EXPECT_NEAR(r.force.x, expected, 1e-12 * expected);
}

TEST(ContactLaw, TangentialSpringIsCappedByCoulombAndHistoryRescaled) {
  const PairCoefficients c = glass();
  ContactState s{};
  s.n = Vec3{0, 1, 0};
  s.delta = 1e-6;
  s.r_eff = 5e-4;
  s.m_eff = 1e-6;
  s.v_rel = Vec3{1.0, 0, 0};  // fast sliding along x
  Vec3 shear{1e-3, 0, 0}, roll;
  const ContactResult r =
      evaluate_contact<NormalModel::Hertz, RollingModel::None>(s, c, 0.0, 1e-7, shear, roll);
  const double fn = r.force.y;
  EXPECT_NEAR(std::fabs(r.force.x), 0.5 * fn, 1e-12 * fn);  // |F_t| = mu F_n
  EXPECT_LT(r.force.x, 0.0);                                // opposes the sliding
  const double kt = 8.0 * c.g_star * std::sqrt(s.r_eff * s.delta);
  EXPECT_NEAR(shear.x, 0.5 * fn / kt, 1e-12 * shear.x);  // xi = -F_t / k_t
}

TEST(ContactLaw, ElasticRestitutionOneHasNoDamping) {
  const PairCoefficients c = make_pair_coefficients(5e9, 0.24, 5e9, 0.24, 1.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(c.beta, 0.0);
}

TEST(ContactLaw, ConstantTorqueRollingResistanceIsMuRRStarKnDelta) {
  PairCoefficients c = make_pair_coefficients(5e9, 0.24, 5e9, 0.24, 0.5, 0.5, 0.1, 0.0);
  ContactState s{};
  s.n = Vec3{0, 1, 0};
  s.delta = 1e-6;
  s.r_eff = 5e-4;
  s.m_eff = 1e-6;
  s.w_rel = Vec3{0, 0, 10.0};
  Vec3 shear, roll;
  const ContactResult r =
      evaluate_contact<NormalModel::Hertz, RollingModel::ConstantTorque>(s, c, 0.0, 1e-7, shear, roll);
  const double kn_delta = 4.0 / 3.0 * c.y_star * std::sqrt(s.r_eff * s.delta) * s.delta;
  EXPECT_NEAR(r.rolling_torque.z, -0.1 * s.r_eff * kn_delta, 1e-12 * kn_delta * s.r_eff);
}

}  // namespace
}  // namespace talus
