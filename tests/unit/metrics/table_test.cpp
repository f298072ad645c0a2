// Result tables (lib/metrics/table): the same rows as aligned text, CSV, Markdown and JSON Lines, byte for byte;
// numbers keep full precision in CSV and JSON, non-finite ones become "-", empty or null.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <msgpack.hpp>

#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "io/json.hpp"
#include "metrics/table.hpp"

using namespace wh;
using namespace wh::metrics;

namespace {

Table sample() {
  Table t;
  t.columns = {"kind", "success", "n"};
  t.add({"flat", Cell(0.98765, 2), 120});
  t.add({"stairs-up", Cell(std::nan("")), 7});
  return t;
}

}  // namespace

TEST(MetricsTable, AlignedText) {
  EXPECT_EQ(sample().render(Format::Table),
            "kind       success    n\n"
            "flat          0.99  120\n"
            "stairs-up        -    7\n");
}

TEST(MetricsTable, Markdown) {
  EXPECT_EQ(sample().render(Format::Markdown),
            "| kind      | success |   n |\n"
            "|-----------|--------:|----:|\n"
            "| flat      |    0.99 | 120 |\n"
            "| stairs-up |       - |   7 |\n");
}

TEST(MetricsTable, CsvAndJsonKeepFullPrecisionAndQuote) {
  Table t = sample();
  t.add({"a,\"b\"", Cell(0.1), 0});
  EXPECT_EQ(t.render(Format::Csv),
            "kind,success,n\n"
            "flat,0.98765,120\n"
            "stairs-up,,7\n"
            "\"a,\"\"b\"\"\",0.1,0\n");
  EXPECT_EQ(t.render(Format::Json),
            "{\"kind\":\"flat\",\"success\":0.98765,\"n\":120}\n"
            "{\"kind\":\"stairs-up\",\"success\":null,\"n\":7}\n"
            "{\"kind\":\"a,\\\"b\\\"\",\"success\":0.1,\"n\":0}\n");
}

TEST(MetricsTable, FormatsByNameAndRowsOfTheWrongWidth) {
  EXPECT_EQ(parse_format("table"), Format::Table);
  EXPECT_EQ(parse_format("csv"), Format::Csv);
  EXPECT_EQ(parse_format("md"), Format::Markdown);
  EXPECT_EQ(parse_format("markdown"), Format::Markdown);
  EXPECT_EQ(parse_format("json"), Format::Json);
  try {
    parse_format("xml");
    ADD_FAILURE();
  } catch (const BadValue& e) {
    EXPECT_EQ(e.key, "format");
    EXPECT_STREQ(e.what(), "format 'xml': expected table, csv, md or json");
  }
  Table t = sample();
  EXPECT_THROW(t.add({"only one"}), Error);
  EXPECT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(Cell(1.23456, 1).text(false), "1.2");
  EXPECT_EQ(Cell(1.23456, 1).text(true), "1.23456");
  EXPECT_EQ(Cell(42).text(false), "42");
}

TEST(MetricsTable, JsonEscapesTabsAndControlCharacters) {
  Table t;
  t.columns = {"name\tcol", "n"};
  t.add({"a\tb\x01\rc", 1});
  const std::string json = t.render(Format::Json);
  EXPECT_EQ(json, "{\"name\\tcol\":\"a\\tb\\u0001\\rc\",\"n\":1}\n");
  // Each line is valid JSON (a strict reader refuses a raw control character) and gives the strings back.
  const std::string bytes = io::json_to_msgpack(json.substr(0, json.size() - 1), "table");
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  const auto& kv = oh.get().via.map.ptr[0];
  EXPECT_EQ(kv.key.as<std::string>(), "name\tcol");
  EXPECT_EQ(kv.val.as<std::string>(), "a\tb\x01\rc");
}
