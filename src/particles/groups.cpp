#include "particles/groups.h"

#include "core/error.h"
#include "core/registry.h"

namespace talus {

bool GroupTable::exists(const std::string& name) const {
  for (const auto& entry : names_)
    if (entry == name) return true;
  return false;
}

unsigned GroupTable::bit(const std::string& name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return 1u << i;
  throw ScriptError(unknown_name_message("group", name, names()));
}

unsigned GroupTable::find_or_create(const std::string& name) {
  if (name.empty()) throw ScriptError("a group needs a name");
  if (exists(name)) return bit(name);
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i].empty()) {
      names_[i] = name;
      return 1u << i;
    }
  }
  if (names_.size() >= 32) throw ScriptError("too many groups (at most 32, including 'all')");
  names_.push_back(name);
  return 1u << (names_.size() - 1);
}

void GroupTable::remove(const std::string& name) {
  if (name == "all") throw ScriptError("group 'all' cannot be deleted");
  for (auto& entry : names_)
    if (entry == name) {
      entry.clear();
      return;
    }
  throw ScriptError(unknown_name_message("group", name, names()));
}

std::vector<std::string> GroupTable::names() const {
  std::vector<std::string> result;
  for (const auto& entry : names_)
    if (!entry.empty()) result.push_back(entry);
  return result;
}

}  // namespace talus
