// JSON Lines both ways: msgpack objects written as one line of JSON, and one JSON value read back as msgpack.
#include "io/json.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/error.hpp"
#include "core/text.hpp"

namespace wh::io {

namespace {

constexpr uint64_t kJsonExactMax = uint64_t{1} << 53;  // the largest integer every JSON reader keeps exactly

class JsonParser {
 public:
  JsonParser(const std::string& text, const std::string& where, msgpack::sbuffer& out)
      : s_(text), where_(where), out_(out), pk_(out) {}

  void parse() {
    value(0);
    skip_ws();
    if (i_ != s_.size()) fail("unexpected text after the value");
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(where_ + ": not valid JSON at column " + std::to_string(i_ + 1) + ": " + what);
  }
  void skip_ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\r' || s_[i_] == '\n')) ++i_;
  }
  bool literal(const char* word) {
    size_t n = std::strlen(word);
    if (s_.compare(i_, n, word) != 0) return false;
    i_ += n;
    return true;
  }
  void value(int depth) {
    if (depth > 32) fail("nesting deeper than 32");
    skip_ws();
    if (i_ >= s_.size()) fail("expected a value");
    const char c = s_[i_];
    if (c == '{') object(depth);
    else if (c == '[') array(depth);
    else if (c == '"') {
      std::string str = string();
      pk_.pack(str);
    } else if (literal("true")) pk_.pack_true();
    else if (literal("false")) pk_.pack_false();
    else if (literal("null")) pk_.pack_nil();
    else number();
  }
  void object(int depth) {
    ++i_;
    // msgpack needs the map size before the entries: pack them aside, then prefix the count.
    skip_ws();
    if (i_ < s_.size() && s_[i_] == '}') {
      ++i_;
      pk_.pack_map(0);
      return;
    }
    msgpack::sbuffer inner;
    uint32_t n = 0;
    for (;;) {
      skip_ws();
      if (i_ >= s_.size() || s_[i_] != '"') fail("expected a string key");
      std::string key = string();
      skip_ws();
      if (i_ >= s_.size() || s_[i_] != ':') fail("expected ':'");
      ++i_;
      JsonParser sub(s_, where_, inner);
      sub.pk_.pack(key);
      sub.i_ = i_;
      sub.value(depth + 1);
      i_ = sub.i_;
      ++n;
      if (!another_item('}')) break;
    }
    pk_.pack_map(n);
    out_.write(inner.data(), inner.size());
  }
  // After an element: true on ',' (another follows), false on the closing bracket; anything else is an error.
  bool another_item(char close) {
    skip_ws();
    if (i_ < s_.size() && (s_[i_] == ',' || s_[i_] == close)) return s_[i_++] == ',';
    fail(std::string("expected ',' or '") + close + "'");
  }
  void array(int depth) {
    ++i_;
    skip_ws();
    if (i_ < s_.size() && s_[i_] == ']') {
      ++i_;
      pk_.pack_array(0);
      return;
    }
    msgpack::sbuffer inner;
    uint32_t n = 0;
    for (;;) {
      JsonParser sub(s_, where_, inner);
      sub.i_ = i_;
      sub.value(depth + 1);
      i_ = sub.i_;
      ++n;
      if (!another_item(']')) break;
    }
    pk_.pack_array(n);
    out_.write(inner.data(), inner.size());
  }
  std::string string() {
    ++i_;
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
      if (c != '\\') {
        out.push_back(c);
        continue;
      }
      if (i_ >= s_.size()) fail("unfinished escape");
      char e = s_[i_++];
      switch (e) {
        case '"': out.push_back('"'); break;
        case '\\': out.push_back('\\'); break;
        case '/': out.push_back('/'); break;
        case 'b': out.push_back('\b'); break;
        case 'f': out.push_back('\f'); break;
        case 'n': out.push_back('\n'); break;
        case 'r': out.push_back('\r'); break;
        case 't': out.push_back('\t'); break;
        case 'u': {
          if (i_ + 4 > s_.size()) fail("short \\u escape");
          unsigned cp = 0;
          for (int k = 0; k < 4; ++k) {
            char h = s_[i_++];
            cp <<= 4;
            if (h >= '0' && h <= '9') cp |= static_cast<unsigned>(h - '0');
            else if (h >= 'a' && h <= 'f') cp |= static_cast<unsigned>(h - 'a' + 10);
            else if (h >= 'A' && h <= 'F') cp |= static_cast<unsigned>(h - 'A' + 10);
            else fail("bad \\u escape");
          }
          if (cp < 0x80) out.push_back(static_cast<char>(cp));
          else if (cp < 0x800) {
            out.push_back(static_cast<char>(0xC0 | (cp >> 6)));
            out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
          } else {
            out.push_back(static_cast<char>(0xE0 | (cp >> 12)));
            out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
            out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
          }
          break;
        }
        default: fail("unknown escape");
      }
    }
    if (i_ >= s_.size()) fail("unterminated string");
    ++i_;
    return out;
  }
  void number() {
    const size_t start = i_;
    if (i_ < s_.size() && s_[i_] == '-') ++i_;
    bool digits = false, integral = true;
    while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_, digits = true;
    if (i_ < s_.size() && s_[i_] == '.') {
      integral = false;
      ++i_;
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_, digits = true;
    }
    if (!digits) {
      i_ = start;
      fail("expected a value");
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      integral = false;
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_]))) fail("bad exponent");
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    const std::string tok = s_.substr(start, i_ - start);
    if (integral && tok.size() < 18) {
      pk_.pack(static_cast<int64_t>(std::strtoll(tok.c_str(), nullptr, 10)));
    } else {
      pk_.pack(std::strtod(tok.c_str(), nullptr));
    }
  }

  const std::string& s_;
  const std::string& where_;
  msgpack::sbuffer& out_;
  msgpack::packer<msgpack::sbuffer> pk_;
  size_t i_ = 0;
};

}  // namespace

// The one JSON string escaper: streams' JSON lines, metrics' tables and replay pages all write through it.
void json_string(std::string& out, std::string_view s, JsonEscape mode) {
  const bool html = mode == JsonEscape::Html;
  out.push_back('"');
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out.push_back('\\');
      out.push_back(static_cast<char>(c));
    } else if (!html && c == '\n') {
      out += "\\n";
    } else if (!html && c == '\r') {
      out += "\\r";
    } else if (!html && c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || (html && (c == '<' || c == '>' || c == '&'))) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out.push_back(static_cast<char>(c));
    }
  }
  out.push_back('"');
}

void to_json(const msgpack::object& o, std::string& out) {
  char buf[40];
  switch (o.type) {
    case msgpack::type::NIL: out += "null"; break;
    case msgpack::type::BOOLEAN: out += o.via.boolean ? "true" : "false"; break;
    case msgpack::type::POSITIVE_INTEGER:
      // Beyond 2^53 a JSON number is rounded by jq and JavaScript: such integers (seeds) are written as strings.
      std::snprintf(buf, sizeof buf, o.via.u64 > kJsonExactMax ? "\"%llu\"" : "%llu",
                    static_cast<unsigned long long>(o.via.u64));
      out += buf;
      break;
    case msgpack::type::NEGATIVE_INTEGER:
      std::snprintf(buf, sizeof buf, o.via.i64 < -static_cast<int64_t>(kJsonExactMax) ? "\"%lld\"" : "%lld",
                    static_cast<long long>(o.via.i64));
      out += buf;
      break;
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64:
      if (!std::isfinite(o.via.f64)) {
        out += "null";
      } else {
        out += number_text(o.via.f64, o.type == msgpack::type::FLOAT32 ? 9 : 17);
      }
      break;
    case msgpack::type::STR: json_string(out, std::string_view(o.via.str.ptr, o.via.str.size)); break;
    case msgpack::type::BIN: {
      // Binary has no JSON form; hex keeps it lossless and readable.
      out.push_back('"');
      for (uint32_t i = 0; i < o.via.bin.size; ++i) {
        std::snprintf(buf, sizeof buf, "%02x", static_cast<unsigned char>(o.via.bin.ptr[i]));
        out += buf;
      }
      out.push_back('"');
      break;
    }
    case msgpack::type::ARRAY:
      out.push_back('[');
      for (uint32_t i = 0; i < o.via.array.size; ++i) {
        if (i) out.push_back(',');
        to_json(o.via.array.ptr[i], out);
      }
      out.push_back(']');
      break;
    case msgpack::type::MAP:
      out.push_back('{');
      for (uint32_t i = 0; i < o.via.map.size; ++i) {
        if (i) out.push_back(',');
        const auto& k = o.via.map.ptr[i].key;
        if (k.type == msgpack::type::STR) {
          json_string(out, std::string_view(k.via.str.ptr, k.via.str.size));
        } else {
          std::string key;
          to_json(k, key);
          json_string(out, key);
        }
        out.push_back(':');
        to_json(o.via.map.ptr[i].val, out);
      }
      out.push_back('}');
      break;
    case msgpack::type::EXT: out += "null"; break;
  }
}

std::string json_to_msgpack(const std::string& text, const std::string& where) {
  msgpack::sbuffer buf;
  JsonParser(text, where, buf).parse();
  return std::string(buf.data(), buf.size());
}

}  // namespace wh::io
