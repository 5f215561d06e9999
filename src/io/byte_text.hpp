/// @file byte_text.hpp  Internal to the IC readers (HDF5 and GADGET binary): the plain byte stream
/// that rank 0's layouts are broadcast in, the quoting and number formats of their messages,
/// and the file-name tests of the file-set search.
#pragma once

#include <sys/stat.h>

#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>

namespace gadfly::io::detail {

/// Append the bytes of a trivially copyable value.
template <class T>
void put(std::string& s, const T& v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
/// Append a length-prefixed string.
inline void put_string(std::string& s, const std::string& v) {
  put<std::uint64_t>(s, v.size());
  s.append(v);
}
/// Reads back what put() and put_string() wrote, in order.
struct ByteReader {
  const std::string& s;
  std::size_t pos = 0;
  /// The next value of type T.
  template <class T>
  T get() {
    T v;
    std::memcpy(&v, s.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  /// The next length-prefixed string.
  std::string get_string() {
    const auto n = static_cast<std::size_t>(get<std::uint64_t>());
    std::string v = s.substr(pos, n);
    pos += n;
    return v;
  }
};

/// 'text', as the messages quote file names and values.
inline std::string quoted(const std::string& s) {
  return "'" + s + "'";
}
/// A double with all 17 significant digits.
inline std::string fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

/// Whether path names a regular file.
inline bool file_exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
/// Whether s ends with suffix.
inline bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace gadfly::io::detail
