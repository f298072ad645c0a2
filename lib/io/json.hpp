// JSON Lines, the text form of every stream: one msgpack object to one line of JSON and one JSON value back.
#pragma once
#include <string>

#include <msgpack.hpp>

namespace wh::io {

// Convert one msgpack object to a single line of JSON (no trailing newline). NaN and infinities become null;
// integers beyond +-2^53 (seeds) become decimal strings, which jq and JavaScript keep exactly.
void to_json(const msgpack::object& o, std::string& out);

// A JSON text (one value) as msgpack bytes; throws Error naming `where` on malformed JSON. Integers of up to
// 17 digits become msgpack integers, other numbers doubles.
std::string json_to_msgpack(const std::string& text, const std::string& where);

}  // namespace wh::io
