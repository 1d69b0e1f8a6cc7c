/// \brief The granular pair style: particle-particle contacts with one contact law for the
/// whole run (Hertz or Hooke, tangential history, optional rolling resistance). The law is a
/// template parameter of the pair loop, chosen once per force evaluation by a switch.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "contact/contact_law.h"
#include "contact/materials.h"
#include "core/registry.h"
#include "core/vec3.h"
#include "script/arguments.h"

namespace talus {

struct Simulation;

/// A uniform acceleration of a group's particles that are not frozen (fix gravity): F += m a.
struct BodyAcceleration {
  Vec3 acceleration;
  unsigned group_bit = 0;
};

/// Work on each thread's own rows [begin, end) of the Hertz pair loop, in its parallel region
/// right after that thread's sums (PairGranular::compute_from_zero_then): after_sums first, then
/// after_reads, on pieces of the rows (each starting at a multiple of
/// NeighborList::kRowAlignment) once no other thread's pairs read their particles any more in
/// this step, so that it may change what those read: positions, velocities and spins. A few
/// virtual calls per thread and step.
class RowWork {
 public:
  virtual ~RowWork() = default;
  virtual void after_sums(std::ptrdiff_t begin, std::ptrdiff_t end) const = 0;
  virtual void after_reads(std::ptrdiff_t begin, std::ptrdiff_t end) const = 0;
};

/// `pair_style gran model hertz tangential history [rolling_friction cdt|epsd]` (LIGGGHTS) or
/// `pair_style hertz/history|hooke/history [rolling cdt|epsd] [velocity V]` (native).
class PairGranular {
 public:
  PairGranular(std::string style, ContactSettings settings) : style_(std::move(style)), settings_(settings) {}

  [[nodiscard]] const std::string& style() const { return style_; }
  [[nodiscard]] const ContactSettings& settings() const { return settings_; }
  void set_characteristic_velocity(double v) { settings_.characteristic_velocity = v; }

  /// Checks the materials and precomputes the per type-pair constants (before a run).
  void setup(const MaterialTable& materials);
  [[nodiscard]] const PairCoefficients& coefficients(int type_i, int type_j) const {
    return table_[static_cast<std::size_t>((type_i - 1) * ntypes_ + (type_j - 1))];
  }
  /// Whether every type pair has the same Hertz constants (Y*, G*, damping, friction): the
  /// pair loop then loads them once instead of per contact.
  [[nodiscard]] bool uniform_hertz_coefficients() const { return uniform_hertz_; }
  /// The constants for a particle of type_i against a wall of type_w (same law).
  [[nodiscard]] PairCoefficients wall_coefficients(const MaterialTable& materials, int type_i,
                                                   int type_w) const;

  /// Adds all particle-particle contact forces and torques to sim.particles.f / torque.
  void compute(Simulation& sim) const;
  /// Sets sim.particles.f / torque to the contact forces and torques: the bits of compute() on
  /// zeroed arrays, without a zeroing pass (the Hertz loop writes each particle's sums).
  /// With `body`, the Hertz loop without rolling resistance then adds m a in the same pass, the
  /// bits of the fix that adds it next; returns whether it did (the other loops leave it to the
  /// fix).
  bool compute_from_zero(Simulation& sim, const BodyAcceleration* body = nullptr) const;
  /// compute_from_zero with `body`, then `rows` on each thread's rows, all in one parallel
  /// region: only the Hertz loop without rolling resistance offers it. Returns false, having
  /// done nothing, for the other loops.
  bool compute_from_zero_then(Simulation& sim, const BodyAcceleration* body, const RowWork& rows) const;
  /// Whether compute_from_zero_then can run (the Hertz loop without rolling resistance).
  [[nodiscard]] bool has_row_loop() const {
    return settings_.normal == NormalModel::Hertz && settings_.rolling == RollingModel::None;
  }
  /// The same forces through the scalar reference loop only (no SIMD lanes): the tests check
  /// that compute() gives its bits.
  void compute_reference(Simulation& sim) const;
  /// Elastic energy stored in the particle-particle contacts (J): Hertz 8/15 Y* sqrt(R*)
  /// delta^(5/2) (the integral of k_n delta), Hooke 1/2 k_n delta^2, plus the tangential
  /// spring 1/2 k_t |xi|^2.
  [[nodiscard]] double elastic_energy(const Simulation& sim) const;

 private:
  std::string style_;
  ContactSettings settings_;
  int ntypes_ = 0;
  std::vector<PairCoefficients> table_;
  bool uniform_hertz_ = false;
};

/// The rolling model named `cdt`, `epsd` or `off` (pair_style and fix wall/gran).
RollingModel parse_rolling(const std::string& word);

/// Builds the pair style named by the first word of `pair_style`'s arguments.
using PairRegistry = Registry<PairGranular, Arguments&>;
PairRegistry make_pair_registry();

/// The constants of a type pair from Y, nu, e, mu, mu_r, eta_r of the two types (equations in
/// contact_law.h).
PairCoefficients make_pair_coefficients(double youngs_i, double poisson_i, double youngs_j, double poisson_j,
                                        double restitution, double friction, double rolling_friction,
                                        double rolling_damping);

}  // namespace talus
