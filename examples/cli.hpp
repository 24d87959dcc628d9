// examples/cli.hpp — command-line number parsing, closing a written file and running the plotting scripts, shared by the example programs.
//
// Each parser takes the whole string (trailing characters, an empty string,
// overflow or a non-finite value are refused) and writes `out` only on success.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace deckland::examples {

/// `s` quoted for a POSIX shell: in single quotes, each ' written as '\''.
inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// The command that runs one of the plotting scripts installed beside the program (the directory of
/// /proc/self/exe, so a program found on PATH finds them too; else argv[0]'s) with /usr/bin/python3.
inline std::string plot_command(const char* argv0, const std::string& script, const std::string& in,
                                const std::string& out) {
  std::error_code ec;
  std::filesystem::path dir = std::filesystem::read_symlink("/proc/self/exe", ec).parent_path();
  if (ec || dir.empty()) dir = std::filesystem::path(argv0).parent_path();
  if (dir.empty()) dir = ".";
  return "/usr/bin/python3 " + shell_quote((dir / script).string()) + " " + shell_quote(in) + " " + shell_quote(out);
}

/// The file a plot goes to: `path` itself, or `path` + ".png" when it has no extension (the format
/// matplotlib then writes, without renaming the file it says it wrote).
inline std::string plot_file(const std::string& path) {
  return std::filesystem::path(path).extension().empty() ? path + ".png" : path;
}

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
