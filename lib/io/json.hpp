// JSON Lines, the text form of every stream: one msgpack object to one line of JSON and one JSON value back, and
// the one string escaper every JSON writer uses.
#pragma once
#include <string>
#include <string_view>

#include <msgpack.hpp>

namespace wh::io {

// Plain: JSON text. Html: JSON inside an HTML <script> block, where '<', '>' and '&' must not appear raw.
enum class JsonEscape { Plain, Html };

// Appends s as a JSON string literal: '"' and '\' escaped; every control character escaped, Plain writing \n, \r
// and \t short and the rest as \u00XX, Html writing all of them and '<', '>', '&' as \u00XX (so no "</script>"
// ends the block early).
void json_string(std::string& out, std::string_view s, JsonEscape mode = JsonEscape::Plain);

// Convert one msgpack object to a single line of JSON (no trailing newline). NaN and infinities become null;
// integers beyond +-2^53 (seeds) become decimal strings, which jq and JavaScript keep exactly.
void to_json(const msgpack::object& o, std::string& out);

// A JSON text (one value) as msgpack bytes; throws Error naming `where` on malformed JSON. Integers of up to
// 17 digits become msgpack integers, other numbers doubles.
std::string json_to_msgpack(const std::string& text, const std::string& where);

}  // namespace wh::io
