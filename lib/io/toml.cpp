#include "io/toml.hpp"

#include <sstream>

#include "core/error.hpp"

namespace wh::io {

namespace {

std::string trimmed(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

// The line without its comment: a '#' outside quotes starts one.
std::string uncommented(const std::string& line) {
  char quote = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote) {
      if (c == '\\' && quote == '"' && i + 1 < line.size()) ++i;
      else if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      return line.substr(0, i);
    }
  }
  return line;
}

// Splits at `sep` outside quotes and brackets.
std::vector<std::string> split_outside(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  char quote = 0;
  int depth = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote) {
      cur += c;
      if (c == '\\' && quote == '"' && i + 1 < s.size()) cur += s[++i];
      else if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    else if (c == '[') ++depth;
    else if (c == ']') --depth;
    if (c == sep && depth == 0) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

class Reader {
 public:
  Reader(std::string name) : name_(std::move(name)) {}
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw Error(name_ + ":" + std::to_string(line) + ": not a TOML file: " + what);
  }
  // A value's text without its quotes ("a b" -> a b); a bare word or number as it is.
  std::string unquoted(const std::string& raw, int line) const {
    const std::string s = trimmed(raw);
    if (s.empty() || (s[0] != '"' && s[0] != '\'')) return s;
    const char q = s[0];
    std::string out;
    size_t i = 1;
    for (; i < s.size() && s[i] != q; ++i) {
      if (q == '"' && s[i] == '\\' && i + 1 < s.size()) {
        const char e = s[++i];
        out += e == 'n' ? '\n' : e == 't' ? '\t' : e;
      } else {
        out += s[i];
      }
    }
    if (i >= s.size()) fail(line, "unterminated string " + s);
    if (!trimmed(s.substr(i + 1)).empty()) fail(line, "text after the string " + s);
    return out;
  }

 private:
  std::string name_;
};

}  // namespace

std::string TomlItem::fullname() const {
  std::string s;
  for (const std::string& p : parents) s += p + ".";
  return s + name;
}

std::vector<TomlItem> parse_toml(const std::string& text, const std::string& name) {
  const Reader r(name);
  std::vector<TomlItem> items;
  std::vector<std::string> section;
  std::istringstream in(text);
  std::string raw;
  auto parts_of = [&](const std::string& dotted, int line) {
    std::vector<std::string> parts;
    for (const std::string& p : split_outside(dotted, '.')) {
      const std::string k = r.unquoted(p, line);
      if (k.empty()) r.fail(line, "an empty key or section name in '" + trimmed(dotted) + "'");
      parts.push_back(k);
    }
    return parts;
  };
  for (int n = 1; std::getline(in, raw); ++n) {
    std::string line = trimmed(uncommented(raw));
    if (line.empty()) continue;
    if (line[0] == '[') {
      if (line.size() > 1 && line[1] == '[') r.fail(n, "arrays of tables ([[...]]) are not read");
      if (line.back() != ']') r.fail(n, "expected [section], got '" + line + "'");
      section = parts_of(line.substr(1, line.size() - 2), n);
      continue;
    }
    const std::vector<std::string> kv = split_outside(line, '=');
    if (kv.size() < 2) r.fail(n, "expected key = value or [section], got '" + line + "'");
    TomlItem it;
    it.line = n;
    std::vector<std::string> key = parts_of(kv[0], n);
    it.name = key.back();
    it.parents = section;
    it.parents.insert(it.parents.end(), key.begin(), key.end() - 1);
    std::string value = trimmed(line.substr(kv[0].size() + 1));
    if (!value.empty() && value[0] == '[') {
      const int start = n;
      // An array runs until its brackets close, over as many lines as it takes.
      auto depth_of = [](const std::string& s) {
        int d = 0;
        char quote = 0;
        for (size_t i = 0; i < s.size(); ++i) {
          const char c = s[i];
          if (quote) {
            if (c == '\\' && quote == '"') ++i;
            else if (c == quote) quote = 0;
          } else if (c == '"' || c == '\'') {
            quote = c;
          } else {
            d += c == '[' ? 1 : c == ']' ? -1 : 0;
          }
        }
        return d;
      };
      while (depth_of(value) > 0) {
        if (!std::getline(in, raw)) r.fail(start, "unterminated array of '" + it.fullname() + "'");
        ++n;
        value += " " + trimmed(uncommented(raw));
      }
      if (value.back() != ']') r.fail(start, "text after the array of '" + it.fullname() + "'");
      const std::string body = trimmed(value.substr(1, value.size() - 2));
      if (!body.empty())
        for (const std::string& e : split_outside(body, ',')) {
          if (trimmed(e).empty()) continue;  // a trailing comma
          it.inputs.push_back(r.unquoted(e, start));
        }
    } else {
      it.inputs.push_back(r.unquoted(value, n));
    }
    items.push_back(std::move(it));
  }
  return items;
}

}  // namespace wh::io
