/// \brief The granular contact laws, written once as small inline functions that the pair loop
/// and the wall loop are templated on (no virtual call per contact). This is the reference
/// style of the code base: every term names its equation.
///
/// Hertz-Mindlin with tangential history, as LIGGGHTS `model hertz tangential history` and
/// ../shared/reference/validation.md define it:
///   1/Y* = (1-nu_i^2)/Y_i + (1-nu_j^2)/Y_j,  1/G* = 2(2-nu_i)(1+nu_i)/Y_i + 2(2-nu_j)(1+nu_j)/Y_j
///   S_n = 2 Y* sqrt(R* delta),  S_t = 8 G* sqrt(R* delta)
///   k_n = 4/3 Y* sqrt(R* delta),  k_t = S_t
///   beta = ln e / sqrt(ln^2 e + pi^2)
///   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*)
///   F_n = (k_n delta - gamma_n v_n) n
///   xi += v_t dt (projected into the contact plane),  F_t = -k_t xi - gamma_t v_t,
///   |k_t xi| > mu |F_n|  =>  F_t = mu |F_n| (-xi/|xi|), xi = -F_t / k_t (sliding, no damping)
/// Hooke with history (LIGGGHTS `model hooke`): k_n = k_t = 16/15 sqrt(R*) Y*
///   (15 m* V^2 / (16 sqrt(R*) Y*))^(1/5) for a characteristic speed V,
///   gamma_n = gamma_t = sqrt(4 m* k_n / (1 + (pi/ln e)^2)).
/// Rolling resistance: constant directional torque (`cdt`, M = -mu_r R* k_n delta w/|w|) and the
/// elastic-plastic spring-dashpot (`epsd`, Ai et al., Powder Technol. 206 (2011) 269):
///   k_r = 2.25 k_n mu_r^2 R*^2, M_k += -k_r w dt capped at mu_r R* k_n delta,
///   M_d = -eta_r 2 sqrt(I_r k_r) w while not fully mobilised.
#pragma once

#include <cmath>
#include <numbers>

#include "core/vec3.h"

namespace talus {

/// How the normal (and tangential stiffness) of a contact is modelled.
enum class NormalModel { Hertz, Hooke };
/// Which rolling resistance applies.
enum class RollingModel { None, ConstantTorque, ElasticPlastic };

/// Constants of one type pair, computed once per run from the MaterialTable.
struct PairCoefficients {
  double y_star = 0.0;       ///< effective Young's modulus Y*
  double g_star = 0.0;       ///< effective shear modulus G*
  double damping_n = 0.0;    ///< -2 sqrt(5/6) beta sqrt(2 Y*): gamma_n = damping_n sqrt(sqrt(R* delta) m*)
  double damping_t = 0.0;    ///< -2 sqrt(5/6) beta sqrt(8 G*): gamma_t = damping_t sqrt(sqrt(R* delta) m*)
  double beta = 0.0;         ///< ln e / sqrt(ln^2 e + pi^2) (negative)
  double hooke_damping = 0;  ///< 1 + (pi / ln e)^2 (Hooke damping denominator)
  double friction = 0.0;     ///< mu
  double rolling_friction = 0.0;  ///< mu_r
  double rolling_damping = 0.0;   ///< eta_r
};

/// Geometry and kinematics of one contact, seen from particle i.
struct ContactState {
  Vec3 n;                  ///< unit normal from j to i
  double delta;            ///< overlap r_i + r_j - |x_i - x_j| (> 0)
  double r_eff;            ///< R* (for a wall: r_i)
  double m_eff;            ///< m* (frozen partner: the other mass; wall: m_i)
  double rolling_inertia;  ///< I_r for epsd (see header)
  Vec3 v_rel;              ///< v_i - v_j
  Vec3 w_sum;              ///< r_i w_i + r_j w_j (contact-point spin term)
  Vec3 w_rel;              ///< w_i - w_j (rolling)
};

/// What one contact gives: force on i (on j: minus it), the lever direction of the tangential
/// force (torque on i is r_i * lever, on j r_j * lever), and the rolling torque on i (on j: minus).
struct ContactResult {
  Vec3 force;
  Vec3 lever;
  Vec3 rolling_torque;
};

/// Settings of the contact law chosen for a run.
struct ContactSettings {
  NormalModel normal = NormalModel::Hertz;
  RollingModel rolling = RollingModel::None;
  double characteristic_velocity = 0.0;  ///< Hooke only, m/s
};

/// Hooke normal stiffness from a characteristic speed V (LIGGGHTS `model hooke`):
/// k_n = 16/15 sqrt(R*) Y* (15 m* V^2 / (16 sqrt(R*) Y*))^(1/5).
inline double hooke_stiffness(const PairCoefficients& c, double r_eff, double m_eff,
                              double characteristic_velocity) {
  const double root_r = std::sqrt(r_eff);
  const double v2 = characteristic_velocity * characteristic_velocity;
  return 16.0 / 15.0 * root_r * c.y_star * std::pow(15.0 * m_eff * v2 / (16.0 * root_r * c.y_star), 0.2);
}

/// Effective mass m* from 1/m* = 1/m_i + 1/m_j (a frozen particle passes 1/m = 0).
inline double effective_mass(double inverse_mass_i, double inverse_mass_j) {
  return 1.0 / (inverse_mass_i + inverse_mass_j);
}

/// Evaluates one contact and updates its history (`shear` = xi, `roll` = epsd spring torque).
template <NormalModel Normal, RollingModel Rolling>
inline ContactResult evaluate_contact(const ContactState& s, const PairCoefficients& c,
                                      double characteristic_velocity, double dt, Vec3& shear, Vec3& roll) {
  double kn, kt, gamma_n, gamma_t;
  if constexpr (Normal == NormalModel::Hertz) {
    // S_n = 2 Y* root and S_t = 8 G* root share sqrt(root m*), so one square root serves both.
    const double root = std::sqrt(s.r_eff * s.delta);
    kn = 4.0 / 3.0 * c.y_star * root;
    kt = 8.0 * c.g_star * root;
    const double root_mass = std::sqrt(root * s.m_eff);
    gamma_n = c.damping_n * root_mass;
    gamma_t = c.damping_t * root_mass;
  } else {
    kn = hooke_stiffness(c, s.r_eff, s.m_eff, characteristic_velocity);
    kt = kn;
    gamma_n = std::sqrt(4.0 * s.m_eff * kn / c.hooke_damping);
    gamma_t = gamma_n;
  }

  // Normal force: elastic repulsion plus viscous damping of the normal relative speed.
  const double vn = dot(s.v_rel, s.n);
  const double fn = kn * s.delta - gamma_n * vn;

  // Tangential: relative velocity of the contact points, spring history, Coulomb limit.
  const Vec3 vt = s.v_rel - vn * s.n + cross(s.n, s.w_sum);
  shear += dt * vt;
  shear -= dot(shear, s.n) * s.n;
  Vec3 ft = -kt * shear;
  const double ft_spring2 = norm2(ft);
  const double ft_limit = c.friction * std::fabs(fn);
  if (ft_spring2 > ft_limit * ft_limit) {
    // Sliding: the spring force is scaled down to the Coulomb limit and the history with it.
    const double scale = ft_limit / std::sqrt(ft_spring2);
    ft *= scale;
    shear *= scale;
  } else {
    ft -= gamma_t * vt;
  }

  ContactResult result;
  result.force = fn * s.n + ft;
  result.lever = -cross(s.n, ft);

  if constexpr (Rolling != RollingModel::None) {
    const Vec3 w = s.w_rel - dot(s.w_rel, s.n) * s.n;  // rolling part of the relative spin
    const double elastic_normal = kn * s.delta;
    if constexpr (Rolling == RollingModel::ConstantTorque) {
      const double wmag = norm(w);
      if (wmag > 0.0) result.rolling_torque = (-c.rolling_friction * s.r_eff * elastic_normal / wmag) * w;
    } else {
      const double kr = 2.25 * kn * c.rolling_friction * c.rolling_friction * s.r_eff * s.r_eff;
      roll -= dot(roll, s.n) * s.n;
      roll -= (kr * dt) * w;
      const double limit = c.rolling_friction * s.r_eff * elastic_normal;
      const double magnitude = norm(roll);
      Vec3 torque = roll;
      if (magnitude > limit) {
        roll *= limit / magnitude;  // fully mobilised: plastic, no damping
        torque = roll;
      } else {
        torque -= (c.rolling_damping * 2.0 * std::sqrt(s.rolling_inertia * kr)) * w;
      }
      result.rolling_torque = torque;
    }
  }
  return result;
}

}  // namespace talus
