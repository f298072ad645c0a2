// JSON Lines both ways: the string escaper leaves no control character raw, json_to_msgpack keeps integers exact
// and names the column of malformed input.
#include <gtest/gtest.h>

#include <msgpack.hpp>

#include "core/error.hpp"
#include "io/json.hpp"

using namespace wh;

TEST(IoJson, ValuesRoundTripThroughMsgpack) {
  const std::string text = R"({"a":[1,-2,3.5,true,false,null],"s":"x\"\u00e9\n","big":12345678901234567,"e":1e3,"m":{}})";
  const std::string bytes = io::json_to_msgpack(text, "test");
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  std::string back;
  io::to_json(oh.get(), back);
  EXPECT_EQ(back, R"({"a":[1,-2,3.5,true,false,null],"s":"x\"é\n","big":"12345678901234567","e":1000,"m":{}})");
  const auto& big = oh.get().via.map.ptr[2].val;
  EXPECT_EQ(big.type, msgpack::type::POSITIVE_INTEGER) << "17 digits stay an integer (written as a string: it is beyond 2^53)";
}

TEST(IoJson, MalformedTextNamesWhereAndWhat) {
  for (const char* bad : {"{\"a\":}", "[1,2", "{\"a\" 1}", "tru", "\"\\q\"", "1 2", "{1:2}"}) {
    try {
      io::json_to_msgpack(bad, "in.jsonl: line 4");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("in.jsonl: line 4: not valid JSON at column ", 0), 0u) << e.what();
    }
  }
}

TEST(IoJson, StringsEscapeEveryControlCharacter) {
  std::string out;
  io::json_string(out, std::string("a\tb\x01\x1f\"\\\n\r<&>\0z", 14));
  EXPECT_EQ(out, R"("a\tb\u0001\u001f\"\\\n\r<&>\u0000z")");
  // What it writes is JSON: read back, the string is the one given.
  std::string doc = "[";
  io::json_string(doc, std::string("tab\there\x7f\x02"));
  doc += "]";
  const std::string bytes = io::json_to_msgpack(doc, "test");
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  EXPECT_EQ(oh.get().via.array.ptr[0].as<std::string>(), std::string("tab\there\x7f\x02"));
}

TEST(IoJson, HtmlStringsKeepMarkupAndControlsOutOfTheScriptBlock) {
  std::string out;
  io::json_string(out, "</script>\t&\"\n", io::JsonEscape::Html);
  EXPECT_EQ(out, R"("\u003c/script\u003e\u0009\u0026\"\u000a")");
}
