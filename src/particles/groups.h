/// \brief Named groups of particles (the `group` command), stored as one bit per group in each
/// particle's mask, as LAMMPS does. Group "all" is bit 0 and always exists; at most 32 groups.
#pragma once

#include <string>
#include <vector>

namespace talus {

/// Group names and their bits.
class GroupTable {
 public:
  GroupTable() : names_{"all"} {}

  /// The bit of an existing group; ScriptError naming the known groups otherwise.
  [[nodiscard]] unsigned bit(const std::string& name) const;
  [[nodiscard]] bool exists(const std::string& name) const;
  /// The bit of `name`, creating the group when new. Throws when all 32 bits are used.
  unsigned find_or_create(const std::string& name);
  /// Forgets a group (its bit becomes free); "all" cannot be deleted.
  void remove(const std::string& name);
  [[nodiscard]] std::vector<std::string> names() const;
  /// The name in each bit slot ("" = free), for restart files.
  [[nodiscard]] const std::vector<std::string>& slots() const { return names_; }
  void set_slots(std::vector<std::string> slots) { names_ = std::move(slots); }

 private:
  std::vector<std::string> names_;  // index = bit number; empty string = free slot
};

}  // namespace talus
