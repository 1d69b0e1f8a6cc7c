/// \brief Material parameters: per type Young's modulus Y and Poisson's ratio nu; per type
/// pair the coefficients of restitution e, sliding friction mu, rolling friction mu_r and
/// rolling viscous damping eta_r. Set by the native `material`/`contact` commands or the
/// LIGGGHTS `fix property/global` form; read by the contact laws.
#pragma once

#include <string>
#include <vector>

namespace talus {

/// What is known of each type and type pair; unset entries are NaN until assigned.
class MaterialTable {
 public:
  /// Sizes the tables for `ntypes` types (create_box); existing values are kept where they fit.
  void resize(int ntypes);
  [[nodiscard]] int ntypes() const { return ntypes_; }

  void set_youngs(int type, double value);
  void set_poisson(int type, double value);
  void set_restitution(int i, int j, double value);
  void set_friction(int i, int j, double value);
  void set_rolling_friction(int i, int j, double value);
  void set_rolling_damping(int i, int j, double value);

  [[nodiscard]] double youngs(int type) const { return youngs_[type - 1]; }
  [[nodiscard]] double poisson(int type) const { return poisson_[type - 1]; }
  [[nodiscard]] double restitution(int i, int j) const { return restitution_[pair(i, j)]; }
  [[nodiscard]] double friction(int i, int j) const { return friction_[pair(i, j)]; }
  [[nodiscard]] double rolling_friction(int i, int j) const { return rolling_friction_[pair(i, j)]; }
  [[nodiscard]] double rolling_damping(int i, int j) const { return rolling_damping_[pair(i, j)]; }

  /// Throws ScriptError naming the first missing parameter needed by a run; `rolling` also
  /// requires mu_r, `rolling_damping` eta_r.
  void check_complete(bool rolling, bool rolling_damping) const;

 private:
  [[nodiscard]] std::size_t pair(int i, int j) const {
    return static_cast<std::size_t>((i - 1) * ntypes_ + (j - 1));
  }
  void check_type(int type) const;
  /// Checks both types and stores value for (i, j) and (j, i).
  void set_symmetric(std::vector<double>& table, int i, int j, double value);
  int ntypes_ = 0;
  std::vector<double> youngs_, poisson_;
  std::vector<double> restitution_, friction_, rolling_friction_, rolling_damping_;
};

}  // namespace talus
