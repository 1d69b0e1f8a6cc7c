/// \brief A string-keyed factory for one family of styles (pair, fix, compute, region, dump,
/// fluid grid). A new style is one class and one `add` line in its module's register.cpp; an
/// unknown name gets an error that lists the known names and suggests the closest one.
#pragma once

#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/strings.h"

namespace talus {

/// The error text for a name that is not among `known`: "unknown FAMILY 'NAME'; did you mean
/// 'X'? known: a, b, c". Shared by every registry and by the command table.
inline std::string unknown_name_message(std::string_view family, std::string_view name,
                                        const std::vector<std::string>& known) {
  std::string message = "unknown " + std::string(family) + " '" + std::string(name) + "'";
  const std::string suggestion = closest_match(name, known);
  if (!suggestion.empty()) message += "; did you mean '" + suggestion + "'?";
  message += known.empty() ? std::string(" (none are registered)") : "; known: " + join(known, ", ");
  return message;
}

/// Maps style names to factory functions returning `std::unique_ptr<Base>`.
template <class Base, class... Args>
class Registry {
 public:
  using Factory = std::unique_ptr<Base> (*)(Args...);

  /// `family` names the registry in messages ("pair style", "fix style", ...).
  explicit Registry(std::string family) : family_(std::move(family)) {}

  /// Registers `make` under `name`; a duplicate name is a programming error and throws.
  void add(std::string_view name, Factory make) {
    auto [it, inserted] = factories_.emplace(std::string(name), make);
    if (!inserted) throw std::logic_error("duplicate " + family_ + " '" + std::string(name) + "'");
  }

  [[nodiscard]] bool contains(std::string_view name) const {
    return factories_.find(std::string(name)) != factories_.end();
  }

  /// Builds the style called `name`; unknown names throw a ScriptError with suggestions.
  std::unique_ptr<Base> create(std::string_view name, Args... args) const {
    const auto it = factories_.find(std::string(name));
    if (it == factories_.end()) throw ScriptError(unknown_name_message(family_, name, names()));
    return it->second(std::forward<Args>(args)...);
  }

  /// Every registered name, sorted.
  [[nodiscard]] std::vector<std::string> names() const {
    std::vector<std::string> result;
    result.reserve(factories_.size());
    for (const auto& entry : factories_) result.push_back(entry.first);
    return result;
  }

  [[nodiscard]] const std::string& family() const { return family_; }

 private:
  std::string family_;
  std::map<std::string, Factory, std::less<>> factories_;
};

}  // namespace talus
