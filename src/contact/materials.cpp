#include "contact/materials.h"

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/strings.h"

namespace talus {
namespace {
constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

void resize_square(std::vector<double>& table, int old_n, int new_n) {
  std::vector<double> resized(static_cast<std::size_t>(new_n * new_n), kUnset);
  for (int i = 0; i < std::min(old_n, new_n); ++i)
    for (int j = 0; j < std::min(old_n, new_n); ++j) resized[i * new_n + j] = table[i * old_n + j];
  table = std::move(resized);
}
}  // namespace

void MaterialTable::resize(int ntypes) {
  youngs_.resize(ntypes, kUnset);
  poisson_.resize(ntypes, kUnset);
  resize_square(restitution_, ntypes_, ntypes);
  resize_square(friction_, ntypes_, ntypes);
  resize_square(rolling_friction_, ntypes_, ntypes);
  resize_square(rolling_damping_, ntypes_, ntypes);
  ntypes_ = ntypes;
}

void MaterialTable::check_type(int type) const {
  if (ntypes_ == 0)
    throw ScriptError("materials can be set only after the box exists (create_box or read_data)");
  if (type < 1 || type > ntypes_)
    throw ScriptError("particle type " + std::to_string(type) + " is out of range 1.." +
                      std::to_string(ntypes_));
}

void MaterialTable::set_youngs(int type, double value) {
  check_type(type);
  if (!(value > 0.0)) throw ScriptError("Young's modulus must be > 0, got " + format_default(value));
  youngs_[type - 1] = value;
}

void MaterialTable::set_poisson(int type, double value) {
  check_type(type);
  if (!(value > -1.0 && value < 0.5))
    throw ScriptError("Poisson's ratio must be in (-1, 0.5), got " + format_default(value));
  poisson_[type - 1] = value;
}

void MaterialTable::set_symmetric(std::vector<double>& table, int i, int j, double value) {
  check_type(i);
  check_type(j);
  table[pair(i, j)] = table[pair(j, i)] = value;
}

void MaterialTable::set_restitution(int i, int j, double value) {
  if (!(value > 0.0 && value <= 1.0))
    throw ScriptError("restitution must be in (0, 1], got " + format_default(value));
  set_symmetric(restitution_, i, j, value);
}

void MaterialTable::set_friction(int i, int j, double value) {
  if (!(value >= 0.0)) throw ScriptError("friction coefficient must be >= 0, got " + format_default(value));
  set_symmetric(friction_, i, j, value);
}

void MaterialTable::set_rolling_friction(int i, int j, double value) {
  if (!(value >= 0.0))
    throw ScriptError("rolling friction coefficient must be >= 0, got " + format_default(value));
  set_symmetric(rolling_friction_, i, j, value);
}

void MaterialTable::set_rolling_damping(int i, int j, double value) {
  if (!(value >= 0.0))
    throw ScriptError("rolling viscous damping must be >= 0, got " + format_default(value));
  set_symmetric(rolling_damping_, i, j, value);
}

void MaterialTable::check_complete(bool rolling, bool needs_damping) const {
  for (int i = 1; i <= ntypes_; ++i) {
    if (std::isnan(youngs(i)))
      throw ScriptError("Young's modulus of type " + std::to_string(i) +
                        " is not set (material or fix property/global youngsModulus)");
    if (std::isnan(poisson(i)))
      throw ScriptError("Poisson's ratio of type " + std::to_string(i) +
                        " is not set (material or fix property/global poissonsRatio)");
    for (int j = 1; j <= ntypes_; ++j) {
      const std::string pair_text = std::to_string(i) + " " + std::to_string(j);
      if (std::isnan(restitution(i, j)))
        throw ScriptError("restitution of type pair " + pair_text + " is not set");
      if (std::isnan(friction(i, j))) throw ScriptError("friction of type pair " + pair_text + " is not set");
      if (rolling && std::isnan(rolling_friction(i, j)))
        throw ScriptError("rolling friction of type pair " + pair_text + " is not set");
      if (needs_damping && std::isnan(rolling_damping(i, j)))
        throw ScriptError("rolling viscous damping of type pair " + pair_text + " is not set");
    }
  }
}

}  // namespace talus
