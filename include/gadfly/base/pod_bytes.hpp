/// @file pod_bytes.hpp  A trivially copyable value as a byte string and back: the run's report
/// counters in restart files (their layout is that of this build, which a restart requires).
#pragma once

#include <cstring>
#include <string>
#include <type_traits>

namespace gadfly {

/// The bytes of v.
template <class T>
std::string pod_bytes(const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  return std::string(reinterpret_cast<const char*>(&v), sizeof(T));
}

/// v from bytes written by pod_bytes; false (v unchanged) if the size differs.
template <class T>
bool from_pod_bytes(const std::string& bytes, T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  if (bytes.size() != sizeof(T)) return false;
  std::memcpy(&v, bytes.data(), sizeof(T));
  return true;
}

}  // namespace gadfly
