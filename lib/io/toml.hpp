// The TOML that robot files are written in, read without the command-line parser (which only lib/app may use):
// `key = value` lines under `[section]` headers, values a string, a bare word or number, or an array of them
// (which may run over several lines), `#` comments. Values stay text; their readers check them.
#pragma once
#include <string>
#include <vector>

namespace wh::io {

struct TomlItem {
  std::vector<std::string> parents;  // the [section] and any dotted key parts, outermost first
  std::string name;                  // the key's last part
  std::vector<std::string> inputs;   // one value, or an array's elements, unquoted
  int line = 0;                      // where the key is, from 1
  std::string fullname() const;      // "section.key"
};

// Throws Error "NAME:LINE: ..." (one line) for a line that is not a section, a key = value or a comment, an
// unterminated string or array, or an array of tables (not used by robot files).
std::vector<TomlItem> parse_toml(const std::string& text, const std::string& name);

}  // namespace wh::io
