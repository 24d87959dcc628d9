// examples/cli.hpp — command-line number parsing, and closing a written file, shared by the example programs.
//
// Each parser takes the whole string (trailing characters, an empty string,
// overflow or a non-finite value are refused) and writes `out` only on success.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace deckland::examples {

/// Closes a file the program wrote: false when a write failed (a full disk, /dev/full) or the close did.
inline bool close_output(std::FILE* f) {
  const bool write_failed = std::ferror(f) != 0;
  return std::fclose(f) == 0 && !write_failed;
}

/// A finite double, the whole string.
inline bool parse_double(const char* s, double& out) {
  if (s == nullptr || *s == '\0') return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || errno != 0 || !std::isfinite(v)) return false;
  out = v;
  return true;
}
/// A finite double in [lo, hi].
inline bool parse_double(const char* s, double lo, double hi, double& out) {
  double v = 0.0;
  if (!parse_double(s, v) || v < lo || v > hi) return false;
  out = v;
  return true;
}
/// A non-negative integer (no sign), the whole string, representable in 64 bits.
inline bool parse_uint(const char* s, std::uint64_t& out) {
  if (s == nullptr || *s == '\0' || *s == '-' || *s == '+') return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s, &end, 10);
  if (end == s || *end != '\0' || errno != 0) return false;
  out = static_cast<std::uint64_t>(v);
  return true;
}
/// An integer in [lo, hi], the whole string.
inline bool parse_long(const char* s, long lo, long hi, long& out) {
  if (s == nullptr || *s == '\0') return false;
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || errno != 0 || v < lo || v > hi) return false;
  out = v;
  return true;
}

inline bool parse_double(const std::string& s, double& out) { return parse_double(s.c_str(), out); }
inline bool parse_uint(const std::string& s, std::uint64_t& out) { return parse_uint(s.c_str(), out); }

}  // namespace deckland::examples
