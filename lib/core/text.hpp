// Small text helpers the readers of hand-written input share (levels tables, course specs, flag values, URDFs): the
// one list splitter, the UTF-8 check, and the one rule each for echoing a value and a number in a message.
#pragma once
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace wh {

// s without the leading and trailing characters in `space`.
inline std::string trim(const std::string& s, const char* space = " \t\r") {
  const size_t a = s.find_first_not_of(space);
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(space);
  return s.substr(a, b - a + 1);
}

// The fields of a list separated by `sep`, as written (untrimmed): n separators give n + 1 fields, so "" is one
// empty field and "a," ends with one.
inline std::vector<std::string> split_list(const std::string& s, char sep = ',') {
  std::vector<std::string> fields;
  size_t start = 0;
  for (;;) {
    const size_t at = s.find(sep, start);
    fields.push_back(s.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return fields;
    start = at + 1;
  }
}

// The whole of s as a finite number (strtod's syntax, nothing after it, no overflow), or false.
inline bool parse_finite(const std::string& s, double& out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return errno == 0 && end == s.c_str() + s.size() && std::isfinite(out);
}

// The most characters of a value that a message echoes: a 100 kB flag or attribute would bury the message.
inline constexpr size_t kShownChars = 80;

// v as a message echoes it: whole up to kShownChars, else its first kShownChars characters (never half a UTF-8
// character), "..." and its full length, so one shared rule keeps every echoed value short.
inline std::string shown(const std::string& v) {
  if (v.size() <= kShownChars) return v;
  size_t n = kShownChars;
  while (n > 0 && (static_cast<unsigned char>(v[n]) & 0xC0) == 0x80) --n;
  return v.substr(0, n) + "... (" + std::to_string(v.size()) + " bytes)";
}

// The offset of the first byte of s that is not well-formed UTF-8 (RFC 3629: no overlong form, no surrogate, nothing
// past U+10FFFF, no sequence cut by the end), or npos when all of s is.
inline size_t utf8_error(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    size_t follow = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // the first continuation byte's range
    if (c < 0x80) follow = 0;
    else if (c >= 0xC2 && c <= 0xDF) follow = 1;
    else if (c >= 0xE0 && c <= 0xEF) follow = 2, lo = c == 0xE0 ? 0xA0 : 0x80, hi = c == 0xED ? 0x9F : 0xBF;
    else if (c >= 0xF0 && c <= 0xF4) follow = 3, lo = c == 0xF0 ? 0x90 : 0x80, hi = c == 0xF4 ? 0x8F : 0xBF;
    else return i;
    if (s.size() - i <= follow) return i;
    for (size_t k = 1; k <= follow; ++k) {
      const unsigned char b = static_cast<unsigned char>(s[i + k]);
      if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xBF)) return i;
    }
    i += follow + 1;
  }
  return std::string::npos;
}

// v in printf's %g with `significant` digits, the one number formatter: 6 (the default) for messages and specs
// written back as text, 9 and 17 for float32 and float64 values that must read back exactly.
inline std::string number_text(double v, int significant = 6) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

}  // namespace wh
