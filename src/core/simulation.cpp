#include "core/simulation.h"

#include "core/error.h"

namespace talus {

Simulation::Simulation() = default;
Simulation::~Simulation() = default;

std::optional<std::string> Simulation::take_pending_state(const std::string& key, const std::string& style) {
  const auto saved = pending_states.find(key);
  if (saved == pending_states.end() || saved->second.first != style) return std::nullopt;
  std::string bytes = std::move(saved->second.second);
  pending_states.erase(saved);
  return bytes;
}

Compute* Simulation::find_compute(const std::string& id) const {
  for (const auto& compute : computes)
    if (compute->id() == id) return compute.get();
  return nullptr;
}

Fix* Simulation::find_fix(const std::string& id) const {
  for (const auto& fix : fixes)
    if (fix->id() == id) return fix.get();
  return nullptr;
}

void Simulation::require_box(const std::string& what) const {
  if (!domain.created) throw ScriptError(what + " needs the box: use create_box or read_data first");
}

}  // namespace talus
