/// \brief Binary state for restart files: StateWriter appends plain values to a byte string,
/// StateReader reads them back in the same order with bounds checks, so a truncated or corrupt
/// payload is a ScriptError, never a read past the end. Values are stored in the machine's byte
/// order (restart files are for continuing a run on the same kind of machine, as in LAMMPS).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "core/vec3.h"

namespace talus {

/// Appends values to a byte string.
class StateWriter {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void put_string(const std::string& text) {
    put<std::uint64_t>(text.size());
    bytes_.append(text);
  }
  template <class T>
  void put_vector(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(values.size());
    if (!values.empty())
      bytes_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  }
  [[nodiscard]] const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

/// Reads the values a StateWriter wrote, in the same order. `what` names the source in errors.
class StateReader {
 public:
  StateReader(const std::string& bytes, std::string what) : bytes_(bytes), what_(std::move(what)) {}

  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T value;
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  std::string get_string() {
    const auto size = get<std::uint64_t>();
    need(size);
    std::string text = bytes_.substr(at_, size);
    at_ += size;
    return text;
  }
  template <class T>
  std::vector<T> get_vector(std::uint64_t expected_size = UINT64_MAX) {
    const auto size = get<std::uint64_t>();
    if (expected_size != UINT64_MAX && size != expected_size) corrupt();
    if (size > (bytes_.size() - at_) / sizeof(T)) corrupt();
    std::vector<T> values(size);
    if (size > 0) std::memcpy(values.data(), bytes_.data() + at_, size * sizeof(T));
    at_ += size * sizeof(T);
    return values;
  }
  [[nodiscard]] bool done() const { return at_ == bytes_.size(); }
  /// Throws unless every byte was read.
  void finish() const {
    if (!done()) corrupt();
  }
  [[noreturn]] void corrupt() const { throw ScriptError(what_ + " is truncated or corrupt"); }

 private:
  void need(std::uint64_t size) const {
    if (size > bytes_.size() - at_) corrupt();
  }
  const std::string& bytes_;
  std::string what_;
  std::size_t at_ = 0;
};

}  // namespace talus
